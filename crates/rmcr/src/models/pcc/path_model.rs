//! The PCC model behind the model-agnostic interface: [`PathModel`] (controls in, events and
//! reports out) and the SI queries of the module magnets.

use super::chain::{Link, Load, arc_chord};
use super::{PathResult, PccModel, PccRoot};
use crate::Result;
use crate::models::{
    Controls, Equilibrium, Event, EventKind, FrameDetail, MagnetPose, PathModel, PlanarPath, no_module,
};
use crate::robot::Robot;
use nalgebra::{Vector2, Vector3};

impl PccModel {
    /// Follows the equilibrium `start` (valid at `path(0)`) to `path(1)` and returns the
    /// roots and jumps ([`PathModel::follow`] gives the events instead). The controls' load
    /// factor scales the dead moments.
    pub fn follow_roots(&self, start: PccRoot, path: &dyn Fn(f64) -> Controls) -> Result<PathResult> {
        let planar = PlanarPath::new("pcc", self.chain.n_modules);
        let result = self.follow_load(start, |s| {
            let c = path(s);
            (planar.field(&c), c.psi, c.load_factor)
        });
        planar.finish(result)
    }

    /// The loads of `c` (checked: in-plane field, one psi per module).
    fn load<'a>(&self, c: &'a Controls) -> Result<Load<'a>> {
        Ok(Load { b: c.planar_field("pcc", self.chain.n_modules)?, psi: &c.psi, dead: c.load_factor })
    }

    /// Centre (m) and axis angle (rad) of every module, base to tip.
    fn module_poses(&self, root: &PccRoot, l: &Load) -> Vec<(Vector2<f64>, f64)> {
        // `moments[i]` is the moment carried by link i (unchanged along an arc).
        let (moments, angles) = self.chain.moments_and_angles(root.base_moment, l);
        let mut p = self.chain.base_position;
        let mut out = Vec::with_capacity(self.chain.n_modules);
        for ((link, m), &theta0) in self.chain.links.iter().zip(&moments).zip(&angles) {
            match *link {
                Link::Arc { ei, length, .. } => p += arc_chord(theta0, m / ei, length),
                Link::Rigid { length, .. } => {
                    let t = Vector2::new(theta0.cos(), theta0.sin());
                    out.push((p + t * (0.5 * length), theta0));
                    p += t * length;
                }
                Link::Torque { .. } => {}
            }
        }
        out
    }
}

impl PathModel for PccModel {
    type State = PccRoot;

    fn name(&self) -> &'static str {
        "pcc"
    }

    fn robot(&self) -> &Robot {
        &self.robot
    }

    fn straight(&self) -> PccRoot {
        PccRoot::STRAIGHT
    }

    fn follow(&self, state: &PccRoot, path: &dyn Fn(f64) -> Controls) -> Result<(PccRoot, Vec<Event>)> {
        let result = self.follow_roots(*state, path)?;
        let mut events = Vec::with_capacity(result.jumps.len());
        for j in &result.jumps {
            let (cb, ca) = (path(j.s_before), path(j.s_after));
            events.push(Event {
                kind: EventKind::Snap,
                at: j.s_after,
                tip_before: self.equilibrium_load(&j.before, &self.load(&cb)?).tip,
                tip_after: self.equilibrium_load(&j.after, &self.load(&ca)?).tip,
                module_distance_mm: None,
                modules: None,
            });
        }
        Ok((result.end, events))
    }

    fn report(&self, state: &PccRoot, controls: &Controls) -> Result<Equilibrium> {
        Ok(self.equilibrium_load(state, &self.load(controls)?))
    }

    /// The report without the Hessian's eigenvalue (the root's stability is the path's) and
    /// with the centreline only when asked for.
    fn frame_report(&self, state: &PccRoot, controls: &Controls, detail: FrameDetail) -> Result<Equilibrium> {
        Ok(self.report_load(state, &self.load(controls)?, detail, false))
    }

    fn magnets(&self, state: &PccRoot, controls: &Controls) -> Result<Vec<MagnetPose>> {
        let l = self.load(controls)?;
        let poses = self.module_poses(state, &l);
        Ok(self
            .robot
            .modules()
            .zip(poses)
            .zip(&controls.psi)
            .map(|((m, (c, axis)), psi)| {
                let phi = axis + psi;
                MagnetPose {
                    name: m.name.clone(),
                    position: Vector3::new(c.x, c.y, 0.0),
                    axis: Vector3::new(axis.cos(), axis.sin(), 0.0),
                    moment: Vector3::new(phi.cos(), phi.sin(), 0.0) * m.magnet.moment,
                }
            })
            .collect())
    }

    /// The applied field: the PCC model has no magnet–magnet interaction.
    fn field_at_magnet(&self, _state: &PccRoot, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        self.load(controls)?;
        if module >= self.chain.n_modules {
            return Err(no_module(module, self.chain.n_modules));
        }
        Ok(controls.b)
    }
}
