//! [`Follower`]: one equilibrium followed warm-started as the controls change — the state a
//! program (a notebook, a viewer) keeps between user actions.

use super::ramp::{Resolution, Setpoint, ramp_fraction, ramp_increments};
use super::{Controls, Equilibrium, Event, Model, ModelState, PathModel};
use crate::{Error, Result};

/// An event met by a [`Follower`], with the controls at which it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowEvent {
    /// The event; its `at` is the fraction of the move (or of the ramp) at which it happened.
    pub event: Event,
    /// The controls there.
    pub controls: Controls,
}

/// What one move of a [`Follower`] reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The equilibrium at the new controls (a model's light frame report: for `rod` without
    /// `min_eigenvalue`), with the move's events.
    pub equilibrium: Equilibrium,
    /// The events met on the way, in order.
    pub events: Vec<FollowEvent>,
}

/// A saved [`Follower`] position ([`Follower::state`], [`Follower::restore`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerState {
    state: ModelState,
    controls: Controls,
    setpoint: Setpoint,
    equilibrium: Equilibrium,
}

/// A model, its present equilibrium and the controls it is at.
///
/// [`set`](Self::set) follows the quasi-static path from the present controls to new ones:
/// linear in field magnitude, in field direction (the shorter way round, at most 180°, in
/// the plane of the two directions) and in every psi, cut into increments of at most the
/// [`Resolution`] (default 1°, 0.1 mT), each followed by the model's continuation — as a
/// scenario steps. The branch it ends on depends on the path: to turn the field by more than
/// 180°, or psi the long way, make several moves. [`ramp_to`](Self::ramp_to) starts afresh
/// from the straight robot ([`ramp_from_straight`](super::ramp_from_straight)).
///
/// A move that fails leaves the follower where it was.
#[derive(Debug, Clone)]
pub struct Follower {
    model: Model,
    resolution: Resolution,
    at: FollowerState,
}

impl Follower {
    /// The straight robot in zero field, at the robot's initial psi values.
    pub fn new(model: Model) -> Result<Follower> {
        let controls = Controls::new(model.robot());
        let state = model.straight();
        let equilibrium = model.report(&state, &controls)?;
        let setpoint = Setpoint::of(&controls);
        Ok(Follower {
            model,
            resolution: Resolution::default(),
            at: FollowerState { state, controls, setpoint, equilibrium },
        })
    }

