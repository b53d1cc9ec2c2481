//! The session's follower: the library's [`rmcr::models::Follower`], with what the page
//! shows beside it — the controls in the units the page edits, the full report of the
//! present equilibrium, the tip after every increment and the events with the control and
//! its value where they happened.
//!
//! **Same path as `rmcr simulate`.** The library's follower takes a scenario's path: its
//! ramp is a scenario's frame 0 and [`Follower::set_streamed`] one step (the target given as
//! a setpoint with its unwrapped field direction), so a session and a scenario with the
//! same steps reach bit-identical states (tested).

mod controls;

pub use controls::Controls;

use rmcr::models::{self, Equilibrium, EventKind, FollowEvent, ModelKind, ModelOptions, TipPose};
use rmcr::robot::Robot;
use rmcr::units::MT;
use rmcr::{Error, Result};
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

impl From<FollowEvent> for StepEvent {
    fn from(e: FollowEvent) -> Self {
        StepEvent {
            kind: e.event.kind,
            control: e.control,
            value: e.value,
            unit: e.unit,
            tip_before: e.event.tip_before,
            tip_after: e.event.tip_after,
            modules: e.event.modules,
            module_distance_mm: e.event.module_distance_mm,
        }
    }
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

/// A robot's equilibrium, followed along the controls it is given.
pub struct Follower {
    inner: models::Follower,
    kind: ModelKind,
    controls: Controls,
    /// The full report of the present equilibrium.
    present: Equilibrium,
}

impl Follower {
    /// The unloaded straight robot (no field, the robot's own psi) under model `kind` of
    /// `robot`, with the options scenarios use (`rmcr simulate`).
    pub fn new(kind: ModelKind, robot: &Robot) -> Result<Follower> {
        let model = models::Model::new(kind, robot, &ModelOptions::default())?;
        let inner = models::Follower::new(model)?.with_label("interactive session");
        let present = inner.report()?;
        Ok(Follower { inner, kind, controls: Controls::new(robot), present })
    }

    /// Sets the largest increments of every later path.
    pub fn with_resolution(mut self, resolution: Resolution) -> Result<Follower> {
        let res = models::Resolution::new(resolution.angle, resolution.magnitude)?;
        self.inner = self.inner.with_resolution(res);
        Ok(self)
    }

    /// Which model it follows.
    pub fn kind(&self) -> ModelKind {
        self.kind
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        models::PathModel::robot(self.inner.model())
    }

    /// The present controls.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// The full report of the present equilibrium.
    pub fn equilibrium(&self) -> Equilibrium {
        self.present.clone()
    }

    /// Starts again from the straight robot and ramps the field magnitude up from zero to
    /// `to` (direction and psi set at once), in increments of at most the magnitude
    /// resolution: a scenario's frame 0. On error the follower is unchanged.
    pub fn ramp_to(&mut self, to: Controls) -> Result<Step> {
        self.check(&to)?;
        let saved = self.inner.state();
        let step = self.inner.ramp_to_setpoint(&to.setpoint())?;
        self.arrive(to, step, saved)
    }

    /// Follows from the present controls to `to`, linearly in field magnitude, field
    /// direction (unwrapped: 90° → 450° is a full turn) and each psi, in increments no larger
    /// than the resolution, calling `on` at the end of every increment. On error the
    /// follower is unchanged (the error names the session's move, the control and the
    /// failing increment).
    pub fn set_streamed(&mut self, to: Controls, on: &mut dyn FnMut(Increment)) -> Result<Step> {
        self.check(&to)?;
        let from = self.controls.clone();
        let saved = self.inner.state();
        let step = self.inner.follow_to(&to.setpoint(), &mut |inc| {
            let controls = from.at_setpoint(inc.setpoint);
            let events: Vec<StepEvent> = inc.events.iter().cloned().map(StepEvent::from).collect();
            on(Increment { controls: &controls, equilibrium: inc.equilibrium, events: &events });
        })?;
        self.arrive(to, step, saved)
    }

    /// As [`set_streamed`](Self::set_streamed), without streaming.
    pub fn set(&mut self, to: Controls) -> Result<Step> {
        self.set_streamed(to, &mut |_| {})
    }

    /// Number of moves since the initial ramp.
    pub fn moves(&self) -> usize {
        self.inner.moves()
    }

    fn check(&self, to: &Controls) -> Result<()> {
        if !to.same_robot(&self.controls) {
            return Err(Error::Invalid { message: "controls of another robot".into() });
        }
        Ok(())
    }

    fn arrive(&mut self, to: Controls, step: models::Step, saved: models::FollowerState) -> Result<Step> {
        let present = match self.inner.report() {
            Ok(eq) => eq,
            Err(e) => {
                self.inner.restore(saved)?;
                return Err(e);
            }
        };
        self.controls = to;
        self.present = present.clone();
        Ok(Step {
            equilibrium: present,
            increments: step.tips.len(),
            trace_mm: step.tips.iter().map(|t| t.position_mm).collect(),
            events: step.events.into_iter().map(StepEvent::from).collect(),
        })
    }
}

#[cfg(test)]
mod tests;
