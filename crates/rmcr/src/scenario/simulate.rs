//! Following a scenario quasi-statically with any [`PathModel`]: frame 0 is the ramp from
//! the straight robot ([`crate::models::ramp_from_straight`]), every step is cut into
//! increments of at most the scenario's resolution ([`Setpoint::increments`]), each
//! increment is followed by the model's continuation, and the state at its end is recorded
//! as a [`SimFrame`].

use super::drive::{Drive, DriveState, FrameDrive};
use super::heat::{self, FrameHeat, HeatRecord, Mrms};
use super::record::{FrameStats, Recorder};
use super::{Action, Scenario};
use crate::Result;
use crate::models::{
    Contact, Controls, EventKind, FrameDetail, Model, ModelKind, ModelOptions, PathModel, Resolution, Setpoint,
    TipPose, ramp_fraction,
};
use crate::units::{MM, MT};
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

/// The state at the end of one increment of a simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimFrame {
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
    /// The frame in 3D (models in 3D only: `rod3d`); the fields above are its projections
    /// on x–y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub space: Option<crate::models::rod3d::Frame3>,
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
    /// For a snap along one psi, the field direction or its magnitude (uniform fields, `rod`
    /// and `pcc`): the fold of the branch it fell from (docs/branches.md, "Snaps in
    /// `simulate`").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fold: Option<EventFold>,
}

/// The fold a snap fell from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventFold {
    /// The control's value at the fold, in the event's `unit`.
    pub value: f64,
    /// Tip angle at the fold, degrees (as the event's `tip_before`).
    pub tip_angle_deg: f64,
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
    pub frames: Vec<SimFrame>,
    /// Events, in order.
    pub events: Vec<SimEvent>,
    /// Steps and their frame ranges.
    pub steps: Vec<StepRecord>,
    /// One record per heat step: rise and return times, psi reached.
    /// (Always present in JSON, empty without heat steps.)
    pub heat: Vec<HeatRecord>,
    /// Summary.
    pub summary: Summary,
}

/// What a simulation produces besides its frames: what [`stream`] returns once the last
/// frame has gone to its sink.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationEnd {
    /// Events, in order.
    pub events: Vec<SimEvent>,
    /// Steps and their frame ranges.
    pub steps: Vec<StepRecord>,
    /// One record per heat step.
    pub heat: Vec<HeatRecord>,
    /// Summary.
    pub summary: Summary,
}

impl Simulation {
    /// The last frame of every step, after frame 0 (the shapes of a filmstrip).
    pub fn step_ends(&self) -> impl Iterator<Item = &SimFrame> {
        std::iter::once(&self.frames[0]).chain(self.steps.iter().map(|s| &self.frames[s.last_frame]))
    }
}

/// Runs `scenario` with the model `kind` and the scenario's interaction model; every frame
/// with its centreline.
pub fn run(scenario: &Scenario, kind: ModelKind) -> Result<Simulation> {
    simulate(&model(scenario, kind)?, scenario)
}

/// The model `kind` for `scenario`'s robot, with the scenario's interaction model and, for
/// `rod3d`, its obstacles (the planar models refuse a scenario with obstacles when it runs).
pub fn model(scenario: &Scenario, kind: ModelKind) -> Result<Model> {
    let options = ModelOptions::default().with_interaction_model(scenario.interaction);
    match Model::new(kind, &scenario.robot, &options)? {
        Model::Rod3d(m) if !scenario.obstacles.is_empty() => {
            Ok(Model::Rod3d(m.with_obstacles(scenario.obstacles.clone())?))
        }
        m => Ok(m),
    }
}

/// A point of a scenario: the model's controls as a [`Setpoint`] (field magnitude,
/// unwrapped direction, psi) and the driven sources.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ScenarioPoint {
    pub(super) set: Setpoint,
    pub(super) drive: Option<DriveState>,
}

impl ScenarioPoint {
    /// The point a fraction `s` of the way to `to`; exactly `self` at 0 and `to` at 1, so a
    /// path's end is the next path's start bit for bit.
    pub(super) fn lerp(&self, to: &ScenarioPoint, s: f64) -> ScenarioPoint {
        ScenarioPoint {
            set: self.set.lerp(&to.set, s),
            drive: match (&self.drive, &to.drive) {
                (Some(a), Some(b)) => Some(a.lerp(b, s)),
                _ => None,
            },
        }
    }

    /// psi of every module, rad.
    pub(super) fn psi(&self) -> &[f64] {
        &self.set.psi
    }
}

