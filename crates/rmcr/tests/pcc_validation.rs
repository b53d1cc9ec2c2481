//! The PCC model against the end-moment and tip-magnet closed forms (docs/validation.md), and its invariants: moment balance
//! at every module, exact shooting derivatives, stability.

use approx::assert_relative_eq;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use rmcr::magnetics::UniformField;
use rmcr::models::pcc::{self, PccModel, PccOptions};
use rmcr::models::{Controls, PathModel};
use rmcr::robot::{Magnet, Material, Module, Part, Robot, Segment, file};
use std::f64::consts::PI;

/// One solid segment, E = 1 MPa, 2 mm diameter, with an optional tip moment (N·mm).
fn cantilever(length_mm: f64, tip_moment_n_mm: f64) -> Robot {
    let text = format!(
        r#"
name = "cantilever"
[[parts]]
kind = "segment"
name = "rod"
length_mm = {length_mm}
outer_diameter_mm = 2.0
youngs_modulus_mpa = 1.0
[[loads]]
at = "tip"
moment_mn_mm = {tip_moment_n_mm}
"#
    );
    file::from_toml_str(&text, "<test>").unwrap()
}

fn ei_cantilever() -> f64 {
    1e6 * PI / 64.0 * (2e-3f64).powi(4)
}

#[test]
fn case1_end_moment_makes_an_arc_and_closes_a_circle() {
    let l = 0.04;
    let ei = ei_cantilever();
    // half circle: M = π EI / L, tip angle 90° + 180°, tip at (−2L/π, 0)
    let m = PI * ei / l;
    let eq = pcc::solve_from_straight(
        &cantilever(40.0, m * 1e3),
        &UniformField::from_mt_deg(0.0, 0.0),
        &PccOptions::default(),
    )
    .unwrap();
    assert!(eq.converged && eq.stable);
    assert_relative_eq!(eq.tip.angle_deg, 270.0, epsilon = 1e-9);
    assert_relative_eq!(eq.tip.position_mm[0], -2.0 * 40.0 / PI, epsilon = 1e-9);
    assert_relative_eq!(eq.tip.position_mm[1], 0.0, epsilon = 1e-9);
    assert_relative_eq!(eq.segments[0].curvature_per_mm, m / ei * 1e-3, max_relative = 1e-12);
    // full circle at M = 2π EI / L: the tip is back at the base
    let m = 2.0 * PI * ei / l;
    let eq = pcc::solve_from_straight(
        &cantilever(40.0, m * 1e3),
        &UniformField::from_mt_deg(0.0, 0.0),
        &PccOptions::default(),
    )
    .unwrap();
    assert_relative_eq!(eq.tip.angle_deg, 450.0, epsilon = 1e-9);
    assert!(eq.tip.position_mm[0].abs() < 1e-9 && eq.tip.position_mm[1].abs() < 1e-9, "{:?}", eq.tip);
}

/// A segment with a (practically) point magnet at its tip.
fn tip_magnet_robot(length: f64, moment: f64) -> Robot {
    Robot {
        name: "tip-magnet".into(),
        base: Default::default(),
        parts: vec![
            Part::Segment(Segment {
                name: "rod".into(),
                length,
                outer_diameter: 2e-3,
                inner_diameter: 0.0,
                material: Material { name: "E1".into(), youngs_modulus: 1e6, density: 1000.0, poisson_ratio: None },
                magnetization: None,
            }),
            Part::Module(Module {
                name: "tip".into(),
                length: 1e-8,
                diameter: 1e-3,
                mass: 0.0,
                reprogrammable: true,
                psi: 0.0,
                magnet: Magnet { moment, geometry: None },
                reprogramming_axis: None,
                psi_range: None,
            }),
        ],
        loads: vec![],
    }
}

