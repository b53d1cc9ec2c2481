//! Planning: a scenario of reprogram and field steps that takes the robot from a start state
//! to a target tip pose, with a set of modules attached (in contact) if asked, in the least
//! time on a lattice of controls.
//!
//! **Lattice.** The field direction takes the values α₀ + kΔα (|kΔα| ≤ the span, default
//! ±180° around the start's, unwrapped), each reprogrammable module's psi the values
//! ψ₀ + jΔψ inside its range (the robot's `psi_range_deg`, or a derived reach,
//! [`reach`]; without one ±360° around the start's) plus the range's ends; the field
//! magnitude stays the start's unless [`PlanOptions::field_mt_values`] gives an axis of
//! magnitudes (the start's added). Neighbours differ in one control by one lattice step.
//!
//! **Nodes and edges.** A node is a lattice point *and* the equilibrium the robot stands in
//! there: the robot is hysteretic, so the same controls reached along different paths can
//! hold different shapes. Two states at the same point are the same node when their
//! module–module and module–rod contacts are the same and their tips agree to 0.5° and
//! 0.5 mm. An edge follows the model from the node's equilibrium to the neighbour's
//! controls ([`Follower::follow_to`], the increments a scenario step takes), so every edge
//! is a step the robot can make; edges whose path snaps are dropped when
//! [`SnapPolicy::Forbid`] is asked, else taken and reported.
//!
//! **Costs** are seconds: a field turn Δα takes |Δα| / slew, a field magnitude change
//! |ΔB| / its ramp rate (default 8 mT/s); a psi change heats or cools the module's SMA spring: moving away
//! from the module's rest psi at the heating rate, toward it at the cooling rate (mean
//! rates of the SMA model's heat step, [`HEAT_RATE_DEG_PER_S`], [`COOL_RATE_DEG_PER_S`]).
//!
//! **Search.** Dijkstra's algorithm (A* with a zero heuristic: no lower bound on the time
//! still needed is known, snaps change the tip at no cost) from the start node, with lazy
//! edges (an edge's cost depends on the controls only: it is followed when it leaves the
//! queue) and without the way back along a move that met no snap (it retraces its branch
//! to the node it came from). The first
//! node taken from the queue that has the required contacts and a tip within the window of
//! the target is the fastest such node on the lattice; its last leg is then refined by
//! inverse kinematics on the field (direction; with a position target also magnitude)
//! along a followed path ([`crate::inverse`]). If the refinement misses the target or loses
//! the contacts the search goes on. The search is complete on the lattice: when it ends
//! without a plan, no lattice path reaches the window with the contacts (within the edge
//! budget, which is reported when it is what stopped it).
//!
//! `docs/inverse.md` ("Planning") has the method, the defaults and the limits.

pub mod reach;
mod toml_out;

#[cfg(test)]
mod tests;

pub use toml_out::scenario_toml;

use crate::inverse::{self, IkOptions, IkStart, Target};
use crate::models::{EventKind, FollowEvent, Follower, FollowerState, Model, PathModel, Resolution, Setpoint, TipPose};
use crate::robot::Robot;
use crate::scenario::{Action, Scenario, Step};
use crate::sensitivity::Input;
use crate::units::MT;
use crate::{Error, Result};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// Mean rate at which heating turns a module's magnet away from rest, deg/s: the SMA
/// model's heat step of the paper's MRM on `paper-rmcr` (rod, 4 mT along the robot, 130 mA
/// for 8 s): 90 % of its 116.9° turn in its rise time of 6.61 s. A test re-derives it.
pub const HEAT_RATE_DEG_PER_S: f64 = 15.9;
/// Mean rate at which cooling turns it back toward rest, deg/s: 90 % of the same turn in
/// the return time of 4.48 s. A test re-derives it.
pub const COOL_RATE_DEG_PER_S: f64 = 23.5;

/// What to do with snaps met on an edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnapPolicy {
    /// Edges that snap may be taken; every snap on the plan is reported.
    Report,
    /// Edges that snap are not taken.
    Forbid,
}

/// Where the plan must end.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanTarget {
    /// The tip (angle unwrapped along the path, optionally position).
    pub tip: Target,
    /// Modules that must be attached: the module–module contacts among them connect them
    /// all (two modules: they touch). Empty: no contact asked.
    pub attached: Vec<String>,
}

