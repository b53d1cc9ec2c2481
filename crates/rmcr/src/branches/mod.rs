//! Every equilibrium along one control, not just the one a path follows: branches of the
//! equilibrium curve by pseudo-arclength continuation, their stability (the number of
//! negative eigenvalues of the Hessian), folds and simple branch points with the branches
//! that leave them, and the hysteresis loop a quasi-static sweep up and down runs
//! (docs/branches.md).
//!
//! ```
//! use rmcr::prelude::*;
//! use rmcr::branches::{self, BranchOptions, Control, SpecialKind};
//!
//! // MRM-1's psi of the paper's robot at 4 mT along +y, from the straight robot at psi 0.
//! let robot = Robot::builtin("paper-rmcr")?;
//! let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default())?;
//! let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
//! let start = rmcr::models::ramp_from_straight(&model, &controls)?.0;
//! let control = Control::parse("psi MRM-1", &robot)?;
//! let d = branches::diagram(&model, &start, &controls, &control, -250.0, 0.0, &BranchOptions::default())?;
//! let fold = d.special.iter().find(|s| s.kind == SpecialKind::Fold).expect("the Step-1 snap's fold");
//! assert!((fold.point.control + 217.6).abs() < 0.5);
//! # Ok::<(), rmcr::Error>(())
//! ```

mod continuation;
mod folds;
mod snap;
mod sweep;
mod system;

use crate::models::{Controls, Model, ModelState};
use crate::robot::Robot;
use crate::units::MT;
use crate::{Error, Result};
use continuation::{End, Kind, OnCurve, Settings, Tracer};
pub use folds::{FoldCurve, FoldCurves, FoldEnd, FoldPoint, fold_curves};
use nalgebra::Vector2;
pub use snap::{SnapFold, snap_fold};
pub use sweep::{Jump, Sweep, SweepLeg, sweep};
pub(crate) use system::{Equations, System};

/// The one control a diagram varies.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// A module's psi (index base to tip, and its name), degrees.
    Psi {
        /// Index among the modules, base to tip.
        module: usize,
        /// The module's name.
        name: String,
    },
    /// The uniform field's direction, degrees CCW from +x (magnitude held).
    FieldDirection,
    /// The uniform field's magnitude, mT (direction held).
    FieldMagnitude,
}

impl Control {
    /// The control named as `simulate` prints it (`psi MRM-1`) or by the flag it replaces
    /// (`field-deg`, `field-mt`; also `psi:MRM-1`, `psi-MRM-1`).
    pub fn parse(text: &str, robot: &Robot) -> Result<Control> {
        let t = text.trim();
        match t {
            "field-deg" | "field_deg" | "field direction" => return Ok(Control::FieldDirection),
            "field-mt" | "field_mt" | "field magnitude" => return Ok(Control::FieldMagnitude),
            _ => {}
        }
        let name = ["psi ", "psi:", "psi-", "psi="].iter().find_map(|p| t.strip_prefix(p)).map(str::trim);
        let modules: Vec<&crate::robot::Module> = robot.modules().collect();
        let valid = || {
            let mut v = vec!["field-deg".to_string(), "field-mt".to_string()];
            v.extend(modules.iter().filter(|m| m.reprogrammable).map(|m| format!("psi {}", m.name)));
            v
        };
        let Some(name) = name else {
            return Err(Error::UnknownName { what: "control", name: t.to_string(), valid: valid() });
        };
        match modules.iter().position(|m| m.name == name) {
            Some(i) if modules[i].reprogrammable => Ok(Control::Psi { module: i, name: name.to_string() }),
            Some(_) => Err(Error::NotReprogrammable {
                name: name.to_string(),
                reprogrammable: modules.iter().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect(),
            }),
            None => Err(Error::UnknownName { what: "control", name: t.to_string(), valid: valid() }),
        }
    }

    /// The name as `simulate` prints it: `psi MRM-1`, `field-deg`, `field-mt`.
    pub fn name(&self) -> String {
        match self {
            Control::Psi { name, .. } => format!("psi {name}"),
            Control::FieldDirection => "field-deg".into(),
            Control::FieldMagnitude => "field-mt".into(),
        }
    }