#[test]
fn case2_tip_magnet_in_a_uniform_field() {
    // k = mBL/EI = 1 with the field at 90° to the base tangent (base at 90°, field at 180°).
    let l = 0.05;
    let m = 0.01;
    let b = ei_cantilever() / (m * l);
    let robot = tip_magnet_robot(l, m);
    let field = UniformField { b: nalgebra::Vector3::new(-b, 0.0, 0.0) };
    let eq = pcc::solve_from_straight(&robot, &field, &PccOptions::default()).unwrap();
    assert!(eq.converged && eq.stable);
    let theta = (eq.tip.angle_deg - 90.0).to_radians();
    assert_relative_eq!(theta, 0.7390851, epsilon = 1e-6);
    // along the base tangent (+y) and toward the field (−x)
    assert_relative_eq!(eq.tip.position_mm[1] / 50.0, 0.91141, epsilon = 1e-5);
    assert_relative_eq!(-eq.tip.position_mm[0] / 50.0, 0.35302, epsilon = 1e-5);
}

#[test]
fn antiparallel_field_buckles_continuously_onto_the_stable_branch() {
    // Field against the moment: straight is an equilibrium but unstable for k > 1; the
    // bent branch solves θ = k sin θ (at k = 2, θ = 1.895494 rad). The bifurcation at
    // k = 1 is supercritical — the bent branch grows continuously out of the straight one —
    // so the path must leave the unstable straight state, yet record no snap.
    let l = 0.05;
    let m = 0.01;
    let b = 2.0 * ei_cantilever() / (m * l);
    let robot = tip_magnet_robot(l, m);
    let model = PccModel::new(&robot, PccOptions::default()).unwrap();
    let psi = vec![0.0];
    let field = Vector3::new(0.0, -b, 0.0);
    let (end, events) =
        PathModel::follow(&model, &model.straight(), &|s| Controls::from_parts(field * s, psi.clone())).unwrap();
    assert!(end.stable);
    let eq = model.report(&end, &Controls::from_parts(field, psi.clone())).unwrap();
    let theta = (eq.tip.angle_deg - 90.0).to_radians().abs();
    assert_relative_eq!(theta, 1.895494, epsilon = 1e-5);
    assert!(events.is_empty(), "a supercritical bifurcation is not a snap: {events:?}");
}

#[test]
fn paper_rmcr_default_solve_is_converged_and_stable() {
    let robot = Robot::builtin("paper-rmcr").unwrap().with_psi_deg("MRM-1", -90.0).unwrap();
    let eq = pcc::solve_from_straight(&robot, &UniformField::from_mt_deg(4.0, 90.0), &PccOptions::default()).unwrap();
    assert!(eq.converged && eq.stable);
    assert_eq!(eq.modules.len(), 2);
    assert_eq!(eq.segments.len(), 3);
    // the tip segment carries no moment: its curvature vanishes
    assert!(eq.segments[2].curvature_per_mm.abs() < 1e-12);
    // polyline starts at the base and ends at the tip
    assert_eq!(eq.centerline_mm[0], [0.0, 0.0]);
    assert_eq!(*eq.centerline_mm.last().unwrap(), eq.tip.position_mm);
}