impl PlanTarget {
    /// A target; checks the module names against `robot` (at least two, distinct).
    pub fn new(robot: &Robot, tip: Target, attached: Vec<String>) -> Result<PlanTarget> {
        let names: Vec<String> = robot.modules().map(|m| m.name.clone()).collect();
        for (i, a) in attached.iter().enumerate() {
            if !names.contains(a) {
                return Err(Error::UnknownName { what: "module", name: a.clone(), valid: names });
            }
            if attached[..i].contains(a) {
                return Err(Error::Invalid {
                    message: format!("module '{a}' is named twice among the attached modules"),
                });
            }
        }
        if attached.len() == 1 {
            return Err(Error::Invalid {
                message: format!(
                    "one attached module ('{}') says nothing: name at least two modules that must touch",
                    attached[0]
                ),
            });
        }
        Ok(PlanTarget { tip, attached })
    }

    /// Whether the modules to attach are connected by the module–module contacts.
    fn attached_in(&self, contacts: &[[String; 2]]) -> bool {
        if self.attached.is_empty() {
            return true;
        }
        let mut reached = vec![self.attached[0].clone()];
        loop {
            let before = reached.len();
            for [a, b] in contacts {
                let (ina, inb) = (reached.contains(a), reached.contains(b));
                if ina && !inb && self.attached.contains(b) {
                    reached.push(b.clone());
                } else if inb && !ina && self.attached.contains(a) {
                    reached.push(a.clone());
                }
            }
            if reached.len() == before {
                return reached.len() == self.attached.len();
            }
        }
    }
}

/// Options of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Lattice step of the field direction, deg (default 30; 0.5 to 180).
    pub field_step_deg: f64,
    /// The field direction stays within ± this of the start's, deg (default 180).
    pub field_span_deg: f64,
    /// Lattice step of each psi, deg (default 45; 0.5 to 360).
    pub psi_step_deg: f64,
    /// Field direction slew rate of the coil system, deg/s (default 90).
    pub slew_deg_per_s: f64,
    /// Field magnitude ramp rate, mT/s (default 8): the cost of a move on the magnitude
    /// axis, and of the refinement's magnitude change with a position target.
    pub field_rate_mt_per_s: f64,
    /// Field magnitudes of the lattice, mT (empty, the default: the start's only). The
    /// start's magnitude is added; each value within `field_range_mt`, above 0.
    pub field_mt_values: Vec<f64>,
    /// Heating rate of a module's SMA, deg/s (default [`HEAT_RATE_DEG_PER_S`]).
    pub heat_rate_deg_per_s: f64,
    /// Cooling rate, deg/s (default [`COOL_RATE_DEG_PER_S`]).
    pub cool_rate_deg_per_s: f64,
    /// Per-module rates (module, [heat, cool] deg/s) that replace the two above, e.g. from a
    /// derived reach ([`reach::Reach`]).
    pub module_rates: Vec<(String, [f64; 2])>,
    /// Snaps: reported (default) or forbidden.
    pub snaps: SnapPolicy,
    /// A lattice node within this of the target angle may end the plan, deg (default 10).
    pub window_deg: f64,
    /// Likewise for the position, mm (default 5).
    pub window_mm: f64,
    /// Refine the last leg by inverse kinematics (default true); without it the windows are
    /// the tolerances.
    pub refine: bool,
    /// Tip angle tolerance of the refined plan, deg (default 0.01).
    pub tolerance_deg: f64,
    /// Tip position tolerance, mm (default 0.01).
    pub tolerance_mm: f64,
    /// Field magnitude range of the refinement, mT (default 0–8, the paper's coil system).
    pub field_range_mt: [f64; 2],
    /// Most edges followed before the search gives up (default 20 000; at most 10⁶).
    pub max_edges: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            field_step_deg: 30.0,
            field_span_deg: 180.0,
            psi_step_deg: 45.0,
            slew_deg_per_s: 90.0,
            field_rate_mt_per_s: 8.0,
            field_mt_values: Vec::new(),
            heat_rate_deg_per_s: HEAT_RATE_DEG_PER_S,
            cool_rate_deg_per_s: COOL_RATE_DEG_PER_S,
            module_rates: Vec::new(),
            snaps: SnapPolicy::Report,
            window_deg: 10.0,
            window_mm: 5.0,
            refine: true,
            tolerance_deg: 0.01,
            tolerance_mm: 0.01,
            field_range_mt: [0.0, 8.0],
            max_edges: 20_000,
        }
    }
}

