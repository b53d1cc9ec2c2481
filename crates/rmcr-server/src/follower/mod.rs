//! A stateful follower of one robot's equilibrium: it holds the present controls and the
//! equilibrium reached along the path that led there, and moves both along straight-line
//! paths of controls, as a scenario step does.
//!
//! This is the server's own stand-in for the library's `models::Follower` (same method
//! names: [`Follower::new`], [`ramp_to`](Follower::ramp_to), [`set`](Follower::set),
//! [`state`](Follower::state)/[`restore`](Follower::restore),
//! [`controls`](Follower::controls), [`equilibrium`](Follower::equilibrium)); its
//! [`Controls`] keep the field as magnitude and unwrapped direction.
//!
//! **Same path as `rmcr simulate`.** [`ramp_to`](Follower::ramp_to) is a scenario's frame
//! 0 (the field magnitude ramped up from zero on the straight robot) and
//! [`set`](Follower::set) one step: n = ⌈|Δ|/resolution⌉ (at least 1) equal increments
//! (the largest over the field direction and every psi at the angle resolution and the
//! magnitude at its own), each followed by the model's continuation from the previous
//! state, with the same interpolation arithmetic. A follower and a scenario with the same
//! steps therefore reach bit-identical states (tested).

mod controls;
mod engine;

pub use controls::Controls;
pub use engine::Model;

use engine::{Engine, SavedState};
use rmcr::Result;
use rmcr::models::{Equilibrium, EventKind, ModelKind, TipPose, ramp_fraction, ramp_increments};
use rmcr::robot::Robot;
use rmcr::units::MT;
use serde::Serialize;

/// The largest increments of a path: the scenarios' defaults are 1° and 0.1 mT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Largest psi or field-direction increment, rad.
    pub angle: f64,
    /// Largest field-magnitude increment, T.
    pub magnitude: f64,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution { angle: 1f64.to_radians(), magnitude: 0.1 * MT }
    }
}

/// An event (snap, attach, detach) met on a step, with the control value where it happened.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepEvent {
    /// Kind.
    pub kind: EventKind,
    /// The control that was moving (`psi MRM-1`, `field direction`, `field magnitude`).
    pub control: String,
    /// Its value at the event, in `unit`.
    pub value: f64,
    /// `deg` or `mT`.
    pub unit: &'static str,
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

/// What one move produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The equilibrium reached (full report; its tip angle unwrapped along the path).
    pub equilibrium: Equilibrium,
    /// Events met, in order.
    pub events: Vec<StepEvent>,
    /// Tip position at the end of every increment, mm.
    pub trace_mm: Vec<[f64; 2]>,
    /// Number of increments followed.
    pub increments: usize,
}

/// The state at the end of one increment, for callers that stream a path.
pub struct Increment<'a> {
    /// Controls reached.
    pub controls: &'a Controls,
    /// The light report there (tip angle unwrapped along the path).
    pub equilibrium: &'a Equilibrium,
    /// Events met in this increment.
    pub events: &'a [StepEvent],
}

/// A saved follower (see [`Follower::state`]).
#[derive(Clone)]
pub struct Saved {
    state: SavedState,
    controls: Controls,
    tip_angle_deg: f64,
    equilibrium: Equilibrium,
}

/// A robot's equilibrium, followed along the controls it is given.
pub struct Follower {
    engine: Box<dyn Engine>,
    robot: Robot,
    controls: Controls,
    tip_angle_deg: f64,
    resolution: Resolution,
    /// The full report of the present equilibrium.
    present: Equilibrium,
}

impl Follower {
    /// The unloaded straight robot (no field, the robot's own psi) under `model` of `robot`.
    pub fn new(model: Model, robot: &Robot) -> Result<Follower> {
        let engine = model.into_engine();
        let controls = Controls::new(robot);
        let present = engine.report(&controls)?;
        let tip_angle_deg = present.tip.angle_deg;
        Ok(Follower {
            engine,
            robot: robot.clone(),
            controls,
            tip_angle_deg,
            resolution: Resolution::default(),
            present,
        })
    }

