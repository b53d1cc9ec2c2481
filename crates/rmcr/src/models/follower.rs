//! [`Follower`]: one equilibrium followed warm-started as the controls change — the state a
//! program (a notebook, a viewer) keeps between user actions.

use super::ramp::{Resolution, Setpoint, ramp_fraction};
use super::{Controls, Equilibrium, Event, FrameDetail, Model, ModelState, PathModel, TipPose};
use crate::units::MT;
use crate::{Error, Result};

/// An event met by a [`Follower`], with where on the path it happened. It serialises as
/// the event's fields with `control`, `value` and `unit` (not the controls).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FollowEvent {
    /// The event; its `at` is the fraction of the move (or of the ramp) at which it happened.
    #[serde(flatten)]
    pub event: Event,
    /// The controls there.
    #[serde(skip)]
    pub controls: Controls,
    /// The control the move is reported against, as a scenario names it: the first psi that
    /// changes (`psi MRM-1`), else `field direction`, else `field magnitude`.
    pub control: String,
    /// That control's value at the event, in `unit`, computed as a simulation's events are.
    pub value: f64,
    /// `deg` or `mT`.
    pub unit: &'static str,
}

/// What one move of a [`Follower`] reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The equilibrium at the new controls (a model's light frame report: for `rod` without
    /// `min_eigenvalue`; [`Follower::report`] gives the full one), its tip angle unwrapped
    /// along the path, with the move's events.
    pub equilibrium: Equilibrium,
    /// The events met on the way, in order.
    pub events: Vec<FollowEvent>,
    /// The tip at the end of every increment (angle unwrapped along the path): the frames a
    /// scenario step of the same move writes (one, at its end, for the ramp from straight).
    pub tips: Vec<TipPose>,
}

/// The end of one increment of a move, for a caller that streams the path
/// ([`Follower::follow_to`]).
#[derive(Debug)]
pub struct Increment<'a> {
    /// Which increment (1 to `of`).
    pub index: usize,
    /// The move's number of increments.
    pub of: usize,
    /// The setpoint reached.
    pub setpoint: &'a Setpoint,
    /// The light report there (tip angle unwrapped along the path).
    pub equilibrium: &'a Equilibrium,
    /// The events met in this increment.
    pub events: &'a [FollowEvent],
}

/// A saved [`Follower`] position ([`Follower::state`], [`Follower::restore`]).
///
/// It serialises (serde) to keep a position across processes; a position read back restores
/// the same equilibrium and controls, and the model's state without its warm-start caches
/// (the rod then solves the first point of the next move again, which can change that
/// move's result in the last digits).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FollowerState {
    state: ModelState,
    controls: Controls,
    setpoint: Setpoint,
    equilibrium: Equilibrium,
    moves: usize,
}

/// A model, its present equilibrium and the controls it is at.
///
/// [`set`](Self::set) follows the quasi-static path from the present controls to new ones:
/// linear in field magnitude, in field direction (the shorter way round, at most 180°, in
/// the plane of the two directions) and in every psi, cut into increments of at most the
/// [`Resolution`] (default 1°, 0.1 mT), each followed by the model's continuation — as a
/// scenario steps. The branch it ends on depends on the path: to turn the field by more than
/// 180°, or psi the long way, make several moves, or give the target as a [`Setpoint`]
/// with an unwrapped angle ([`follow_to`](Self::follow_to)). [`ramp_to`](Self::ramp_to)
/// starts afresh from the straight robot ([`ramp_from_straight`](super::ramp_from_straight)).
///
/// **Same path as a scenario.** The ramp is a scenario's frame 0 and a move one scenario
/// step, with the same increments and the same interpolation arithmetic: a follower and a
/// scenario with the same steps reach bit-identical states, tip angles (unwrapped at every
/// increment, as frames are) and event values.
///
/// A move that fails leaves the follower where it was; its error names the move
/// (`start` for the ramp, `move-k` for the k-th move since), the control and the failing
/// increment, as a scenario's do.
#[derive(Debug, Clone)]
pub struct Follower {
    model: Model,
    resolution: Resolution,
    label: String,
    at: FollowerState,
}

