//! # rmcr — reprogrammable magnetic continuum robots
//!
//! Physics library behind the `rmcr` command-line tool: robot descriptions, magnetics,
//! the paper's piecewise-constant-curvature model, a Kirchhoff rod model, their path
//! followers, scenarios and the MRM mechanism. It prints nothing and knows nothing of the
//! command line; every quantity is SI internally (metres, radians, tesla, newtons), while
//! file formats and reports carry their units in their key names (`length_mm`). The
//! conventions (frames, angles, psi, units) are in `docs/conventions.md`.
//!
//! The source paper is *A Magnetic Continuum Robot with In-situ Magnetic Reprogramming
//! Capability*; equation numbers in the docs, "(1)"–"(9)", are the paper's.
//!
//! A warm-started path: ramp the field up to 4 mT from the straight robot, then turn
//! MRM-1's magnet to −225° in steps (the paper's Step-1), reading the tip as it goes and the
//! psi at which the two modules attach.
//!
//! ```
//! use rmcr::prelude::*;
//!
//! let robot = Robot::builtin("paper-rmcr")?;
//! let mut follower = Follower::new(Model::new(ModelKind::Rod, &robot, &ModelOptions::default())?)?;
//! follower.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0))?;
//! for psi in (1..=9).map(|k| -25.0 * k as f64) {
//!     let step = follower.set(&follower.controls().clone().psi_deg("MRM-1", psi)?)?;
//!     for e in step.events.iter().filter(|e| e.event.kind == EventKind::Attach) {
//!         println!("attached at psi {:.1}°", e.controls.psi_of("MRM-1")?.to_degrees());
//!     }
//!     println!("psi {psi}°: tip at {:.1}°", step.equilibrium.tip.angle_deg);
//! }
//! assert!(!follower.equilibrium().contacts.is_empty());
//! # Ok::<(), rmcr::Error>(())
//! ```
#![warn(missing_docs)]

pub mod branches;
pub mod calibration;
pub mod error;
pub mod geometry;
pub mod input;
pub mod inverse;
pub mod magnetics;
pub mod mechanism;
pub mod models;
pub mod numerics;
pub mod planning;
pub mod robot;
pub mod scenario;
pub mod sensitivity;
pub mod testkit;
pub mod units;

pub use error::{Error, Result};
/// The linear algebra types of the public API (`Vector3` fields and the like).
pub use nalgebra;

/// The types most programs need.
pub mod prelude {
    pub use crate::error::{Error, Result};
    pub use crate::magnetics::{
        CurrentLoop, CylinderMagnet, Dipole, FieldSample, FieldSource, HelmholtzPair, HelmholtzSystem, Source,
        SourceSet, UniformField,
    };
    pub use crate::models::pcc::{PccModel, PccOptions};
    pub use crate::models::rod::{InteractionModel, RodModel, RodOptions, RodState};
    pub use crate::models::{
        Controls, Equilibrium, Event, EventKind, FollowEvent, Follower, MagnetPose, Model, ModelKind, ModelOptions,
        ModelState, PathModel, Resolution, Step,
    };
    pub use crate::robot::{Module, Part, Robot, Segment};
    pub use crate::scenario::Scenario;
    pub use nalgebra::{Vector2, Vector3};
}
