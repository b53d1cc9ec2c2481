//! Inverse kinematics: controls whose equilibrium, reached along a path from a start state,
//! puts the tip at a target angle (and optionally position).
//!
//! The unknowns z are the free controls — any of the field magnitude, the field direction
//! and each reprogrammable module's psi — in file units (mT, deg); the residuals are
//!
//! ```text
//! r(z) = [θ_tip(z) − θ*, (x_tip(z) − x*), (y_tip(z) − y*)]      (deg, mm, mm)
//! ```
//!
//! (1° weighs as 1 mm; the position rows only with a position target), θ_tip the tip angle
//! unwrapped along the path as a simulation reports it. Each start runs a bounded
//! Levenberg–Marquardt iteration ([`crate::numerics::least_squares`]) on the exact
//! Jacobian dr/dz of the sensitivities ([`crate::sensitivity`]) at the equilibrium the
//! iteration stands on; every trial point is reached by following the path from the
//! present one ([`Follower`]), so the equilibrium is the one the robot gets to, never a
//! re-solve on another branch. A trial that does not lower |r|² is undone and the damping
//! raised (a trust region); steps are also capped and projected into the bounds.
//!
//! Every converged start is checked: the path from the start to its controls is followed
//! again from scratch — first the direct path (for a start at the straight robot, the ramp
//! `rmcr solve` takes; else one move), and when that lands on another branch, the
//! iteration's own path through its accepted points — and its end compared with the
//! target. Distinct solutions (other controls, or the same controls on another branch) are
//! all reported. When no start reaches the target the closest pose is reported with what
//! stopped it: a bound that the descent pushes against, a fold (a snap met, or the Hessian
//! near singular), or a local minimum of the residual.
//!
//! The equations and the limits are in `docs/inverse.md`.

use crate::models::{Controls, FollowEvent, Follower, Model, PathModel, Resolution, Setpoint, TipPose};
use crate::numerics::least_squares::damped_step;
use crate::sensitivity::{Input, Output, Sensitivities};
use crate::units::MT;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

#[cfg(test)]
mod tests;
pub mod track;

/// Where the tip must go (file units).
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Tip angle, degrees CCW from +x, unwrapped along the path (300° is not −60°).
    pub tip_angle_deg: f64,
    /// Tip position, mm, when it matters.
    pub tip_position_mm: Option<[f64; 2]>,
}

impl Target {
    /// A target tip angle (deg) and optional position (mm); refuses numbers that are not
    /// finite.
    pub fn new(tip_angle_deg: f64, tip_position_mm: Option<[f64; 2]>) -> Result<Target> {
        if !tip_angle_deg.is_finite() {
            return Err(Error::out_of_range("target tip angle (deg)", tip_angle_deg, "a finite angle"));
        }
        if let Some(p) = tip_position_mm.iter().flatten().find(|v| !v.is_finite()) {
            return Err(Error::out_of_range("target tip position (mm)", *p, "finite coordinates"));
        }
        Ok(Target { tip_angle_deg, tip_position_mm })
    }

    /// The residuals of a tip (deg, mm, mm).
    fn residual(&self, tip: &TipPose) -> DVector<f64> {
        let mut r = vec![tip.angle_deg - self.tip_angle_deg];
        if let Some(p) = self.tip_position_mm {
            r.push(tip.position_mm[0] - p[0]);
            r.push(tip.position_mm[1] - p[1]);
        }
        DVector::from_vec(r)
    }

    /// The angle error (deg) and the position error (mm, when a position is targeted).
    pub fn errors(&self, tip: &TipPose) -> (f64, Option<f64>) {
        let r = self.residual(tip);
        let position = self.tip_position_mm.map(|_| r[1].hypot(r[2]));
        (r[0], position)
    }
}

