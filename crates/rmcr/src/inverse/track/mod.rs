//! Tracking: resolved-rate control of the tip along a path in time.
//!
//! A plant (the robot as simulated) and a controller (the model the controller believes in:
//! by default the same robot; a mismatch is, e.g., the controller's Young's moduli scaled)
//! start at the same controls. At every sample k of the path, with target y*ₖ, the
//! controller takes the exact Jacobian J = dy/dz of the tip (angle, and position when the
//! path gives one) with respect to the free controls z at **its own** model's state
//! ([`crate::sensitivity`]), and makes one damped least-squares step toward the target from
//! the **measured** plant tip y (closed loop):
//!
//! ```text
//! (JᵀJ + λ D²) δ = −Jᵀ (y − y*ₖ),     D² = diag(JᵀJ) + ε,     zₖ = clamp(zₖ₋₁ + δ)
//! ```
//!
//! (1° weighs as 1 mm; the step capped as in inverse kinematics, projected into the same
//! bounds). The plant is then followed along its own path to the new controls
//! ([`Follower`]), as is the controller's model, and the plant's error at the sample is
//! recorded with the events (snaps, attach, detach) met on the way.
//!
//! [`Feedback::Controller`] feeds back the controller's own model tip instead: the controls
//! it computes are then those an open-loop schedule made from the model would play, and the
//! plant's error under them is the error of replaying the model's controls without
//! feedback — the comparison that shows what the closed loop corrects.
//!
//! The equations, defaults and limits are in `docs/inverse.md` ("Tracking").

mod path;
#[cfg(test)]
mod tests;

pub use path::{PathSample, TipPath};

use super::{Bound, IkOptions, IkStart, Target, bounds, check_free, control_name, set, value};
use crate::models::{EventKind, FollowEvent, Follower, Setpoint, TipPose};
use crate::numerics::least_squares::damped_step;
use crate::robot::{Part, Robot};
use crate::sensitivity::{Input, Output, Sensitivities};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Whose tip the controller steers by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// The measured plant tip (closed loop).
    Plant,
    /// The controller's own model tip: its controls are played on the plant without feedback
    /// (an open-loop replay of the model's controls).
    Controller,
}

/// Options of [`track`] and [`Tracker`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// Range of the field magnitude, mT (default 0–8 mT; at least 0.1 mT with the direction
    /// free), as inverse kinematics.
    pub field_range_mt: [f64; 2],
    /// Damping λ of the least-squares step, relative to diag(JᵀJ) (default 0.01).
    pub damping: f64,
    /// Largest change of an angle per sample, deg (default 30).
    pub max_step_deg: f64,
    /// Largest change of the field magnitude per sample, mT (default 1).
    pub max_step_mt: f64,
    /// Whose tip is fed back (default the plant's: closed loop).
    pub feedback: Feedback,
    /// Weight μ of a Tikhonov term pulling the free controls toward their start values
    /// (default 0: none): the step minimises |J δ + r|² + λ|D δ|² + μ|W (z + δ − z₀)|² with
    /// W = diag(1/cap), cap the per-sample caps (30°, 1 mT), so μ is in the residual's units²
    /// (deg², mm²) per cap² of control.
    pub regularisation: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            field_range_mt: [0.0, 8.0],
            damping: 0.01,
            max_step_deg: 30.0,
            max_step_mt: 1.0,
            feedback: Feedback::Plant,
            regularisation: 0.0,
        }
    }
}

impl TrackOptions {
    fn ik(&self) -> Result<IkOptions> {
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(Error::out_of_range("tracking damping", self.damping, "a finite number ≥ 0"));
        }
        if !(self.regularisation.is_finite() && (0.0..=1e6).contains(&self.regularisation)) {
            return Err(Error::out_of_range("tracking regularisation", self.regularisation, "0 ≤ value ≤ 10⁶"));
        }
        let o = IkOptions {
            field_range_mt: self.field_range_mt,
            max_step_deg: self.max_step_deg,
            max_step_mt: self.max_step_mt,
            ..IkOptions::default()
        };
        o.check()?;
        Ok(o)
    }
}

/// `robot` with the Young's modulus of every segment multiplied by `factor` (a controller
/// whose material model is off).
pub fn with_youngs_scaled(robot: &Robot, factor: f64) -> Result<Robot> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(Error::out_of_range("Young's modulus scale", factor, "a finite number > 0"));
    }
    let mut r = robot.clone();
    for p in r.parts.iter_mut() {
        if let Part::Segment(s) = p {
            s.material.youngs_modulus *= factor;
        }
    }
    Ok(r)
}