    /// The unit of its values: `deg` or `mT`.
    pub fn unit(&self) -> &'static str {
        match self {
            Control::FieldMagnitude => "mT",
            _ => "deg",
        }
    }

    /// A value in the control's unit (deg, mT) in the continuation's (rad, mT).
    fn internal(&self, v: f64) -> f64 {
        match self {
            Control::FieldMagnitude => v,
            _ => v.to_radians(),
        }
    }

    /// A value of the continuation (rad, mT) in the control's unit.
    fn external(&self, u: f64) -> f64 {
        match self {
            Control::FieldMagnitude => u,
            _ => u.to_degrees(),
        }
    }

    /// The control's value (deg or mT) in `controls`.
    pub fn value(&self, controls: &Controls) -> f64 {
        self.external(self.planar_value(&controls.b.xy(), &controls.psi))
    }

    /// `controls` with the control at `value` (deg or mT).
    pub fn set(&self, controls: &Controls, value: f64) -> Controls {
        let mut c = controls.clone();
        let mut psi = c.psi.clone();
        let b = self.apply_planar(&controls.b.xy(), &mut psi, self.internal(value));
        c.b = nalgebra::Vector3::new(b.x, b.y, controls.b.z);
        c.psi = psi;
        c
    }

    /// The value (rad or mT) in a planar field and psi.
    pub(crate) fn planar_value(&self, b: &Vector2<f64>, psi: &[f64]) -> f64 {
        match self {
            Control::Psi { module, .. } => psi.get(*module).copied().unwrap_or(f64::NAN),
            Control::FieldDirection => b.y.atan2(b.x),
            Control::FieldMagnitude => b.norm() / MT,
        }
    }

    /// The field at value `u` (rad or mT) of the control, `psi` set in place; `b` is the
    /// base field.
    pub(crate) fn apply_planar(&self, b: &Vector2<f64>, psi: &mut [f64], u: f64) -> Vector2<f64> {
        match self {
            Control::Psi { module, .. } => {
                if let Some(p) = psi.get_mut(*module) {
                    *p = u;
                }
                *b
            }
            Control::FieldDirection => Vector2::new(u.cos(), u.sin()) * b.norm(),
            Control::FieldMagnitude => b.normalize() * (u * MT),
        }
    }

    /// dB/du at `u` for the field controls (zero for psi).
    pub(crate) fn field_rate(&self, b: &Vector2<f64>, u: f64) -> Vector2<f64> {
        match self {
            Control::Psi { .. } => Vector2::zeros(),
            Control::FieldDirection => Vector2::new(-u.sin(), u.cos()) * b.norm(),
            Control::FieldMagnitude => b.normalize() * MT,
        }
    }
}

/// How a diagram is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchOptions {
    max_step: f64,
    min_step: f64,
    tolerance: f64,
    budget: usize,
    max_branches: usize,
}

impl Default for BranchOptions {
    /// Steps of arclength (rad of shape and control, or mT) between 1e-9 and 0.2, relative
    /// residual 1e-10, a budget of 200 000 corrector iterations, at most 16 branches.
    fn default() -> Self {
        BranchOptions { max_step: 0.2, min_step: 1e-9, tolerance: 1e-10, budget: 200_000, max_branches: 16 }
    }
}

impl BranchOptions {
    /// The continuation's settings: these steps, tolerance and budget, and at most 0.1 rad
    /// of change of any unknown per step.
    pub(crate) fn settings(&self) -> Settings {
        Settings {
            max_step: self.max_step,
            min_step: self.min_step,
            tolerance: self.tolerance,
            max_turn: 0.1,
            budget: self.budget,
        }
    }

    /// Largest and smallest continuation step (arclength in rad of shape and control, or
    /// mT for a field magnitude; 0 < min < max ≤ 10).
    pub fn with_steps(mut self, max_step: f64, min_step: f64) -> Result<Self> {
        if !(max_step > 0.0 && max_step <= 10.0) {
            return Err(Error::out_of_range("largest continuation step", max_step, "0 < step ≤ 10"));
        }
        if !(min_step > 0.0 && min_step < max_step) {
            return Err(Error::out_of_range("smallest continuation step", min_step, "0 < min < max step"));
        }
        self.max_step = max_step;
        self.min_step = min_step;
        Ok(self)
    }