/// Options of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Range of the field magnitude, mT (default 0–8 mT, the paper's Helmholtz coil system);
    /// with the field direction free the lower end is at least 0.1 mT (a direction needs a
    /// field).
    pub field_range_mt: [f64; 2],
    /// Number of starts (default 4): the start state's controls, then points spread over the
    /// bounds of the free controls.
    pub starts: usize,
    /// Tip angle tolerance, deg (default 0.01).
    pub tolerance_deg: f64,
    /// Tip position tolerance, mm (default 0.01).
    pub tolerance_mm: f64,
    /// Most accepted steps per start (default 40).
    pub max_iterations: usize,
    /// Largest change of an angle per step, deg (default 30).
    pub max_step_deg: f64,
    /// Largest change of the field magnitude per step, mT (default 1).
    pub max_step_mt: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            field_range_mt: [0.0, 8.0],
            starts: 4,
            tolerance_deg: 0.01,
            tolerance_mm: 0.01,
            max_iterations: 40,
            max_step_deg: 30.0,
            max_step_mt: 1.0,
        }
    }
}

impl IkOptions {
    fn check(&self) -> Result<()> {
        let [lo, hi] = self.field_range_mt;
        let max = crate::magnetics::MAX_FIELD_T / MT;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi && hi <= max) {
            return Err(Error::Invalid {
                message: format!("the field range must satisfy 0 ≤ low < high ≤ {max} mT, got [{lo}, {hi}]"),
            });
        }
        if self.starts == 0 {
            return Err(Error::out_of_range("number of starts", 0.0, "at least 1"));
        }
        for (what, v) in [
            ("tip angle tolerance (deg)", self.tolerance_deg),
            ("tip position tolerance (mm)", self.tolerance_mm),
            ("largest angle step (deg)", self.max_step_deg),
            ("largest field step (mT)", self.max_step_mt),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(what, v, "a finite number > 0"));
            }
        }
        if self.max_iterations == 0 {
            return Err(Error::out_of_range("iterations", 0.0, "at least 1"));
        }
        Ok(())
    }
}

/// Where the paths start.
#[derive(Debug, Clone)]
pub struct IkStart {
    follower: Follower,
    ramp: bool,
    guess: Setpoint,
}

impl IkStart {
    /// From the unloaded straight robot of `model`: every path begins with the ramp from
    /// straight (`rmcr solve`'s) to its first controls, and moves in increments of at most
    /// `resolution`. `controls` give the controls that are not free and the first start's
    /// values of the free ones.
    pub fn straight(model: Model, resolution: Resolution, controls: &Controls) -> Result<IkStart> {
        let f = Follower::new(model)?.with_resolution(resolution).with_label("ik");
        controls.check(f.controls().psi.len())?;
        if controls.b.z != 0.0 {
            return Err(Error::OutOfPlane { model: f.model().name(), bz_mt: controls.b.z / MT });
        }
        Ok(IkStart { guess: Setpoint::of(controls), follower: f, ramp: true })
    }

    /// From the follower's present equilibrium (a scenario's end): every path begins with a
    /// move from there.
    pub fn at(follower: &Follower) -> IkStart {
        IkStart { guess: follower.setpoint().clone(), follower: follower.clone(), ramp: false }
    }

    /// The controls at the start, as the paths are linear in.
    pub fn setpoint(&self) -> &Setpoint {
        &self.guess
    }

    /// Follows `waypoints` from the start: the first by the ramp from straight or by a move,
    /// the rest by moves. Returns the follower at the end and the events met.
    fn follow(&self, waypoints: &[Setpoint]) -> Result<(Follower, Vec<FollowEvent>)> {
        let mut f = self.follower.clone();
        let mut events = Vec::new();
        for (i, w) in waypoints.iter().enumerate() {
            let step = match (i, self.ramp) {
                (0, true) => f.ramp_to_setpoint(w)?,
                _ => f.follow_to(w, &mut |_| {})?,
            };
            events.extend(step.events);
        }
        Ok((f, events))
    }
}

/// Why an attempt ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The tip meets the target within the tolerances.
    Reached,
    /// A free control sits at a bound that the descent pushes against.
    Bound {
        /// The control (`field-mt`, `field-deg`, `psi:MRM-1`).
        control: String,
        /// `lower` or `upper`.
        side: &'static str,
        /// The bound, in `unit`.
        value: f64,
        /// `mT` or `deg`.
        unit: &'static str,
    },
    /// The branch ends at a fold: steps toward the target snap to another branch, or the
    /// Hessian is nearly singular.
    Fold {
        /// λ_min over the robot's stiffness scale at the last state ([`crate::sensitivity::Conditioning`]).
        fold_margin: f64,
        /// Whether a trial step met a snap.
        snapped: bool,
    },
    /// The residual has a local minimum here (no bound, no fold): the free controls cannot
    /// bring the tip nearer along this branch.
    LocalMinimum,
    /// The iteration limit was reached before the target.
    IterationLimit,
    /// The start itself could not be reached or linearised.
    Failed(String),
}

