//! The `rod` model: a planar Kirchhoff rod — inextensible, unshearable —
//! discretised along every flexible segment and carrying the rigid modules at their true
//! length, loaded by magnet torques and forces from any field source, magnet–magnet
//! interaction, magnetised segments, dead loads, optional gravity, and kept free of
//! interpenetration by a contact barrier. Equilibria are minima of the total potential
//! energy, found by Newton's method with the exact Hessian; paths are followed
//! quasi-statically with snap, attach and detach events. See `docs/rod-model.md`.
//!
//! With interaction, gravity and contact off, in a uniform field, the bending moment is
//! piecewise constant and the discrete element angles coincide with the exact arcs of the
//! `pcc` model at the element midpoints (docs/validation.md, "chain of magnets").
//!
//! ```
//! use rmcr::prelude::*;
//! use rmcr::models::EventKind;
//!
//! // Turn MRM-1 of the paper's robot from psi 0 to −225° at 4 mT (the paper's Step-1).
//! let robot = Robot::builtin("paper-rmcr")?;
//! let model = RodModel::new(&robot, RodOptions::default())?;
//! let at = Controls::new(&robot).field_mt_deg(4.0, 90.0);
//! let path = |s: f64| at.clone().psi_deg("MRM-1", -225.0 * s).expect("a reprogrammable module");
//! let (state, events) = model.follow(&model.straight(), &path)?;
//! assert!(events.iter().any(|e| e.kind == EventKind::Attach));
//! let eq = model.report(&state, &path(1.0))?;
//! assert!(eq.converged && eq.stable && !eq.contacts.is_empty());
//! # Ok::<(), rmcr::Error>(())
//! ```

pub(crate) mod branches;
mod chain_rule;
pub(crate) mod contact;
mod continuation;
mod discretization;
mod energy;
mod interaction;
pub(crate) mod jet;
mod magnets;
pub(crate) mod newton;
mod path_model;
pub(crate) mod sensitivity;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_derivatives;

use super::{Contact, Controls, EnergySplit, Equilibrium, ModuleState, SegmentState, TipPose};
use crate::magnetics::FieldSource;
use crate::robot::{LoadPoint, Part, Robot};
use crate::units::MM;
use crate::{Error, Result};
use contact::{Barrier, Pair};
use discretization::{ElementKind, Layout};
use energy::{Loads, Scratch};
pub use interaction::InteractionModel;

/// Most elements of a discretised robot (segments' elements and modules): the dense Newton
/// matrices of that many unknowns take 1.6 GB. Raise it when the factorisation exploits
/// the chain's structure.
pub const MAX_ELEMENTS: usize = 10_000;
use nalgebra::Vector2;
pub use path_model::solve_from_straight;
use std::sync::Arc;

/// Settings of the rod model, validated when set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodOptions {
    elements_per_mm: f64,
    gravity: Option<Vector2<f64>>,
    interaction: bool,
    interaction_model: InteractionModel,
    contact: bool,
    tolerance: f64,
    max_iterations: usize,
    barrier_reach: f64,
    barrier_stiffness: f64,
    max_newton_step: f64,
    max_step: f64,
    min_step: f64,
    max_angle_change: f64,
    work_budget: usize,
    dense_hessian: bool,
}

impl Default for RodOptions {
    /// 1 element/mm, gravity off, interaction and contact on, tolerance 1e-9, barrier reach
    /// 0.1 mm and stiffness 1 N/m.
    fn default() -> Self {
        RodOptions {
            elements_per_mm: 1.0,
            gravity: None,
            interaction: true,
            interaction_model: InteractionModel::Dipole,
            contact: true,
            tolerance: 1e-9,
            max_iterations: 200,
            barrier_reach: 0.1 * MM,
            barrier_stiffness: 1.0,
            max_newton_step: 0.5,
            max_step: 1.0,
            min_step: 1e-6,
            max_angle_change: 0.1,
            work_budget: 20_000,
            dense_hessian: false,
        }
    }
}