    /// Relative residual ‖g‖∞/S of a point of a branch (1e-14 ≤ tol ≤ 1e-4).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(1e-14..=1e-4).contains(&tolerance) {
            return Err(Error::out_of_range("branch tolerance", tolerance, "1e-14 ≤ tolerance ≤ 1e-4"));
        }
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Corrector iterations the whole diagram may spend (≥ 1).
    pub fn with_budget(mut self, iterations: usize) -> Result<Self> {
        if iterations == 0 {
            return Err(Error::out_of_range("branch budget (corrector iterations)", 0.0, "≥ 1"));
        }
        self.budget = iterations;
        Ok(self)
    }

    /// Most branches (the start's and those leaving branch points, ≥ 1).
    pub fn with_max_branches(mut self, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::out_of_range("most branches", 0.0, "≥ 1"));
        }
        self.max_branches = n;
        Ok(self)
    }
}

/// A point of a branch.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BranchPoint {
    /// The control's value (deg or mT).
    pub control: f64,
    /// Tip angle, degrees (unwrapped from the base angle).
    pub tip_angle_deg: f64,
    /// Tip position, mm.
    pub tip_mm: [f64; 2],
    /// Number of negative eigenvalues of the Hessian: 0 is a stable equilibrium.
    pub unstable: usize,
}

/// How a branch ends, at each of its two ends.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "end")]
pub enum BranchEnd {
    /// At a bound of the control range.
    Range,
    /// It closes on itself (a loop).
    Closed,
    /// The continuation step fell below the smallest step at this control value: the curve
    /// turns too sharply to be followed (a contact too stiff, a cusp).
    Stalled {
        /// The control's value (deg or mT).
        control: f64,
    },
}

/// One branch: a connected piece of the equilibrium curve, in order along it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Branch {
    /// The branch's points.
    pub points: Vec<BranchPoint>,
    /// Where it was traced from.
    pub origin: Origin,
    /// The special point it leaves (index into [`Diagram::special`]), for a branch point's.
    pub from_special: Option<usize>,
    /// How its first and last points end it.
    pub ends: [BranchEnd; 2],
    /// For an angle control (psi, field direction), whose equilibria repeat every turn: the
    /// branch this one is a copy of, turned by `shift` (index into [`Diagram::branches`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub copy_of: Option<usize>,
    /// The copy's shift in the control (deg; 0 for a traced branch).
    pub shift: f64,
}

/// Where a branch was traced from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The start's equilibrium.
    Start,
    /// A branch point of another branch (the branch crossing it there).
    BranchPoint,
    /// A state of the sweep on no branch found before.
    Sweep,
}

/// The kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecialKind {
    /// A limit point: the branch turns back in the control; one eigenvalue crosses zero.
    Fold,
    /// A simple branch point: an eigenvalue crosses zero without a fold; another branch
    /// crosses here.
    BranchPoint,
}

/// A fold or branch point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpecialPoint {
    /// What it is.
    pub kind: SpecialKind,
    /// The branch it was found on (index into [`Diagram::branches`]).
    pub branch: usize,
    /// Where it is.
    #[serde(flatten)]
    pub point: BranchPoint,
    /// Negative eigenvalues of the Hessian just before and just after it along the branch.
    pub unstable_before: usize,
    /// See `unstable_before`.
    pub unstable_after: usize,
}

/// The branch diagram along one control.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Diagram {
    /// The control, named as `simulate` prints it.
    pub control: String,
    /// Its unit (`deg`, `mT`).
    pub unit: &'static str,
    /// The range, in the control's unit.
    pub range: [f64; 2],
    /// The start's value of the control.
    pub start: f64,
    /// The start's equilibrium as the continuation takes it (corrected at the start's
    /// control to the branch tolerance): the first branch's point at `start`.
    pub start_point: BranchPoint,
    /// Every branch found.
    pub branches: Vec<Branch>,
    /// Folds and branch points, in the order found.
    pub special: Vec<SpecialPoint>,
    /// Corrector iterations spent.
    pub iterations: usize,
}

/// The branch diagram of `model` along `control` over [from, to] (deg or mT), from the
/// equilibrium `start` at `controls` (whose value of the control must lie in the range):
/// the start's branch in both directions, and every branch leaving a branch point found,
/// up to the options' limits.
pub fn diagram(
    model: &Model,
    start: &ModelState,
    controls: &Controls,
    control: &Control,
    from: f64,
    to: f64,
    options: &BranchOptions,
) -> Result<Diagram> {
    diagram_with(model, start, controls, control, from, to, options, &[])
}

