//! [`Model`]: every equilibrium model behind one concrete type, picked by [`ModelKind`].

use super::pcc::{PccModel, PccOptions, PccRoot};
use super::rod::{InteractionModel, RodModel, RodOptions, RodState};
use super::rod3d::{Event3, Rod3dEquilibrium, Rod3dModel, Rod3dOptions, Rod3dState};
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
/// at 1 mm spacing; `rod` takes [`RodOptions::default`], `rod3d` [`Rod3dOptions::default`].
/// The interaction model is the `rod` options' for both rods: `rod3d` offers point dipoles
/// only and refuses the exact ring interaction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    pcc: PccOptions,
    rod: RodOptions,
    rod3d: Rod3dOptions,
}

impl Default for ModelOptions {
    fn default() -> Self {
        let pcc = PccOptions::default()
            .with_steps(1.0, PccOptions::default().min_step())
            .and_then(|o| o.with_centerline_spacing_mm(1.0))
            .unwrap_or_default();
        ModelOptions { pcc, rod: RodOptions::default(), rod3d: Rod3dOptions::default() }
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

    /// These options with `rod3d`'s.
    pub fn with_rod3d(mut self, rod3d: Rod3dOptions) -> Self {
        self.rod3d = rod3d;
        self
    }

    /// The module–module interaction of the models that have one (`rod`, `rod3d`): point dipoles or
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

    /// The `rod3d` options.
    pub fn rod3d(&self) -> &Rod3dOptions {
        &self.rod3d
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
    /// The Kirchhoff rod in 3D.
    Rod3d(Rod3dModel),
}

/// A state of a [`Model`] (the warm start of its next solve).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum ModelState {
    /// A `pcc` root.
    Pcc(PccRoot),
    /// A `rod` state.
    Rod(RodState),
    /// A `rod3d` state.
    Rod3d(Rod3dState),
}

impl Model {
    /// The model of `kind` for `robot`, with that kind's options from `options`.
    pub fn new(kind: ModelKind, robot: &Robot, options: &ModelOptions) -> Result<Model> {
        Ok(match kind {
            ModelKind::Pcc => Model::Pcc(PccModel::new(robot, options.pcc)?),
            ModelKind::Rod => Model::Rod(RodModel::new(robot, options.rod)?),
            ModelKind::Rod3d => {
                if options.rod.interaction_model() != InteractionModel::Dipole {
                    return Err(Error::Invalid {
                        message: "the rod3d model takes point-dipole interaction only; the exact ring interaction \
                                  (interaction = \"exact\") is offered by the rod model"
                            .into(),
                    });
                }
                Model::Rod3d(Rod3dModel::new(robot, options.rod3d)?)
            }
        })
    }

    /// Which kind of model this is.
    pub fn kind(&self) -> ModelKind {
        match self {
            Model::Pcc(_) => ModelKind::Pcc,
            Model::Rod(_) => ModelKind::Rod,
            Model::Rod3d(_) => ModelKind::Rod3d,
        }
    }

    /// The 3D report of a `rod3d` state at `controls` ([`Rod3dModel::report3_of`]); the
    /// planar models have none ([`Error::Invalid`]). [`PathModel::report`] of a `rod3d`
    /// model is this report projected on x–y.
    pub fn report3(&self, state: &ModelState, controls: &Controls) -> Result<Rod3dEquilibrium> {
        match (self, state) {
            (Model::Rod3d(m), ModelState::Rod3d(s)) => m.report3_of(s, controls, None),
            (Model::Rod3d(_), state) => Err(mismatch("rod3d", state)),
            (model, _) => Err(not_3d(model.name())),
        }
    }

    /// The one ramp from the straight robot of a `rod3d` model
    /// ([`Rod3dModel::ramp3_from_straight`]: the state of
    /// [`ramp_from_straight`](super::ramp_from_straight)) with its 3D events; the planar
    /// models have none ([`Error::Invalid`]).
    pub fn ramp3_from_straight(&self, controls: &Controls) -> Result<(ModelState, Vec<Event3>)> {
        match self {
            Model::Rod3d(m) => m.ramp3_from_straight(controls).map(|(s, e)| (ModelState::Rod3d(s), e)),
            model => Err(not_3d(model.name())),
        }
    }
}

fn not_3d(model: &str) -> Error {
    Error::Invalid { message: format!("the {model} model is planar and has no 3D report; use the rod3d model") }
}

fn mismatch(model: &str, state: &ModelState) -> Error {
    let of = match state {
        ModelState::Pcc(_) => "pcc",
        ModelState::Rod(_) => "rod",
        ModelState::Rod3d(_) => "rod3d",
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
            (Model::Rod3d($m), ModelState::Rod3d($s)) => $body,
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
            Model::Rod3d(m) => PathModel::name(m),
        }
    }

    fn robot(&self) -> &Robot {
        match self {
            Model::Pcc(m) => PathModel::robot(m),
            Model::Rod(m) => PathModel::robot(m),
            Model::Rod3d(m) => PathModel::robot(m),
        }
    }

    fn straight(&self) -> ModelState {
        match self {
            Model::Pcc(m) => ModelState::Pcc(m.straight()),
            Model::Rod(m) => ModelState::Rod(m.straight()),
            Model::Rod3d(m) => ModelState::Rod3d(m.straight()),
        }
    }

