//! One model and its present state behind an object-safe interface, so that a follower can
//! hold either model ([`PathModel`] has an associated state type).

use rmcr::models::pcc::PccModel;
use rmcr::models::rod::{InteractionModel, RodModel, RodOptions};
use rmcr::models::{Equilibrium, Event, ModelKind, ModelOptions, PathModel};
use rmcr::robot::Robot;
use rmcr::{Error, Result};
use std::any::Any;
use std::sync::Arc;

use super::Controls;

/// An equilibrium model of one robot, ready to be followed.
pub enum Model {
    /// The paper's PCC model, with the options path drivers use (boxed, as the rod: both are large).
    Pcc(Box<PccModel>),
    /// The discretised rod with magnet interaction and contact (boxed: it is large).
    Rod(Box<RodModel>),
}

impl Model {
    /// Model `kind` of `robot`, with the options scenarios use (`rmcr simulate`).
    pub fn new(kind: ModelKind, robot: &Robot) -> Result<Model> {
        Self::with_interaction(kind, robot, InteractionModel::Dipole)
    }

    /// As [`Model::new`], with the rod's module–module interaction model (a scenario's
    /// `interaction`); pcc has no interaction and refuses anything but the default.
    pub fn with_interaction(kind: ModelKind, robot: &Robot, interaction: InteractionModel) -> Result<Model> {
        match kind {
            ModelKind::Pcc if interaction == InteractionModel::Dipole => {
                // The library's path-driver options: drivers cut paths into small increments.
                let options = *ModelOptions::default().pcc();
                Ok(Model::Pcc(Box::new(PccModel::new(robot, options)?)))
            }
            ModelKind::Pcc => {
                Err(Error::Invalid { message: "the pcc model has no magnet–magnet interaction to choose".into() })
            }
            ModelKind::Rod => Ok(Model::Rod(Box::new(RodModel::new(
                robot,
                RodOptions::default().with_interaction_model(interaction),
            )?))),
            other => Err(Error::Invalid { message: format!("the {} model cannot be followed here", other.name()) }),
        }
    }

    pub(super) fn into_engine(self) -> Box<dyn Engine> {
        match self {
            Model::Pcc(model) => {
                let model = *model;
                let state = model.straight();
                Box::new(Typed { kind: ModelKind::Pcc, model, state })
            }
            Model::Rod(model) => {
                let model = *model;
                let state = model.straight();
                Box::new(Typed { kind: ModelKind::Rod, model, state })
            }
        }
    }
}

/// A saved model state (opaque).
pub(super) type SavedState = Arc<dyn Any + Send + Sync>;

/// What a follower asks of its model.
pub(super) trait Engine: Send {
    fn kind(&self) -> ModelKind;
    /// Back to the unloaded straight robot.
    fn reset(&mut self);
    /// Follows `path` (the model's controls at s ∈ [0, 1]) from the present state; on error
    /// the state is unchanged.
    fn follow(&mut self, path: &dyn Fn(f64) -> rmcr::models::Controls) -> Result<Vec<Event>>;
    /// The light report of the state a path has just ended at `c`.
    fn frame(&self, c: &rmcr::models::Controls) -> Result<Equilibrium>;
    /// The full report at `c` (with the Hessian's smallest eigenvalue).
    fn report(&self, c: &Controls) -> Result<Equilibrium>;
    fn save(&self) -> SavedState;
    fn restore(&mut self, saved: &SavedState) -> Result<()>;
}

struct Typed<M: PathModel> {
    kind: ModelKind,
    model: M,
    state: M::State,
}

impl<M> Engine for Typed<M>
where
    M: PathModel + Send,
    M::State: 'static,
{
    fn kind(&self) -> ModelKind {
        self.kind
    }

    fn reset(&mut self) {
        self.state = self.model.straight();
    }

    fn follow(&mut self, path: &dyn Fn(f64) -> rmcr::models::Controls) -> Result<Vec<Event>> {
        let (next, events) = self.model.follow(&self.state, path)?;
        self.state = next;
        Ok(events)
    }

    fn frame(&self, c: &rmcr::models::Controls) -> Result<Equilibrium> {
        self.model.frame_report(&self.state, c)
    }

    fn report(&self, c: &Controls) -> Result<Equilibrium> {
        self.model.report(&self.state, &c.model_controls())
    }

    fn save(&self) -> SavedState {
        Arc::new(self.state.clone())
    }

    fn restore(&mut self, saved: &SavedState) -> Result<()> {
        match saved.downcast_ref::<M::State>() {
            Some(s) => {
                self.state = s.clone();
                Ok(())
            }
            None => Err(Error::Invalid {
                message: format!(
                    "a saved state of another model cannot be restored into the {} model",
                    self.kind.name()
                ),
            }),
        }
    }
}
