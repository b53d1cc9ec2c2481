//! [`Model`]: every equilibrium model behind one concrete type, picked by [`ModelKind`].

use super::pcc::{PccModel, PccOptions, PccRoot};
use super::rod::{InteractionModel, RodModel, RodOptions, RodState};
use super::{Controls, Equilibrium, Event, FrameDetail, MagnetPose, ModelKind, PathModel, SourcePath};
use crate::magnetics::FieldSource;
use crate::robot::Robot;
use crate::{Error, Result};
use nalgebra::Vector3;

/// The options of every model; [`Model::new`] takes the ones of the kind it builds.
///
/// The defaults are for drivers that cut their paths into small increments themselves (the
/// ramp, [`Follower`](super::Follower), scenarios): `pcc` tries each increment in one
/// continuation step (its adaptive halving still guards the branch) and draws its centreline
/// at 1 mm spacing; `rod` takes [`RodOptions::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    pcc: PccOptions,
    rod: RodOptions,
}

impl Default for ModelOptions {
    fn default() -> Self {
        let pcc = PccOptions::default()
            .with_steps(1.0, PccOptions::default().min_step())
            .and_then(|o| o.with_centerline_spacing_mm(1.0))
            .unwrap_or_default();
        ModelOptions { pcc, rod: RodOptions::default() }
    }
}

impl ModelOptions {
    /// These options with `pcc`'s.
    pub fn with_pcc(mut self, pcc: PccOptions) -> Self {
        self.pcc = pcc;
        self
    }

    /// These options with `rod`'s.
    pub fn with_rod(mut self, rod: RodOptions) -> Self {
        self.rod = rod;
        self
    }

    /// The module–module interaction of the models that have one (`rod`): point dipoles or
    /// the exact ring fields (a scenario's `interaction` key).
    pub fn with_interaction_model(mut self, interaction: InteractionModel) -> Self {
        self.rod = self.rod.with_interaction_model(interaction);
        self
    }

    /// The `pcc` options.
    pub fn pcc(&self) -> &PccOptions {
        &self.pcc
    }

    /// The `rod` options.
    pub fn rod(&self) -> &RodOptions {
        &self.rod
    }
}

/// An equilibrium model of one robot, whichever kind.
#[derive(Debug, Clone)]
#[non_exhaustive]
// One model per robot, built once and held for a whole run: its size does not matter, and
// boxing the rod would add an indirection to every solve.
#[allow(clippy::large_enum_variant)]
pub enum Model {
    /// The paper's piecewise constant curvature model.
    Pcc(PccModel),
    /// The discretised Kirchhoff rod.
    Rod(RodModel),
}

/// A state of a [`Model`] (the warm start of its next solve).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum ModelState {
    /// A `pcc` root.
    Pcc(PccRoot),
    /// A `rod` state.
    Rod(RodState),
}

impl Model {
    /// The model of `kind` for `robot`, with that kind's options from `options`.
    pub fn new(kind: ModelKind, robot: &Robot, options: &ModelOptions) -> Result<Model> {
        Ok(match kind {
            ModelKind::Pcc => Model::Pcc(PccModel::new(robot, options.pcc)?),
            ModelKind::Rod => Model::Rod(RodModel::new(robot, options.rod)?),
        })
    }

    /// Which kind of model this is.
    pub fn kind(&self) -> ModelKind {
        match self {
            Model::Pcc(_) => ModelKind::Pcc,
            Model::Rod(_) => ModelKind::Rod,
        }
    }
}

fn mismatch(model: &str, state: &ModelState) -> Error {
    let of = match state {
        ModelState::Pcc(_) => "pcc",
        ModelState::Rod(_) => "rod",
    };
    Error::Invalid { message: format!("a state of the {of} model was given to the {model} model") }
}

/// Runs `$body` with the concrete model `$m` and its state `$s`; a state of another model
/// is an error.
macro_rules! with_state {
    ($self:expr, $state:expr, |$m:ident, $s:ident| $body:expr) => {
        match ($self, $state) {
            (Model::Pcc($m), ModelState::Pcc($s)) => $body,
            (Model::Rod($m), ModelState::Rod($s)) => $body,
            (model, state) => Err(mismatch(model.name(), state)),
        }
    };
}

impl PathModel for Model {
    type State = ModelState;

    fn name(&self) -> &'static str {
        match self {
            Model::Pcc(m) => m.name(),
            Model::Rod(m) => m.name(),
        }
    }

    fn robot(&self) -> &Robot {
        match self {
            Model::Pcc(m) => PathModel::robot(m),
            Model::Rod(m) => PathModel::robot(m),
        }
    }

    fn straight(&self) -> ModelState {
        match self {
            Model::Pcc(m) => ModelState::Pcc(m.straight()),
            Model::Rod(m) => ModelState::Rod(m.straight()),
        }
    }

    fn follow(&self, state: &ModelState, path: &dyn Fn(f64) -> Controls) -> Result<(ModelState, Vec<Event>)> {
        match (self, state) {
            (Model::Pcc(m), ModelState::Pcc(s)) => m.follow(s, path).map(|(s, e)| (ModelState::Pcc(s), e)),
            (Model::Rod(m), ModelState::Rod(s)) => m.follow(s, path).map(|(s, e)| (ModelState::Rod(s), e)),
            (model, state) => Err(mismatch(model.name(), state)),
        }
    }

    fn follow_in(&self, state: &ModelState, path: &SourcePath) -> Result<(ModelState, Vec<Event>)> {
        match (self, state) {
            (Model::Pcc(m), ModelState::Pcc(s)) => m.follow_in(s, path).map(|(s, e)| (ModelState::Pcc(s), e)),
            (Model::Rod(m), ModelState::Rod(s)) => m.follow_in(s, path).map(|(s, e)| (ModelState::Rod(s), e)),
            (model, state) => Err(mismatch(model.name(), state)),
        }
    }

    fn report(&self, state: &ModelState, controls: &Controls) -> Result<Equilibrium> {
        with_state!(self, state, |m, s| m.report(s, controls))
    }

    fn frame_report(&self, state: &ModelState, controls: &Controls, detail: FrameDetail) -> Result<Equilibrium> {
        with_state!(self, state, |m, s| m.frame_report(s, controls, detail))
    }

    fn report_in(&self, state: &ModelState, controls: &Controls, source: &dyn FieldSource) -> Result<Equilibrium> {
        with_state!(self, state, |m, s| m.report_in(s, controls, source))
    }

    fn magnets(&self, state: &ModelState, controls: &Controls) -> Result<Vec<MagnetPose>> {
        with_state!(self, state, |m, s| m.magnets(s, controls))
    }

    fn field_at_magnet(&self, state: &ModelState, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        with_state!(self, state, |m, s| m.field_at_magnet(s, controls, module))
    }

    fn magnet_torque(&self, state: &ModelState, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        with_state!(self, state, |m, s| m.magnet_torque(s, controls, module))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_of_another_model_is_refused() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let pcc = Model::new(ModelKind::Pcc, &robot, &ModelOptions::default()).unwrap();
        let rod = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
        let c = Controls::new(&robot).field_mt_deg(4.0, 90.0);
        let e = pcc.report(&rod.straight(), &c).unwrap_err();
        assert!(e.to_string().contains("rod model was given to the pcc model"), "{e}");
        assert!(rod.follow(&pcc.straight(), &|_| c.clone()).is_err());
        assert_eq!((pcc.kind(), rod.kind(), rod.name()), (ModelKind::Pcc, ModelKind::Rod, "rod"));
    }
}