impl Stop {
    /// A sentence for reports.
    pub fn describe(&self) -> String {
        match self {
            Stop::Reached => "reached".into(),
            Stop::Bound { control, side, value, unit } => {
                format!("stopped by the {side} bound of {control} ({value} {unit})")
            }
            Stop::Fold { fold_margin, snapped: true } => {
                format!(
                    "stopped by a fold: steps toward the target snap off the branch (fold margin {fold_margin:.1e})"
                )
            }
            Stop::Fold { fold_margin, snapped: false } => {
                format!("stopped by a fold: the equilibrium is near losing stability (fold margin {fold_margin:.1e})")
            }
            Stop::LocalMinimum => "stopped at a local minimum of the tip error on this branch".into(),
            Stop::IterationLimit => "stopped at the iteration limit".into(),
            Stop::Failed(why) => format!("failed: {why}"),
        }
    }
}

/// One start's iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Attempt {
    /// Which start (0: the start state's controls).
    pub start: usize,
    /// The free controls' values at the end, file units, in the order of the free inputs.
    pub values: Vec<f64>,
    /// The controls at the end, as the path is linear in (unwrapped field direction).
    pub setpoint: Setpoint,
    /// The tip there (angle unwrapped along the path).
    pub tip: TipPose,
    /// Tip angle minus the target, deg.
    pub error_deg: f64,
    /// Distance of the tip from the target position, mm (with a position target).
    pub error_mm: Option<f64>,
    /// Accepted steps.
    pub iterations: usize,
    /// Equilibria followed (accepted and rejected trials, the start's path included).
    pub evaluations: usize,
    /// The points the iteration's path went through, the first being the start guess.
    pub waypoints: Vec<Setpoint>,
    /// Why it ended.
    pub stop: Stop,
}

/// Which path a solution's check followed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathKind {
    /// Straight to the solution's controls (from straight: the ramp `rmcr solve` takes).
    Direct,
    /// Through the iteration's accepted points (the direct path lands on another branch).
    Waypoints,
}

/// A solution: the controls, the path that reaches them, and the check of that path.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The iteration that found it.
    pub attempt: Attempt,
    /// The path to follow from the start: one point (direct) or the waypoints.
    pub path: Vec<Setpoint>,
    /// Which path that is.
    pub path_kind: PathKind,
    /// The tip at the end of the path, followed again from the start.
    pub checked_tip: TipPose,
    /// Its angle error, deg, and position error, mm.
    pub checked_error_deg: f64,
    /// Position error of the check, mm (with a position target).
    pub checked_error_mm: Option<f64>,
    /// Events (snaps, attach, detach) met along the path.
    pub events: Vec<FollowEvent>,
}

/// What [`solve`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct IkResult {
    /// The free controls.
    pub free: Vec<Input>,
    /// The target.
    pub target: Target,
    /// The distinct solutions whose path was checked to meet the target.
    pub solutions: Vec<Solution>,
    /// When there is none: the attempt that came closest (with why it stopped).
    pub closest: Option<Attempt>,
    /// Every start's attempt.
    pub attempts: Vec<Attempt>,
}

/// The bounds of one free control, file units.
#[derive(Debug, Clone, Copy)]
struct Bound {
    lo: f64,
    hi: f64,
    unit: &'static str,
}

fn value(sp: &Setpoint, input: &Input) -> f64 {
    match input {
        Input::FieldMagnitude => sp.magnitude / MT,
        Input::FieldDirection => sp.angle.to_degrees(),
        Input::Psi { index, .. } => sp.psi[*index].to_degrees(),
        _ => unreachable!("checked free inputs are controls"),
    }
}

