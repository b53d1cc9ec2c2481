//! Following a scenario quasi-statically with any [`PathModel`]: every step is cut into
//! increments of at most the scenario's resolution, each increment is followed by the
//! model's continuation, and the state at its end is recorded as a [`Frame`].

use super::drive::{Drive, DriveState, FrameDrive};
use super::heat::{self, FrameHeat, HeatRecord, Mrms};
use super::{Action, Scenario};
use crate::Result;
use crate::models::rod::{InteractionModel, RodModel, RodOptions};
use crate::models::{Contact, Controls, EventKind, ModelKind, PathModel, TipPose, WithModel};
use crate::robot::Robot;
use crate::units::{MM, MT};
use nalgebra::Vector2;
use serde::Serialize;

/// A module in a frame: its control (psi) and its pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameModule {
    /// Module name.
    pub name: String,
    /// Body-frame psi, degrees.
    pub psi_deg: f64,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Global axis angle, degrees.
    pub axis_angle_deg: f64,
    /// Global moment direction, degrees.
    pub moment_angle_deg: f64,
}

/// Distance between two module bodies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairState {
    /// First module (nearer the base).
    pub a: String,
    /// Second module.
    pub b: String,
    /// Distance between the module centres (the magnets), mm.
    pub center_distance_mm: f64,
    /// Surface gap between the capsule bodies, mm; negative when a model without contact
    /// lets them overlap.
    pub gap_mm: f64,
}

/// The state at the end of one increment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Frame number (0: the initial field ramped up on the straight robot).
    pub index: usize,
    /// Step name (`start` for frame 0).
    pub step: String,
    /// Time, s: advanced by heat steps only (the other steps take no time).
    pub t_s: f64,
    /// Field magnitude, mT: the uniform field, plus the coils' centre field when the
    /// scenario drives a coil system (permanent magnets are not included: see `drive`).
    pub field_mt: f64,
    /// Field direction, degrees CCW from +x (as ramped: may leave [−180, 180]).
    pub field_deg: f64,
    /// Tip pose; the angle is unwrapped along the path.
    pub tip: TipPose,
    /// Modules, base to tip, with their psi.
    pub modules: Vec<FrameModule>,
    /// Every pair of modules.
    pub pairs: Vec<PairState>,
    /// Active contacts reported by the model (empty for models without contact).
    pub contacts: Vec<Contact>,
    /// Whether any two modules touch (a module–module contact is active).
    pub in_contact: bool,
    /// Solver converged.
    pub converged: bool,
    /// Equilibrium stable.
    pub stable: bool,
    /// The heated MRM's state (frames of heat steps only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heat: Option<FrameHeat>,
    /// The driven sources (coil currents, source positions) when the scenario has sources.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive: Option<FrameDrive>,
    /// Centreline, mm (not serialised: large; use the step ends or `rmcr solve`).
    #[serde(skip)]
    pub centerline_mm: Vec<[f64; 2]>,
}

/// An event (snap, attach, detach) located in the scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimEvent {
    /// Kind.
    pub kind: EventKind,
    /// Step in which it happened.
    pub step: String,
    /// The control being ramped (`psi MRM-1`, `field direction`, `field magnitude`).
    pub control: String,
    /// Its value at the event.
    pub value: f64,
    /// Unit of `value` (`deg` or `mT`).
    pub unit: &'static str,
    /// The first frame after the event.
    pub frame: usize,
    /// Tip pose just before.
    pub tip_before: TipPose,
    /// Tip pose just after.
    pub tip_after: TipPose,
    /// Modules involved (attach/detach).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modules: Option<[String; 2]>,
    /// Their centre distance at the event, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub module_distance_mm: Option<f64>,
}

/// Where a step starts and ends in the frame list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// Step name.
    pub name: String,
    /// The control it ramps.
    pub control: String,
    /// Value before, in `unit`.
    pub from: f64,
    /// Value after.
    pub to: f64,
    /// `deg` or `mT`.
    pub unit: &'static str,
    /// First frame of the step.
    pub first_frame: usize,
    /// Last frame (the state at the step's end).
    pub last_frame: usize,
}