impl PlanOptions {
    /// Checks every number (finite, positive, within its bound); errors name the option.
    pub fn check(&self) -> Result<()> {
        // lattice steps of at least 0.5°: the axes stay below 15,000 values
        for (what, v, lo, hi) in [
            ("field lattice step (deg)", self.field_step_deg, 0.5, 180.0),
            ("psi lattice step (deg)", self.psi_step_deg, 0.5, 360.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::out_of_range(what, v, format!("{lo} ≤ value ≤ {hi}")));
            }
        }
        for (what, v, hi) in [
            ("field span (deg)", self.field_span_deg, 3600.0),
            ("slew rate (deg/s)", self.slew_deg_per_s, 1e9),
            ("field ramp rate (mT/s)", self.field_rate_mt_per_s, 1e9),
            ("heating rate (deg/s)", self.heat_rate_deg_per_s, 1e9),
            ("cooling rate (deg/s)", self.cool_rate_deg_per_s, 1e9),
            ("target window (deg)", self.window_deg, 360.0),
            ("target window (mm)", self.window_mm, 1e5),
            ("tip angle tolerance (deg)", self.tolerance_deg, 360.0),
            ("tip position tolerance (mm)", self.tolerance_mm, 1e5),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= hi) {
                return Err(Error::out_of_range(what, v, format!("0 < value ≤ {hi}")));
            }
        }
        for (m, r) in &self.module_rates {
            if let Some(v) = r.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(Error::out_of_range(format!("SMA rate of {m} (deg/s)"), *v, "a finite number > 0"));
            }
        }
        if self.field_span_deg < self.field_step_deg {
            return Err(Error::Invalid {
                message: format!(
                    "the field span ±{}° is smaller than the field step {}°: the lattice has no field move",
                    self.field_span_deg, self.field_step_deg
                ),
            });
        }
        let [lo, hi] = self.field_range_mt;
        if self.field_mt_values.len() > 1000 {
            return Err(Error::out_of_range(
                "field magnitudes of the lattice",
                self.field_mt_values.len() as f64,
                "at most 1000 values",
            ));
        }
        for &v in &self.field_mt_values {
            if !(v.is_finite() && v > 0.0 && v >= lo && v <= hi) {
                return Err(Error::out_of_range(
                    "lattice field magnitude (mT)",
                    v,
                    format!("0 < value, within the field range {lo}–{hi} mT"),
                ));
            }
        }
        if !(1..=1_000_000).contains(&self.max_edges) {
            return Err(Error::out_of_range("edge budget", self.max_edges as f64, "1 to 1000000 edges"));
        }
        Ok(())
    }
}

/// Where the plan starts: the end of a scenario of reprogram and field steps (frame 0's
/// ramp from straight, then the steps), which the plan's scenario repeats before its own
/// steps.
#[derive(Debug, Clone)]
pub struct PlanStart {
    scenario: Scenario,
}

impl PlanStart {
    /// From the straight robot ramped to `field_mt` at `field_deg` (the robot's own psi),
    /// moving in increments of at most `resolution`.
    pub fn straight(robot: &Robot, field_mt: f64, field_deg: f64, resolution: Resolution) -> Result<PlanStart> {
        let bound = crate::input::bounds::FIELD_MT;
        bound.check("field", field_mt).map_err(|m| Error::Invalid { message: m })?;
        crate::input::bounds::ANGLE_DEG
            .check("field direction", field_deg)
            .map_err(|m| Error::Invalid { message: m })?;
        Ok(PlanStart {
            scenario: Scenario {
                name: "plan".into(),
                robot: robot.clone(),
                model: crate::models::ModelKind::Rod,
                resolution: resolution.angle(),
                resolution_magnitude: resolution.field(),
                field_magnitude: field_mt * MT,
                field_angle: field_deg.to_radians(),
                steps: Vec::new(),
                drive: None,
                resolution_length: 1e-3,
                interaction: crate::models::rod::InteractionModel::Dipole,
                obstacles: Vec::new(),
            },
        })
    }

    /// From the end of `scenario` (reprogram and field steps only, uniform field).
    pub fn from_scenario(scenario: &Scenario) -> Result<PlanStart> {
        if scenario.drive.is_some() {
            return Err(Error::Invalid {
                message: format!(
                    "scenario '{}' drives the robot with field sources: a plan starts from scenarios of reprogram and field steps only",
                    scenario.name
                ),
            });
        }
        if let Some(o) = scenario.obstacles.first() {
            return Err(Error::Invalid {
                message: format!(
                    "scenario '{}' has obstacle '{}': a plan starts from scenarios without obstacles (the planner is planar)",
                    scenario.name,
                    o.name()
                ),
            });
        }
        if let Some(s) =
            scenario.steps.iter().find(|s| !matches!(s.action, Action::Reprogram { .. } | Action::Field { .. }))
        {
            return Err(Error::Invalid {
                message: format!(
                    "scenario '{}' has step '{}', not a reprogram or field step: a plan starts from scenarios of reprogram and field steps only",
                    scenario.name, s.name
                ),
            });
        }
        Ok(PlanStart { scenario: scenario.clone() })
    }

