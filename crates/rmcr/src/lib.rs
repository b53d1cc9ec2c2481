//! # rmcr — reprogrammable magnetic continuum robots
//!
//! Physics library behind the `rmcr` command-line tool: robot descriptions, magnetics,
//! the paper's piecewise-constant-curvature model and its solvers. It prints nothing and
//! knows nothing of the command line; every quantity is SI internally (metres, radians,
//! tesla, newtons), while file formats carry their units in their key names (`length_mm`).
//!
//! The source paper is *A Magnetic Continuum Robot with In-situ Magnetic Reprogramming
//! Capability*; equation numbers in the docs, "(1)"–"(9)", are the paper's.
//!
//! ```
//! use rmcr::prelude::*;
//!
//! let robot = Robot::builtin("paper-rmcr")?.with_psi_deg("MRM-1", -90.0)?;
//! let field = UniformField::from_mt_deg(4.0, 90.0);
//! let eq = rmcr::models::pcc::solve_from_straight(&robot, &field, &PccOptions::default())?;
//! assert!(eq.converged && eq.stable);
//! # Ok::<(), rmcr::Error>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod input;
pub mod magnetics;
pub mod mechanism;
pub mod models;
pub mod numerics;
pub mod robot;
pub mod scenario;
pub mod testkit;
pub mod units;

pub use error::{Error, Result};

/// The types most programs need.
pub mod prelude {
    pub use crate::error::{Error, Result};
    pub use crate::magnetics::{FieldSample, FieldSource, UniformField};
    pub use crate::models::Equilibrium;
    pub use crate::models::pcc::PccOptions;
    pub use crate::models::rod::{RodModel, RodOptions, RodState};
    pub use crate::robot::{Module, Part, Robot, Segment};
}