fn set(sp: &mut Setpoint, input: &Input, v: f64) {
    match input {
        Input::FieldMagnitude => sp.magnitude = v * MT,
        Input::FieldDirection => sp.angle = v.to_radians(),
        Input::Psi { index, .. } => sp.psi[*index] = v.to_radians(),
        _ => unreachable!("checked free inputs are controls"),
    }
}

/// The command-line name of a free control.
pub fn control_name(input: &Input) -> String {
    match input {
        Input::FieldMagnitude => "field-mt".into(),
        Input::FieldDirection => "field-deg".into(),
        Input::Psi { module, .. } => format!("psi:{module}"),
        other => other.name(),
    }
}

fn bounds(start: &IkStart, free: &[Input], options: &IkOptions) -> Vec<Bound> {
    let robot = start.follower.model().robot();
    let sp = &start.guess;
    free.iter()
        .map(|input| match input {
            Input::FieldMagnitude => {
                let lo = match free.contains(&Input::FieldDirection) {
                    true => options.field_range_mt[0].max(0.1),
                    false => options.field_range_mt[0],
                };
                Bound { lo, hi: options.field_range_mt[1], unit: "mT" }
            }
            Input::FieldDirection => {
                let a = sp.angle.to_degrees();
                Bound { lo: a - 360.0, hi: a + 360.0, unit: "deg" }
            }
            Input::Psi { index, .. } => match robot.modules().nth(*index).and_then(|m| m.psi_range) {
                Some([lo, hi]) => Bound { lo: lo.to_degrees(), hi: hi.to_degrees(), unit: "deg" },
                None => {
                    let p = sp.psi[*index].to_degrees();
                    Bound { lo: p - 360.0, hi: p + 360.0, unit: "deg" }
                }
            },
            _ => unreachable!("checked free inputs are controls"),
        })
        .collect()
}

fn check_free(free: &[Input]) -> Result<()> {
    if free.is_empty() {
        return Err(Error::Invalid {
            message: "no free control: free at least one of field-mt, field-deg, psi:MODULE".into(),
        });
    }
    for (i, input) in free.iter().enumerate() {
        if !matches!(input, Input::FieldMagnitude | Input::FieldDirection | Input::Psi { .. }) {
            return Err(Error::Invalid {
                message: format!(
                    "'{}' is a parameter, not a control: inverse kinematics frees field-mt, field-deg and psi:MODULE",
                    input.name()
                ),
            });
        }
        if free[..i].contains(input) {
            return Err(Error::Invalid { message: format!("'{}' is freed twice", control_name(input)) });
        }
    }
    Ok(())
}

/// The values of start `k`: the start state's (clamped into the bounds), then points spread
/// over the bounds (a field direction within ±180° of the start's).
fn guess(k: usize, start: &Setpoint, free: &[Input], bounds: &[Bound]) -> Vec<f64> {
    // additive recurrences with irrational steps, a different one per control
    const STEPS: [f64; 4] = [0.618_033_988_7, 0.754_877_666_2, 0.569_840_290_9, 0.839_286_755_2];
    free.iter()
        .zip(bounds)
        .enumerate()
        .map(|(i, (input, b))| {
            let v = value(start, input);
            if k == 0 {
                return v.clamp(b.lo, b.hi);
            }
            let frac = (0.5 + k as f64 * STEPS[i % STEPS.len()]).fract();
            match input {
                Input::FieldDirection => v + 360.0 * frac - 180.0,
                _ => b.lo + (b.hi - b.lo) * frac,
            }
        })
        .collect()
}

/// The Jacobian of the residuals in the free controls (file units) at the follower's state.
fn jacobian(f: &Follower, free: &[Input], target: &Target) -> Result<(DMatrix<f64>, Sensitivities)> {
    let s = Sensitivities::of(f.model(), f.model_state(), f.controls(), free)?;
    let mut rows = vec![Output::TipAngle];
    if target.tip_position_mm.is_some() {
        rows.extend([Output::TipX, Output::TipY]);
    }
    let mut j = DMatrix::zeros(rows.len(), free.len());
    for (r, o) in rows.iter().enumerate() {
        for (c, i) in free.iter().enumerate() {
            j[(r, c)] = s.get_in_file_units(o, i).unwrap_or(0.0);
        }
    }
    Ok((j, s))
}

