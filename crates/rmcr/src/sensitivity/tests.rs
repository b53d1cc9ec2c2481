//! The sensitivities against central finite differences of full re-solves.

use super::*;
use crate::models::{Equilibrium, ModelKind, ModelOptions, PathModel};
use crate::testkit::{StressGenerator, StressRanges};
use proptest::prelude::*;

/// The outputs of a report, in SI, in the order of `outputs` (contacts by body names).
fn values(eq: &Equilibrium, outputs: &[Output]) -> Vec<f64> {
    outputs
        .iter()
        .map(|o| match o {
            Output::TipX => eq.tip.position_mm[0] * 1e-3,
            Output::TipY => eq.tip.position_mm[1] * 1e-3,
            Output::TipAngle => eq.tip.angle_deg.to_radians(),
            Output::ModuleX(k) => eq.modules[*k].center_mm[0] * 1e-3,
            Output::ModuleY(k) => eq.modules[*k].center_mm[1] * 1e-3,
            Output::ModuleAxis(k) => eq.modules[*k].axis_angle_deg.to_radians(),
            Output::ModuleMoment(k) => eq.modules[*k].moment_angle_deg.to_radians(),
            Output::ContactForce { a, b } => {
                eq.contacts.iter().find(|c| c.a == *a && c.b == *b).map_or(0.0, |c| c.normal_force_mn * 1e-3)
            }
        })
        .collect()
}

/// The robot and controls with `input` moved by `t` (SI).
fn moved(robot: &Robot, controls: &Controls, input: &Input, t: f64) -> (Robot, Controls) {
    let (mut r, mut c) = (robot.clone(), controls.clone());
    match input {
        Input::FieldMagnitude => c.b *= (c.b.norm() + t) / c.b.norm(),
        Input::FieldDirection => c.b = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), t) * c.b,
        Input::Psi { index, .. } => c.psi[*index] += t,
        Input::YoungsModulus { material } => {
            for p in r.parts.iter_mut() {
                if let Part::Segment(s) = p
                    && material_key(s) == *material
                {
                    s.material.youngs_modulus += t;
                }
            }
        }
        Input::Moment { index, .. } => {
            let name = r.modules().nth(*index).unwrap().name.clone();
            r.module_mut(&name).unwrap().magnet.moment += t;
        }
        Input::BaseAngle => r.base.angle += t,
        Input::CoilCurrent { .. } => {
            unreachable!("coil currents are checked by coil_current_sensitivities_match_re_solves")
        }
    }
    (r, c)
}

/// A relative step for `input` at these robot and controls.
fn step(robot: &Robot, controls: &Controls, input: &Input) -> f64 {
    match input {
        Input::FieldMagnitude => 1e-4 * controls.b.norm(),
        Input::YoungsModulus { material } => {
            1e-4 * robot.segments().find(|s| material_key(s) == *material).map_or(1.0, |s| s.material.youngs_modulus)
        }
        Input::Moment { index, .. } => 1e-4 * robot.modules().nth(*index).unwrap().magnet.moment,
        _ => 1e-4,
    }
}

