//! The magnetic reprogramming module (MRM): its springs, their design, the shape-memory-alloy
//! spring (SMAS) that drives it, and the force balance that sets the magnet's angle.
//!
//! Paper §II-B (force analysis, Fig. 2), §II-C (design methodology, eqs. 2–5, Fig. 3),
//! §IV-A (SMAS characterisation, Figs. 6–7) and §IV-B (SWS stiffness fit, Fig. 8).
//! Everything is SI internally (m, N, Pa, K or °C where stated, s, A).

pub mod design;
pub mod fit;
pub mod mrm;
pub mod params_file;
pub mod sma;
pub mod spring;

pub use design::{DesignConfig, DesignPoint, DesignRegion};
pub use fit::{FitModel, FitReport};
pub use mrm::{MrmActuator, MrmParams};

pub use spring::{ExtensionSpring, WireMaterial};