/// What one tracking step did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackStep {
    /// The controls played, as the path is linear in.
    pub setpoint: Setpoint,
    /// The free controls' values, file units (mT, deg), in the order of the free inputs.
    pub values: Vec<f64>,
    /// The plant's tip after the step (angle unwrapped along its path).
    pub tip: TipPose,
    /// The controller's model tip after the step (the plant's when they are the same).
    pub model_tip: TipPose,
    /// Events met by the plant on its way to the new controls.
    pub events: Vec<FollowEvent>,
    /// Whether a free control was clamped at a bound in this step.
    pub at_bound: bool,
    /// Whether the controller's state was flagged near a fold when it took its Jacobian.
    pub near_fold: bool,
}

/// A plant and a controller at their present controls, stepped sample by sample.
#[derive(Debug, Clone)]
pub struct Tracker {
    plant: Follower,
    /// None: the controller's model is the plant's (no second state to follow).
    controller: Option<Follower>,
    free: Vec<Input>,
    bounds: Vec<Bound>,
    options: TrackOptions,
    z: Vec<f64>,
    /// The free controls at the start (the regularisation's reference), file units.
    z0: Vec<f64>,
}

impl Tracker {
    /// Starts the plant at `plant` and the controller at `controller` (None: the plant's
    /// model), both at the plant start's controls (from straight: by the ramp).
    pub fn new(
        plant: &IkStart,
        controller: Option<&IkStart>,
        free: &[Input],
        options: &TrackOptions,
    ) -> Result<Tracker> {
        check_free(free)?;
        let ik = options.ik()?;
        let bounds = bounds(plant, free, &ik);
        if let Some((i, b)) = free.iter().zip(&bounds).find(|(_, b)| b.lo >= b.hi) {
            return Err(Error::Invalid {
                message: format!("the range of {} is empty: [{}, {}] {}", control_name(i), b.lo, b.hi, b.unit),
            });
        }
        let mut sp = plant.setpoint().clone();
        let z: Vec<f64> = free.iter().zip(&bounds).map(|(i, b)| value(&sp, i).clamp(b.lo, b.hi)).collect();
        for (i, v) in free.iter().zip(&z) {
            set(&mut sp, i, *v);
        }
        let (p, _) = plant.follow(std::slice::from_ref(&sp))?;
        let c = match controller {
            Some(c) => {
                if c.setpoint().psi.len() != sp.psi.len() {
                    return Err(Error::Invalid {
                        message: "the controller's robot has another number of modules than the plant's".into(),
                    });
                }
                Some(c.follow(std::slice::from_ref(&sp))?.0)
            }
            None => None,
        };
        let z0 = z.clone();
        Ok(Tracker { plant: p, controller: c, free: free.to_vec(), bounds, options: options.clone(), z, z0 })
    }

    /// The plant's follower.
    pub fn plant(&self) -> &Follower {
        &self.plant
    }

    /// The controller's follower (the plant's when the models are the same).
    pub fn controller(&self) -> &Follower {
        self.controller.as_ref().unwrap_or(&self.plant)
    }

    /// The free controls.
    pub fn free(&self) -> &[Input] {
        &self.free
    }

    /// The free controls' present values, file units.
    pub fn values(&self) -> &[f64] {
        &self.z
    }