/// Bounding box in mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoxMm {
    /// Lower corner.
    pub min_mm: [f64; 2],
    /// Upper corner.
    pub max_mm: [f64; 2],
}

/// Numbers that sum a simulation up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Robot name.
    pub robot: String,
    /// Model name.
    pub model: String,
    /// Number of frames.
    pub frames: usize,
    /// Number of events.
    pub events: usize,
    /// Smallest unwrapped tip angle, degrees.
    pub tip_angle_min_deg: f64,
    /// Largest unwrapped tip angle, degrees.
    pub tip_angle_max_deg: f64,
    /// max − min, degrees.
    pub tip_angle_range_deg: f64,
    /// Tip angle of frame 0.
    pub initial_tip_angle_deg: f64,
    /// Tip angle of the last frame.
    pub final_tip_angle_deg: f64,
    /// Bounding box of the tip positions.
    pub tip_bbox: BoxMm,
    /// Width and height of that box, mm.
    pub tip_spread_mm: [f64; 2],
    /// Smallest module–module surface gap over the run, mm (None with fewer than two modules).
    pub min_module_gap_mm: Option<f64>,
    /// Whether every frame converged and was stable.
    pub all_converged_stable: bool,
    /// Time of one reprogramming by heating, s: the rise time of the first heat step that
    /// turns a module plus the return time of that module's first cooling after it (None
    /// without heat steps, or when the module never returns).
    pub reprogramming_time_s: Option<f64>,
    /// Time simulated by the heat steps, s.
    pub duration_s: f64,
}

/// Everything a simulation produces.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Simulation {
    /// Frames, in order.
    pub frames: Vec<Frame>,
    /// Events, in order.
    pub events: Vec<SimEvent>,
    /// Steps and their frame ranges.
    pub steps: Vec<StepRecord>,
    /// One record per heat step: rise and return times, psi reached.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub heat: Vec<HeatRecord>,
    /// Summary.
    pub summary: Summary,
}

impl Simulation {
    /// The last frame of every step, after frame 0 (the shapes of a filmstrip).
    pub fn step_ends(&self) -> impl Iterator<Item = &Frame> {
        std::iter::once(&self.frames[0]).chain(self.steps.iter().map(|s| &self.frames[s.last_frame]))
    }
}

/// Runs `scenario` with the model `kind` (the one place that picks a concrete model).
pub fn run(scenario: &Scenario, kind: ModelKind) -> Result<Simulation> {
    struct Task<'a>(&'a Scenario);
    impl WithModel for Task<'_> {
        type Output = Simulation;
        fn call<M: PathModel + Sync>(self, model: &M) -> Result<Simulation> {
            simulate(model, self.0)
        }
    }
    if kind == ModelKind::Rod && scenario.interaction != InteractionModel::Dipole {
        let options = RodOptions::default().with_interaction_model(scenario.interaction);
        return simulate(&RodModel::new(&scenario.robot, options)?, scenario);
    }
    kind.with(&scenario.robot, Task(scenario))
}

/// The controls of a scenario, in SI: field magnitude (T), direction (rad), psi (rad).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct State {
    magnitude: f64,
    angle: f64,
    pub(super) psi: Vec<f64>,
    drive: Option<DriveState>,
}

impl State {
    pub(super) fn controls(&self) -> Controls {
        Controls { b: Vector2::new(self.angle.cos(), self.angle.sin()) * self.magnitude, psi: self.psi.clone() }
    }
    /// The state a fraction `s` of the way to `to`; exactly `self` at 0 and `to` at 1, so a
    /// path's end is the next path's start bit for bit.
    pub(super) fn lerp(&self, to: &State, s: f64) -> State {
        let mix = |a: f64, b: f64| a * (1.0 - s) + b * s;
        State {
            magnitude: mix(self.magnitude, to.magnitude),
            angle: mix(self.angle, to.angle),
            psi: self.psi.iter().zip(&to.psi).map(|(a, b)| mix(*a, *b)).collect(),
            drive: match (&self.drive, &to.drive) {
                (Some(a), Some(b)) => Some(a.lerp(b, s)),
                _ => None,
            },
        }
    }
}