impl RodOptions {
    /// Elements per millimetre of flexible segment (0.05–50; at least two per segment).
    pub fn with_elements_per_mm(mut self, n: f64) -> Result<Self> {
        if !(n.is_finite() && (0.05..=50.0).contains(&n)) {
            return Err(Error::out_of_range("rod elements per mm", n, "0.05 ≤ n ≤ 50"));
        }
        self.elements_per_mm = n;
        Ok(self)
    }

    /// Gravity along `direction` (any non-zero in-plane vector, normalised; g = 9.80665 m/s²),
    /// or off with `None`.
    pub fn with_gravity(mut self, direction: Option<[f64; 2]>) -> Result<Self> {
        self.gravity = match direction {
            None => None,
            Some(d) => {
                let v = Vector2::new(d[0], d[1]);
                let n = v.norm();
                if !(n.is_finite() && n > 0.0) {
                    return Err(Error::out_of_range("gravity direction length", n, "a finite non-zero vector"));
                }
                Some(v / n)
            }
        };
        Ok(self)
    }

    /// Magnet–magnet interaction on or off.
    pub fn with_interaction(mut self, on: bool) -> Self {
        self.interaction = on;
        self
    }

    /// How module magnets interact: point dipoles (default) or the exact ring fields.
    pub fn with_interaction_model(mut self, model: InteractionModel) -> Self {
        self.interaction_model = model;
        self
    }

    /// Contact (module–module and module–rod) on or off.
    pub fn with_contact(mut self, on: bool) -> Self {
        self.contact = on;
        self
    }

    /// Convergence tolerance on ‖∇E‖∞ relative to the load scale (0 < tol ≤ 1e-4).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance <= 1e-4) {
            return Err(Error::out_of_range("rod tolerance", tolerance, "0 < tolerance ≤ 1e-4"));
        }
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Newton iteration limit per solve (≥ 1); the descent of a snap may go on for what is
    /// left of the path's work budget (docs/rod-model.md, "Budget").
    pub fn with_max_iterations(mut self, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::out_of_range("rod max iterations", 0.0, "≥ 1"));
        }
        self.max_iterations = n;
        Ok(self)
    }

    /// Contact barrier: reach ĝ in mm (0.001–1) and stiffness κ in N/m (> 0).
    pub fn with_barrier(mut self, reach_mm: f64, stiffness_n_per_m: f64) -> Result<Self> {
        if !(reach_mm.is_finite() && (0.001..=1.0).contains(&reach_mm)) {
            return Err(Error::out_of_range("barrier reach (mm)", reach_mm, "0.001 ≤ reach ≤ 1"));
        }
        if !(stiffness_n_per_m.is_finite() && stiffness_n_per_m > 0.0) {
            return Err(Error::out_of_range("barrier stiffness (N/m)", stiffness_n_per_m, "> 0"));
        }
        self.barrier_reach = reach_mm * MM;
        self.barrier_stiffness = stiffness_n_per_m;
        Ok(self)
    }

    /// Largest and smallest continuation step as fractions of a path (0 < min < max ≤ 1).
    pub fn with_steps(mut self, max_step: f64, min_step: f64) -> Result<Self> {
        if !(max_step > 0.0 && max_step <= 1.0) {
            return Err(Error::out_of_range("rod max continuation step", max_step, "0 < step ≤ 1"));
        }
        if !(min_step > 0.0 && min_step < max_step) {
            return Err(Error::out_of_range("rod min continuation step", min_step, "0 < min < max step"));
        }
        self.max_step = max_step;
        self.min_step = min_step;
        Ok(self)
    }

    /// Newton iterations one path (a `follow`, or the load ramp of a solve from straight)
    /// may spend in total — correctors, snaps and event location included — before it fails
    /// with its residual (≥ 1; default 20 000, docs/rod-model.md "Budget").
    pub fn with_work_budget(mut self, iterations: usize) -> Result<Self> {
        if iterations == 0 {
            return Err(Error::out_of_range("rod work budget (Newton iterations)", 0.0, "≥ 1"));
        }
        self.work_budget = iterations;
        Ok(self)
    }

    /// Factorise and analyse the Hessian as a dense n × n matrix (O(n³)) instead of by its
    /// chain structure (O(n + r³)): the same matrix and the same results to round-off, for
    /// checking and comparison only (docs/rod-model.md, "Solver").
    pub fn with_dense_hessian(mut self, dense: bool) -> Self {
        self.dense_hessian = dense;
        self
    }

    /// Elements per mm.
    pub fn elements_per_mm(&self) -> f64 {
        self.elements_per_mm
    }
    /// Unit gravity direction, if gravity is on.
    pub fn gravity(&self) -> Option<Vector2<f64>> {
        self.gravity
    }
    /// Whether magnet–magnet interaction is on.
    pub fn interaction(&self) -> bool {
        self.interaction
    }
    /// How module magnets interact.
    pub fn interaction_model(&self) -> InteractionModel {
        self.interaction_model
    }
    /// Whether contact is on.
    pub fn contact(&self) -> bool {
        self.contact
    }
    /// Relative convergence tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