/// Follows `scenario` with `model` and records frames, events and the summary.
///
/// Frame 0 is the ramp from the straight robot to the initial controls (field, and every
/// other load, raised together; the branch connected to the unloaded robot, as `rmcr
/// solve`), in field increments of at most the magnitude resolution; with non-uniform
/// sources also of their largest field at a module of the straight robot, the sources
/// ramping with the load factor. Each step is cut into n equal increments
/// ([`Setpoint::increments`]; for sources, also their own increments), each followed by
/// [`PathModel::follow`] from the previous state.
///
/// Every frame carries its centreline; [`stream`] leaves it out when nothing draws it.
pub fn simulate<M: PathModel>(model: &M, scenario: &Scenario) -> Result<Simulation> {
    let mut frames = Vec::new();
    let end = stream(model, scenario, FrameDetail::FULL, &mut |f| {
        frames.push(f);
        Ok(())
    })?;
    Ok(Simulation { frames, events: end.events, steps: end.steps, heat: end.heat, summary: end.summary })
}

/// [`simulate`], handing each frame to `sink` as soon as it is final instead of keeping it:
/// memory stays flat however many frames a run makes, and a writer can emit frame 0 before
/// the last is solved. A frame is final when the next one is recorded (a heat step adds its
/// mechanism state to the frame it has just recorded), the last one when the run ends. An
/// error of the sink stops the run and is returned.
pub fn stream<M: PathModel>(
    model: &M,
    scenario: &Scenario,
    detail: FrameDetail,
    sink: &mut dyn FnMut(SimFrame) -> Result<()>,
) -> Result<SimulationEnd> {
    stream_until(model, scenario, detail, sink, None)
}