/// Follows `scenario` with `model` and records frames, events and the summary.
///
/// Frame 0 is the initial field ramped up from zero on the straight robot, in increments
/// of at most the magnitude resolution (the branch connected to the unloaded robot, as
/// `rmcr solve`). Each step is cut into
/// n = ⌈|Δ|/resolution⌉ (at least 1) equal increments, each followed by
/// [`PathModel::follow`] from the previous state.
pub fn simulate<M: PathModel>(model: &M, scenario: &Scenario) -> Result<Simulation> {
    let robot = &scenario.robot;
    let start = State {
        magnitude: scenario.field_magnitude,
        angle: scenario.field_angle,
        psi: robot.modules().map(|m| m.psi).collect(),
        drive: scenario.drive.as_ref().map(Drive::initial),
    };
    let drive = scenario.drive.as_ref();
    let mut rec =
        Recorder { model, robot, drive, scenario: &scenario.name, frames: Vec::new(), events: Vec::new(), t: 0.0 };

    // Frame 0: ramp the field up on the straight robot, in increments of the magnitude
    // resolution; only the end is a frame.
    // With sources, they ramp up with it (scaled 0 → 1), in increments of at most the
    // magnitude resolution of their largest field at a module of the straight robot.
    let zero = State {
        magnitude: 0.0,
        drive: start.drive.as_ref().map(|d| DriveState { scale: 0.0, ..d.clone() }),
        ..start.clone()
    };
    let mut n0 = ((start.magnitude / scenario.resolution_magnitude).ceil() as usize).max(1);
    if let (Some(d), Some(ds)) = (drive, &start.drive) {
        let straight = model.report(&model.straight(), &start.controls());
        let src = d.source(ds);
        let peak = straight
            .modules
            .iter()
            .map(|m| src.field(&nalgebra::Vector3::new(m.center_mm[0] * MM, m.center_mm[1] * MM, 0.0)).norm())
            .fold(0.0, f64::max);
        n0 = n0.max((peak / scenario.resolution_magnitude).ceil().min(1e6) as usize);
    }
    let mut state = model.straight();
    for k in 1..=n0 {
        let a = zero.lerp(&start, (k - 1) as f64 / n0 as f64);
        let b = zero.lerp(&start, k as f64 / n0 as f64);
        let (v0, v1) = (a.magnitude / MT, b.magnitude / MT);
        let value = |s: f64| v0 + (v1 - v0) * s;
        state = if k < n0 {
            rec.follow_only(&state, &a, &b, "start", "field magnitude", "mT", &value)?
        } else {
            rec.increment_mapped(&state, &a, &b, "start", "field magnitude", "mT", &value)?
        };
    }

    let mut cur = start;
    let mut steps = Vec::with_capacity(scenario.steps.len());
    let (mut mrms, mut heat_records) = (Mrms::default(), Vec::new());
    for step in &scenario.steps {
        if let Action::Heat { .. } = &step.action {
            let first_frame = rec.frames.len();
            let (next, record) = heat::run_step(&mut rec, state, &mut cur, &mut mrms, scenario, step)
                .map_err(|e| e.in_step(&scenario.name, &step.name, "time", (rec.t, rec.t), "s"))?;
            state = next;
            steps.push(StepRecord {
                name: step.name.clone(),
                control: format!("psi {}", record.module),
                from: record.psi_start_deg,
                to: record.psi_end_deg,
                unit: "deg",
                first_frame,
                last_frame: rec.frames.len() - 1,
            });
            heat_records.push(record);
            continue;
        }
        let mut to = cur.clone();
        let (control, from_v, to_v, unit, n) = match &step.action {
            Action::Reprogram { module, index, to: psi } => {
                to.psi[*index] = *psi;
                let d = (psi - cur.psi[*index]).abs();
                (
                    format!("psi {module}"),
                    cur.psi[*index].to_degrees(),
                    psi.to_degrees(),
                    "deg",
                    (d / scenario.resolution).ceil(),
                )
            }
            Action::Heat { .. } => unreachable!("heat steps are run above"),
            Action::Field { to_angle, to_magnitude } => {
                if let Some(a) = to_angle {
                    to.angle = *a;
                }
                if let Some(m) = to_magnitude {
                    to.magnitude = *m;
                }
                let na = ((to.angle - cur.angle).abs() / scenario.resolution).ceil();
                let nm = ((to.magnitude - cur.magnitude).abs() / scenario.resolution_magnitude).ceil();
                if to_angle.is_some() {
                    ("field direction".to_string(), cur.angle.to_degrees(), to.angle.to_degrees(), "deg", na.max(nm))
                } else {
                    ("field magnitude".to_string(), cur.magnitude / MT, to.magnitude / MT, "mT", na.max(nm))
                }
            }
            Action::Coils { target } => {
                super::drive::coil_step(scenario, cur.drive.as_ref(), to.drive.as_mut(), target)?
            }
            Action::Move { source, index, to: p } => {
                let (Some(d), Some(ds)) = (drive, to.drive.as_mut()) else {
                    return Err(no_sources(&step.name));
                };
                let dist = (p - ds.positions[*index]).norm();
                ds.positions[*index] = *p;
                let n = d.increments(cur.drive.as_ref().unwrap_or(ds), ds, 1.0, 1.0, scenario.resolution_length);
                (format!("move {source}"), 0.0, dist / MM, "mm", n)
            }
        };
        let n = (n as usize).max(1);
        let first_frame = rec.frames.len();
        let mut a = cur.clone();
        for k in 1..=n {
            let b = cur.lerp(&to, k as f64 / n as f64);
            if let (Some(d), Some(c)) = (drive, b.drive.as_ref().and_then(|ds| ds.coils)) {
                d.check(&c).map_err(|e| crate::Error::Invalid {
                    message: format!("step '{}' (increment {k} of {n}): {e}", step.name),
                })?;
            }
            let s0 = (k - 1) as f64 / n as f64;
            let value = |s: f64| from_v + (to_v - from_v) * (s0 + s / n as f64);
            state = rec.increment_mapped(&state, &a, &b, &step.name, &control, unit, &value)?;
            a = b;
        }
        steps.push(StepRecord {
            name: step.name.clone(),
            control,
            from: from_v,
            to: to_v,
            unit,
            first_frame,
            last_frame: rec.frames.len() - 1,
        });
        cur = to;
    }

    let Recorder { frames, events, t, .. } = rec;
    let mut summary = summarize(scenario, model.name(), &frames, events.len());
    summary.reprogramming_time_s = heat::reprogramming_time(&heat_records);
    summary.duration_s = t;
    Ok(Simulation { frames, events, steps, heat: heat_records, summary })
}

