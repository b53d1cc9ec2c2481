//! The vessel phantom example (docs/rod3d.md, "The vessel example"): the paper's robot in a
//! curved vessel, its distal part bent into the curve by a field turning out of the robot's
//! plane. A library-level driver until scenarios take the rod3d model.

use super::{Controls3, Obstacle, Rod3dEquilibrium, Rod3dModel, Rod3dOptions};
use crate::Result;
use crate::robot::Robot;
use crate::units::{MM, MT};
use nalgebra::Vector3;

/// The phantom: a lumen of 6 mm radius around a centreline running along +y from
/// y = −5 mm to 60 mm, then bending toward +z on an arc of 50 mm radius through 90°
/// (centreline points every 2°).
pub fn vessel_phantom() -> Obstacle {
    let r = 50.0 * MM;
    let mut centreline = vec![Vector3::new(0.0, -5.0 * MM, 0.0), Vector3::new(0.0, 60.0 * MM, 0.0)];
    for k in 1..=45 {
        let b = (2.0 * k as f64).to_radians();
        centreline.push(Vector3::new(0.0, 60.0 * MM + r * b.sin(), r * (1.0 - b.cos())));
    }
    Obstacle::Vessel { name: "vessel".into(), centreline, radius: 6.0 * MM }
}

/// `paper-rmcr` in the phantom (base at the origin along +y, default options).
pub fn vessel_model() -> Result<Rod3dModel> {
    Rod3dModel::new(&Robot::builtin("paper-rmcr")?, Rod3dOptions::default())?.with_obstacles(vec![vessel_phantom()])
}

/// The field of frame `k` of `frames`: 4 mT turning in the y–z plane from +y to +z.
pub fn vessel_field(k: usize, frames: usize) -> Vector3<f64> {
    let a = 90f64.to_radians() * k as f64 / (frames - 1).max(1) as f64;
    Vector3::new(0.0, a.cos(), a.sin()) * 4.0 * MT
}

/// Follows the reach in `frames` frames (≥ 2): the field ramped up along +y from the
/// straight robot, then turned toward +z; one report per frame, each with the events met
/// since the previous one.
pub fn reach_into_vessel(model: &Rod3dModel, frames: usize) -> Result<Vec<Rod3dEquilibrium>> {
    let frames = frames.max(2);
    let psi = vec![0.0; model.layout.modules.len()];
    let b0 = vessel_field(0, frames);
    let (mut state, events) = model.follow3(&model.straight(), &|s| Controls3 { b: b0 * s, psi: psi.clone() })?;
    let mut out = Vec::with_capacity(frames);
    let mut eq = model.report3(&state, &Controls3 { b: b0, psi: psi.clone() })?;
    eq.events = events;
    out.push(eq);
    for k in 1..frames {
        let (a, b) = (vessel_field(k - 1, frames), vessel_field(k, frames));
        let path = |s: f64| Controls3 { b: (a * (1.0 - s) + b * s).normalize() * 4.0 * MT, psi: psi.clone() };
        let (next, events) = model.follow3(&state, &path)?;
        state = next;
        let mut eq = model.report3(&state, &path(1.0))?;
        eq.events = events;
        out.push(eq);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The robot reaches into the curve, touches the wall, never enters it, and every frame
    /// is a converged, stable equilibrium.
    #[test]
    fn the_paper_robot_reaches_into_the_vessel_without_entering_its_wall() {
        let model = vessel_model().unwrap();
        let frames = reach_into_vessel(&model, 10).unwrap();
        for eq in &frames {
            assert!(eq.converged, "residual {}", eq.residual);
            for c in &eq.obstacle_contacts {
                assert!(c.gap_mm > 0.0, "{c:?}");
            }
        }
        let last = frames.last().unwrap();
        assert!(last.tip.position_mm[2] > 5.0, "bent toward +z: {:?}", last.tip);
        assert!(frames.iter().any(|f| !f.obstacle_contacts.is_empty()), "the wall is touched");
        assert!(frames.iter().flat_map(|f| &f.events).any(|e| e.kind == super::super::Event3Kind::Touch));
    }
}