    /// The start as a scenario (no steps for a start at straight).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// A follower of `model` standing at the start.
    pub fn follower(&self, model: Model) -> Result<Follower> {
        crate::scenario::follow::follower_at_end(model, &self.scenario)
    }
}

/// One step of a plan.
#[derive(Debug, Clone, PartialEq)]
pub enum Move {
    /// Turn (and with a refinement perhaps scale) the field: absolute, unwrapped degrees.
    Field {
        /// Target direction, deg.
        to_deg: f64,
        /// Target magnitude, mT (None: unchanged).
        magnitude_mt: Option<f64>,
    },
    /// Reprogram a module to a psi, deg.
    Reprogram {
        /// Module name.
        module: String,
        /// Index among the robot's modules.
        index: usize,
        /// Target psi, deg.
        to_deg: f64,
    },
}

/// A move of the plan with what it costs and what it reaches.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanMove {
    /// The move.
    pub action: Move,
    /// Its time, s.
    pub cost_s: f64,
    /// The tip at its end (angle unwrapped along the path).
    pub tip: TipPose,
    /// The contacts at its end (pairs of bodies).
    pub contacts: Vec<[String; 2]>,
    /// Events (snap, attach, detach) met on it.
    pub events: Vec<FollowEvent>,
    /// Whether it belongs to the refined last leg (off the lattice).
    pub refined: bool,
}

/// Why the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStop {
    /// A plan meets the target.
    Reached,
    /// Every lattice node reachable from the start was expanded: no lattice path reaches
    /// the target window with the contacts (the closest node is reported).
    Exhausted,
    /// The edge budget ran out first.
    EdgeLimit,
}

impl PlanStop {
    /// A sentence for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            PlanStop::Reached => "reached",
            PlanStop::Exhausted => {
                "not reachable on this lattice: every lattice node the robot can get to was searched"
            }
            PlanStop::EdgeLimit => "the edge budget ran out before a plan was found",
        }
    }
}

/// What [`plan`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The target.
    pub target: PlanTarget,
    /// Why it ended.
    pub stop: PlanStop,
    /// The moves from the start: the plan, or the path to the closest node.
    pub moves: Vec<PlanMove>,
    /// Total time, s.
    pub total_s: f64,
    /// The tip at the end.
    pub tip: TipPose,
    /// Tip angle minus the target, deg.
    pub error_deg: f64,
    /// Distance from the target position, mm (with a position target).
    pub error_mm: Option<f64>,
    /// Whether the modules to attach are attached at the end.
    pub attached: bool,
    /// The contacts at the end.
    pub contacts: Vec<[String; 2]>,
    /// Lattice nodes found, and expanded.
    pub nodes: usize,
    /// Nodes taken from the queue.
    pub expanded: usize,
    /// Edges followed (the refinements' paths not counted).
    pub edges: usize,
    /// The lattice's axes, deg: field directions, and per reprogrammable module its psi.
    pub axes: Vec<(String, Vec<f64>)>,
}

impl Plan {
    /// Whether the plan meets the target.
    pub fn reached(&self) -> bool {
        self.stop == PlanStop::Reached
    }

    /// The snaps met along the plan.
    pub fn snaps(&self) -> impl Iterator<Item = &FollowEvent> {
        self.moves.iter().flat_map(|m| &m.events).filter(|e| e.event.kind == EventKind::Snap)
    }

    /// The plan's steps as scenario steps (named `plan-K-…`), after `start`'s own.
    pub fn steps(&self) -> Vec<Step> {
        self.moves
            .iter()
            .enumerate()
            .map(|(k, m)| match &m.action {
                Move::Field { to_deg, magnitude_mt } => Step {
                    name: format!("plan-{}-field", k + 1),
                    action: Action::Field {
                        to_angle: Some(to_deg.to_radians()),
                        to_magnitude: magnitude_mt.map(|b| b * MT),
                    },
                },
                Move::Reprogram { module, index, to_deg } => Step {
                    name: format!("plan-{}-{module}", k + 1),
                    action: Action::Reprogram { module: module.clone(), index: *index, to: to_deg.to_radians() },
                },
            })
            .collect()
    }