/// Checks every column of the sensitivities of `state` against central differences of
/// re-solves warm-started from it; `tol` relative to the largest entry of its kind.
fn check(kind: ModelKind, robot: &Robot, controls: &Controls, state: &ModelState, tol: f64) -> Sensitivities {
    let options = ModelOptions::default();
    let model = Model::new(kind, robot, &options).unwrap();
    let s = Sensitivities::all(&model, state, controls).unwrap();
    for (j, input) in s.inputs.iter().enumerate() {
        let h = step(robot, controls, input);
        let solve = |t: f64| {
            let (r, c) = moved(robot, controls, input, t);
            let m = Model::new(kind, &r, &options).unwrap();
            // A control is followed from its value to the moved one, as the robot would. A
            // parameter makes another robot: the rod's state (its shape) is warm-started;
            // a pcc state is only its base moment, from which a changed robot's shape is
            // re-shot far off on long soft chains, so it is re-solved as it was made (every
            // pcc state checked here is a ramp from straight).
            let control = matches!(input, Input::FieldMagnitude | Input::FieldDirection | Input::Psi { .. });
            let path = |s: f64| if control { moved(robot, controls, input, t * s).1 } else { c.clone() };
            let (st, events) = match (control, kind) {
                (false, ModelKind::Pcc) => crate::models::ramp_from_straight(&m, &c).unwrap(),
                _ => m.follow(state, &path).unwrap(),
            };
            assert!(events.is_empty(), "{}: events on a step of {t}: {events:?}", input.name());
            values(&m.report(&st, &c).unwrap(), &s.outputs)
        };
        let (p, m) = (solve(h), solve(-h));
        // the largest entry among outputs of the same unit (m, rad, N)
        let unit = |o: &Output| match o {
            Output::TipX | Output::TipY | Output::ModuleX(_) | Output::ModuleY(_) => 0,
            Output::ContactForce { .. } => 2,
            _ => 1,
        };
        let mut scale = [0.0_f64; 3];
        for (r, o) in s.outputs.iter().enumerate() {
            scale[unit(o)] = scale[unit(o)].max(s.jacobian[(r, j)].abs());
        }
        for (r, o) in s.outputs.iter().enumerate() {
            let fd = (p[r] - m[r]) / (2.0 * h);
            let exact = s.jacobian[(r, j)];
            // a floor for entries that vanish: 10⁻⁶ of a unit sensitivity (robot length or a
            // radian or a millinewton per nominal input)
            let typical = [robot.length(), 1.0, 1e-3][unit(o)];
            // a contact force is known only to the solver's tolerance times the barrier's
            // stiffness, so its differences carry that noise over 2h: 1 % for them
            let tol = if unit(o) == 2 { tol.max(1e-2) } else { tol };
            let bound = tol * scale[unit(o)] + 1e-6 * typical / (h * 1e4);
            assert!(
                (fd - exact).abs() <= bound,
                "{kind:?} d{o:?}/d{}: exact {exact:e}, differences {fd:e} (bound {bound:e})",
                input.name()
            );
        }
    }
    s
}

fn paper(kind: ModelKind, psi1_deg: f64, field_deg: f64) -> (Robot, Controls, ModelState) {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
    let controls = Controls::new(&robot).field_mt_deg(4.0, field_deg).psi_deg("MRM-1", psi1_deg).unwrap();
    let (state, _) = crate::models::ramp_from_straight(&model, &controls).unwrap();
    (robot, controls, state)
}

#[test]
fn paper_robot_every_input_matches_re_solves() {
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let (robot, controls, state) = paper(kind, -90.0, 60.0);
        let s = check(kind, &robot, &controls, &state, 1e-5);
        assert_eq!(s.inputs.len(), Input::all(&robot).len());
        assert!(!s.conditioning.near_fold && s.conditioning.message.is_none());
        assert!(s.conditioning.min_eigenvalue > 0.0 && s.conditioning.condition_number >= 1.0);
        // turning the field turns the tip the same way
        assert!(s.get(&Output::TipAngle, &Input::FieldDirection).unwrap() > 0.0);
    }
}

#[test]
fn attached_modules_contact_forces_match_re_solves() {
    // the paper's Step-1: MRM-1 turned to −225° at 4 mT attaches to MRM-2
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let at = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let (state, _) = crate::models::ramp_from_straight(&model, &at).unwrap();
    let end = at.clone().psi_deg("MRM-1", -225.0).unwrap();
    let (state, _) = model.follow(&state, &|s| at.clone().psi_deg("MRM-1", -225.0 * s).unwrap()).unwrap();
    let s = check(ModelKind::Rod, &robot, &end, &state, 1e-4);
    let forces: Vec<_> = s.outputs.iter().filter(|o| matches!(o, Output::ContactForce { .. })).collect();
    assert!(!forces.is_empty(), "an active contact");
    let r = s.outputs.iter().position(|o| matches!(o, Output::ContactForce { .. })).unwrap();
    assert!(s.jacobian.row(r).iter().any(|v| v.abs() > 0.0));
}

