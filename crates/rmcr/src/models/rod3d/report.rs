//! Reports of 3D equilibria (JSON, docs/rod3d.md "Output"), and the planar [`PathModel`]
//! view of the model for in-plane controls.

use super::chain_rule::Scratch;
use super::energy::Loads;
use super::layout::Kind;
use super::{Controls3, Rod3dModel, Rod3dState};
use crate::magnetics::FieldSource;
use crate::models::{
    Contact, Controls, EnergySplit, Equilibrium, Event, EventKind, FrameDetail, MagnetPose, ModuleState, PathModel,
    SegmentState, SourcePath, TipPose,
};
use crate::robot::{Part, Robot};
use crate::units::MM;
use crate::{Error, Result};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A pose in 3D: position, the body axes, and the frame as a quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipPose3 {
    /// Position, mm.
    pub position_mm: [f64; 3],
    /// Unit tangent d₁ (toward the tip).
    pub tangent: [f64; 3],
    /// Unit d₃ (for a planar robot, +z; the default reprogramming axis).
    pub normal: [f64; 3],
    /// Frame (d₁, d₂, d₃) as a unit quaternion [w, x, y, z] (global = q · body).
    pub quaternion: [f64; 4],
}

/// One module in a 3D equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModuleState3 {
    /// Module name.
    pub name: String,
    /// Centre (magnet position), mm.
    pub center_mm: [f64; 3],
    /// Unit axis of the module (toward the tip).
    pub axis: [f64; 3],
    /// Unit direction of the magnet's moment.
    pub moment_direction: [f64; 3],
    /// Module frame as a unit quaternion [w, x, y, z].
    pub quaternion: [f64; 4],
}

/// One flexible segment in a 3D equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentState3 {
    /// Segment name.
    pub name: String,
    /// Mean bending curvature |κ| over the segment, 1/mm.
    pub curvature_per_mm: f64,
    /// Mean twist rate (torsion of the material frame about the tangent), degrees per mm.
    pub twist_deg_per_mm: f64,
}

/// Contact with an obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleContact {
    /// Obstacle name.
    pub obstacle: String,
    /// Smallest surface gap, mm.
    pub gap_mm: f64,
    /// Total normal force on the robot, mN.
    pub normal_force_mn: f64,
}

/// A 3D equilibrium of the robot and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rod3dEquilibrium {
    /// `rod3d`.
    pub model: String,
    /// Whether the solver met its tolerance.
    pub converged: bool,
    /// Whether the Hessian on the tangent space of the rotations is positive definite.
    pub stable: bool,
    /// Newton iterations of the last solve.
    pub iterations: usize,
    /// Residual relative to the load scale.
    pub residual: f64,
    /// Smallest Hessian eigenvalue, N·mm/rad².
    pub min_eigenvalue: f64,
    /// Tip pose.
    pub tip: TipPose3,
    /// Modules, base to tip.
    pub modules: Vec<ModuleState3>,
    /// Segments, base to tip.
    pub segments: Vec<SegmentState3>,
    /// Node positions base to tip, mm.
    pub centerline_mm: Vec<[f64; 3]>,
    /// Element frames base to tip, unit quaternions [w, x, y, z].
    pub frames: Vec<[f64; 4]>,
    /// Active body contacts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<Contact>,
    /// Active obstacle contacts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacle_contacts: Vec<ObstacleContact>,
    /// Energy split, mJ.
    pub energy_mj: EnergySplit,
    /// Events of the path that produced this state.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<super::Event3>,
}