    /// The whole scenario: `start`'s steps, then the plan's.
    pub fn scenario(&self, start: &PlanStart) -> Scenario {
        let mut s = start.scenario.clone();
        s.steps.extend(self.steps());
        s
    }
}

/// A lattice point: the field direction index and each reprogrammable module's psi index,
/// then (with a magnitude axis) the field magnitude's index.
type Point = (i64, Vec<usize>);

struct Node {
    point: Point,
    sp: Setpoint,
    at: FollowerState,
    tip: TipPose,
    contacts: Vec<[String; 2]>,
    cost: f64,
    parent: Option<(usize, PlanMove)>,
}

#[derive(PartialEq)]
struct Queued(f64, usize);
impl Eq for Queued {}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> Ordering {
        // smallest cost first; ties by insertion order
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The contacts of an equilibrium, each pair sorted, the list sorted.
fn contacts_of(f: &Follower) -> Vec<[String; 2]> {
    let mut c: Vec<[String; 2]> = f
        .equilibrium()
        .contacts
        .iter()
        .map(|c| if c.a <= c.b { [c.a.clone(), c.b.clone()] } else { [c.b.clone(), c.a.clone()] })
        .collect();
    c.sort();
    c.dedup();
    c
}

/// The module–module contacts among `contacts`.
fn module_contacts(robot: &Robot, contacts: &[[String; 2]]) -> Vec<[String; 2]> {
    let is_module = |n: &String| robot.modules().any(|m| &m.name == n);
    contacts.iter().filter(|[a, b]| is_module(a) && is_module(b)).cloned().collect()
}

/// The psi axis of a module: ψ₀ + jΔψ inside [lo, hi], and the ends.
fn psi_axis(p0: f64, range: [f64; 2], step: f64) -> (Vec<f64>, usize) {
    let [lo, hi] = range;
    let mut v = vec![lo, hi, p0];
    let (jlo, jhi) = (((lo - p0) / step).ceil() as i64, ((hi - p0) / step).floor() as i64);
    for j in jlo..=jhi {
        let x = p0 + j as f64 * step;
        if x > lo + 1e-9 && x < hi - 1e-9 && j != 0 {
            v.push(x);
        }
    }
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let i0 = v.iter().position(|x| (x - p0).abs() < 1e-9).expect("the start is on its axis");
    (v, i0)
}

/// One module's psi axis.
struct PsiAxis {
    /// Index among the robot's modules.
    index: usize,
    name: String,
    /// The lattice values, deg.
    values: Vec<f64>,
    /// The module's rest psi (robot file), deg.
    rest: f64,
    /// [heating, cooling] rates, deg/s.
    rates: [f64; 2],
}

struct Lattice {
    alpha0: f64,
    kmax: i64,
    psi: Vec<PsiAxis>,
    /// The field magnitudes, mT, ascending (empty: the start's only, no axis).
    mags: Vec<f64>,
}

/// Which control a lattice move changes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Axis {
    Field,
    Psi(usize),
    Magnitude,
}

impl Lattice {
    fn new(robot: &Robot, sp: &Setpoint, o: &PlanOptions) -> Result<(Lattice, Point)> {
        let mut psi = Vec::new();
        let mut idx = Vec::new();
        for (i, m) in robot.modules().enumerate().filter(|(_, m)| m.reprogrammable) {
            let p0 = sp.psi[i].to_degrees();
            let range = match m.psi_range {
                Some([lo, hi]) => [lo.to_degrees(), hi.to_degrees()],
                None => [p0 - 360.0, p0 + 360.0],
            };
            if p0 < range[0] - 1e-9 || p0 > range[1] + 1e-9 {
                return Err(Error::Invalid {
                    message: format!(
                        "module {}'s psi at the start ({p0}°) is outside its range [{}, {}]°",
                        m.name, range[0], range[1]
                    ),
                });
            }
            let (axis, i0) = psi_axis(p0.clamp(range[0], range[1]), range, o.psi_step_deg);
            let rates = o
                .module_rates
                .iter()
                .find(|(n, _)| *n == m.name)
                .map(|r| r.1)
                .unwrap_or([o.heat_rate_deg_per_s, o.cool_rate_deg_per_s]);
            psi.push(PsiAxis { index: i, name: m.name.clone(), values: axis, rest: m.psi.to_degrees(), rates });
            idx.push(i0);
        }
        let kmax = (o.field_span_deg / o.field_step_deg + 1e-9).floor() as i64;
        let mut mags = Vec::new();
        if !o.field_mt_values.is_empty() {
            let b0 = sp.magnitude / MT;
            mags = o.field_mt_values.clone();
            mags.push(b0);
            mags.sort_by(f64::total_cmp);
            mags.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
            let i0 = mags.iter().position(|v| (v - b0).abs() < 1e-9).expect("the start is on its axis");
            // the start's own value exactly
            mags[i0] = b0;
            idx.push(i0);
        }
        Ok((Lattice { alpha0: sp.angle.to_degrees(), kmax, psi, mags }, (0, idx)))
    }
}