/// [`stream`]; with `until` (a target psi, rad) the scenario's last step, a heat step,
/// stops where psi reaches it (the schedule's reprogram steps, `heat::run_step`).
pub(super) fn stream_until<M: PathModel>(
    model: &M,
    scenario: &Scenario,
    detail: FrameDetail,
    sink: &mut dyn FnMut(SimFrame) -> Result<()>,
    until: Option<f64>,
) -> Result<SimulationEnd> {
    let robot = &scenario.robot;
    if let Some(why) = scenario.needs_rod3d()
        && model.name() != ModelKind::Rod3d.name()
    {
        return Err(crate::Error::Invalid {
            message: format!(
                "scenario '{}' {why}, which the {} model (planar) cannot follow; use the rod3d model (--model rod3d, or model = \"rod3d\" in the file)",
                scenario.name,
                model.name()
            ),
        });
    }
    let res = Resolution::new(scenario.resolution, scenario.resolution_magnitude)?;
    let psi = Controls::new(robot).psi;
    let start = ScenarioPoint {
        set: Setpoint::planar(scenario.field_magnitude, scenario.field_angle, psi),
        drive: scenario.drive.as_ref().map(Drive::initial),
    };
    let drive = scenario.drive.as_ref();
    let mut rec = Recorder::new(model, robot, drive, &scenario.name, detail, sink);

    // Frame 0: the ramp from straight; only its end is a frame.
    let c0 = rec.controls(&start);
    // One path (models::ramp_from_straight); with non-uniform sources cut into increments
    // of at most the field resolution of the sources' largest field at a module.
    let mut n0 = 1;
    let source = rec.nonuniform().zip(start.drive.as_ref()).map(|(d, ds)| d.source(ds));
    if let Some(src) = &source {
        let peak =
            model.magnets(&model.straight(), &c0)?.iter().map(|m| src.field(&m.position).norm()).fold(0.0, f64::max);
        let uniform = (c0.magnitude() / res.field()).ceil();
        n0 = (peak / res.field()).ceil().max(uniform).clamp(1.0, 1e6) as usize;
    }
    let mut state = model.straight();
    let v1 = start.set.magnitude / MT;
    for k in 0..n0 {
        let (f0, f1) = (ramp_fraction(k, n0, 0.0), ramp_fraction(k, n0, 1.0));
        let value = |s: f64| v1 * ramp_fraction(k, n0, s);
        let point = |s: f64| (c0.scaled(ramp_fraction(k, n0, s)), source.clone());
        state = rec
            .follow_path(&state, &point, "start", "field magnitude", "mT", &value)
            .map_err(|e| e.in_step(&scenario.name, "start", "field magnitude", (v1 * f0, v1 * f1), "mT"))?;
    }
    rec.record(&state, &start, "start")
        .map_err(|e| e.in_step(&scenario.name, "start", "field magnitude", (v1, v1), "mT"))?;

    let mut cur = start;
    let mut steps = Vec::with_capacity(scenario.steps.len());
    let (mut mrms, mut heat_records) = (Mrms::default(), Vec::new());
    for (i, step) in scenario.steps.iter().enumerate() {
        if let Action::Heat { .. } = &step.action {
            let first_frame = rec.frame_count();
            let until = until.filter(|_| i + 1 == scenario.steps.len());
            let (next, record) = heat::run_step(&mut rec, state, &mut cur, &mut mrms, scenario, step, until)
                .map_err(|e| e.in_step(&scenario.name, &step.name, "time", (rec.t, rec.t), "s"))?;
            state = next;
            steps.push(StepRecord {
                name: step.name.clone(),
                control: format!("psi {}", record.module),
                from: record.psi_start_deg,
                to: record.psi_end_deg,
                unit: "deg",
                first_frame,
                last_frame: rec.frame_count() - 1,
            });
            heat_records.push(record);
            continue;
        }
        let mut to = cur.clone();
        let (control, from_v, to_v, unit, n) = match &step.action {
            Action::Reprogram { module, index, to: psi } => {
                to.set.psi[*index] = *psi;
                (format!("psi {module}"), cur.set.psi[*index].to_degrees(), psi.to_degrees(), "deg", 0.0)
            }
            Action::Heat { .. } => unreachable!("heat steps are run above"),
            Action::Field { to_angle: Some(a), to_magnitude } if !is_planar(&cur.set) => {
                // the field has left the x–y plane: back to the in-plane direction the short way
                let d = nalgebra::Vector3::new(a.cos(), a.sin(), 0.0);
                turn_toward(&mut cur, &mut to, &d, *to_magnitude, &step.name)?
            }
            Action::Field3 { to_direction, to_magnitude } => {
                turn_toward(&mut cur, &mut to, to_direction, *to_magnitude, &step.name)?
            }
            Action::Field { to_angle, to_magnitude } => {
                if let Some(a) = to_angle {
                    to.set.angle = *a;
                }
                if let Some(m) = to_magnitude {
                    to.set.magnitude = *m;
                }
                if to_angle.is_some() {
                    ("field direction".to_string(), cur.set.angle.to_degrees(), to.set.angle.to_degrees(), "deg", 0.0)
                } else {
                    ("field magnitude".to_string(), cur.set.magnitude / MT, to.set.magnitude / MT, "mT", 0.0)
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
        let n = cur.set.increments(&to.set, &res).max(n.min(1e9) as usize);
        let first_frame = rec.frame_count();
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
            last_frame: rec.frame_count() - 1,
        });
        cur = to;
    }

    let (frames, stats) = (rec.frame_count(), rec.stats.clone());
    let (events, t) = rec.finish()?;
    let mut summary = summarize(scenario, model.name(), frames, &stats, events.len());
    summary.reprogramming_time_s = heat::reprogramming_time(&heat_records);
    summary.duration_s = t;
    Ok(SimulationEnd { events, steps, heat: heat_records, summary })
}

/// Whether the setpoint's field turns in the x–y plane (its direction angle CCW from +x).
pub(super) fn is_planar(set: &Setpoint) -> bool {
    set.plane == [nalgebra::Vector3::x(), nalgebra::Vector3::y()]
}

/// A field step to the direction `d` (unit): `cur` re-expressed in the plane of the turn
/// (the same field, bit for bit) and `to` its end, the field turning along the great circle
/// the short way ([`Setpoint::toward`]); the control and its values in degrees in that plane.
fn turn_toward(
    cur: &mut ScenarioPoint,
    to: &mut ScenarioPoint,
    d: &nalgebra::Vector3<f64>,
    to_magnitude: Option<f64>,
    step: &str,
) -> Result<(String, f64, f64, &'static str, f64)> {
    let magnitude = to_magnitude.unwrap_or(cur.set.magnitude);
    let mut target = Controls::from_parts(d * magnitude, cur.set.psi.clone());
    target.load_factor = cur.set.load_factor;
    let (start, end) = cur.set.toward(&target);
    if !(start.angle.is_finite() && end.angle.is_finite()) {
        return Err(crate::Error::Invalid {
            message: format!(
                "step '{step}': the field cannot turn to [{}, {}, {}]: the plane of the turn is not defined (opposite directions); turn in two steps",
                d.x, d.y, d.z
            ),
        });
    }
    cur.set = start;
    to.set = end;
    Ok(("field direction".to_string(), cur.set.angle.to_degrees(), to.set.angle.to_degrees(), "deg", 0.0))
}

fn no_sources(step: &str) -> crate::Error {
    crate::Error::Invalid { message: format!("step '{step}' drives sources, but the scenario has none") }
}

fn summarize(scenario: &Scenario, model: &str, frames: usize, stats: &FrameStats, events: usize) -> Summary {
    let (lo, hi) = (stats.lo, stats.hi);
    Summary {
        scenario: scenario.name.clone(),
        robot: scenario.robot.name.clone(),
        model: model.to_string(),
        frames,
        events,
        tip_angle_min_deg: stats.angle[0],
        tip_angle_max_deg: stats.angle[1],
        tip_angle_range_deg: stats.angle[1] - stats.angle[0],
        initial_tip_angle_deg: stats.first_last[0],
        final_tip_angle_deg: stats.first_last[1],
        tip_bbox: BoxMm { min_mm: lo, max_mm: hi },
        tip_spread_mm: [hi[0] - lo[0], hi[1] - lo[1]],
        min_module_gap_mm: stats.min_gap,
        all_converged_stable: stats.all_converged_stable,
        reprogramming_time_s: None,
        duration_s: 0.0,
    }
}