    /// One resolved-rate step toward `target` (see the module's docs).
    pub fn step(&mut self, target: &Target) -> Result<TrackStep> {
        let position = target.tip_position_mm.is_some();
        let measured = match self.options.feedback {
            Feedback::Plant => self.plant.equilibrium().tip,
            Feedback::Controller => self.controller().equilibrium().tip,
        };
        let c = self.controller();
        let s = Sensitivities::of(c.model(), c.model_state(), c.controls(), &self.free)?;
        let mut rows = vec![Output::TipAngle];
        if position {
            rows.extend([Output::TipX, Output::TipY]);
        }
        let mut j = DMatrix::zeros(rows.len(), self.free.len());
        for (r, o) in rows.iter().enumerate() {
            for (k, i) in self.free.iter().enumerate() {
                j[(r, k)] = s.get_in_file_units(o, i).unwrap_or(0.0);
            }
        }
        let r: DVector<f64> = target.residual(&measured);
        let o = &self.options;
        let mut d = if o.regularisation > 0.0 {
            // (JᵀJ + λ diag JᵀJ + μW²) δ = −Jᵀr − μW²(z − z₀)
            let jtj = j.transpose() * &j;
            let mut a = jtj.clone();
            let mut g = j.transpose() * &r;
            let eps = 1e-12 * jtj.diagonal().iter().fold(0.0f64, |m, v| m.max(*v)).max(f64::MIN_POSITIVE);
            for (k, i) in self.free.iter().enumerate() {
                let cap = if *i == Input::FieldMagnitude { o.max_step_mt } else { o.max_step_deg };
                let w2 = o.regularisation / (cap * cap);
                a[(k, k)] += o.damping * (jtj[(k, k)] + eps) + w2;
                g[k] += w2 * (self.z[k] - self.z0[k]);
            }
            a.cholesky().map(|c| -c.solve(&g)).filter(|s| s.iter().all(|v| v.is_finite()))
        } else {
            damped_step(&j, &r, o.damping)
        }
        .ok_or_else(|| Error::Invalid { message: format!("no finite control step: the Jacobian of the tip is {j}") })?;
        let ratio = self.free.iter().zip(d.iter()).fold(1.0f64, |m, (i, d)| {
            let cap = if *i == Input::FieldMagnitude { o.max_step_mt } else { o.max_step_deg };
            m.max(d.abs() / cap)
        });
        d /= ratio;
        let mut at_bound = false;
        let z: Vec<f64> = self
            .z
            .iter()
            .zip(d.iter())
            .zip(&self.bounds)
            .map(|((z, d), b)| {
                let v = z + d;
                at_bound |= v < b.lo || v > b.hi;
                v.clamp(b.lo, b.hi)
            })
            .collect();
        let mut sp = self.plant.setpoint().clone();
        for (i, v) in self.free.iter().zip(&z) {
            set(&mut sp, i, *v);
        }
        let step = self.plant.follow_to(&sp, &mut |_| {})?;
        if let Some(c) = self.controller.as_mut() {
            c.follow_to(&sp, &mut |_| {})?;
        }
        self.z = z;
        Ok(TrackStep {
            values: self.z.clone(),
            setpoint: sp,
            tip: self.plant.equilibrium().tip,
            model_tip: self.controller().equilibrium().tip,
            events: step.events,
            at_bound,
            near_fold: s.conditioning.near_fold,
        })
    }
}

/// One sample of a tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSample {
    /// The path's sample (time, target, line of the file).
    pub sample: PathSample,
    /// The step taken at it.
    pub step: TrackStep,
    /// Plant tip angle minus the target, deg.
    pub error_deg: f64,
    /// Distance of the plant tip from the target position, mm (with a position path).
    pub error_mm: Option<f64>,
}

/// What [`track`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackResult {
    /// The free controls.
    pub free: Vec<Input>,
    /// Whose tip was fed back.
    pub feedback: Feedback,
    /// Every sample, in time order.
    pub samples: Vec<TrackSample>,
    /// RMS and largest |angle error| over the samples, deg.
    pub rms_deg: f64,
    /// Largest |angle error|, deg.
    pub max_deg: f64,
    /// RMS of the position error, mm (with a position path).
    pub rms_mm: Option<f64>,
    /// Largest position error, mm (with a position path).
    pub max_mm: Option<f64>,
    /// The snaps met by the plant: (time of the sample, event).
    pub snaps: Vec<(f64, FollowEvent)>,
}

/// Tracks `path` with `tracker` (one [`Tracker::step`] per sample). A sample the plant or
/// the controller cannot follow to is an error naming the path's file, line and sample.
pub fn track(tracker: &mut Tracker, path: &TipPath) -> Result<TrackResult> {
    if path.samples.is_empty() {
        return Err(Error::Invalid { message: "the tip path has no samples".into() });
    }
    let mut samples = Vec::with_capacity(path.samples.len());
    for (k, s) in path.samples.iter().enumerate() {
        let step = tracker.step(&s.target).map_err(|e| Error::Input {
            file: path.file.clone(),
            line: (s.line > 0).then_some(s.line),
            key: format!("sample {} (t = {} s)", k + 1, s.t_s),
            message: format!("the tracking step cannot be taken: {e}"),
        })?;
        let (error_deg, error_mm) = s.target.errors(&step.tip);
        samples.push(TrackSample { sample: s.clone(), step, error_deg, error_mm });
    }
    let n = samples.len() as f64;
    let rms = |f: &dyn Fn(&TrackSample) -> f64| (samples.iter().map(|s| f(s).powi(2)).sum::<f64>() / n).sqrt();
    let max = |f: &dyn Fn(&TrackSample) -> f64| samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
    let position = path.has_position();
    let mm = |s: &TrackSample| s.error_mm.unwrap_or(0.0);
    let snaps = samples
        .iter()
        .flat_map(|s| {
            s.step.events.iter().filter(|e| e.event.kind == EventKind::Snap).map(|e| (s.sample.t_s, e.clone()))
        })
        .collect();
    Ok(TrackResult {
        free: tracker.free.clone(),
        feedback: tracker.options.feedback,
        rms_deg: rms(&|s| s.error_deg),
        max_deg: max(&|s| s.error_deg),
        rms_mm: position.then(|| rms(&mm)),
        max_mm: position.then(|| max(&mm)),
        samples,
        snaps,
    })
}