/// Time of a psi change from `a` to `b` (deg) of a module at rest at `rest`: away from rest
/// at the heating rate, toward it at the cooling rate.
fn psi_cost(a: f64, b: f64, rest: f64, [heat, cool]: [f64; 2]) -> f64 {
    let (da, db) = (a - rest, b - rest);
    if da * db >= 0.0 {
        let (da, db) = (da.abs(), db.abs());
        if db > da { (db - da) / heat } else { (da - db) / cool }
    } else {
        da.abs() / cool + db.abs() / heat
    }
}

/// An edge waiting in the queue: its cost is known from the controls alone, so it is
/// followed only when it is taken from the queue (lazy Dijkstra).
struct Pending {
    from: usize,
    point: Point,
    sp: Setpoint,
    action: Move,
    cost_s: f64,
}

/// The fastest plan on the lattice from `start` to `target` (see the module's docs).
/// `model` is the model of the robot whose ranges the lattice keeps to.
pub fn plan(model: Model, start: &PlanStart, target: &PlanTarget, options: &PlanOptions) -> Result<Plan> {
    options.check()?;
    let robot = model.robot().clone();
    let mut f = start.follower(model)?;
    let sp0 = f.setpoint().clone();
    let (lattice, p0) = Lattice::new(&robot, &sp0, options)?;
    let mut axes = vec![(
        "field-deg".to_string(),
        (-lattice.kmax..=lattice.kmax).map(|k| lattice.alpha0 + k as f64 * options.field_step_deg).collect(),
    )];
    axes.extend(lattice.psi.iter().map(|a| (format!("psi:{}", a.name), a.values.clone())));
    if !lattice.mags.is_empty() {
        axes.push(("field-mt".to_string(), lattice.mags.clone()));
    }

    let mut nodes = vec![Node {
        point: p0.clone(),
        sp: sp0.clone(),
        at: f.state(),
        tip: f.equilibrium().tip,
        contacts: contacts_of(&f),
        cost: 0.0,
        parent: None,
    }];
    let mut index: HashMap<Point, Vec<usize>> = HashMap::from([(p0, vec![0])]);
    let mut pending: Vec<Pending> = Vec::new();
    let mut queue = BinaryHeap::new();
    let (mut edges, mut expanded) = (0usize, 0usize);
    let mut closest = 0usize;
    let score = |n: &Node| {
        let (deg, mm) = target.tip.errors(&n.tip);
        let missing = !target.attached_in(&module_contacts(&robot, &n.contacts));
        (missing, deg.abs() + mm.unwrap_or(0.0))
    };
    let mut stop = PlanStop::Exhausted;
    let mut fresh = Some(0usize);
    loop {
        // a node just reached: the goal test, then its edges into the queue
        if let Some(id) = fresh.take() {
            expanded += 1;
            let (a, b) = (score(&nodes[id]), score(&nodes[closest]));
            if (!a.0 && b.0) || (a.0 == b.0 && a.1 < b.1) {
                closest = id;
            }
            if in_window(target, &nodes[id], &robot, options) {
                f.restore(nodes[id].at.clone())?;
                if let Some(leg) = finish(&mut f, &robot, target, options)? {
                    return Ok(assemble(&robot, target, &nodes, id, leg, PlanStop::Reached, (expanded, edges), axes));
                }
            }
            let n = &nodes[id];
            // the way back along a move that met no snap is the same branch: it leads to the
            // node it came from, reached earlier (a followed path without a fold retraces)
            let back = n.parent.as_ref().and_then(|(p, mv)| {
                (!mv.events.iter().any(|e| e.event.kind == EventKind::Snap)).then(|| nodes[*p].point.clone())
            });
            for (dk, which, dj) in neighbours(&lattice, &n.point) {
                let mut point = n.point.clone();
                let mut sp = n.sp.clone();
                let (action, cost_s) = match which {
                    Axis::Magnitude => {
                        let m = lattice.psi.len();
                        let (i, j) = (n.point.1[m], (n.point.1[m] as i64 + dj) as usize);
                        point.1[m] = j;
                        let (from, to) = (lattice.mags[i], lattice.mags[j]);
                        sp.magnitude = to * MT;
                        let deg = lattice.alpha0 + n.point.0 as f64 * options.field_step_deg;
                        let mv = Move::Field { to_deg: deg, magnitude_mt: Some(to) };
                        (mv, (to - from).abs() / options.field_rate_mt_per_s)
                    }
                    Axis::Field => {
                        point.0 += dk;
                        let from = lattice.alpha0 + n.point.0 as f64 * options.field_step_deg;
                        let to = lattice.alpha0 + point.0 as f64 * options.field_step_deg;
                        sp.angle = to.to_radians();
                        (Move::Field { to_deg: to, magnitude_mt: None }, (to - from).abs() / options.slew_deg_per_s)
                    }
                    Axis::Psi(m) => {
                        let a = &lattice.psi[m];
                        let j = (n.point.1[m] as i64 + dj) as usize;
                        point.1[m] = j;
                        sp.psi[a.index] = a.values[j].to_radians();
                        let c = psi_cost(a.values[n.point.1[m]], a.values[j], a.rest, a.rates);
                        (Move::Reprogram { module: a.name.clone(), index: a.index, to_deg: a.values[j] }, c)
                    }
                };
                if back.as_ref() == Some(&point) {
                    continue;
                }
                queue.push(Queued(n.cost + cost_s, pending.len()));
                pending.push(Pending { from: id, point, sp, action, cost_s });
            }
        }
        let Some(Queued(total, e)) = queue.pop() else { break };
        if edges >= options.max_edges {
            stop = PlanStop::EdgeLimit;
            break;
        }
        let Pending { from, point, sp, action, cost_s } = std::mem::replace(
            &mut pending[e],
            Pending {
                from: 0,
                point: (0, Vec::new()),
                sp: sp0.clone(),
                action: Move::Field { to_deg: 0.0, magnitude_mt: None },
                cost_s: 0.0,
            },
        );
        f.restore(nodes[from].at.clone())?;
        edges += 1;
        let Ok(step) = f.follow_to(&sp, &mut |_| {}) else { continue };
        let eq = f.equilibrium();
        if !(eq.converged && eq.stable) {
            continue;
        }
        if options.snaps == SnapPolicy::Forbid && step.events.iter().any(|e| e.event.kind == EventKind::Snap) {
            continue;
        }
        let contacts = contacts_of(&f);
        let tip = eq.tip;
        let known = index.get(&point).is_some_and(|ids| {
            ids.iter().any(|&n| {
                let t = &nodes[n].tip;
                nodes[n].contacts == contacts
                    && (t.angle_deg - tip.angle_deg).abs() < 0.5
                    && (t.position_mm[0] - tip.position_mm[0]).hypot(t.position_mm[1] - tip.position_mm[1]) < 0.5
            })
        });
        // taken in order of cost: a state already reached was reached no later
        if known {
            continue;
        }
        let mv = PlanMove { action, cost_s, tip, contacts: contacts.clone(), events: step.events, refined: false };
        let id = nodes.len();
        nodes.push(Node {
            point: point.clone(),
            sp: f.setpoint().clone(),
            at: f.state(),
            tip,
            contacts,
            cost: total,
            parent: Some((from, mv)),
        });
        index.entry(point).or_default().push(id);
        fresh = Some(id);
    }
    Ok(assemble(&robot, target, &nodes, closest, Vec::new(), stop, (expanded, edges), axes))
}