#[test]
fn bad_states_and_inputs_are_refused_with_reasons() {
    let (robot, controls, state) = paper(ModelKind::Rod, -90.0, 60.0);
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let other = controls.clone().field_mt_deg(6.0, 10.0);
    let e = Sensitivities::all(&model, &state, &other).unwrap_err().to_string();
    assert!(e.contains("not an equilibrium at these controls"), "{e}");
    let zero = controls.clone().field_mt_deg(0.0, 0.0);
    let e = Sensitivities::of(&model, &model.straight(), &zero, &[Input::FieldDirection]).unwrap_err().to_string();
    assert!(e.contains("non-zero field"), "{e}");
    let pcc = Model::new(ModelKind::Pcc, &robot, &ModelOptions::default()).unwrap();
    assert!(Sensitivities::all(&pcc, &state, &controls).is_err());
    assert!(Input::parse(&robot, "psi:MRM-9").is_err());
    assert!(Input::parse(&robot, "youngs_modulus:steel").unwrap_err().to_string().contains("steel"));
    assert_eq!(Input::parse(&robot, "moment:MRM-1").unwrap(), Input::Moment { module: "MRM-1".into(), index: 1 });
    let exact = ModelOptions::default().with_interaction_model(crate::models::InteractionModel::Exact);
    let m = Model::new(ModelKind::Rod, &robot, &exact).unwrap();
    assert!(Sensitivities::all(&m, &state, &controls).unwrap_err().to_string().contains("exact Hessian"));
}

#[test]
fn the_fold_flag_follows_the_margin() {
    let far = Conditioning::new(1.0, 10.0, 2.0);
    assert!(!far.near_fold && far.message.is_none() && far.condition_number == 10.0);
    let near = Conditioning::new(1e-6, 10.0, 2.0);
    assert!(near.near_fold && near.message.as_deref().unwrap().contains("near a fold"));
}

#[test]
fn approaching_a_fold_the_margin_vanishes_and_is_flagged() {
    // every moment along the straight robot, the field against it: the straight robot is an
    // equilibrium at every field, stable up to a critical field where it buckles
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let n = robot.modules().count();
    let a = robot.base.angle + std::f64::consts::PI;
    let at = |t: f64| Controls::from_parts(nalgebra::Vector3::new(a.cos(), a.sin(), 0.0) * t, vec![0.0; n]);
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let model = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
        let straight = model.straight();
        let stable = |t: f64| Sensitivities::of(&model, &straight, &at(t), &[Input::FieldDirection]);
        let (mut lo, mut hi) = (0.0, crate::magnetics::MAX_FIELD_T);
        assert!(stable(hi).is_err(), "{kind:?}: the straight robot buckles below the largest field");
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if stable(mid).is_ok() { lo = mid } else { hi = mid }
        }
        let far = stable(0.5 * lo).unwrap();
        let near = stable(lo * (1.0 - 1e-6)).unwrap();
        assert!(!far.conditioning.near_fold, "{kind:?} {:?}", far.conditioning);
        assert!(near.conditioning.near_fold, "{kind:?} {:?}", near.conditioning);
        assert!(near.conditioning.fold_margin < 1e-3 * far.conditioning.fold_margin);
        assert!(near.conditioning.message.as_deref().unwrap().contains("fold"));
        assert!(stable(hi).unwrap_err().to_string().contains("stable equilibrium"));
        // the tip follows the field direction ever more strongly
        let (d_far, d_near) = (far.jacobian[(2, 0)].abs(), near.jacobian[(2, 0)].abs());
        assert!(d_near > 1e3 * d_far, "{kind:?}: {d_near:e} vs {d_far:e}");
    }
}