    /// This follower with increments of at most `resolution`.
    pub fn with_resolution(mut self, resolution: Resolution) -> Self {
        self.resolution = resolution;
        self
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The increments' bounds.
    pub fn resolution(&self) -> &Resolution {
        &self.resolution
    }

    /// The present controls.
    pub fn controls(&self) -> &Controls {
        &self.at.controls
    }

    /// The present equilibrium.
    pub fn equilibrium(&self) -> &Equilibrium {
        &self.at.equilibrium
    }

    /// A copy of the present position, to [`restore`](Self::restore) later.
    pub fn state(&self) -> FollowerState {
        self.at.clone()
    }

    /// Goes back to a saved position of this follower's model.
    pub fn restore(&mut self, saved: FollowerState) -> Result<()> {
        let same = matches!(
            (&self.model, &saved.state),
            (Model::Pcc(_), ModelState::Pcc(_)) | (Model::Rod(_), ModelState::Rod(_))
        );
        if !same || saved.controls.psi.len() != self.at.controls.psi.len() {
            return Err(Error::Invalid {
                message: format!("the saved position is not one of this follower's {} model", self.model.name()),
            });
        }
        self.at = saved;
        Ok(())
    }

    /// Ramps from the straight robot to `controls` (every load and the field raised from
    /// zero together, in field increments of at most the resolution).
    pub fn ramp_to(&mut self, controls: &Controls) -> Result<Step> {
        let target = controls.clone().named_like(&self.at.controls);
        let n = ramp_increments(&target, &self.resolution);
        let mut state = self.model.straight();
        let mut events = Vec::new();
        for k in 0..n {
            let (next, met) = self.model.follow(&state, &|s| target.scaled(ramp_fraction(k, n, s)))?;
            for e in met {
                let at = ramp_fraction(k, n, e.at);
                events.push(FollowEvent { controls: target.scaled(at), event: Event { at, ..e } });
            }
            state = next;
        }
        self.arrive(state, target.clone(), Setpoint::of(&target), events)
    }

    /// Follows the path from the present controls to `controls` (see the type's docs).
    pub fn set(&mut self, controls: &Controls) -> Result<Step> {
        let target = controls.clone().named_like(&self.at.controls);
        target.check(self.at.controls.psi.len())?;
        let (from, to) = self.at.setpoint.toward(&target);
        let n = from.increments(&to, &self.resolution);
        // The path's ends are the controls given, bit for bit (so that a model can reuse the
        // solve that ended the previous move); in between, the setpoints' interpolation.
        let start = self.at.controls.clone();
        let at = |u: f64| -> Controls {
            if u == 0.0 {
                start.clone()
            } else if u == 1.0 {
                target.clone()
            } else {
                from.lerp(&to, u).controls()
            }
        };
        let mut state = self.at.state.clone();
        let mut events = Vec::new();
        for k in 0..n {
            let (next, met) = self.model.follow(&state, &|s| at(ramp_fraction(k, n, s)))?;
            for e in met {
                let u = ramp_fraction(k, n, e.at);
                events.push(FollowEvent { controls: at(u).named_like(&start), event: Event { at: u, ..e } });
            }
            state = next;
        }
        self.arrive(state, target, to, events)
    }

    fn arrive(
        &mut self,
        state: ModelState,
        controls: Controls,
        setpoint: Setpoint,
        events: Vec<FollowEvent>,
    ) -> Result<Step> {
        let mut equilibrium = self.model.frame_report(&state, &controls)?;
        equilibrium.events = events.iter().map(|e| e.event.clone()).collect();
        self.at = FollowerState { state, controls, setpoint, equilibrium: equilibrium.clone() };
        Ok(Step { equilibrium, events })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{EventKind, ModelKind, ModelOptions};
    use crate::robot::Robot;

    fn follower(kind: ModelKind) -> (Robot, Follower) {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let model = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
        (robot.clone(), Follower::new(model).unwrap())
    }

    /// Saving, moving on and restoring gives back the saved equilibrium, and the same move
    /// from there lands on the same equilibrium again.
    #[test]
    fn set_and_restore_round_trip() {
        let (robot, mut f) = follower(ModelKind::Pcc);
        assert_eq!(f.equilibrium().tip.angle_deg, 90.0);
        f.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
        let saved = f.state();
        let a = f.set(&f.controls().clone().psi_deg("MRM-1", -120.0).unwrap()).unwrap();
        f.set(&f.controls().clone().field_mt_deg(3.0, 10.0)).unwrap();
        f.restore(saved.clone()).unwrap();
        assert_eq!(f.state(), saved);
        let b = f.set(&f.controls().clone().psi_deg("MRM-1", -120.0).unwrap()).unwrap();
        assert_eq!(a.equilibrium.tip, b.equilibrium.tip);
        assert_eq!(f.controls().psi_of("MRM-1").unwrap(), (-120f64).to_radians());
        // a rod position does not fit a pcc follower
        let (_, rod) = follower(ModelKind::Rod);
        assert!(f.restore(rod.state()).is_err());
    }

    /// Turning MRM-1 to −225° at 4 mT attaches the modules; the follower reports the attach
    /// with the psi at which it happened, and one move equals the same path in many.
    #[test]
    fn events_carry_their_controls_and_moves_compose() {
        let (robot, mut f) = follower(ModelKind::Rod);
        f.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
        let start = f.state();
        let target = f.controls().clone().psi_deg("MRM-1", -225.0).unwrap();
        let one = f.set(&target).unwrap();
        let attach = one.events.iter().find(|e| e.event.kind == EventKind::Attach).expect("an attach");
        let psi = attach.controls.psi_of("MRM-1").unwrap().to_degrees();
        assert!(psi < -90.0 && psi > -225.0, "attach at psi {psi}°");
        assert!((psi - (-225.0 * attach.event.at)).abs() < 1e-9, "{psi} at {}", attach.event.at);
        assert!(one.equilibrium.converged && one.equilibrium.stable && !one.equilibrium.contacts.is_empty());
        f.restore(start).unwrap();
        let mut tip = None;
        for k in 1..=9 {
            tip =
                Some(f.set(&f.controls().clone().psi_deg("MRM-1", -25.0 * k as f64).unwrap()).unwrap().equilibrium.tip);
        }
        let (a, b) = (one.equilibrium.tip, tip.unwrap());
        assert!((a.angle_deg - b.angle_deg).abs() < 1e-6, "{a:?} vs {b:?}");
    }

    #[test]
    fn a_bad_move_leaves_the_follower_where_it_was() {
        let (robot, mut f) = follower(ModelKind::Pcc);
        f.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
        let before = f.state();
        let out = f.controls().clone().field(nalgebra::Vector3::new(0.0, 4e-3, 1e-3));
        assert!(matches!(f.set(&out).unwrap_err(), Error::OutOfPlane { model: "pcc", .. }));
        assert!(f.set(&Controls::from_parts(out.b, vec![0.0])).is_err());
        assert_eq!(f.state(), before);
    }
}
