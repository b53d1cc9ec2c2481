//! One browser tab's robot: its follower, its path and what the page draws beside the
//! robot (tip trace, event log); and the bounded store of sessions.

mod history;
mod store;

pub use history::{History, Move, RobotRef, decimal};
pub use store::{SessionHandle, Sessions};

use crate::api::ApiError;
use crate::follower::{Controls, Follower, Increment, Resolution, Step, StepEvent};
use crate::limits::Limits;
use rmcr::models::ModelKind;
use rmcr::robot::Robot;
use std::collections::VecDeque;

/// An event of the session's log: which move met it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LoggedEvent {
    /// Move number (0: the initial ramp).
    #[serde(rename = "move")]
    pub move_index: usize,
    /// The event.
    #[serde(flatten)]
    pub event: StepEvent,
}

/// A session's robot and everything it went through.
pub struct Session {
    /// Follows the equilibrium.
    pub follower: Follower,
    /// How the robot is named in exports.
    pub robot_ref: RobotRef,
    /// Start and moves.
    pub history: History,
    /// Tip positions, oldest first (bounded by [`Limits::trace_points`]).
    pub trace: VecDeque<[f64; 2]>,
    /// Events, oldest first (bounded by [`Limits::events`]).
    pub events: VecDeque<LoggedEvent>,
    limits: Limits,
}

impl Session {
    /// `robot` under `kind`, its field ramped up to the start of `history` (whose moves are
    /// then followed).
    pub fn new(
        robot: &Robot,
        robot_ref: RobotRef,
        kind: ModelKind,
        history: History,
        limits: &Limits,
    ) -> Result<Session, ApiError> {
        let follower = Follower::new(kind, robot).map_err(ApiError::model)?;
        let mut s = Session {
            follower: follower.with_resolution(resolution(&history)).map_err(ApiError::invalid)?,
            robot_ref,
            history: History { moves: Vec::new(), ..history.clone() },
            trace: VecDeque::new(),
            events: VecDeque::new(),
            limits: limits.clone(),
        };
        let step = s.follower.ramp_to(history.start(robot)).map_err(ApiError::solver)?;
        s.log(0, step);
        for m in history.moves {
            s.apply(m)?;
        }
        Ok(s)
    }

    /// The same robot and path under another model: the path is followed again from its
    /// start (the robot is path dependent; a model switch does not jump).
    pub fn with_model(&self, kind: ModelKind) -> Result<Session, ApiError> {
        Session::new(self.follower.robot(), self.robot_ref.clone(), kind, self.history.clone(), &self.limits)
    }

    /// Follows one move and records it.
    pub fn apply(&mut self, m: Move) -> Result<Step, ApiError> {
        self.apply_streamed(m, &mut |_| {})
    }

    /// As [`apply`](Session::apply), calling `on` at the end of every increment.
    pub fn apply_streamed(&mut self, m: Move, on: &mut dyn FnMut(Increment)) -> Result<Step, ApiError> {
        if self.history.moves.len() >= self.limits.history {
            return Err(ApiError::conflict(format!(
                "this session's path is full ({} moves); export it as a scenario, then reset",
                self.limits.history
            )));
        }
        let to = m.apply(self.follower.controls()).map_err(ApiError::invalid)?;
        // the follower names its moves in errors as the path does: move-1, move-2, …
        debug_assert_eq!(self.follower.moves(), self.history.moves.len());
        let step = self.follower.set_streamed(to, on).map_err(ApiError::solver)?;
        self.history.moves.push(m);
        self.log(self.history.moves.len(), step.clone());
        Ok(step)
    }

    /// Back to the straight robot: no field (its direction kept), the robot's own psi, an
    /// empty path and log.
    pub fn reset(&mut self) -> Result<(), ApiError> {
        let (_, angle, _) = self.history.user_controls(self.follower.robot());
        let history = History { field_mt: 0.0, field_deg: angle, moves: Vec::new(), ..self.history.clone() };
        *self = Session::new(
            &self.follower.robot().clone(),
            self.robot_ref.clone(),
            self.follower.kind(),
            history,
            &self.limits,
        )?;
        Ok(())
    }

    /// Records a step's trace and events.
    pub fn log(&mut self, move_index: usize, step: Step) {
        self.trace.extend(step.trace_mm);
        while self.trace.len() > self.limits.trace_points {
            self.trace.pop_front();
        }
        self.events.extend(step.events.into_iter().map(|event| LoggedEvent { move_index, event }));
        while self.events.len() > self.limits.events {
            self.events.pop_front();
        }
    }

    /// The bounds it was made with.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The present controls.
    pub fn controls(&self) -> &Controls {
        self.follower.controls()
    }
}

/// The follower's resolution for a path.
pub fn resolution(h: &History) -> Resolution {
    Resolution { angle: h.resolution_deg.to_radians(), magnitude: h.resolution_mt * rmcr::units::MT }
}