/// Controls (among `free`, around the start) that put the tip of the equilibrium reached
/// from `start` at `target`; see the module's docs.
pub fn solve(start: &IkStart, free: &[Input], target: &Target, options: &IkOptions) -> Result<IkResult> {
    check_free(free)?;
    options.check()?;
    let bounds = bounds(start, free, options);
    if let Some((i, b)) = free.iter().zip(&bounds).find(|(_, b)| b.lo >= b.hi) {
        return Err(Error::Invalid {
            message: format!("the range of {} is empty: [{}, {}] {}", control_name(i), b.lo, b.hi, b.unit),
        });
    }
    let attempts: Vec<Attempt> =
        (0..options.starts).map(|k| attempt(k, start, free, &bounds, target, options)).collect();
    let mut solutions: Vec<Solution> = Vec::new();
    for a in attempts.iter().filter(|a| a.stop == Stop::Reached) {
        let same = |s: &Solution| {
            let controls = free.iter().zip(a.values.iter().zip(&s.attempt.values)).all(|(i, (x, y))| match i {
                Input::FieldDirection => ((x - y).rem_euclid(360.0)).min((y - x).rem_euclid(360.0)) < 1e-2,
                _ => (x - y).abs() < 1e-2,
            });
            let tip = (0..2).all(|k| (a.tip.position_mm[k] - s.attempt.tip.position_mm[k]).abs() < 0.05);
            controls && tip
        };
        if solutions.iter().any(same) {
            continue;
        }
        if let Some(s) = check(start, a, target, options) {
            solutions.push(s);
        }
    }
    let closest = match solutions.is_empty() {
        true => attempts
            .iter()
            .filter(|a| !matches!(a.stop, Stop::Failed(_)))
            .min_by(|a, b| cost(a).total_cmp(&cost(b)))
            .or(attempts.first())
            .cloned(),
        false => None,
    };
    Ok(IkResult { free: free.to_vec(), target: target.clone(), solutions, closest, attempts })
}

fn cost(a: &Attempt) -> f64 {
    a.error_deg.powi(2) + a.error_mm.unwrap_or(0.0).powi(2)
}

fn met(target: &Target, tip: &TipPose, options: &IkOptions, slack: f64) -> bool {
    let (deg, mm) = target.errors(tip);
    deg.abs() <= options.tolerance_deg * slack && mm.is_none_or(|mm| mm <= options.tolerance_mm * slack)
}

/// Follows the solution's path again from the start: directly, else through the
/// iteration's waypoints; `None` if neither meets the target.
fn check(start: &IkStart, a: &Attempt, target: &Target, options: &IkOptions) -> Option<Solution> {
    let direct = vec![a.setpoint.clone()];
    for (path, kind) in [(direct, PathKind::Direct), (a.waypoints.clone(), PathKind::Waypoints)] {
        let Ok((f, events)) = start.follow(&path) else { continue };
        let tip = f.equilibrium().tip;
        // the re-followed end agrees with the iteration's to the solver's tolerance
        if met(target, &tip, options, 1.0 + 1e-3) {
            let (deg, mm) = target.errors(&tip);
            return Some(Solution {
                attempt: a.clone(),
                path,
                path_kind: kind,
                checked_tip: tip,
                checked_error_deg: deg,
                checked_error_mm: mm,
                events,
            });
        }
    }
    None
}