    /// Sets the largest increments of every later path.
    pub fn with_resolution(mut self, resolution: Resolution) -> Follower {
        self.resolution = resolution;
        self
    }

    /// Which model it follows.
    pub fn kind(&self) -> ModelKind {
        self.engine.kind()
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The present controls.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// The full report of the present equilibrium.
    pub fn equilibrium(&self) -> Equilibrium {
        self.present.clone()
    }

    /// A copy of the present state, to [`restore`](Follower::restore) later.
    pub fn state(&self) -> Saved {
        Saved {
            state: self.engine.save(),
            controls: self.controls.clone(),
            tip_angle_deg: self.tip_angle_deg,
            equilibrium: self.present.clone(),
        }
    }

    /// Goes back to a saved state of this follower.
    pub fn restore(&mut self, saved: &Saved) -> Result<()> {
        if !saved.controls.same_robot(&self.controls) {
            return Err(rmcr::Error::Invalid { message: "a saved state of another robot cannot be restored".into() });
        }
        self.engine.restore(&saved.state)?;
        self.controls = saved.controls.clone();
        self.tip_angle_deg = saved.tip_angle_deg;
        self.present = saved.equilibrium.clone();
        Ok(())
    }

    /// Starts again from the straight robot and ramps the field magnitude up from zero to
    /// `to` (direction and psi set at once), in increments of at most the magnitude
    /// resolution: a scenario's frame 0. On error the follower is unchanged.
    pub fn ramp_to(&mut self, to: Controls) -> Result<Step> {
        self.check(&to)?;
        let saved = self.state();
        let mut zero = to.clone();
        zero.magnitude = 0.0;
        // As a scenario's frame 0 (`rmcr::scenario::simulate`): the target's field and loads
        // scaled by (k + s)/n in n = ⌈|B|/resolution⌉ increments.
        let target = to.model_controls();
        let res = rmcr::models::Resolution::new(self.resolution.angle, self.resolution.magnitude)?;
        let n = ramp_increments(&target, &res);
        self.engine.reset();
        self.controls = zero.clone();
        let line = Line { control: "field magnitude".into(), unit: "mT", from: 0.0, to: to.magnitude / MT };
        let path = |k: usize, s: f64| target.scaled(ramp_fraction(k - 1, n, s));
        let result = self.follow_line(&zero, &to, n, &line, false, "start", &mut |_| {}, &path);
        self.finish(result, saved)
    }

    /// Follows from the present controls to `to`, linearly in field magnitude, field
    /// direction and each psi, in increments no larger than the resolution. On error the
    /// follower is unchanged (the error names the control and the failing increment).
    pub fn set(&mut self, to: Controls) -> Result<Step> {
        self.set_streamed(to, "set", &mut |_| {})
    }

    /// As [`set`](Follower::set), calling `on` with the state at the end of every
    /// increment; `name` names the step in errors.
    pub fn set_streamed(&mut self, to: Controls, name: &str, on: &mut dyn FnMut(Increment)) -> Result<Step> {
        self.check(&to)?;
        let saved = self.state();
        let from = self.controls.clone();
        let angle_n = |a: f64, b: f64| ((b - a).abs() / self.resolution.angle).ceil();
        let mut n = angle_n(from.angle, to.angle)
            .max(((to.magnitude - from.magnitude).abs() / self.resolution.magnitude).ceil());
        for (a, b) in from.psi.iter().zip(&to.psi) {
            n = n.max(angle_n(*a, *b));
        }
        let line = Line::between(&from, &to);
        let n = (n as usize).max(1);
        // As a scenario step: increment k follows the straight line between the controls a
        // fraction (k − 1)/n and k/n of the way.
        let path = |k: usize, s: f64| {
            let (a, b) = (from.lerp(&to, (k - 1) as f64 / n as f64), from.lerp(&to, k as f64 / n as f64));
            a.lerp(&b, s).model_controls()
        };
        let result = self.follow_line(&from, &to, n, &line, true, name, on, &path);
        self.finish(result, saved)
    }

    fn check(&self, to: &Controls) -> Result<()> {
        if !to.same_robot(&self.controls) {
            return Err(rmcr::Error::Invalid { message: "controls of another robot".into() });
        }
        Ok(())
    }

    fn finish(&mut self, result: Result<(Vec<StepEvent>, Vec<[f64; 2]>, usize)>, saved: Saved) -> Result<Step> {
        let reported = result.and_then(|r| {
            let mut eq = self.engine.report(&self.controls)?;
            eq.tip.angle_deg = self.tip_angle_deg;
            Ok((r, eq))
        });
        match reported {
            Ok(((events, trace_mm, increments), eq)) => {
                self.present = eq.clone();
                Ok(Step { equilibrium: eq, events, trace_mm, increments })
            }
            Err(e) => {
                self.restore(&saved)?;
                Err(e)
            }
        }
    }

    /// Follows `n` equal increments from `from` to `to`; `unwrap` carries the tip angle
    /// along (a step) or takes the model's at the end (the initial ramp).
    #[allow(clippy::too_many_arguments)]
    fn follow_line(
        &mut self,
        from: &Controls,
        to: &Controls,
        n: usize,
        line: &Line,
        unwrap: bool,
        name: &str,
        on: &mut dyn FnMut(Increment),
        path: &dyn Fn(usize, f64) -> rmcr::models::Controls,
    ) -> Result<(Vec<StepEvent>, Vec<[f64; 2]>, usize)> {
        let (mut events, mut trace) = (Vec::new(), Vec::with_capacity(n));
        for k in 1..=n {
            let b = from.lerp(to, k as f64 / n as f64);
            let s0 = (k - 1) as f64 / n as f64;
            let value = |s: f64| line.from + (line.to - line.from) * (s0 + s / n as f64);
            let met = self.engine.follow(&|s| path(k, s)).map_err(|e| {
                e.in_step("interactive session", name, &line.control, (value(0.0), value(1.0)), line.unit)
            })?;
            let first = events.len();
            events.extend(met.into_iter().map(|e| StepEvent {
                kind: e.kind,
                control: line.control.clone(),
                value: value(e.at),
                unit: line.unit,
                tip_before: e.tip_before,
                tip_after: e.tip_after,
                modules: e.modules,
                module_distance_mm: e.module_distance_mm,
            }));
            let mut eq = self.engine.frame(&path(k, 1.0))?;
            if unwrap {
                self.tip_angle_deg += wrap_deg(eq.tip.angle_deg - self.tip_angle_deg);
            } else if k == n {
                self.tip_angle_deg = eq.tip.angle_deg;
            }
            eq.tip.angle_deg = self.tip_angle_deg;
            trace.push(eq.tip.position_mm);
            on(Increment { controls: &b, equilibrium: &eq, events: &events[first..] });
        }
        self.controls = to.clone();
        Ok((events, trace, n))
    }
}

/// The control a path is reported against, and its values at the ends.
struct Line {
    control: String,
    unit: &'static str,
    from: f64,
    to: f64,
}

impl Line {
    /// The first control that changes, as scenarios name it: a psi, else the field
    /// direction, else its magnitude.
    fn between(a: &Controls, b: &Controls) -> Line {
        let names: Vec<&str> = a.module_names().collect();
        for (i, (pa, pb)) in a.psi.iter().zip(&b.psi).enumerate() {
            if pa != pb {
                return Line {
                    control: format!("psi {}", names[i]),
                    unit: "deg",
                    from: pa.to_degrees(),
                    to: pb.to_degrees(),
                };
            }
        }
        if a.angle != b.angle {
            return Line {
                control: "field direction".into(),
                unit: "deg",
                from: a.angle.to_degrees(),
                to: b.angle.to_degrees(),
            };
        }
        Line { control: "field magnitude".into(), unit: "mT", from: a.magnitude / MT, to: b.magnitude / MT }
    }
}

/// The angle `d` (degrees) wrapped into (−180, 180].
fn wrap_deg(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

#[cfg(test)]
mod tests;