proptest! {
    // a fixed seed: CI draws the same 6 cases every run (the ignored test below runs them all)
    #![proptest_config(ProptestConfig {
        cases: 6,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5E45),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_robots_match_re_solves(index in 0usize..1000, rod in any::<bool>()) {
        let ranges = StressRanges { segments: (1, 3), modules: (1, 3), field_mt: (1.0, 8.0), ..StressRanges::default() };
        let case = StressGenerator::case_in(0x5E45, index, &ranges);
        let kind = if rod { ModelKind::Rod } else { ModelKind::Pcc };
        let Ok(model) = Model::new(kind, &case.robot, &ModelOptions::default()) else { return Ok(()) };
        let controls = Controls::new(&case.robot).field(case.controls().b);
        let Ok((state, _)) = crate::models::ramp_from_straight(&model, &controls) else { return Ok(()) };
        let report = model.report(&state, &controls).unwrap();
        prop_assume!(report.converged && report.stable);
        let s = Sensitivities::all(&model, &state, &controls).unwrap();
        prop_assume!(s.conditioning.fold_margin > 1e-2);
        check(kind, &case.robot, &controls, &state, 1e-3);
    }
}

#[test]
fn rod_closed_form_rates_match_differences_of_its_outputs() {
    // Step-1 state (attached): the closed-form output rates against central differences of
    // the explicit output functions along the same direction
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let at = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let (state, _) = crate::models::ramp_from_straight(&model, &at).unwrap();
    let end = at.clone().psi_deg("MRM-1", -225.0).unwrap();
    let (state, _) = model.follow(&state, &|s| at.clone().psi_deg("MRM-1", -225.0 * s).unwrap()).unwrap();
    let (Model::Rod(rm), ModelState::Rod(rs)) = (&model, &state) else { unreachable!() };
    let s = Sensitivities::all(&model, &state, &end).unwrap();
    let lin = rm.linearise(rs, &end).unwrap();
    for (j, input) in s.inputs.iter().enumerate() {
        let v: Vec<f64> = s.state.column(j).iter().cloned().collect();
        let direct = if matches!(input, Input::Psi { .. } | Input::BaseAngle) { 1.0 } else { 0.0 };
        let h = 1e-5 / v.iter().fold(direct, |m: f64, x| m.max(x.abs()));
        let (mut p, mut m) = (Vec::new(), Vec::new());
        let xp: Vec<f64> = rs.theta.iter().zip(&v).map(|(a, b)| a + h * b).collect();
        let xm: Vec<f64> = rs.theta.iter().zip(&v).map(|(a, b)| a - h * b).collect();
        lin.evaluate_outputs(&xp, input, h, &mut p);
        lin.evaluate_outputs(&xm, input, -h, &mut m);
        for (r, o) in s.outputs.iter().enumerate() {
            let fd = (p[r] - m[r]) / (2.0 * h);
            let exact = s.jacobian[(r, j)];
            assert!((fd - exact).abs() <= 1e-4 * exact.abs() + 1e-9, "d{o:?}/d{}: {exact:e} vs {fd:e}", input.name());
        }
    }
}

/// Case 426 of the random robots (4 parts, tip near −245°, far from any fold): a pcc
/// re-solve after a 1e-4 relative change of the field once reported a snap to another
/// root at s = 0 (the node angles shot from the old base moment under the new field were
/// far off, and the descent from them fell into another basin); the follower now moves
/// the root in M_0 first, and the sensitivities match the re-solves.
#[test]
fn pcc_re_solve_after_a_small_change_stays_on_its_root() {
    let ranges = StressRanges { segments: (1, 3), modules: (1, 3), field_mt: (1.0, 8.0), ..StressRanges::default() };
    let case = StressGenerator::case_in(0x5E45, 426, &ranges);
    let model = Model::new(ModelKind::Pcc, &case.robot, &ModelOptions::default()).unwrap();
    let controls = Controls::new(&case.robot).field(case.controls().b);
    let (state, _) = crate::models::ramp_from_straight(&model, &controls).unwrap();
    let report = model.report(&state, &controls).unwrap();
    assert!(report.converged && report.stable);
    let s = Sensitivities::all(&model, &state, &controls).unwrap();
    assert!(s.conditioning.fold_margin > 0.1, "{:?}", s.conditioning);
    check(ModelKind::Pcc, &case.robot, &controls, &state, 1e-3);
}