/// The control a move is reported against, and its values at the ends.
struct Line {
    control: String,
    unit: &'static str,
    from: f64,
    to: f64,
}

impl Line {
    /// The first control that changes from `a` to `b`, as scenarios name it: a psi, else
    /// the field direction, else its magnitude.
    fn between(a: &Setpoint, b: &Setpoint, names: &[String]) -> Line {
        for (i, (pa, pb)) in a.psi.iter().zip(&b.psi).enumerate() {
            if pa != pb {
                let name = names.get(i).cloned().unwrap_or_else(|| format!("module {}", i + 1));
                return Line {
                    control: format!("psi {name}"),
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
            label: "follower".into(),
            at: FollowerState { state, controls, setpoint, equilibrium, moves: 0 },
        })
    }

    /// This follower with increments of at most `resolution`.
    pub fn with_resolution(mut self, resolution: Resolution) -> Self {
        self.resolution = resolution;
        self
    }

    /// This follower with its errors naming it `label` where a scenario's name its scenario
    /// (default `follower`).
    pub fn with_label(mut self, label: &str) -> Self {
        self.label = label.to_string();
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

    /// The present controls as the setpoint paths are linear in (the field direction
    /// unwrapped along the moves that led here).
    pub fn setpoint(&self) -> &Setpoint {
        &self.at.setpoint
    }

    /// The present equilibrium (tip angle unwrapped along the path; after a move, the light
    /// frame report).
    pub fn equilibrium(&self) -> &Equilibrium {
        &self.at.equilibrium
    }

    /// The model's full report of the present equilibrium (for `rod` with the Hessian's
    /// smallest eigenvalue), with the tip angle unwrapped along the path and the last move's
    /// events.
    pub fn report(&self) -> Result<Equilibrium> {
        let mut eq = self.model.report(&self.at.state, &self.at.controls)?;
        eq.tip.angle_deg = self.at.equilibrium.tip.angle_deg;
        eq.events.clone_from(&self.at.equilibrium.events);
        Ok(eq)
    }

    /// The model's state at the present equilibrium (the input of
    /// [`Sensitivities::of`](crate::sensitivity::Sensitivities::of)).
    pub fn model_state(&self) -> &ModelState {
        &self.at.state
    }

    /// Number of moves since the last ramp (0 right after [`ramp_to`](Self::ramp_to)).
    pub fn moves(&self) -> usize {
        self.at.moves
    }

    /// A copy of the present position, to [`restore`](Self::restore) later.
    pub fn state(&self) -> FollowerState {
        self.at.clone()
    }

    /// Goes back to a saved position of this follower's model (of its robot: psi values for
    /// as many modules).
    pub fn restore(&mut self, mut saved: FollowerState) -> Result<()> {
        let same = matches!(
            (&self.model, &saved.state),
            (Model::Pcc(_), ModelState::Pcc(_))
                | (Model::Rod(_), ModelState::Rod(_))
                | (Model::Rod3d(_), ModelState::Rod3d(_))
        );
        if !same || saved.controls.psi.len() != self.at.controls.psi.len() {
            return Err(Error::Invalid {
                message: format!("the saved position is not one of this follower's {} model", self.model.name()),
            });
        }
        saved.controls = saved.controls.named_like(&self.at.controls);
        self.at = saved;
        Ok(())
    }

    /// Ramps from the straight robot to `controls` (every load and the field raised from
    /// zero together as one path: [`ramp_from_straight`](super::ramp_from_straight)).
    pub fn ramp_to(&mut self, controls: &Controls) -> Result<Step> {
        let target = controls.clone().named_like(&self.at.controls);
        let setpoint = Setpoint::of(&target);
        self.ramp(target, setpoint)
    }

    /// [`ramp_to`](Self::ramp_to) the controls of `setpoint`, keeping its (unwrapped)
    /// direction angle for the moves that follow: a scenario's frame 0.
    pub fn ramp_to_setpoint(&mut self, setpoint: &Setpoint) -> Result<Step> {
        let target = setpoint.controls().named_like(&self.at.controls);
        self.ramp(target, setpoint.clone())
    }

    fn ramp(&mut self, target: Controls, setpoint: Setpoint) -> Result<Step> {
        target.check(self.at.controls.psi.len())?;
        let v1 = setpoint.magnitude / MT;
        let path = |s: f64| target.scaled(s);
        let at = |e: Error| e.in_step(&self.label, "start", "field magnitude", (0.0, v1), "mT");
        let (state, met) = self.model.follow(&self.model.straight(), &path).map_err(at)?;
        let events: Vec<_> = met
            .into_iter()
            .map(|event| FollowEvent {
                controls: path(event.at),
                control: "field magnitude".into(),
                value: v1 * event.at,
                unit: "mT",
                event,
            })
            .collect();
        let mut equilibrium = self.model.frame_report(&state, &path(1.0), FrameDetail::FULL).map_err(at)?;
        let tips = vec![equilibrium.tip];
        equilibrium.events = events.iter().map(|e| e.event.clone()).collect();
        self.at = FollowerState { state, controls: target, setpoint, equilibrium: equilibrium.clone(), moves: 0 };
        Ok(Step { equilibrium, events, tips })
    }

    /// Follows the path from the present controls to `controls` (see the type's docs).
    pub fn set(&mut self, controls: &Controls) -> Result<Step> {
        let target = controls.clone().named_like(&self.at.controls);
        target.check(self.at.controls.psi.len())?;
        let (from, to) = self.at.setpoint.toward(&target);
        self.follow(from, to, target, &mut |_| {})
    }

    /// Follows the path from the present setpoint to `to`, linear in its numbers (an angle of
    /// 450° from 90° is a full turn), calling `on` at the end of every increment: a scenario
    /// step. `to` must turn the field in the present setpoint's plane (for the planar models,
    /// the x–y plane of [`Setpoint::planar`]).
    pub fn follow_to(&mut self, to: &Setpoint, on: &mut dyn FnMut(Increment<'_>)) -> Result<Step> {
        let from = self.at.setpoint.clone();
        let plane = |p: &Setpoint| p.plane.iter().zip(&from.plane).all(|(a, b)| (a - b).norm() <= 1e-12);
        if !plane(to) {
            return Err(Error::Invalid {
                message: "the target setpoint turns the field in another plane than the follower's; give it as controls (Follower::set)".into(),
            });
        }
        let target = to.controls().named_like(&self.at.controls);
        target.check(self.at.controls.psi.len())?;
        let to = Setpoint { plane: from.plane, ..to.clone() };
        self.follow(from, to, target, on)
    }

    fn follow(
        &mut self,
        from: Setpoint,
        to: Setpoint,
        target: Controls,
        on: &mut dyn FnMut(Increment<'_>),
    ) -> Result<Step> {
        let names: Vec<String> = self.model.robot().modules().map(|m| m.name.clone()).collect();
        let line = Line::between(&from, &to, &names);
        let step = format!("move-{}", self.at.moves + 1);
        let n = from.increments(&to, &self.resolution);
        // As a scenario step: increment k follows the straight line between the setpoints a
        // fraction (k − 1)/n and k/n of the way. The path's ends are the controls given, bit
        // for bit (so that a model can reuse the solve that ended the previous move).
        let start = self.at.controls.clone();
        let mut state = self.at.state.clone();
        let mut tip_angle = self.at.equilibrium.tip.angle_deg;
        let (mut events, mut tips) = (Vec::new(), Vec::with_capacity(n));
        let mut equilibrium = None;
        let mut a = from.clone();
        for k in 1..=n {
            let b = from.lerp(&to, k as f64 / n as f64);
            let path = |s: f64| -> Controls {
                if k == 1 && s == 0.0 {
                    start.clone()
                } else if k == n && s == 1.0 {
                    target.clone()
                } else {
                    a.lerp(&b, s).controls().named_like(&start)
                }
            };
            let s0 = (k - 1) as f64 / n as f64;
            let value = |s: f64| line.from + (line.to - line.from) * (s0 + s / n as f64);
            let at = |e: Error| e.in_step(&self.label, &step, &line.control, (value(0.0), value(1.0)), line.unit);
            let (next, met) = self.model.follow(&state, &path).map_err(at)?;
            let first = events.len();
            for e in met {
                events.push(FollowEvent {
                    controls: path(e.at),
                    control: line.control.clone(),
                    value: value(e.at),
                    unit: line.unit,
                    event: Event { at: ramp_fraction(k - 1, n, e.at), ..e },
                });
            }
            state = next;
            let mut eq = self.model.frame_report(&state, &path(1.0), FrameDetail::FULL).map_err(at)?;
            tip_angle += wrap_deg(eq.tip.angle_deg - tip_angle);
            eq.tip.angle_deg = tip_angle;
            tips.push(eq.tip);
            on(Increment { index: k, of: n, setpoint: &b, equilibrium: &eq, events: &events[first..] });
            equilibrium = Some(eq);
            a = b;
        }
        let mut equilibrium = equilibrium.expect("a move has at least one increment");
        equilibrium.events = events.iter().map(|e| e.event.clone()).collect();
        let moves = self.at.moves + 1;
        self.at = FollowerState { state, controls: target, setpoint: to, equilibrium: equilibrium.clone(), moves };
        Ok(Step { equilibrium, events, tips })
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
        match f.set(&out).unwrap_err() {
            Error::Step { source, scenario, step, .. } => {
                assert!(matches!(*source, Error::OutOfPlane { model: "pcc", .. }), "{source}");
                assert_eq!((scenario.as_str(), step.as_str()), ("follower", "move-1"));
            }
            e => panic!("{e}"),
        }
        assert!(f.set(&Controls::from_parts(out.b, vec![0.0])).is_err());
        assert_eq!(f.state(), before);
    }

    /// A position written out and read back (serde) restores the same equilibrium and
    /// controls; the next move from it lands where it lands from the original (pcc: bit for
    /// bit; rod: to its solver's tolerance, as it solves the move's first point again).
    #[test]
    fn a_serialised_position_restores() {
        for kind in [ModelKind::Pcc, ModelKind::Rod] {
            let (robot, mut f) = follower(kind);
            f.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
            f.set(&f.controls().clone().psi_deg("MRM-1", -60.0).unwrap()).unwrap();
            let saved = f.state();
            let text = serde_json::to_string(&saved).unwrap();
            let read: FollowerState = serde_json::from_str(&text).unwrap();
            assert_eq!(read.equilibrium, saved.equilibrium, "{kind:?}");
            assert_eq!((&read.controls, &read.setpoint, read.moves), (&saved.controls, &saved.setpoint, saved.moves));
            let to = f.controls().clone().psi_deg("MRM-1", -150.0).unwrap();
            let a = f.set(&to).unwrap().equilibrium.tip;
            let (_, mut g) = follower(kind);
            g.restore(read).unwrap();
            // the names come back from the follower's robot
            assert_eq!(g.controls().psi_of("MRM-1").unwrap(), (-60f64).to_radians());
            let b = g.set(&to).unwrap().equilibrium.tip;
            match kind {
                ModelKind::Pcc => assert_eq!(a, b),
                _ => {
                    assert!((a.angle_deg - b.angle_deg).abs() < 1e-6, "{a:?} vs {b:?}");
                    assert!((a.position_mm[0] - b.position_mm[0]).abs() < 1e-6, "{a:?} vs {b:?}");
                }
            }
        }
    }
}