/// One start's bounded Levenberg–Marquardt iteration along the followed path.
fn attempt(k: usize, start: &IkStart, free: &[Input], bounds: &[Bound], target: &Target, o: &IkOptions) -> Attempt {
    let mut z = guess(k, &start.guess, free, bounds);
    let mut sp = start.guess.clone();
    for (i, v) in free.iter().zip(&z) {
        set(&mut sp, i, *v);
    }
    let failed = |why: String, sp: Setpoint, z: Vec<f64>| Attempt {
        start: k,
        values: z,
        setpoint: sp.clone(),
        tip: TipPose { position_mm: [f64::NAN; 2], angle_deg: f64::NAN },
        error_deg: f64::NAN,
        error_mm: None,
        iterations: 0,
        evaluations: 1,
        waypoints: vec![sp],
        stop: Stop::Failed(why),
    };
    let mut f = match start.follow(std::slice::from_ref(&sp)) {
        Ok((f, _)) => f,
        Err(e) => return failed(format!("the start could not be reached: {e}"), sp, z),
    };
    let mut waypoints = vec![sp.clone()];
    let mut r = target.residual(&f.equilibrium().tip);
    let mut lambda = 1e-3;
    let (mut iterations, mut evaluations) = (0, 1);
    let mut snapped;
    let stop = loop {
        if met(target, &f.equilibrium().tip, o, 1.0) {
            break Stop::Reached;
        }
        if iterations >= o.max_iterations {
            break Stop::IterationLimit;
        }
        let (j, sens) = match jacobian(&f, free, target) {
            Ok(js) => js,
            Err(e) => break Stop::Failed(format!("no linearisation at the iterate: {e}")),
        };
        let cost = r.norm_squared();
        let mut accepted = false;
        let mut lost = None;
        // whether a trial of this step snapped (a fold between here and the target)
        snapped = false;
        while lambda <= 1e8 {
            let Some(mut d) = damped_step(&j, &r, lambda) else {
                lambda *= 10.0;
                continue;
            };
            // cap the step, then project it into the bounds
            let ratio = free.iter().zip(d.iter()).fold(1.0f64, |m, (i, d)| {
                let cap = if *i == Input::FieldMagnitude { o.max_step_mt } else { o.max_step_deg };
                m.max(d.abs() / cap)
            });
            d /= ratio;
            let trial: Vec<f64> =
                z.iter().zip(d.iter()).zip(bounds).map(|((z, d), b)| (z + d).clamp(b.lo, b.hi)).collect();
            if trial.iter().zip(&z).all(|(a, b)| (a - b).abs() < 1e-9) {
                break;
            }
            let mut next = sp.clone();
            for (i, v) in free.iter().zip(&trial) {
                set(&mut next, i, *v);
            }
            let saved = f.state();
            evaluations += 1;
            // a trial the model cannot follow is rejected like one that does not help
            if let Ok(step) = f.follow_to(&next, &mut |_| {}) {
                let r_new = target.residual(&f.equilibrium().tip);
                let snap = step.events.iter().any(|e| e.event.kind == crate::models::EventKind::Snap);
                if r_new.norm_squared() < cost {
                    z = trial;
                    sp = next;
                    waypoints.push(sp.clone());
                    r = r_new;
                    lambda = (lambda / 3.0).max(1e-9);
                    accepted = true;
                    break;
                }
                snapped |= snap;
            }
            if let Err(e) = f.restore(saved) {
                lost = Some(e.to_string());
                break;
            }
            lambda *= 4.0;
        }
        if let Some(why) = lost {
            break Stop::Failed(why);
        }
        if accepted {
            iterations += 1;
            continue;
        }
        // why no step helps: a bound the descent pushes against, a fold, or a minimum
        let g = j.transpose() * &r;
        let bound = free.iter().zip(&z).zip(bounds).zip(g.iter()).find_map(|(((i, v), b), g)| {
            let tol = 1e-9 * (b.hi - b.lo);
            if *v <= b.lo + tol && *g > 0.0 {
                Some((i, "lower", b.lo, b.unit))
            } else if *v >= b.hi - tol && *g < 0.0 {
                Some((i, "upper", b.hi, b.unit))
            } else {
                None
            }
        });
        break match bound {
            Some((i, side, value, unit)) => Stop::Bound { control: control_name(i), side, value, unit },
            None if snapped || sens.conditioning.near_fold => {
                Stop::Fold { fold_margin: sens.conditioning.fold_margin, snapped }
            }
            None => Stop::LocalMinimum,
        };
    };
    let tip = f.equilibrium().tip;
    let (error_deg, error_mm) = target.errors(&tip);
    Attempt { start: k, values: z, setpoint: sp, tip, error_deg, error_mm, iterations, evaluations, waypoints, stop }
}