/// A scenario frame in 3D (its `space` block, docs/json.md "rmcr simulate"): what the planar
/// frame fields, projections on x–y, leave out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame3 {
    /// The uniform field (with a uniform source set's), mT, [x, y, z].
    pub field_mt: [f64; 3],
    /// Tip pose in 3D.
    pub tip: TipPose3,
    /// Modules in 3D, base to tip.
    pub modules: Vec<ModuleState3>,
    /// Every obstacle of the model, in order: smallest gap and total normal force (0 beyond
    /// the barrier's reach).
    pub obstacles: Vec<ObstacleContact>,
    /// Node positions base to tip, mm (with centrelines asked for, else empty and left out).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub centerline_mm: Vec<[f64; 3]>,
    /// Element frames base to tip, unit quaternions [w, x, y, z] (with the centreline).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<[f64; 4]>,
}

fn mm3(p: &Vector3<f64>) -> [f64; 3] {
    [p.x / MM, p.y / MM, p.z / MM]
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn quat(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

impl Rod3dModel {
    /// The tip pose of `rot`.
    pub(crate) fn tip(&self, rot: &[UnitQuaternion<f64>]) -> TipPose3 {
        let mut f = super::layout::Frames::default();
        self.layout.frames(rot, &mut f);
        let last = self.layout.elements.len() - 1;
        let q = self.layout.frame(rot, last);
        let p = f.nodes.last().copied().unwrap_or(self.layout.base);
        TipPose3 {
            position_mm: mm3(&p),
            tangent: arr(&f.tangent(last)),
            normal: arr(&f.q[last].column(2).into_owned()),
            quaternion: quat(&q),
        }
    }

    /// The report of `state` at `controls`, with the smallest Hessian eigenvalue.
    pub fn report3(&self, state: &Rod3dState, controls: &Controls3) -> Result<Rod3dEquilibrium> {
        self.report3_at(state, controls, 1.0, None, true)
    }

    /// The 3D report of `state` at planar-API `controls` (their load factor scaling every
    /// load but the uniform field, as in [`PathModel::report`]), with `source` acting
    /// besides the uniform field when given.
    pub fn report3_of(
        &self,
        state: &Rod3dState,
        controls: &Controls,
        source: Option<&dyn FieldSource>,
    ) -> Result<Rod3dEquilibrium> {
        controls.check(self.robot.modules().count())?;
        self.report3_at(state, &to3(controls), controls.load_factor, source, true)
    }

    /// The planar frame report and the 3D block of a scenario frame, from one analysis of
    /// `state` (with `source` besides the uniform field when given); without
    /// `detail.centerline` both leave their centrelines (and the element frames) out.
    pub fn frame_reports3(
        &self,
        state: &Rod3dState,
        controls: &Controls,
        detail: FrameDetail,
        source: Option<&dyn FieldSource>,
    ) -> Result<(Equilibrium, Frame3)> {
        controls.check(self.robot.modules().count())?;
        // a state a path has just ended at: convergence and stability from its solve (as the
        // planar rod's frame report), no eigenvalues
        let c3 = to3(controls);
        let factor = controls.load_factor.min(1.0);
        let solved_here = source.is_none() && state.solved_at.as_ref().is_some_and(|(c, f)| *c == c3 && *f == factor);
        let eq3 = self.report3_at(state, &c3, controls.load_factor, source, !solved_here)?;
        let mut eq = self.planar_report(state, &eq3, controls);
        if solved_here {
            eq.min_eigenvalue = None;
        }
        let mut f = super::layout::Frames::default();
        self.layout.frames(&state.rotations, &mut f);
        let obstacles = (0..self.obstacles.len())
            .map(|o| {
                let (force, gap) = self.obstacle_force(o, &f);
                ObstacleContact {
                    obstacle: self.obstacles[o].0.name().to_string(),
                    gap_mm: gap / MM,
                    normal_force_mn: force * 1e3,
                }
            })
            .collect();
        let b = controls.b / crate::units::MT;
        let mut frame = Frame3 {
            field_mt: [b.x, b.y, b.z],
            tip: eq3.tip,
            modules: eq3.modules,
            obstacles,
            centerline_mm: eq3.centerline_mm,
            frames: eq3.frames,
        };
        if !detail.centerline {
            eq.centerline_mm = Vec::new();
            frame.centerline_mm = Vec::new();
            frame.frames = Vec::new();
        }
        Ok((eq, frame))
    }

    /// [`PathModel::follow`] with the 3D events: snaps, attach/detach and touch/release,
    /// their tip poses in 3D.
    pub fn follow_controls(
        &self,
        state: &Rod3dState,
        path: &dyn Fn(f64) -> Controls,
    ) -> Result<(Rod3dState, Vec<super::Event3>)> {
        // the ends are checked whole (field, psi, load factor); a continuation may probe a
        // round-off beyond them
        for s in [0.0, 1.0] {
            path(s).check(self.robot.modules().count())?;
        }
        self.follow_loads(state, &|s| {
            let c = path(s);
            (to3(&c), c.load_factor.min(1.0), None)
        })
    }

    /// The one ramp from the straight robot to `controls`
    /// ([`ramp_from_straight`](crate::models::ramp_from_straight): the same single path, so
    /// the same state) with the 3D events, their `at` the load fraction.
    pub fn ramp3_from_straight(&self, controls: &Controls) -> Result<(Rod3dState, Vec<super::Event3>)> {
        controls.check(self.robot.modules().count())?;
        self.follow_controls(&self.straight(), &|s| controls.scaled(s))
    }

    /// [`report3`](Self::report3) with every load but the uniform field scaled by `factor`
    /// (the load factor of a ramp). With `analyse` false (a state its solve has just ended
    /// at these controls) convergence and stability are the solve's and `min_eigenvalue` is
    /// NaN: no Hessian is assembled, factorised or diagonalised.
    fn report3_at(
        &self,
        state: &Rod3dState,
        controls: &Controls3,
        factor: f64,
        extra: Option<&dyn FieldSource>,
        analyse: bool,
    ) -> Result<Rod3dEquilibrium> {
        self.check_controls(controls)?;
        self.check_state(state)?;
        let mut ws = Scratch::new(&self.layout);
        let loads = Loads { b: controls.b, psi: &controls.psi, factor, extra };
        let rot = &state.rotations;
        let evaluated = match analyse {
            true => self.evaluate(rot, &loads, &mut ws, true),
            false => self.evaluate_gradient(rot, &loads, &mut ws),
        };
        if evaluated.is_none() {
            return Err(Error::Invalid { message: "the rod3d state interpenetrates".into() });
        }
        let residual = crate::models::rod::newton::inf_norm(&ws.grad) / self.moment_scale(&loads);
        let min_eig = match analyse {
            true => ws.hess.clone().symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min),
            false => f64::NAN,
        };
        let f = &ws.frames;
        let layout = &self.layout;
        let mut modules = Vec::new();
        let mut segments = Vec::new();
        for (pi, part) in self.robot.parts.iter().enumerate() {
            let first = layout.elements.iter().position(|e| e.part == pi).unwrap_or(0);
            let last = layout.elements.iter().rposition(|e| e.part == pi).unwrap_or(0);
            match part {
                Part::Module(m) => {
                    let Kind::Module { module } = layout.elements[first].kind else { continue };
                    let q = layout.frame(rot, first);
                    let c = layout.point(f, first, 0.5 * layout.elements[first].length);
                    let md = f.q[first] * self.moment_direction(module, controls.psi[module]);
                    modules.push(ModuleState3 {
                        name: m.name.clone(),
                        center_mm: mm3(&c),
                        axis: arr(&f.tangent(first)),
                        moment_direction: arr(&md),
                        quaternion: quat(&q),
                    });
                }
                Part::Segment(s) => {
                    let (bend, twist, _) = self.segment_rotation(rot, first, last);
                    segments.push(SegmentState3 {
                        name: s.name.clone(),
                        curvature_per_mm: bend / s.length * MM,
                        twist_deg_per_mm: (twist / s.length * MM).to_degrees(),
                    });
                }
            }
        }
        let mut contacts: Vec<Contact> = Vec::new();
        for p in &self.pairs {
            let gap = self.pair_gap(p, f);
            if gap >= self.barrier.reach {
                continue;
            }
            let name = |k: usize| self.robot.parts[layout.elements[k].part].name().to_string();
            let (a, b) = (name(p.a.element), name(p.b.element));
            let force = self.pair_force(p, f) * 1e3;
            match contacts.iter_mut().find(|c| c.a == a && c.b == b) {
                Some(c) => {
                    c.gap_mm = c.gap_mm.min(gap / MM);
                    c.normal_force_mn += force;
                }
                None => contacts.push(Contact { a, b, gap_mm: gap / MM, normal_force_mn: force }),
            }
        }
        let obstacle_contacts = (0..self.obstacles.len())
            .filter_map(|o| {
                let (force, gap) = self.obstacle_force(o, f);
                (gap < self.barrier.reach).then(|| ObstacleContact {
                    obstacle: self.obstacles[o].0.name().to_string(),
                    gap_mm: gap / MM,
                    normal_force_mn: force * 1e3,
                })
            })
            .collect();
        let s = ws.split;
        let mj = |e: f64| e * 1e3;
        let (converged, stable) = match analyse {
            true => (residual <= self.options.tolerance || located(&ws), min_eig > 0.0),
            // the path's solve converged (else the path failed) and judged the stability
            false => (true, state.stable),
        };
        Ok(Rod3dEquilibrium {
            model: "rod3d".into(),
            converged,
            stable,
            iterations: state.iterations,
            residual,
            min_eigenvalue: min_eig * 1e3,
            tip: self.tip(rot),
            modules,
            segments,
            centerline_mm: f.nodes.iter().map(mm3).collect(),
            frames: (0..layout.elements.len()).map(|i| quat(&layout.frame(rot, i))).collect(),
            contacts,
            obstacle_contacts,
            energy_mj: EnergySplit {
                elastic: mj(s.elastic),
                field: mj(s.field),
                interaction: mj(s.interaction),
                gravity: mj(s.gravity),
                loads: mj(s.loads),
                contact: mj(s.contact),
            },
            events: Vec::new(),
        })
    }

    /// Over the joints from the element before a segment (or the clamp) to the element after
    /// it (if any): Σ|φ_bend|, Σ φ_twist and Σ φ_z (rad).
    fn segment_rotation(&self, rot: &[UnitQuaternion<f64>], first: usize, last: usize) -> (f64, f64, f64) {
        let layout = &self.layout;
        let (mut bend, mut twist, mut z) = (0.0, 0.0, 0.0);
        for j in layout.joints.iter().filter(|j| j.b >= first && j.b <= last + 1) {
            let qa = j.a.map_or(layout.base_q, |a| layout.frame(rot, a));
            let phi = (qa.inverse() * layout.frame(rot, j.b)).scaled_axis();
            bend += phi.yz().norm();
            twist += phi.x;
            z += phi.z;
        }
        (bend, twist, z)
    }

    /// Unwrapped in-plane angles of the element tangents (their projections on x–y), rad.
    fn planar_angles(&self, rot: &[UnitQuaternion<f64>]) -> Vec<f64> {
        let base = self.layout.base_q * Vector3::x();
        let mut prev = base.y.atan2(base.x);
        let mut f = super::layout::Frames::default();
        self.layout.frames(rot, &mut f);
        (0..self.layout.elements.len())
            .map(|i| {
                let t = f.tangent(i);
                let a = t.y.atan2(t.x);
                let d = (a - prev + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
                prev += d;
                prev
            })
            .collect()
    }

    fn planar_tip(&self, rot: &[UnitQuaternion<f64>]) -> TipPose {
        let t = self.tip(rot);
        TipPose {
            position_mm: [t.position_mm[0], t.position_mm[1]],
            angle_deg: self.planar_angles(rot).last().copied().unwrap_or(0.0).to_degrees(),
        }
    }

    /// The planar report (projection on x–y) of a 3D report.
    fn planar_report(&self, state: &Rod3dState, eq: &Rod3dEquilibrium, controls: &Controls) -> Equilibrium {
        let angles = self.planar_angles(&state.rotations);
        let layout = &self.layout;
        let modules = eq
            .modules
            .iter()
            .zip(layout.modules.iter())
            .enumerate()
            .map(|(i, (m, md))| ModuleState {
                name: m.name.clone(),
                center_mm: [m.center_mm[0], m.center_mm[1]],
                axis_angle_deg: angles[md.element].to_degrees(),
                moment_angle_deg: (angles[md.element] + controls.psi[i]).to_degrees(),
            })
            .collect();
        let mut segments = Vec::new();
        for (pi, part) in self.robot.parts.iter().enumerate() {
            let Part::Segment(s) = part else { continue };
            let first = layout.elements.iter().position(|e| e.part == pi).unwrap_or(0);
            let last = layout.elements.iter().rposition(|e| e.part == pi).unwrap_or(0);
            let (_, _, z) = self.segment_rotation(&state.rotations, first, last);
            segments.push(SegmentState { name: s.name.clone(), curvature_per_mm: z / s.length * MM });
        }
        Equilibrium {
            model: "rod3d".into(),
            converged: eq.converged,
            stable: eq.stable,
            iterations: eq.iterations,
            residual: eq.residual,
            min_eigenvalue: Some(eq.min_eigenvalue),
            tip: self.planar_tip(&state.rotations),
            modules,
            segments,
            centerline_mm: eq.centerline_mm.iter().map(|p| [p[0], p[1]]).collect(),
            contacts: eq.contacts.clone(),
            energy_mj: Some(eq.energy_mj),
            events: Vec::new(),
        }
    }

    fn planar_event(&self, e: &super::Event3, before: &TipPose, after: &TipPose) -> Option<Event> {
        let kind = match e.kind {
            super::Event3Kind::Snap => EventKind::Snap,
            super::Event3Kind::Attach => EventKind::Attach,
            super::Event3Kind::Detach => EventKind::Detach,
            _ => return None,
        };
        let modules = e.bodies.clone().filter(|_| kind != EventKind::Snap);
        Some(Event {
            kind,
            at: e.at,
            tip_before: *before,
            tip_after: *after,
            module_distance_mm: e.module_distance_mm,
            modules,
        })
    }
}

impl Rod3dModel {
    /// The planar view of a path's 3D events (snaps, attach, detach; touch/release have no
    /// planar kind and are left out), their tip angles unwrapped next to the end state's.
    pub fn planar_events(&self, end: Rod3dState, events: &[super::Event3]) -> (Rod3dState, Vec<Event>) {
        let reference = self.planar_tip(&end.rotations).angle_deg.to_radians();
        let events = events
            .iter()
            .filter_map(|e| {
                self.planar_event(e, &planar_pose(&e.tip_before, reference), &planar_pose(&e.tip_after, reference))
            })
            .collect();
        (end, events)
    }
}

/// The solver's second convergence test (`newton.rs`): a positive definite Hessian (last
/// assembled in `ws`) whose Newton step is at most the planar rod's `LOCATED_STEP`.
fn located(ws: &Scratch) -> bool {
    let n = ws.grad.len();
    let mut factor = vec![0.0; n * n];
    if crate::numerics::dense::cholesky(&ws.hess, 0.0, &mut factor).is_err() {
        return false;
    }
    let mut step = ws.grad.clone();
    crate::numerics::dense::cholesky_solve(&factor, &mut step);
    crate::numerics::inf_norm(&step) <= crate::models::rod::newton::LOCATED_STEP
}

fn to3(c: &Controls) -> Controls3 {
    Controls3 { b: c.b, psi: c.psi.clone() }
}

fn planar_pose(t: &TipPose3, reference: f64) -> TipPose {
    let a = t.tangent[1].atan2(t.tangent[0]);
    let two_pi = 2.0 * std::f64::consts::PI;
    let a = a + ((reference - a) / two_pi).round() * two_pi;
    TipPose { position_mm: [t.position_mm[0], t.position_mm[1]], angle_deg: a.to_degrees() }
}

/// The planar view: in-plane controls (field in x–y), reports projected on x–y. Events:
/// snaps, attach and detach (touch/release have no planar kind and are left out); their
/// tip angles are unwrapped next to the end state's. The controls' load factor scales every
/// load but the uniform field (dead loads, gravity, interaction), along paths and in
/// reports, as in the planar models.
impl PathModel for Rod3dModel {
    type State = Rod3dState;

    fn name(&self) -> &'static str {
        "rod3d"
    }

    fn straight(&self) -> Rod3dState {
        Rod3dModel::straight(self)
    }

    fn follow(&self, state: &Rod3dState, path: &dyn Fn(f64) -> Controls) -> Result<(Rod3dState, Vec<Event>)> {
        let (st, events) = self.follow_controls(state, path)?;
        Ok(self.planar_events(st, &events))
    }

    fn follow_in(&self, state: &Rod3dState, path: &SourcePath) -> Result<(Rod3dState, Vec<Event>)> {
        for s in [0.0, 1.0] {
            path(s).0.check(self.robot.modules().count())?;
        }
        let (st, events) = self.follow_loads(state, &|s| {
            let (c, src) = path(s);
            (to3(&c), c.load_factor.min(1.0), Some(src))
        })?;
        Ok(self.planar_events(st, &events))
    }

    fn report_in(&self, state: &Rod3dState, controls: &Controls, source: &dyn FieldSource) -> Result<Equilibrium> {
        let eq = self.report3_of(state, controls, Some(source))?;
        Ok(self.planar_report(state, &eq, controls))
    }

    fn robot(&self) -> &Robot {
        Rod3dModel::robot(self)
    }

    fn frame_reports(
        &self,
        state: &Rod3dState,
        controls: &Controls,
        detail: FrameDetail,
        source: Option<&dyn FieldSource>,
    ) -> Result<(Equilibrium, Option<Frame3>)> {
        self.frame_reports3(state, controls, detail, source).map(|(eq, f)| (eq, Some(f)))
    }

    fn report(&self, state: &Rod3dState, controls: &Controls) -> Result<Equilibrium> {
        let eq = self.report3_of(state, controls, None)?;
        Ok(self.planar_report(state, &eq, controls))
    }

    /// The magnets in 3D (the planar view does not flatten them).
    fn magnets(&self, state: &Rod3dState, controls: &Controls) -> Result<Vec<MagnetPose>> {
        let c = to3(controls);
        self.check_controls(&c)?;
        self.check_state(state)?;
        // the poses only: no energy, no Hessian
        let layout = &self.layout;
        let mut f = super::layout::Frames::default();
        layout.frames(&state.rotations, &mut f);
        Ok(layout
            .modules
            .iter()
            .zip(self.robot.modules())
            .enumerate()
            .map(|(i, (md, m))| {
                let k = md.element;
                MagnetPose {
                    name: m.name.clone(),
                    position: layout.point(&f, k, 0.5 * layout.elements[k].length),
                    axis: f.tangent(k),
                    moment: f.q[k] * self.moment_direction(i, c.psi[i]) * md.moment,
                }
            })
            .collect())
    }

    /// Not answered yet: the 3D rod's interaction field at a magnet is not exposed, and the
    /// applied field alone would be a wrong answer.
    fn field_at_magnet(&self, _state: &Rod3dState, _controls: &Controls, _module: usize) -> Result<Vector3<f64>> {
        Err(Error::Invalid {
            message: "the rod3d model does not answer field_at_magnet (nor magnet_torque) yet".into(),
        })
    }
}