    fn follow(&self, state: &ModelState, path: &dyn Fn(f64) -> Controls) -> Result<(ModelState, Vec<Event>)> {
        match (self, state) {
            (Model::Pcc(m), ModelState::Pcc(s)) => m.follow(s, path).map(|(s, e)| (ModelState::Pcc(s), e)),
            (Model::Rod(m), ModelState::Rod(s)) => m.follow(s, path).map(|(s, e)| (ModelState::Rod(s), e)),
            (Model::Rod3d(m), ModelState::Rod3d(s)) => {
                PathModel::follow(m, s, path).map(|(s, e)| (ModelState::Rod3d(s), e))
            }
            (model, state) => Err(mismatch(model.name(), state)),
        }
    }

    fn follow_in(&self, state: &ModelState, path: &SourcePath) -> Result<(ModelState, Vec<Event>)> {
        match (self, state) {
            (Model::Pcc(m), ModelState::Pcc(s)) => m.follow_in(s, path).map(|(s, e)| (ModelState::Pcc(s), e)),
            (Model::Rod(m), ModelState::Rod(s)) => m.follow_in(s, path).map(|(s, e)| (ModelState::Rod(s), e)),
            (Model::Rod3d(m), ModelState::Rod3d(s)) => m.follow_in(s, path).map(|(s, e)| (ModelState::Rod3d(s), e)),
            (model, state) => Err(mismatch(model.name(), state)),
        }
    }

    fn report(&self, state: &ModelState, controls: &Controls) -> Result<Equilibrium> {
        with_state!(self, state, |m, s| m.report(s, controls))
    }

    fn snap_fold(&self, state: &ModelState, from: &Controls, to: &Controls) -> Option<crate::branches::SnapFold> {
        // auxiliary: a fold not located leaves the snap without one
        crate::branches::snap_fold(self, state, from, to).ok().flatten()
    }

    fn frame_report(&self, state: &ModelState, controls: &Controls, detail: FrameDetail) -> Result<Equilibrium> {
        with_state!(self, state, |m, s| m.frame_report(s, controls, detail))
    }

    fn frame_reports(
        &self,
        state: &ModelState,
        controls: &Controls,
        detail: FrameDetail,
        source: Option<&dyn FieldSource>,
    ) -> Result<(Equilibrium, Option<super::rod3d::Frame3>)> {
        match (self, state) {
            (Model::Rod3d(m), ModelState::Rod3d(s)) => m.frame_reports(s, controls, detail, source),
            _ => super::planar_frame_reports(self, state, controls, detail, source),
        }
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

    #[test]
    fn rod3d_is_a_model_kind_with_a_3d_report_and_a_serialisable_state() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let model = Model::new(ModelKind::from_name("rod3d").unwrap(), &robot, &ModelOptions::default()).unwrap();
        assert_eq!((model.kind(), model.name()), (ModelKind::Rod3d, "rod3d"));
        let c = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -90.0).unwrap();
        // the 3D ramp reaches the state of the one ramp, and its planar view is the report
        let (state, events3) = model.ramp3_from_straight(&c).unwrap();
        let (same, events) = super::super::ramp_from_straight(&model, &c).unwrap();
        assert_eq!(state, same);
        assert_eq!(events3.len(), events.len());
        let eq3 = model.report3(&state, &c).unwrap();
        let eq = model.report(&state, &c).unwrap();
        assert!(eq3.converged && eq3.stable && eq.converged && eq.stable);
        for k in 0..2 {
            assert_eq!(eq3.tip.position_mm[k], eq.tip.position_mm[k]);
        }
        assert_eq!(eq3.tip.position_mm[2], 0.0);
        // states of other models and planar models' 3D reports are refused
        let rod = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
        let e = model.report(&rod.straight(), &c).unwrap_err();
        assert!(e.to_string().contains("rod model was given to the rod3d model"), "{e}");
        let e = model.report3(&rod.straight(), &c).unwrap_err();
        assert!(e.to_string().contains("rod model was given to the rod3d model"), "{e}");
        let e = rod.report3(&rod.straight(), &c).unwrap_err();
        assert!(e.to_string().contains("the rod model is planar and has no 3D report"), "{e}");
        assert!(rod.ramp3_from_straight(&c).is_err());
        // the state round-trips through JSON (caches dropped) and solves again to itself
        let text = serde_json::to_string(&state).unwrap();
        let back: ModelState = serde_json::from_str(&text).unwrap();
        let (ModelState::Rod3d(a), ModelState::Rod3d(b)) = (&state, &back) else { panic!("{text}") };
        for (p, q) in a.rotations.iter().zip(&b.rotations) {
            assert!(p.angle_to(q) < 1e-15, "{p} {q}");
        }
        assert_eq!((a.attached.clone(), a.stable), (b.attached.clone(), b.stable));
        let again = model.report(&back, &c).unwrap();
        assert!((again.tip.angle_deg - eq.tip.angle_deg).abs() < 1e-12);
        let bad = text.replacen("[[", "[[0.0,0.0,0.0,0.0],[", 1);
        let e = serde_json::from_str::<ModelState>(&bad).unwrap_err().to_string();
        assert!(e.contains("rotation 0 is not a quaternion of finite non-zero length"), "{e}");
        // the exact ring interaction is the rod's only
        let exact = ModelOptions::default().with_interaction_model(InteractionModel::Exact);
        let e = Model::new(ModelKind::Rod3d, &robot, &exact).unwrap_err();
        assert!(e.to_string().contains("point-dipole interaction only"), "{e}");
    }
}
