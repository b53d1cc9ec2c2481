//! Scenarios: a robot, an initial field and a sequence of steps (reprogram a module, turn or
//! scale the field, heat an SMA spring, drive coils or move magnets), followed
//! quasi-statically (docs/scenarios.md). The paper's motion sequence (Fig. 9) and its MCR
//! counterpart (Figs. 10–11) are built in.
//!
//! - [`file`] reads scenario files (TOML) with located errors;
//! - [`simulate`] follows a scenario with any [`PathModel`](crate::models::PathModel) and
//!   records frames, events and a summary (or streams the frames to a sink);
//! - [`output`] writes a simulation as JSON while it runs;
//! - [`sweep`] maps the reachable tip poses over a grid of controls (beyond the paper);
//! - [`design`] runs one scenario on many robot designs and reads metrics off each.
//! - [`follow`] stands a [`Follower`](crate::models::Follower) at a scenario's end (the start of
//!   an inverse problem).

pub mod checks;
pub mod compare;
pub mod design;
pub mod drive;
pub mod file;
pub mod follow;
pub mod heat;
pub mod output;
mod record;
pub mod schedule;
pub mod simulate;
pub mod sweep;

#[cfg(test)]
mod one_ramp_tests;

pub use heat::{FrameHeat, HeatRecord};
pub use simulate::{
    EventFold, PairState, SimEvent, SimFrame, Simulation, SimulationEnd, StepRecord, Summary, simulate, stream,
};

use crate::input::builtin;
use crate::models::ModelKind;
use crate::robot::Robot;
use crate::{Error, Result};

/// What one step changes. Targets are absolute; the change is a continuous ramp from the
/// present value (a psi of 0 → −225° passes −90° and −180°).
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Turn a reprogrammable module's body-frame psi to `to` (rad).
    Reprogram {
        /// Module name.
        module: String,
        /// Index among the robot's modules, base to tip.
        index: usize,
        /// Target psi, rad.
        to: f64,
    },
    /// Turn and/or scale the uniform field.
    Field {
        /// Target direction, rad CCW from +x (None: unchanged).
        to_angle: Option<f64>,
        /// Target magnitude, T (None: unchanged).
        to_magnitude: Option<f64>,
    },
    /// Turn the uniform field toward a direction in 3D (and/or scale it): along the great
    /// circle from its present direction, the shorter way (the `rod3d` model; in the x–y
    /// plane every model).
    Field3 {
        /// Target direction (unit vector, global frame).
        to_direction: nalgebra::Vector3<f64>,
        /// Target magnitude, T (None: unchanged).
        to_magnitude: Option<f64>,
    },
    /// Heat a module's SMA spring: the magnet angle follows from the MRM mechanism
    /// ([`crate::mechanism::MrmActuator`]) coupled to the robot's shape (see [`heat`]).
    Heat {
        /// Module name.
        module: String,
        /// Index among the robot's modules, base to tip.
        index: usize,
        /// Heating current, A (0: the step only cools).
        current: f64,
        /// Time the current is on, s.
        duration: f64,
        /// Time with the current off after the heating, s (0: none).
        cool: f64,
        /// +1 if heating turns the moment counter-clockwise, −1 if clockwise.
        sense: f64,
    },
    /// Set the coil system's currents (needs [`Scenario::drive`] with a coil system).
    Coils {
        /// Target centre field or currents.
        target: drive::CoilTarget,
    },
    /// Move a source of [`Scenario::drive`] to `to` (m), along the straight segment.
    Move {
        /// Source name.
        source: String,
        /// Index in the source set.
        index: usize,
        /// Target centre, m.
        to: nalgebra::Vector3<f64>,
    },
}

/// One named step of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Step name (unique in the scenario).
    pub name: String,
    /// What it changes.
    pub action: Action,
}

/// A scenario, validated against its robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// The robot (its psi values are the initial ones).
    pub robot: Robot,
    /// The model the file asks for (the command line may override it).
    pub model: ModelKind,
    /// Largest angle increment (psi or field direction) per quasi-static step, rad.
    pub resolution: f64,
    /// Largest field-magnitude increment per quasi-static step, T.
    pub resolution_magnitude: f64,
    /// Initial field magnitude, T.
    pub field_magnitude: f64,
    /// Initial field direction, rad CCW from +x.
    pub field_angle: f64,
    /// Steps in order.
    pub steps: Vec<Step>,
    /// Real field sources driving the robot besides the uniform field (None: uniform only).
    pub drive: Option<drive::Drive>,
    /// Largest source displacement per quasi-static step of a `move`, m.
    pub resolution_length: f64,
    /// Module–module interaction of the rod model (`interaction = "dipole" | "exact"`).
    pub interaction: crate::models::rod::InteractionModel,
    /// Fixed obstacles (`[[obstacles]]`: planes, spheres, vessels), taken by the `rod3d`
    /// model only.
    pub obstacles: Vec<crate::models::rod3d::Obstacle>,
}

/// Why a scenario needs the `rod3d` model (its first obstacle, or its first field step out
/// of the x–y plane), or None when every model can follow it.
pub(crate) fn needs_rod3d(steps: &[Step], obstacles: &[crate::models::rod3d::Obstacle]) -> Option<String> {
    if let Some(o) = obstacles.first() {
        return Some(format!("it has obstacle '{}'", o.name()));
    }
    steps.iter().find_map(|s| match &s.action {
        Action::Field3 { to_direction, .. } if to_direction.z != 0.0 => {
            Some(format!("step '{}' turns the field out of the x–y plane", s.name))
        }
        _ => None,
    })
}

impl Scenario {
    /// Why this scenario needs the `rod3d` model (an obstacle, a field step out of the x–y
    /// plane), or None when every model can follow it.
    pub fn needs_rod3d(&self) -> Option<String> {
        needs_rod3d(&self.steps, &self.obstacles)
    }

    /// Names of the built-in scenarios.
    pub const BUILTINS: &'static [&'static str] = builtin::SCENARIO_NAMES;

    /// A built-in scenario by name (`paper-sequence`, `paper-mcr-sequence`, …): the file
    /// `examples/scenarios/NAME.toml`, compiled in.
    pub fn builtin(name: &str) -> Result<Scenario> {
        match builtin::scenario(name) {
            Some(text) => file::from_toml_str(text, &builtin::file_name(name), None),
            None => Err(Error::UnknownName {
                what: "scenario",
                name: name.to_string(),
                valid: Self::BUILTINS.iter().map(|s| s.to_string()).collect(),
            }),
        }
    }

    /// The TOML text of a built-in scenario (the file `examples/scenarios/NAME.toml`).
    pub fn builtin_text(name: &str) -> Option<&'static str> {
        builtin::scenario(name)
    }
}