/// [`diagram`], also tracing the branch of every state of `also` (an equilibrium at the
/// given value of the control, deg or mT, the other controls as in `controls`) that lies on
/// no branch found before it: the states of a sweep ([`Sweep::states`]) bring in the
/// branches its loop runs on that are not connected to the start's.
#[allow(clippy::too_many_arguments)]
pub fn diagram_with(
    model: &Model,
    start: &ModelState,
    controls: &Controls,
    control: &Control,
    from: f64,
    to: f64,
    options: &BranchOptions,
    also: &[(ModelState, f64)],
) -> Result<Diagram> {
    for (what, v) in [("--from", from), ("--to", to)] {
        if !v.is_finite() {
            return Err(Error::out_of_range(format!("{what} of {}", control.name()), v, "a finite value"));
        }
    }
    if from == to {
        return Err(Error::Invalid {
            message: format!("the range of {} is empty: --from and --to are both {from}", control.name()),
        });
    }
    if let Control::Psi { module, name } = control
        && controls.psi.len() <= *module
    {
        return Err(Error::Invalid { message: format!("the controls have no psi for module {name}") });
    }
    let value = control.value(controls);
    let (lo, hi) = (from.min(to), from.max(to));
    let slack = 1e-9 * (hi - lo);
    if !(value >= lo - slack && value <= hi + slack) {
        return Err(Error::out_of_range(
            format!("the start's {} ({})", control.name(), control.unit()),
            value,
            format!("the range [{lo}, {hi}] of --from/--to"),
        ));
    }
    if control == &Control::FieldMagnitude && lo < 0.0 {
        return Err(Error::out_of_range("--from/--to of field-mt (mT)", lo, "≥ 0"));
    }
    let settings = options.settings();
    let range = (control.internal(lo), control.internal(hi));
    let mut out = Diagram {
        control: control.name(),
        unit: control.unit(),
        range: [lo, hi],
        start: value,
        start_point: BranchPoint { control: value, tip_angle_deg: f64::NAN, tip_mm: [f64::NAN; 2], unstable: 0 },
        branches: Vec::new(),
        special: Vec::new(),
        iterations: 0,
    };
    match (model, start) {
        (Model::Rod(m), ModelState::Rod(s)) => {
            let mut sys = crate::models::rod::branches::RodSystem::new(m, controls, control.clone())?;
            let x = sys.unknowns(s)?;
            let u = sys.value();
            let mut seeds = Vec::new();
            for (state, v) in also {
                if let ModelState::Rod(s) = state {
                    seeds.push((sys.unknowns(s)?, control.internal(*v)));
                }
            }
            run(&mut sys, (&x, u), &seeds, range, settings, options.max_branches, control, &mut out)?;
        }
        (Model::Pcc(m), ModelState::Pcc(s)) => {
            let mut sys = crate::models::pcc::branches::PccSystem::new(m, controls, control.clone())?;
            let u = sys.value();
            let x = sys.unknowns(s, u);
            let seeds: Vec<(Vec<f64>, f64)> = also
                .iter()
                .filter_map(|(state, v)| match state {
                    ModelState::Pcc(s) => Some((sys.unknowns(s, control.internal(*v)), control.internal(*v))),
                    _ => None,
                })
                .collect();
            run(&mut sys, (&x, u), &seeds, range, settings, options.max_branches, control, &mut out)?;
        }
        (Model::Rod3d(_), _) => return Err(not_rod3d()),
        _ => return Err(Error::Invalid { message: "the start state is of another model than the diagram's".into() }),
    }
    if control != &Control::FieldMagnitude {
        add_turned_copies(&mut out);
    }
    // a point found again (on a branch traced from a sweep's state that overlaps a turned
    // copy) is listed once
    let mut unique: Vec<SpecialPoint> = Vec::new();
    for s in out.special.drain(..) {
        let same = |t: &SpecialPoint| {
            t.kind == s.kind
                && (t.point.control - s.point.control).abs() < 1e-6
                && (t.point.tip_angle_deg - s.point.tip_angle_deg).abs() < 1e-6
        };
        if !unique.iter().any(same) {
            unique.push(s);
        }
    }
    out.special = unique;
    Ok(out)
}

/// The refusal of the 3D rod: branches are traced under the planar models.
pub(crate) fn not_rod3d() -> Error {
    Error::Invalid {
        message: "branches and fold curves are traced under the planar models (rod, pcc), not rod3d".into(),
    }
}