pub(super) struct Recorder<'a, M: PathModel> {
    pub(super) model: &'a M,
    robot: &'a Robot,
    drive: Option<&'a Drive>,
    /// Scenario name, for errors.
    pub(super) scenario: &'a str,
    pub(super) frames: Vec<Frame>,
    events: Vec<SimEvent>,
    /// Simulated time, s.
    pub(super) t: f64,
}

impl<M: PathModel> Recorder<'_, M> {
    /// Follows from `a` to `b` and records the events (at the next frame), not the state.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn follow_only(
        &mut self,
        state: &M::State,
        a: &State,
        b: &State,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
    ) -> Result<M::State> {
        let at = |e: crate::Error| e.in_step(self.scenario, step, control, (value(0.0), value(1.0)), unit);
        let (next, events) = match (self.drive, &a.drive) {
            (Some(d), Some(_)) if !d.is_uniform() => {
                let path = |s: f64| {
                    let st = a.lerp(b, s);
                    let src = st.drive.as_ref().map(|ds| d.source(ds));
                    (st.controls(), src.unwrap_or_else(|| d.source(&d.initial())))
                };
                self.model.follow_in(state, &path).map_err(at)?
            }
            _ => self.model.follow(state, &|s: f64| self.controls(&a.lerp(b, s))).map_err(at)?,
        };
        let frame = self.frames.len();
        for e in events {
            self.events.push(SimEvent {
                kind: e.kind,
                step: step.to_string(),
                control: control.to_string(),
                value: value(e.at),
                unit,
                frame,
                tip_before: e.tip_before,
                tip_after: e.tip_after,
                modules: e.modules,
                module_distance_mm: e.module_distance_mm,
            });
        }
        Ok(next)
    }

    /// Follows from `a` to `b`, records the events and the state at `b` as a frame.
    #[allow(clippy::too_many_arguments)]
    fn increment_mapped(
        &mut self,
        state: &M::State,
        a: &State,
        b: &State,
        step: &str,
        control: &str,
        unit: &'static str,
        value: &dyn Fn(f64) -> f64,
    ) -> Result<M::State> {
        let next = self.follow_only(state, a, b, step, control, unit, value)?;
        let scenario = self.scenario;
        self.record(&next, b, step).map_err(|e| e.in_step(scenario, step, control, (value(1.0), value(1.0)), unit))?;
        Ok(next)
    }

    /// Records the state `next` at the controls `b` as a frame, at the present time.
    pub(super) fn record(&mut self, next: &M::State, b: &State, step: &str) -> Result<()> {
        let frame = self.frames.len();
        let eq = match (self.drive, &b.drive) {
            (Some(d), Some(ds)) if !d.is_uniform() => {
                self.model.report_in(next, &b.controls(), d.source(ds).as_ref())?
            }
            _ => self.model.frame_report(next, &self.controls(b)),
        };
        let field = match (self.drive, &b.drive) {
            (Some(d), Some(ds)) => match ds.coils {
                Some(c) => {
                    let coil = d.centre_field(&c) * ds.scale;
                    let total = Vector2::new(coil.x, coil.y) + self.controls(b).b;
                    match c {
                        // A ramped coil direction stays unwrapped, as the uniform one.
                        super::drive::CoilSetting::Field { magnitude, angle } if b.magnitude == 0.0 => {
                            (magnitude * ds.scale, angle)
                        }
                        _ => (total.norm(), total.y.atan2(total.x)),
                    }
                }
                None => (b.magnitude, b.angle),
            },
            _ => (b.magnitude, b.angle),
        };
        let prev_angle = self.frames.last().map(|f| f.tip.angle_deg);
        let angle = match prev_angle {
            Some(p) => p + wrap_deg(eq.tip.angle_deg - p),
            None => eq.tip.angle_deg,
        };
        let modules: Vec<FrameModule> = eq
            .modules
            .iter()
            .zip(&b.psi)
            .map(|(m, psi)| FrameModule {
                name: m.name.clone(),
                psi_deg: psi.to_degrees(),
                center_mm: m.center_mm,
                axis_angle_deg: m.axis_angle_deg,
                moment_angle_deg: m.moment_angle_deg,
            })
            .collect();
        let module_names: Vec<&str> = self.robot.modules().map(|m| m.name.as_str()).collect();
        let in_contact =
            eq.contacts.iter().any(|c| module_names.contains(&c.a.as_str()) && module_names.contains(&c.b.as_str()));
        self.frames.push(Frame {
            index: frame,
            step: step.to_string(),
            t_s: self.t,
            field_mt: field.0 / MT,
            field_deg: field.1.to_degrees(),
            tip: TipPose { position_mm: eq.tip.position_mm, angle_deg: angle },
            pairs: pairs(self.robot, &modules),
            modules,
            contacts: eq.contacts,
            in_contact,
            converged: eq.converged,
            stable: eq.stable,
            heat: None,
            centerline_mm: eq.centerline_mm,
            drive: self.drive.zip(b.drive.as_ref()).map(|(d, ds)| d.frame(ds)),
        });
        Ok(())
    }
}

