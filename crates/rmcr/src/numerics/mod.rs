//! Generic numerical kernels shared by the models (root finding, …), free of physics.

pub mod scalar;
