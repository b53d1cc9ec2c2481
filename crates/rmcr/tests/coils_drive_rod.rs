//! The coil system plugs into the rod model as a background `FieldSource`: paper-rmcr bent
//! by reprogramming MRM-1 in the coils' real (slightly non-uniform) 4 mT field lands close
//! to where the ideal uniform field puts it, and a `UniformField` background reproduces the
//! uniform-field controls exactly.

use nalgebra::{Vector2, Vector3};
use rmcr::magnetics::{FieldSource, SourceSet, UniformField};
use rmcr::models::rod::{RodModel, RodOptions};
use rmcr::models::{Controls, Equilibrium, PathModel};
use rmcr::robot::Robot;
use std::sync::Arc;

/// Follows MRM-1's psi from 0 to −90° (MRM-2 stays at 0) with uniform controls `b` and the
/// model's background, from the straight robot.
fn bend(model: &RodModel, b: Vector2<f64>) -> Equilibrium {
    let path = |s: f64| Controls::from_parts(Vector3::new(b.x, b.y, 0.0), vec![0.0, -90f64.to_radians() * s]);
    let (state, _) = model.follow(&model.straight(), &path).expect("path followed");
    model.report(&state, &path(1.0)).expect("report")
}

#[test]
fn paper_hcs_drives_the_rod_model_like_its_ideal_field() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let opts = RodOptions::default();
    let b = Vector2::new(0.0, 4e-3);
    let ideal = bend(&RodModel::new(&robot, opts).unwrap(), b);

    let uniform_bg = RodModel::new(&robot, opts)
        .unwrap()
        .with_background(Arc::new(UniformField { b: Vector3::new(0.0, 4e-3, 0.0) }));
    let same = bend(&uniform_bg, Vector2::zeros());
    let d = |a: &Equilibrium, c: &Equilibrium| {
        Vector2::from(a.tip.position_mm).metric_distance(&Vector2::from(c.tip.position_mm))
    };
    assert!(d(&ideal, &same) < 1e-6, "uniform background vs uniform controls: {} mm", d(&ideal, &same));

    // paper-hcs with its workspace centre at the middle of the 78 mm robot.
    let text = "[[sources]]\nkind = \"helmholtz-system\"\nradius_mm = [150, 170, 190]\nturns = [300, 340, 380]\n\
                max_current_a = [5, 5, 5]\nfield_mt = [0, 4, 0]\nposition_mm = [0, 39, 0]\n";
    let coils = SourceSet::from_toml_str(text, "hcs.toml").unwrap();
    assert!(!coils.is_uniform());
    let real = bend(&RodModel::new(&robot, opts).unwrap().with_background(Arc::new(coils)), Vector2::zeros());
    assert!(real.converged && ideal.converged);
    let dist = d(&ideal, &real);
    // 0.04 mm and 0.05° when written: the coils' field is within ~1 % over the robot.
    assert!(dist > 1e-6 && dist < 0.2, "tip moved {dist} mm between the ideal and the real coil field");
    assert!((ideal.tip.angle_deg - real.tip.angle_deg).abs() < 0.5);
}