/// The tip angle where one of `branches` passes through `control`, nearest `tip`.
fn on_a_branch(branches: &[Branch], control: f64, tip: f64) -> bool {
    branches.iter().flat_map(|b| b.points.windows(2)).any(|w| {
        let (p, q) = (&w[0], &w[1]);
        let (a, b) = (p.control.min(q.control), p.control.max(q.control));
        if !(a <= control && control <= b) {
            return false;
        }
        let r = if b > a { (control - p.control) / (q.control - p.control) } else { 0.0 };
        let t = p.tip_angle_deg + r * (q.tip_angle_deg - p.tip_angle_deg);
        (t - tip).abs() < 1e-2 + 0.1 * (q.tip_angle_deg - p.tip_angle_deg).abs()
    })
}

/// The equilibria of an angle control repeat every turn with the same shape: every traced
/// branch turned by ±360° (twice, for ranges up to 1080°) where it enters the range and is
/// not already there, cut into its runs inside the range, with its special points.
fn add_turned_copies(d: &mut Diagram) {
    let [lo, hi] = d.range;
    let traced = d.branches.len();
    let specials = d.special.clone();
    for i in 0..traced {
        for k in [-3.0, -2.0, -1.0, 1.0, 2.0, 3.0] {
            let shift = 360.0 * k;
            let turned: Vec<BranchPoint> =
                d.branches[i].points.iter().map(|p| BranchPoint { control: p.control + shift, ..p.clone() }).collect();
            let inside: Vec<&BranchPoint> = turned.iter().filter(|p| p.control >= lo && p.control <= hi).collect();
            if inside.is_empty() {
                continue;
            }
            // already there: a branch periodic in the control is its own copy
            let samples = [inside[0], inside[inside.len() / 2], inside[inside.len() - 1]];
            if samples.iter().all(|p| on_a_branch(&d.branches, p.control, p.tip_angle_deg)) {
                continue;
            }
            let mut runs: Vec<Vec<BranchPoint>> = Vec::new();
            let mut open = false;
            for p in turned {
                let within = p.control >= lo && p.control <= hi;
                match (within, open) {
                    (true, true) => runs.last_mut().expect("an open run").push(p),
                    (true, false) => runs.push(vec![p]),
                    _ => {}
                }
                open = within;
            }
            for run in runs.into_iter().filter(|r| r.len() >= 2) {
                let index = d.branches.len();
                let branch = Branch {
                    points: run,
                    origin: d.branches[i].origin,
                    from_special: d.branches[i].from_special,
                    ends: [BranchEnd::Range; 2],
                    copy_of: Some(i),
                    shift,
                };
                for s in specials.iter().filter(|s| s.branch == i) {
                    let c = s.point.control + shift;
                    if c >= lo && c <= hi && on_a_branch(std::slice::from_ref(&branch), c, s.point.tip_angle_deg) {
                        let point = BranchPoint { control: c, ..s.point.clone() };
                        d.special.push(SpecialPoint { branch: index, point, ..s.clone() });
                    }
                }
                d.branches.push(branch);
            }
        }
    }
}

/// A point in the control's units.
fn report<S: System>(sys: &mut S, p: &OnCurve, control: &Control) -> BranchPoint {
    let (angle, tip) = sys.tip(&p.x, p.u);
    BranchPoint {
        control: control.external(p.u),
        tip_angle_deg: angle.to_degrees(),
        tip_mm: [tip[0] * 1e3, tip[1] * 1e3],
        unstable: p.unstable,
    }
}

fn end(e: End, control: &Control) -> BranchEnd {
    match e {
        End::Range => BranchEnd::Range,
        End::Closed => BranchEnd::Closed,
        End::Stalled(u) => BranchEnd::Stalled { control: control.external(u) },
    }
}

/// Distance in (x, u) of two points.
fn distance(a: &OnCurve, b: &OnCurve) -> f64 {
    (a.x.iter().zip(&b.x).map(|(p, q)| (p - q).powi(2)).sum::<f64>() + (a.u - b.u).powi(2)).sqrt()
}

/// Where a branch is traced from: a regular point (both ways along its tangent), or the
/// two first points either side of a branch point on the branch leaving it (each traced
/// away from the branch point, which is not passed through).
enum Seed {
    Through(OnCurve, Origin),
    Leaving { special: usize, at: OnCurve, sides: [OnCurve; 2] },
}

