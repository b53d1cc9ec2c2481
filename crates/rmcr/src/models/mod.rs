//! Equilibrium models of the robot: the paper's PCC model ([`pcc`]).

mod equilibrium;
pub mod pcc;

pub use equilibrium::{Equilibrium, ModuleState, SegmentState, TipPose};