/// The random-robot property over all 1,000 indices of its generator and both models (the
/// CI property test draws 6): `cargo test -p rmcr --release --lib
/// every_random_robot_matches_re_solves -- --ignored --nocapture`. Open: it fails on 3 of
/// the ~2,000 cases (rod, indices 186, 436, 986), each a contact-force entry off by 1.6–3 %
/// at bodies pressed to round-off gaps, where the re-solved forces are noise-limited; which
/// side is off is not settled.
#[test]
#[ignore]
fn every_random_robot_matches_re_solves() {
    let ranges = StressRanges { segments: (1, 3), modules: (1, 3), field_mt: (1.0, 8.0), ..StressRanges::default() };
    let mut bad = Vec::new();
    for index in 0..1000 {
        for rod in [false, true] {
            let case = StressGenerator::case_in(0x5E45, index, &ranges);
            let kind = if rod { ModelKind::Rod } else { ModelKind::Pcc };
            let Ok(model) = Model::new(kind, &case.robot, &ModelOptions::default()) else { continue };
            let controls = Controls::new(&case.robot).field(case.controls().b);
            let Ok((state, _)) = crate::models::ramp_from_straight(&model, &controls) else { continue };
            let report = model.report(&state, &controls).unwrap();
            if !(report.converged && report.stable) {
                continue;
            }
            let s = Sensitivities::all(&model, &state, &controls).unwrap();
            if s.conditioning.fold_margin <= 1e-2 {
                continue;
            }
            let r = std::panic::catch_unwind(|| {
                check(kind, &case.robot, &controls, &state, 1e-3);
            });
            if let Err(e) = r {
                let msg = e.downcast_ref::<String>().cloned().unwrap_or_default();
                bad.push((index, rod, msg.chars().take(200).collect::<String>()));
            }
        }
    }
    for b in &bad {
        eprintln!("case {} ({}): {}", b.0, if b.1 { "rod" } else { "pcc" }, b.2);
    }
    assert!(bad.is_empty(), "{} of the random robots' sensitivities differ from their re-solves", bad.len());
}

/// paper-rmcr (rod) in the field of the paper's coil system `paper-hcs` centred on the
/// straight robot's middle, with `currents` (A) and no uniform field.
fn in_coils(robot: &Robot, currents: [f64; 3]) -> Model {
    use crate::models::rod::{RodModel, RodOptions};
    let mut set = crate::magnetics::SourceSet::builtin("paper-hcs").unwrap();
    let c = crate::scenario::schedule::robot_centre_mm(robot);
    let d = nalgebra::Vector3::new(c[0], c[1], c[2]) * 1e-3;
    for s in set.sources.iter_mut() {
        s.translate(&d);
    }
    set.coil_system_mut().unwrap().set_currents(currents).unwrap();
    Model::Rod(RodModel::new(robot, RodOptions::default()).unwrap().with_background_coils(set).unwrap())
}