/// The lattice moves from `p`: (field index change, axis, psi or magnitude index change).
fn neighbours(l: &Lattice, p: &Point) -> Vec<(i64, Axis, i64)> {
    let mut out = Vec::new();
    for dk in [-1i64, 1] {
        if (p.0 + dk).abs() <= l.kmax {
            out.push((dk, Axis::Field, 0));
        }
    }
    for (m, axis) in l.psi.iter().enumerate() {
        for dj in [-1i64, 1] {
            let j = p.1[m] as i64 + dj;
            if j >= 0 && (j as usize) < axis.values.len() {
                out.push((0, Axis::Psi(m), dj));
            }
        }
    }
    if !l.mags.is_empty() {
        let m = l.psi.len();
        for dj in [-1i64, 1] {
            let j = p.1[m] as i64 + dj;
            if j >= 0 && (j as usize) < l.mags.len() {
                out.push((0, Axis::Magnitude, dj));
            }
        }
    }
    out
}

fn in_window(target: &PlanTarget, n: &Node, robot: &Robot, o: &PlanOptions) -> bool {
    let (deg, mm) = target.tip.errors(&n.tip);
    target.attached_in(&module_contacts(robot, &n.contacts))
        && deg.abs() <= o.window_deg
        && mm.is_none_or(|mm| mm <= o.window_mm)
}

