//! The one place that maps a model name (`pcc`, `rod`) to a [`PathModel`] implementation.
//!
//! Drivers that work with any model (scenarios, workspace sweeps, benches) are generic over
//! [`PathModel`] and reach a concrete model through [`ModelKind::with`]; adding a model is
//! one variant, one name and one match arm here.

use super::PathModel;
use super::pcc::{PccModel, PccOptions};
use super::rod::{RodModel, RodOptions};
use crate::robot::Robot;
use crate::{Error, Result};

/// The equilibrium models rmcr offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ModelKind {
    /// The paper's piecewise constant curvature model (eqs. 6–9).
    Pcc,
    /// The discretised Kirchhoff rod with interaction and contact.
    Rod,
}

/// Something to do with a model, whatever its concrete type.
pub trait WithModel {
    /// What the visit returns.
    type Output;
    /// Runs with `model`.
    fn call<M: PathModel + Sync>(self, model: &M) -> Result<Self::Output>;
}

impl ModelKind {
    /// Every model, in the order they are listed to users.
    pub const ALL: &'static [ModelKind] = &[ModelKind::Pcc, ModelKind::Rod];

    /// The model's name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Pcc => "pcc",
            ModelKind::Rod => "rod",
        }
    }

    /// The model called `name`.
    pub fn from_name(name: &str) -> Result<ModelKind> {
        Self::ALL.iter().copied().find(|k| k.name() == name).ok_or_else(|| Error::UnknownName {
            what: "model",
            name: name.to_string(),
            valid: Self::ALL.iter().map(|k| k.name().to_string()).collect(),
        })
    }

    /// Builds this model for `robot` with the options path drivers use, and runs `task`
    /// with it.
    ///
    /// Drivers cut their paths into small increments themselves (a scenario's resolution,
    /// a ramp), so `pcc` may try each increment in one continuation step (its adaptive
    /// halving still guards the branch), and draws its centreline at 1 mm spacing.
    pub fn with<W: WithModel>(self, robot: &Robot, task: W) -> Result<W::Output> {
        match self {
            ModelKind::Pcc => {
                let options = PccOptions { max_step: 1.0, centerline_spacing_mm: 1.0, ..PccOptions::default() };
                task.call(&PccModel::new(robot, options)?)
            }
            ModelKind::Rod => task.call(&RodModel::new(robot, RodOptions::default())?),
        }
    }
}