/// Random chains of 1–4 modules between segments of random stiffness and length.
fn arb_robot() -> impl Strategy<Value = (Robot, Vec<f64>, f64, f64)> {
    let part = (2.0..40.0f64, 0.05..2.0f64, 5.0..20.0f64, 0.005..0.03f64, -360.0..360.0f64);
    (prop::collection::vec(part, 1..=4), 0.0..8.0f64, -180.0..180.0f64, any::<bool>()).prop_map(
        |(mods, b_mt, b_deg, tip_module)| {
            let mut parts = Vec::new();
            let mut psi = Vec::new();
            for (i, (seg_mm, e_mpa, mod_mm, moment, psi_deg)) in mods.iter().enumerate() {
                parts.push(Part::Segment(Segment {
                    name: format!("S{i}"),
                    length: seg_mm * 1e-3,
                    outer_diameter: 3e-3,
                    inner_diameter: 1.5e-3,
                    material: Material {
                        name: "x".into(),
                        youngs_modulus: e_mpa * 1e6,
                        density: 1000.0,
                        poisson_ratio: None,
                    },
                    magnetization: None,
                }));
                parts.push(Part::Module(Module {
                    name: format!("M{i}"),
                    length: mod_mm * 1e-3,
                    diameter: 6e-3,
                    mass: 0.0,
                    reprogrammable: true,
                    psi: psi_deg.to_radians(),
                    magnet: Magnet { moment: *moment, geometry: None },
                    reprogramming_axis: None,
                    psi_range: None,
                }));
                psi.push(psi_deg.to_radians());
            }
            if !tip_module {
                parts.push(Part::Segment(Segment {
                    name: "tip".into(),
                    length: 0.01,
                    outer_diameter: 3e-3,
                    inner_diameter: 1.5e-3,
                    material: Material::dragon_skin_30(),
                    magnetization: None,
                }));
            }
            (Robot { name: "random".into(), base: Default::default(), parts, loads: vec![] }, psi, b_mt, b_deg)
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn converged_solutions_balance_moments_at_every_module((robot, psi, b_mt, b_deg) in arb_robot()) {
        let field = UniformField::from_mt_deg(b_mt, b_deg);
        let eq = pcc::solve_from_straight(&robot, &field, &PccOptions::default()).unwrap();
        prop_assert!(eq.converged);
        let model = PccModel::new(&robot, PccOptions::default()).unwrap();
        let b = pcc::planar(&field);
        // Re-derive the root from the reported first-segment curvature, then check the
        // balance τ_j = M⁻ − M⁺ at each module and M = 0 at the tip.
        let Part::Segment(first) = &robot.parts[0] else { unreachable!() };
        let m0 = eq.segments[0].curvature_per_mm * 1e3 * first.bending_stiffness();
        let root = model.newton(&b, &psi, m0).unwrap();
        prop_assert!((root.base_moment - m0).abs() <= 1e-9 * model.load_scale(&b).max(1e-30));
        let scale = model.load_scale(&b);
        for r in model.moment_balance(&root, &b, &psi) {
            prop_assert!(r.abs() <= 1e-9 * scale.max(1e-300), "imbalance {r} vs scale {scale}");
        }
    }

    #[test]
    fn shooting_derivative_matches_finite_differences((robot, psi, b_mt, b_deg) in arb_robot(), frac in -1.0..1.0f64) {
        let model = PccModel::new(&robot, PccOptions::default()).unwrap();
        let b = pcc::planar(&UniformField::from_mt_deg(b_mt.max(0.5), b_deg));
        let m0 = frac * model.load_scale(&b);
        let h = 1e-7 * model.load_scale(&b);
        let (_, d) = model.shooting_residual(m0, &b, &psi).unwrap();
        let (rp, _) = model.shooting_residual(m0 + h, &b, &psi).unwrap();
        let (rm, _) = model.shooting_residual(m0 - h, &b, &psi).unwrap();
        let fd = (rp - rm) / (2.0 * h);
        prop_assert!((d - fd).abs() <= 1e-5 * d.abs().max(1.0), "analytic {d} vs fd {fd}");
    }
}

#[test]
fn wrong_number_of_psi_values_is_an_error_not_a_panic() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = PccModel::new(&robot, PccOptions::default()).unwrap();
    assert!(model.newton(&Vector2::new(0.0, 4e-3), &[0.0], 0.0).is_err());
    assert!(model.newton(&Vector2::new(0.0, 4e-3), &[0.0, f64::NAN], 0.0).is_err());
}

/// A field no laboratory makes would overflow the energies: both models refuse it instead of
/// reporting a straight or NaN "equilibrium".
#[test]
fn absurd_fields_are_refused_not_solved() {
    let robot = Robot::builtin("paper-rmcr").unwrap().with_psi_deg("MRM-1", -90.0).unwrap();
    let field = UniformField { b: nalgebra::Vector3::new(0.0, 1e305, 0.0) };
    let e = pcc::solve_from_straight(&robot, &field, &PccOptions::default()).unwrap_err();
    assert!(e.to_string().contains("field magnitude"), "{e}");
    let e =
        rmcr::models::rod::solve_from_straight(&robot, &field, &rmcr::models::rod::RodOptions::default()).unwrap_err();
    assert!(e.to_string().contains("field magnitude"), "{e}");
}