#[allow(clippy::too_many_arguments)]
fn run<S: System>(
    sys: &mut S,
    (x, u): (&[f64], f64),
    seeds: &[(Vec<f64>, f64)],
    range: (f64, f64),
    settings: Settings,
    max_branches: usize,
    control: &Control,
    out: &mut Diagram,
) -> Result<()> {
    let mut tracer = Tracer::new(sys, settings);
    let first_step = 0.05 * settings.max_step;
    let first = tracer.start(x, u)?;
    out.start_point = report(tracer.sys, &first, control);
    let mut seed = Some(Seed::Through(first, Origin::Start));
    let mut seeds = seeds.iter();
    // the branch points whose other branch is still to be followed
    let mut pending: Vec<(usize, OnCurve)> = Vec::new();
    let mut known: Vec<(Kind, OnCurve)> = Vec::new();
    while let Some(next) = seed.take() {
        let mut specials = Vec::new();
        let (points, ends, from_special, origin) = match next {
            Seed::Through(p, origin) => {
                let (fwd, sp, e1) = tracer.trace(&p, 1.0, range, first_step)?;
                specials.extend(sp);
                if e1 == End::Closed {
                    (fwd, [BranchEnd::Closed; 2], None, origin)
                } else {
                    let (back, sp, e0) = tracer.trace(&p, -1.0, range, first_step)?;
                    specials.extend(sp);
                    let points: Vec<OnCurve> = back.into_iter().rev().chain(fwd.into_iter().skip(1)).collect();
                    (points, [end(e0, control), end(e1, control)], None, origin)
                }
            }
            Seed::Leaving { special, at, sides: [a, b] } => {
                let (pa, sp, ea) = tracer.trace(&a, 1.0, range, first_step)?;
                specials.extend(sp);
                let (pb, sp, eb) = tracer.trace(&b, 1.0, range, first_step)?;
                specials.extend(sp);
                let points: Vec<OnCurve> = pb.into_iter().rev().chain([at]).chain(pa).collect();
                (points, [end(eb, control), end(ea, control)], Some(special), Origin::BranchPoint)
            }
        };
        let index = out.branches.len();
        out.branches.push(Branch {
            points: points.iter().map(|q| report(tracer.sys, q, control)).collect(),
            origin,
            from_special,
            ends,
            copy_of: None,
            shift: 0.0,
        });
        for s in specials {
            let tol = 1e-5 * (1.0 + s.at.x.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
            if known.iter().any(|(k, q)| *k == s.kind && distance(q, &s.at) <= tol) {
                continue;
            }
            known.push((s.kind, s.at.clone()));
            let (lo, hi) = range;
            if s.at.u < lo || s.at.u > hi {
                continue;
            }
            let kind = match s.kind {
                Kind::Fold => SpecialKind::Fold,
                Kind::BranchPoint => SpecialKind::BranchPoint,
            };
            out.special.push(SpecialPoint {
                kind,
                branch: index,
                point: report(tracer.sys, &s.at, control),
                unstable_before: s.unstable_before,
                unstable_after: s.unstable_after,
            });
            if kind == SpecialKind::BranchPoint {
                pending.push((out.special.len() - 1, s.at));
            }
        }
        // the next branch: the other one through a pending branch point
        while seed.is_none() && out.branches.len() < max_branches {
            let Some((special, at)) = pending.pop() else { break };
            let Some(dir) = tracer.other_direction(&at) else { continue };
            let back: Vec<f64> = dir.iter().map(|v| -v).collect();
            if let (Some(a), Some(b)) = (tracer.leave(&at, &dir), tracer.leave(&at, &back)) {
                seed = Some(Seed::Leaving { special, at, sides: [a, b] });
            }
        }
        // then a state of `also` on no branch yet
        while seed.is_none() && out.branches.len() < max_branches {
            let Some((x, u)) = seeds.next() else { break };
            let Ok(p) = tracer.start(x, *u) else { continue };
            let here = report(tracer.sys, &p, control);
            let turns: &[f64] =
                if control == &Control::FieldMagnitude { &[0.0] } else { &[0.0, -360.0, 360.0, -720.0, 720.0] };
            if !turns.iter().any(|t| on_a_branch(&out.branches, here.control + t, here.tip_angle_deg)) {
                seed = Some(Seed::Through(p, Origin::Sweep));
            }
        }
    }
    out.iterations = tracer.work;
    Ok(())
}
