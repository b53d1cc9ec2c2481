//! Sums of placed sources.

use super::{FieldSample, FieldSource};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// The sum of any number of sources (coils, magnets, uniform fields…).
#[derive(Debug, Clone, Default)]
pub struct Superposition {
    /// The parts.
    pub sources: Vec<Arc<dyn FieldSource>>,
}

impl Superposition {
    /// An empty sum (zero field).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a source.
    pub fn with(mut self, s: impl FieldSource + 'static) -> Self {
        self.sources.push(Arc::new(s));
        self
    }

    /// Adds a shared source.
    pub fn push(&mut self, s: Arc<dyn FieldSource>) {
        self.sources.push(s);
    }
}

impl FieldSource for Superposition {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        self.sources.iter().fold(FieldSample::zero(), |acc, s| acc + s.sample(p))
    }
    fn field(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.sources.iter().map(|s| s.field(p)).sum()
    }
    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        let mut h = [Matrix3::zeros(); 3];
        for s in &self.sources {
            let hs = s.second_derivatives(p);
            for i in 0..3 {
                h[i] += hs[i];
            }
        }
        h
    }
    fn is_uniform(&self) -> bool {
        self.sources.iter().all(|s| s.is_uniform())
    }
}
