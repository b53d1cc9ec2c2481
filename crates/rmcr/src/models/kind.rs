//! The one place that maps a model name (`pcc`, `rod`, `rod3d`) to a model kind.
//!
//! [`Model::new`](super::Model::new) builds the model of a kind; adding a model is one
//! variant and one name here, and one variant of [`Model`](super::Model).

use crate::{Error, Result};

/// The equilibrium models rmcr offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ModelKind {
    /// The paper's piecewise constant curvature model (eqs. 6–9).
    Pcc,
    /// The discretised Kirchhoff rod with interaction and contact.
    Rod,
    /// The Kirchhoff rod in 3D: bending about both axes and torsion (docs/rod3d.md).
    Rod3d,
}

impl ModelKind {
    /// Every model, in the order they are listed to users.
    pub const ALL: &'static [ModelKind] = &[ModelKind::Pcc, ModelKind::Rod, ModelKind::Rod3d];

    /// The model's name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Pcc => "pcc",
            ModelKind::Rod => "rod",
            ModelKind::Rod3d => "rod3d",
        }
    }

    /// What the model is, in one line (for help texts).
    pub fn description(self) -> &'static str {
        match self {
            ModelKind::Pcc => "the paper's piecewise constant curvature model (eqs. 6–9): uniform fields, torques only",
            ModelKind::Rod => {
                "discretised Kirchhoff rod with magnet forces, interaction, contact, gravity and field sources"
            }
            ModelKind::Rod3d => {
                "the rod in 3D: bending about both axes and torsion, 3D fields, dipole interaction, contact (reports projected on x–y; --json of solve gives the 3D report)"
            }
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
}