/// The controls as the solver takes them: the in-plane field (T) and psi (rad); the load
/// factor travels beside them. Converted from [`Controls`] at the model's boundary.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanarControls {
    pub b: Vector2<f64>,
    pub psi: Vec<f64>,
}

/// A dead load located on the discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlacedLoad {
    element: usize,
    offset: f64,
    force: Vector2<f64>,
    moment: f64,
}

/// An equilibrium of the rod model (warm start for the next solve). It serialises without
/// its caches (the controls it was last solved at and its Hessian's factor): a state read
/// back solves the first point of its next path again.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RodState {
    /// Tangent angle of every unknown element, rad (unwrapped).
    pub theta: Vec<f64>,
    /// Per module–module contact pair: whether the modules are attached (hysteresis:
    /// attached below half the barrier reach, detached beyond the reach).
    pub attached: Vec<bool>,
    /// Newton iterations of the last solve.
    pub iterations: usize,
    /// Relative residual of the last solve.
    pub residual: f64,
    /// Whether the Hessian was positive definite.
    pub stable: bool,
    /// The controls and load factor this state was last converged at, so that a path
    /// starting there need not solve its first point again.
    #[serde(skip)]
    pub(crate) solved_at: Option<(PlanarControls, f64)>,
    /// Cholesky factor of the (positive definite) Hessian at `solved_at`, when the solve
    /// ended with one: the next path's tangent predictor.
    #[serde(skip)]
    pub(crate) factor: Option<Arc<crate::numerics::ChainFactor>>,
}

/// The rod model of one robot.
#[derive(Debug, Clone)]
pub struct RodModel {
    robot: Robot,
    layout: Layout,
    options: RodOptions,
    background: Option<Arc<dyn FieldSource>>,
    /// The three-axis coil system of the background, when it has one: its currents are
    /// inputs of the sensitivities (`sensitivity::Input::CoilCurrent`).
    coils: Option<crate::magnetics::HelmholtzSystem>,
    pairs: Vec<Pair>,
    barrier: Barrier,
    dead_loads: Vec<PlacedLoad>,
    thinnest_radius: f64,
}

impl RodModel {
    /// Discretises `robot`.
    pub fn new(robot: &Robot, options: RodOptions) -> Result<Self> {
        let layout = Layout::new(robot, options.elements_per_mm)?;
        if options.interaction
            && options.interaction_model == InteractionModel::Exact
            && let Some(m) = robot.modules().find(|m| m.magnet.geometry.is_none())
        {
            return Err(Error::Invalid {
                message: format!(
                    "interaction = \"exact\" needs every module's magnet shape; module '{}' gives only its moment",
                    m.name
                ),
            });
        }
        let pairs = if options.contact { contact::pairs(&layout) } else { Vec::new() };
        let dead_loads = robot
            .loads
            .iter()
            .map(|l| {
                let s = match l.at {
                    LoadPoint::Tip => layout.length,
                    LoadPoint::ArcLength(s) => s,
                };
                if !(s >= 0.0 && s <= layout.length * (1.0 + 1e-12)) {
                    return Err(Error::out_of_range(
                        "dead load arc length (m)",
                        s,
                        format!("0 ≤ s ≤ {}", layout.length),
                    ));
                }
                let (element, offset) = layout.locate(s);
                Ok(PlacedLoad { element, offset, force: l.force, moment: l.moment })
            })
            .collect::<Result<Vec<_>>>()?;
        let thinnest_radius = pairs.iter().map(|p| p.a.radius.min(p.b.radius)).fold(f64::INFINITY, f64::min);
        Ok(RodModel {
            robot: robot.clone(),
            barrier: Barrier { reach: options.barrier_reach, stiffness: options.barrier_stiffness },
            layout,
            options,
            background: None,
            coils: None,
            pairs,
            dead_loads,
            thinnest_radius,
        })
    }

