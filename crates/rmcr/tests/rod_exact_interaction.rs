//! `interaction = "exact"` in the rod model: the finite rings' exact energy and forces
//! (dipole Hessian) against the point-dipole interaction on the paper's robot.

use nalgebra::Vector2;
use rmcr::magnetics::UniformField;
use rmcr::models::rod::{InteractionModel, RodModel, RodOptions, solve_from_straight};
use rmcr::models::{Controls, Equilibrium, EventKind, PathModel};
use rmcr::robot::Robot;

fn options(m: InteractionModel) -> RodOptions {
    RodOptions::default().with_interaction_model(m)
}

#[test]
fn exact_and_dipole_agree_with_the_modules_41_mm_apart() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let field = UniformField { b: nalgebra::Vector3::new(0.0, 4e-3, 0.0) };
    let d = solve_from_straight(&robot, &field, &options(InteractionModel::Dipole)).unwrap();
    let e = solve_from_straight(&robot, &field, &options(InteractionModel::Exact)).unwrap();
    assert!(d.converged && e.converged && e.stable);
    let (ud, ue) = (d.energy_mj.unwrap().interaction, e.energy_mj.unwrap().interaction);
    // Coaxial rings 41 mm apart: the dipole energy is within a few 0.1 % of the exact one
    // (0.20 % when written; the force table gives −1.35 % already at 20 mm).
    assert!(ue < 0.0 && ((ud - ue) / ue).abs() < 5e-3 && ((ud - ue) / ue).abs() > 1e-4, "{ud} vs {ue}");
}

/// Step-1 of the paper's sequence: MRM-1 from psi 0 to −225° at 4 mT; the modules attach.
fn step1(m: InteractionModel) -> (Equilibrium, bool) {
    let model = RodModel::new(&Robot::builtin("paper-rmcr").unwrap(), options(m)).unwrap();
    let b = rmcr::nalgebra::Vector3::new(0.0, 4e-3, 0.0);
    let path = |s: f64| Controls::from_parts(b, vec![0.0, (-225.0 * s).to_radians()]);
    let (state, events) = model.follow(&model.straight(), &path).unwrap();
    (model.report(&state, &path(1.0)).unwrap(), events.iter().any(|e| e.kind == EventKind::Attach))
}

#[test]
fn exact_interaction_follows_the_attach_of_step_1() {
    let (d, da) = step1(InteractionModel::Dipole);
    let (e, ea) = step1(InteractionModel::Exact);
    // Convergence is judged on the exact gradient; the quasi-Newton Hessian only slows it.
    assert!(e.converged && e.stable && ea && da, "{} {}", e.residual, e.stable);
    let dist =
        |q: &Equilibrium| Vector2::from(q.modules[0].center_mm).metric_distance(&Vector2::from(q.modules[1].center_mm));
    assert!(dist(&e) < 10.0, "attached modules: {} mm apart", dist(&e));
    // Attached (centres ~8.5 mm apart) the two models differ by a few per cent in the
    // interaction energy, but the contact decides the shape: tips within 0.5 mm.
    let (ud, ue) = (d.energy_mj.unwrap().interaction, e.energy_mj.unwrap().interaction);
    let rel = ((ud - ue) / ue).abs();
    assert!(rel > 2e-3 && rel < 0.1, "{ud} vs {ue}: {rel}");
    let tip = Vector2::from(d.tip.position_mm).metric_distance(&Vector2::from(e.tip.position_mm));
    assert!(tip < 0.5, "{tip} mm");
}

#[test]
fn exact_interaction_needs_magnet_shapes() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/robots/paper-rmcr.toml"))
        .unwrap()
        .replace(
            "magnet = { outer_diameter_mm = 3.0, inner_diameter_mm = 1.0, height_mm = 3.3, remanence_t = 1.3 }",
            "moment_a_m2 = 0.0214",
        );
    let robot = rmcr::robot::file::from_toml_str(&text, "r.toml").unwrap();
    let e = RodModel::new(&robot, options(InteractionModel::Exact)).unwrap_err().to_string();
    assert!(e.contains("exact") && e.contains("magnet shape"), "{e}");
    assert!(RodModel::new(&robot, options(InteractionModel::Dipole)).is_ok());
    assert!(InteractionModel::from_name("exakt").unwrap_err().to_string().contains("dipole"));
}