impl<M: PathModel> Recorder<'_, M> {
    /// The uniform controls of a state, with a uniform source set folded in.
    /// The model's controls at `st`: its uniform field plus a uniform source set's field.
    pub(super) fn controls(&self, st: &State) -> Controls {
        let mut c = st.controls();
        if let (Some(d), Some(ds)) = (self.drive, &st.drive)
            && d.is_uniform()
        {
            c.b += d.uniform_b() * ds.scale;
        }
        c
    }
}

fn no_sources(step: &str) -> crate::Error {
    crate::Error::Invalid { message: format!("step '{step}' drives sources, but the scenario has none") }
}

/// The angle `d` (degrees) wrapped into (−180, 180].
fn wrap_deg(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// Centre distance and capsule surface gap of every module pair. A module body is a
/// capsule of radius r = diameter/2 and total length L: a core segment of length L − 2r.
fn pairs(robot: &Robot, modules: &[FrameModule]) -> Vec<PairState> {
    let shapes: Vec<(f64, f64)> = robot.modules().map(|m| (m.length / MM, m.diameter / MM / 2.0)).collect();
    let core = |i: usize| {
        let m = &modules[i];
        let half = (0.5 * shapes[i].0 - shapes[i].1).max(0.0);
        let t = m.axis_angle_deg.to_radians();
        let d = Vector2::new(t.cos(), t.sin()) * half;
        let c = Vector2::new(m.center_mm[0], m.center_mm[1]);
        (c - d, c + d)
    };
    let mut out = Vec::new();
    for i in 0..modules.len() {
        for j in i + 1..modules.len() {
            let (ci, cj) = (&modules[i].center_mm, &modules[j].center_mm);
            let dist = ((ci[0] - cj[0]).powi(2) + (ci[1] - cj[1]).powi(2)).sqrt();
            let (p0, p1) = core(i);
            let (q0, q1) = core(j);
            out.push(PairState {
                a: modules[i].name.clone(),
                b: modules[j].name.clone(),
                center_distance_mm: dist,
                gap_mm: segment_distance(p0, p1, q0, q1) - shapes[i].1 - shapes[j].1,
            });
        }
    }
    out
}

/// Shortest distance between segments [p0, p1] and [q0, q1] in the plane.
pub(crate) fn segment_distance(p0: Vector2<f64>, p1: Vector2<f64>, q0: Vector2<f64>, q1: Vector2<f64>) -> f64 {
    let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
    let (r, s) = (p1 - p0, q1 - q0);
    let denom = cross(r, s);
    if denom.abs() > 1e-15 {
        let t = cross(q0 - p0, s) / denom;
        let u = cross(q0 - p0, r) / denom;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
            return 0.0; // they cross
        }
    }
    let point_seg = |p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| {
        let ab = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 { ((p - a).dot(&ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
        (p - (a + ab * t)).norm()
    };
    point_seg(p0, q0, q1).min(point_seg(p1, q0, q1)).min(point_seg(q0, p0, p1)).min(point_seg(q1, p0, p1))
}

fn summarize(scenario: &Scenario, model: &str, frames: &[Frame], events: usize) -> Summary {
    let angles = frames.iter().map(|f| f.tip.angle_deg);
    let min = angles.clone().fold(f64::INFINITY, f64::min);
    let max = angles.fold(f64::NEG_INFINITY, f64::max);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for f in frames {
        for i in 0..2 {
            lo[i] = lo[i].min(f.tip.position_mm[i]);
            hi[i] = hi[i].max(f.tip.position_mm[i]);
        }
    }
    let gaps = frames.iter().flat_map(|f| f.pairs.iter().map(|p| p.gap_mm));
    let min_gap = gaps.fold(None, |acc: Option<f64>, g| Some(acc.map_or(g, |a| a.min(g))));
    Summary {
        scenario: scenario.name.clone(),
        robot: scenario.robot.name.clone(),
        model: model.to_string(),
        frames: frames.len(),
        events,
        tip_angle_min_deg: min,
        tip_angle_max_deg: max,
        tip_angle_range_deg: max - min,
        initial_tip_angle_deg: frames[0].tip.angle_deg,
        final_tip_angle_deg: frames[frames.len() - 1].tip.angle_deg,
        tip_bbox: BoxMm { min_mm: lo, max_mm: hi },
        tip_spread_mm: [hi[0] - lo[0], hi[1] - lo[1]],
        min_module_gap_mm: min_gap,
        all_converged_stable: frames.iter().all(|f| f.converged && f.stable),
        reprogramming_time_s: None,
        duration_s: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_cases() {
        let v = Vector2::new;
        assert_eq!(segment_distance(v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0), v(1.0, 1.0)), 1.0);
        assert_eq!(segment_distance(v(0.0, 0.0), v(2.0, 2.0), v(0.0, 2.0), v(2.0, 0.0)), 0.0);
        assert!((segment_distance(v(0.0, 0.0), v(1.0, 0.0), v(2.0, 1.0), v(3.0, 1.0)) - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn wrap_is_into_half_open_interval() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
    }
}
