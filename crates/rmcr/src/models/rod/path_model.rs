//! The rod model behind the model-agnostic interface: [`PathModel`] (controls in, events and
//! reports out), converting the controls at this boundary for the solver.

use super::{PlanarControls, RodModel, RodOptions, RodState};
use crate::Result;
use crate::magnetics::{FieldSource, UniformField};
use crate::models::{Controls, Equilibrium, Event, FrameDetail, MagnetPose, PathModel, PlanarPath, SourcePath};
use crate::robot::Robot;
use nalgebra::Vector3;

impl PathModel for RodModel {
    type State = RodState;

    fn name(&self) -> &'static str {
        "rod"
    }

    fn robot(&self) -> &Robot {
        &self.robot
    }

    fn straight(&self) -> RodState {
        self.straight_state()
    }

    fn follow(&self, state: &RodState, path: &dyn Fn(f64) -> Controls) -> Result<(RodState, Vec<Event>)> {
        let planar = PlanarPath::new("rod", self.layout.modules.len());
        let result = self.follow_loads(state, &|s| {
            let c = path(s);
            (PlanarControls { b: planar.field(&c), psi: c.psi }, c.load_factor, None)
        });
        planar.finish(result)
    }

    fn follow_in(&self, state: &RodState, path: &SourcePath) -> Result<(RodState, Vec<Event>)> {
        let planar = PlanarPath::new("rod", self.layout.modules.len());
        let result = self.follow_loads(state, &|s| {
            let (c, src) = path(s);
            (PlanarControls { b: planar.field(&c), psi: c.psi }, c.load_factor, Some(src))
        });
        planar.finish(result)
    }

    fn report(&self, state: &RodState, controls: &Controls) -> Result<Equilibrium> {
        self.equilibrium(state, controls)
    }

    fn report_in(&self, state: &RodState, controls: &Controls, source: &dyn FieldSource) -> Result<Equilibrium> {
        self.equilibrium_in(state, controls, Some(source))
    }

    fn frame_report(&self, state: &RodState, controls: &Controls, detail: FrameDetail) -> Result<Equilibrium> {
        let (here, factor) = self.planar(controls)?;
        let mut eq = match &state.solved_at {
            Some((c, f)) if *c == here && *f == factor => self.light_equilibrium(state, controls)?,
            _ => self.equilibrium(state, controls)?,
        };
        if !detail.centerline {
            eq.centerline_mm = Vec::new();
        }
        Ok(eq)
    }

    fn magnets(&self, state: &RodState, controls: &Controls) -> Result<Vec<MagnetPose>> {
        self.magnet_poses(state, controls)
    }

    fn field_at_magnet(&self, state: &RodState, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        self.magnet_field(state, controls, module)
    }

    fn magnet_torque(&self, state: &RodState, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        self.torque_on_magnet(state, controls, module)
    }
}

/// The equilibrium reached by ramping every load (field, interaction, gravity, dead loads)
/// up from zero at the robot's own psi values, starting from the straight robot
/// (`rmcr solve`), with the events met on the ramp: a thin wrapper of
/// [`crate::models::solve`] for this model.
pub fn solve_from_straight(robot: &Robot, field: &UniformField, options: &RodOptions) -> Result<Equilibrium> {
    let model = RodModel::new(robot, *options)?;
    crate::models::solve(&model, &Controls::new(robot).field(field.b))
}