/// Coil currents as inputs (issue part 1, "each coil current when the field comes from
/// coils"): paper-rmcr (rod) in paper-hcs's field, currents making 4 mT at 120° at the
/// centre (x and y pairs both on), MRM-1 at −60°; the uniform-field inputs are replaced by
/// the three currents, and d(output)/d(I_k) (the chain rule through the field and its
/// gradient at every magnet, exact since the field is linear in each current) matches
/// central differences of re-solves with pair k's current moved by ±10⁻³ A, warm-started
/// from the state, to 10⁻⁵ of each column's largest entry. The z pair's in-plane field
/// vanishes in the robot's plane, so its column is zero. A model without coils refuses the
/// input, and so does pcc.
#[test]
fn coil_current_sensitivities_match_re_solves() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let controls = Controls::new(&robot).psi_deg("MRM-1", -60.0).unwrap();
    assert_eq!(controls.magnitude(), 0.0);
    let sys = crate::magnetics::SourceSet::builtin("paper-hcs").unwrap().coil_system().unwrap().clone();
    let a = 120f64.to_radians();
    let currents = sys.currents_for_field(&(nalgebra::Vector3::new(a.cos(), a.sin(), 0.0) * 4e-3)).unwrap();
    let model = in_coils(&robot, currents);
    let (state, _) = crate::models::ramp_from_straight(&model, &controls).unwrap();
    let s = Sensitivities::all(&model, &state, &controls).unwrap();
    assert!(!s.inputs.iter().any(|i| matches!(i, Input::FieldMagnitude | Input::FieldDirection)));
    assert_eq!(&s.inputs[..3], &[0, 1, 2].map(|pair| Input::CoilCurrent { pair }));
    let h = 1e-3;
    for pair in 0..3 {
        let j = s.inputs.iter().position(|i| *i == Input::CoilCurrent { pair }).unwrap();
        let solve = |t: f64| {
            let mut c = currents;
            c[pair] += t;
            let m = in_coils(&robot, c);
            let (st, events) = m.follow(&state, &|_| controls.clone()).unwrap();
            assert!(events.is_empty());
            values(&m.report(&st, &controls).unwrap(), &s.outputs)
        };
        let (p, m) = (solve(h), solve(-h));
        let scale = s.jacobian.column(j).iter().take(3).fold(0.0f64, |a, x| a.max(x.abs()));
        for (r, o) in s.outputs.iter().enumerate() {
            let fd = (p[r] - m[r]) / (2.0 * h);
            let exact = s.jacobian[(r, j)];
            let bound = 1e-5 * scale.max(1e-6) + 1e-9;
            let bound = if matches!(o, Output::TipAngle | Output::ModuleAxis(_) | Output::ModuleMoment(_)) {
                1e-5 * s.jacobian.column(j).iter().skip(2).fold(0.0f64, |a, x| a.max(x.abs())).max(1e-6) + 1e-9
            } else {
                bound
            };
            assert!((fd - exact).abs() <= bound, "pair {pair} d{o:?}/dI: exact {exact:e}, differences {fd:e}");
        }
        if pair < 2 {
            assert!(s.jacobian[(2, j)].abs() > 1e-3, "pair {pair} turns the tip: {}", s.jacobian[(2, j)]);
        } else {
            assert!(s.jacobian.column(j).iter().all(|x| x.abs() < 1e-9), "z pair: {}", s.jacobian.column(j));
        }
    }
    // the uniform-field model has no coil currents; pcc takes the uniform field only
    let plain = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let c4 = controls.clone().field_mt_deg(4.0, 120.0);
    let (st, _) = crate::models::ramp_from_straight(&plain, &c4).unwrap();
    let e = Sensitivities::of(&plain, &st, &c4, &[Input::CoilCurrent { pair: 0 }]).unwrap_err().to_string();
    assert!(e.contains("coil system"), "{e}");
    let pcc = Model::new(ModelKind::Pcc, &robot, &ModelOptions::default()).unwrap();
    let (st, _) = crate::models::ramp_from_straight(&pcc, &c4).unwrap();
    let e = Sensitivities::of(&pcc, &st, &c4, &[Input::CoilCurrent { pair: 0 }]).unwrap_err().to_string();
    assert!(e.contains("uniform field only"), "{e}");
}