fn met(target: &PlanTarget, tip: &TipPose, o: &PlanOptions) -> bool {
    let (deg, mm) = target.tip.errors(tip);
    deg.abs() <= o.tolerance_deg * (1.0 + 1e-3) && mm.is_none_or(|mm| mm <= o.tolerance_mm * (1.0 + 1e-3))
}

/// The last leg from the follower's node: nothing when the node already meets the
/// tolerances (or refinement is off), else the refinement's field moves, checked by
/// following them; `None` when no refinement meets the target with the contacts.
fn finish(f: &mut Follower, robot: &Robot, target: &PlanTarget, o: &PlanOptions) -> Result<Option<Vec<PlanMove>>> {
    if !o.refine || met(target, &f.equilibrium().tip, o) {
        return Ok(Some(Vec::new()));
    }
    let node = f.state();
    let mut free = vec![Input::FieldDirection];
    if target.tip.tip_position_mm.is_some() {
        free.push(Input::FieldMagnitude);
    }
    let ik = IkOptions {
        field_range_mt: o.field_range_mt,
        starts: 1,
        tolerance_deg: o.tolerance_deg,
        tolerance_mm: o.tolerance_mm,
        ..IkOptions::default()
    };
    let Ok(result) = inverse::solve(&IkStart::at(f), &free, &target.tip, &ik) else { return Ok(None) };
    for s in &result.solutions {
        f.restore(node.clone())?;
        let mut legs = Vec::new();
        let mut ok = true;
        for w in &s.path {
            let from = f.setpoint().clone();
            // the numbers the scenario file will carry, followed as the file will be
            let to_deg = w.angle.to_degrees();
            let mt = (w.magnitude != from.magnitude).then(|| w.magnitude / MT);
            let mut sp = from.clone();
            sp.angle = to_deg.to_radians();
            if let Some(b) = mt {
                sp.magnitude = b * MT;
            }
            let cost = ((to_deg - from.angle.to_degrees()).abs() / o.slew_deg_per_s)
                .max(mt.map_or(0.0, |b| (b - from.magnitude / MT).abs() / o.field_rate_mt_per_s));
            let Ok(step) = f.follow_to(&sp, &mut |_| {}) else {
                ok = false;
                break;
            };
            if o.snaps == SnapPolicy::Forbid && step.events.iter().any(|e| e.event.kind == EventKind::Snap) {
                ok = false;
                break;
            }
            legs.push(PlanMove {
                action: Move::Field { to_deg, magnitude_mt: mt },
                cost_s: cost,
                tip: f.equilibrium().tip,
                contacts: contacts_of(f),
                events: step.events,
                refined: true,
            });
        }
        if ok && met(target, &f.equilibrium().tip, o) && target.attached_in(&module_contacts(robot, &contacts_of(f))) {
            return Ok(Some(legs));
        }
    }
    f.restore(node)?;
    Ok(None)
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    robot: &Robot,
    target: &PlanTarget,
    nodes: &[Node],
    end: usize,
    leg: Vec<PlanMove>,
    stop: PlanStop,
    (expanded, edges): (usize, usize),
    axes: Vec<(String, Vec<f64>)>,
) -> Plan {
    let mut moves = Vec::new();
    let mut at = end;
    while let Some((parent, mv)) = &nodes[at].parent {
        moves.push(mv.clone());
        at = *parent;
    }
    moves.reverse();
    let (tip, contacts) = match leg.last() {
        Some(m) => (m.tip, m.contacts.clone()),
        None => (nodes[end].tip, nodes[end].contacts.clone()),
    };
    moves.extend(leg);
    let total_s = moves.iter().map(|m| m.cost_s).sum();
    let (error_deg, error_mm) = target.tip.errors(&tip);
    let attached = target.attached_in(&module_contacts(robot, &contacts));
    Plan {
        target: target.clone(),
        stop,
        moves,
        total_s,
        tip,
        error_deg,
        error_mm,
        attached,
        contacts,
        nodes: nodes.len(),
        expanded,
        edges,
        axes,
    }
}