    /// Adds a non-uniform background field source acting on every magnet (torque and
    /// gradient force) besides the uniform field of the controls.
    pub fn with_background(mut self, source: Arc<dyn FieldSource>) -> Self {
        self.background = Some(source);
        self
    }

    /// Adds the field sources `set` as the background ([`with_background`](Self::with_background)),
    /// with its three-axis coil system (it must have exactly one) known as such: the
    /// sensitivities then take each pair's current as an input.
    pub fn with_background_coils(mut self, set: crate::magnetics::SourceSet) -> Result<Self> {
        self.coils = Some(set.coil_system()?.clone());
        self.background = Some(Arc::new(set));
        Ok(self)
    }

    /// The background's coil system, when the background was given with
    /// [`with_background_coils`](Self::with_background_coils).
    pub fn coils(&self) -> Option<&crate::magnetics::HelmholtzSystem> {
        self.coils.as_ref()
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The options.
    pub fn options(&self) -> &RodOptions {
        &self.options
    }

    /// Number of unknowns (element angles).
    pub fn unknowns(&self) -> usize {
        self.layout.n_dof
    }

    fn straight_state(&self) -> RodState {
        RodState {
            theta: self.layout.straight(),
            attached: vec![false; self.module_pairs().count()],
            iterations: 0,
            residual: 0.0,
            stable: true,
            solved_at: None,
            factor: None,
        }
    }

    fn module_pairs(&self) -> impl Iterator<Item = &Pair> {
        self.pairs.iter().filter(|p| p.modules.is_some())
    }

    fn check_controls(&self, c: &PlanarControls) -> Result<()> {
        if c.psi.len() != self.layout.modules.len() {
            return Err(Error::Invalid {
                message: format!("{} psi values given for {} modules", c.psi.len(), self.layout.modules.len()),
            });
        }
        if let Some(p) = c.psi.iter().find(|p| !p.is_finite()) {
            return Err(Error::out_of_range("psi (rad)", *p, "a finite angle"));
        }
        crate::magnetics::check_applied_field(&c.b)?;
        Ok(())
    }

    /// `c` as the solver takes it (checked: in-plane field, one psi per module) and its
    /// load factor.
    pub(crate) fn planar(&self, c: &Controls) -> Result<(PlanarControls, f64)> {
        let b = c.planar_field("rod", self.layout.modules.len())?;
        Ok((PlanarControls { b, psi: c.psi.clone() }, c.load_factor))
    }

    /// One Newton solve at `controls` warm-started from `start` (no continuation).
    pub fn solve(&self, start: &RodState, controls: &Controls) -> Result<RodState> {
        let (controls, factor) = self.planar(controls)?;
        let mut ws = Scratch::new(&self.layout);
        let loads = Loads { b: controls.b, psi: &controls.psi, factor, extra: None };
        let m = self.minimise(&start.theta, &loads, &mut ws)?;
        let attached = self.attachment(&m.theta, &start.attached, &mut ws);
        Ok(RodState {
            theta: m.theta,
            attached,
            iterations: m.iterations,
            residual: m.residual,
            stable: m.stable,
            solved_at: Some((controls, factor)),
            factor: None,
        })
    }

    /// Updated attachment flags of the module pairs for `theta` (with hysteresis).
    fn attachment(&self, theta: &[f64], before: &[bool], ws: &mut Scratch) -> Vec<bool> {
        self.layout.nodes(theta, &mut ws.nodes);
        self.module_pairs()
            .enumerate()
            .map(|(i, p)| {
                let gap = self.pair_state(p, &ws.nodes).gap;
                let was = before.get(i).copied().unwrap_or(false);
                if was { gap < self.barrier.reach } else { gap < 0.5 * self.barrier.reach }
            })
            .collect()
    }

    /// Centre distance (mm) of the modules of module pair `i`.
    fn module_distance_mm(&self, i: usize, theta: &[f64], ws: &mut Scratch) -> (f64, [String; 2]) {
        let Some(p) = self.module_pairs().nth(i) else { return (f64::NAN, [String::new(), String::new()]) };
        self.layout.nodes(theta, &mut ws.nodes);
        let centre =
            |b: &contact::Body| self.layout.point(&ws.nodes, b.element, 0.5 * self.layout.elements[b.element].length);
        let d = (centre(&p.a) - centre(&p.b)).norm() / MM;
        (d, [self.body_name(&p.a), self.body_name(&p.b)])
    }

    fn body_name(&self, b: &contact::Body) -> String {
        self.robot.parts[self.layout.elements[b.element].part].name().to_string()
    }

    /// Smallest surface gap over every body pair that may touch, mm (≤ 0 means
    /// interpenetration, which the solver never accepts); infinite without contact pairs.
    pub fn clearance_mm(&self, state: &RodState) -> f64 {
        let mut frames = discretization::Frames::default();
        if state.theta.len() != self.layout.n_dof {
            return f64::NAN;
        }
        self.layout.nodes(&state.theta, &mut frames);
        self.pairs.iter().map(|p| self.pair_state(p, &frames).gap / MM).fold(f64::INFINITY, f64::min)
    }

    /// Tip pose of a state (mm, degrees).
    fn tip(&self, theta: &[f64], ws: &mut Scratch) -> TipPose {
        self.layout.nodes(theta, &mut ws.nodes);
        let p = ws.nodes.nodes.last().copied().unwrap_or(self.layout.base);
        TipPose { position_mm: to_mm(&p), angle_deg: self.tip_angle(theta).to_degrees() }
    }

    /// Tangent at the tip: the last element's angle, plus the half-element rotation of a
    /// dead tip moment (M l / 2EI) that the midpoint angle does not see.
    pub(crate) fn tip_angle(&self, theta: &[f64]) -> f64 {
        let last = self.layout.elements.len() - 1;
        let mut a = self.layout.angle(theta, last);
        if let ElementKind::Flexible { ei, .. } = self.layout.elements[last].kind {
            for l in self.dead_loads.iter().filter(|l| l.element == last) {
                a += l.moment * l.offset * 0.5 / ei;
            }
        }
        a
    }

    /// The report of `state` at `controls` (docs/json.md; events empty: the path adds them).
    pub fn equilibrium(&self, state: &RodState, controls: &Controls) -> Result<Equilibrium> {
        self.equilibrium_in(state, controls, None)
    }

    /// [`equilibrium`](Self::equilibrium) with `extra` acting besides the background.
    pub fn equilibrium_in(
        &self,
        state: &RodState,
        controls: &Controls,
        extra: Option<&dyn FieldSource>,
    ) -> Result<Equilibrium> {
        let (planar, factor) = self.planar(controls)?;
        let mut ws = Scratch::new(&self.layout);
        let loads = Loads { b: planar.b, psi: &planar.psi, factor, extra };
        let theta = &state.theta;
        if theta.len() != self.layout.n_dof {
            return Err(Error::Invalid {
                message: format!("rod state has {} angles, the model {}", theta.len(), self.layout.n_dof),
            });
        }
        let Some(_) = self.evaluate(theta, &loads, &mut ws, true) else {
            return Err(self.interpenetration("the rod state", theta));
        };
        let residual = newton::inf_norm(&ws.grad) / self.moment_scale(&loads);
        let converged = self.converged_at(residual, &ws);
        let min_eig = Self::smallest_eigenvalue(&ws);
        Ok(self.describe(state, controls, &mut ws, (residual, converged), min_eig > 0.0, Some(min_eig * 1e3)))
    }

    /// The light report of a simulation frame ([`PathModel::frame_report`]): the energy
    /// without derivatives, residual and stability from the solve at these controls.
    fn light_equilibrium(&self, state: &RodState, controls: &Controls) -> Result<Equilibrium> {
        let (planar, factor) = self.planar(controls)?;
        let mut ws = Scratch::new(&self.layout);
        let loads = Loads { b: planar.b, psi: &planar.psi, factor, extra: None };
        if state.theta.len() != self.layout.n_dof || self.evaluate(&state.theta, &loads, &mut ws, false).is_none() {
            return Err(Error::Invalid { message: "the rod state is malformed or interpenetrates".into() });
        }
        // The state was solved at these controls: it met the solver's convergence test.
        Ok(self.describe(state, controls, &mut ws, (state.residual, true), state.stable, None))
    }

    /// The report of `state` from the evaluation last made in `ws` (nodes, energy split) and
    /// the given diagnosis (relative residual and whether it passed the convergence test,
    /// `min_eigenvalue` in N·mm/rad²).
    fn describe(
        &self,
        state: &RodState,
        controls: &Controls,
        ws: &mut Scratch,
        (residual, converged): (f64, bool),
        stable: bool,
        min_eigenvalue: Option<f64>,
    ) -> Equilibrium {
        let theta = &state.theta;
        let split = ws.split;
        let layout = &self.layout;
        let nodes = ws.nodes.clone();
        let mut modules = Vec::new();
        let mut segments = Vec::new();
        let mut module_index = 0;
        for (pi, part) in self.robot.parts.iter().enumerate() {
            let first = layout.elements.iter().position(|e| e.part == pi).unwrap_or(0);
            let last = layout.elements.iter().rposition(|e| e.part == pi).unwrap_or(0);
            match part {
                Part::Module(m) => {
                    let a = layout.angle(theta, first);
                    let c = layout.point(&nodes, first, 0.5 * layout.elements[first].length);
                    modules.push(ModuleState {
                        name: m.name.clone(),
                        center_mm: to_mm(&c),
                        axis_angle_deg: a.to_degrees(),
                        moment_angle_deg: (a + controls.psi[module_index]).to_degrees(),
                    });
                    module_index += 1;
                }
                Part::Segment(s) => {
                    let before = if first == 0 { layout.base_angle } else { layout.angle(theta, first - 1) };
                    let after = if last + 1 < layout.elements.len() {
                        layout.angle(theta, last + 1)
                    } else {
                        self.tip_angle(theta)
                    };
                    segments.push(SegmentState {
                        name: s.name.clone(),
                        curvature_per_mm: (after - before) / s.length * MM,
                    });
                }
            }
        }
        // One entry per pair of bodies (a module against a whole segment sums its elements).
        let mut contacts: Vec<Contact> = Vec::new();
        for p in &self.pairs {
            let st = self.pair_state(p, &nodes);
            if st.gap >= self.barrier.reach {
                continue;
            }
            let (a, b) = (self.body_name(&p.a), self.body_name(&p.b));
            match contacts.iter_mut().find(|c| c.a == a && c.b == b) {
                Some(c) => {
                    c.gap_mm = c.gap_mm.min(st.gap / MM);
                    c.normal_force_mn += st.normal_force * 1e3;
                }
                None => contacts.push(Contact { a, b, gap_mm: st.gap / MM, normal_force_mn: st.normal_force * 1e3 }),
            }
        }
        let mj = |e: f64| e * 1e3;
        Equilibrium {
            model: "rod".into(),
            converged,
            stable,
            iterations: state.iterations,
            residual,
            min_eigenvalue,
            tip: self.tip(theta, ws),
            modules,
            segments,
            centerline_mm: nodes.nodes.iter().map(to_mm).collect(),
            contacts,
            energy_mj: Some(EnergySplit {
                elastic: mj(split.elastic),
                field: mj(split.field),
                interaction: mj(split.interaction),
                gravity: mj(split.gravity),
                loads: mj(split.loads),
                contact: mj(split.contact),
            }),
            events: Vec::new(),
        }
    }
}

fn to_mm(p: &Vector2<f64>) -> [f64; 2] {
    [p.x / MM, p.y / MM]
}
