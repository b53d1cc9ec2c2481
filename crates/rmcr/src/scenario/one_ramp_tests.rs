//! Property tests of the one ramp over the stress run's random robots
//! ([`crate::testkit`]): `solve`, a one-step scenario and a workspace sweep point of the same
//! controls are the same equilibrium under both models (bit for bit where the same solve
//! ends both; within the solver's tolerance where a step solves the point it holds again).
//!
//! CI runs the first `RMCR_ONE_RAMP_CASES` cases (default 10) of seed 2025; more with, e.g.,
//! `RMCR_ONE_RAMP_CASES=200 cargo test --release -p rmcr --lib one_ramp`.

use super::sweep::{self, SweepGrid};
use super::{Action, Scenario, Step, simulate};
use crate::models::{Controls, Equilibrium, Model, ModelKind, ModelOptions, planar_field, solve};
use crate::testkit::StressGenerator;
use crate::units::MT;

const SEED: u64 = 2025;

fn cases() -> usize {
    std::env::var("RMCR_ONE_RAMP_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10)
}

/// What two runs reached: the tip and every module's pose, or the failure.
fn pose(eq: &Equilibrium) -> (Vec<f64>, Vec<[f64; 2]>) {
    let mut tip = eq.tip.position_mm.to_vec();
    tip.push(eq.tip.angle_deg);
    (tip, eq.modules.iter().map(|m| m.center_mm).collect())
}

#[test]
fn solve_and_a_one_step_scenario_agree_on_random_robots() {
    let (mut compared, mut refused) = (0, 0);
    for i in 0..cases() {
        let case = StressGenerator::case(SEED, i);
        let robot = &case.robot;
        // the scenario's controls: magnitude and direction, as a scenario file gives them
        let (mt, deg) = (case.field_mt(), case.field_deg());
        let controls = Controls::from_parts(planar_field(mt * MT, deg.to_radians()), case.controls().psi);
        for &kind in ModelKind::ALL {
            let model = Model::new(kind, robot, &ModelOptions::default()).unwrap();
            let solved = solve(&model, &controls);
            let mut scenario = Scenario::builtin("paper-sequence").unwrap();
            scenario.robot = robot.clone();
            scenario.drive = None;
            (scenario.field_magnitude, scenario.field_angle) = (mt * MT, deg.to_radians());
            scenario.steps = vec![Step {
                name: "hold".into(),
                action: Action::Field { to_angle: Some(deg.to_radians()), to_magnitude: None },
            }];
            match (solved, simulate::run(&scenario, kind)) {
                (Ok(eq), Ok(sim)) => {
                    compared += 1;
                    assert_eq!(sim.frames.len(), 2, "case {i} {kind:?}");
                    // frame 0 is the ramp's end: the solve bit for bit. The step that holds
                    // the controls may solve the same point again, which lands within the
                    // solvers' tolerance of it: round-off for most robots, but a pcc root
                    // accepted on a steep shooting (relative residual ~1e-8) with a soft mode
                    // (smallest eigenvalue ~1e-4 of the load scale) moves by up to ~1e-4 mm
                    // or degree (case 56 of 200: 4.3e-5). Another branch is degrees away.
                    let f0 = &sim.frames[0];
                    let tip = vec![f0.tip.position_mm[0], f0.tip.position_mm[1], f0.tip.angle_deg];
                    let centres: Vec<[f64; 2]> = f0.modules.iter().map(|m| m.center_mm).collect();
                    assert_eq!((tip, centres), pose(&eq), "case {i} {kind:?}: frame 0 = solve");
                    let f1 = &sim.frames[1];
                    let d = (f1.tip.position_mm[0] - eq.tip.position_mm[0])
                        .hypot(f1.tip.position_mm[1] - eq.tip.position_mm[1])
                        .max((f1.tip.angle_deg - eq.tip.angle_deg).abs());
                    assert!(d <= 1e-3, "case {i} {kind:?}: frame 1 off by {d} (mm or deg)");
                    for f in &sim.frames {
                        assert_eq!((f.converged, f.stable), (eq.converged, eq.stable), "case {i} {kind:?}");
                    }
                }
                // a robot a model refuses is refused by both paths
                (Err(_), Err(_)) => refused += 1,
                (a, b) => {
                    panic!("case {i} {kind:?}: solve {:?} but the scenario {:?}", a.map(|e| e.tip), b.map(|_| ()))
                }
            }
        }
    }
    assert!(compared >= cases(), "{compared} compared, {refused} refused by both");
}

#[test]
fn sweep_points_are_solves_on_random_robots() {
    let mut compared = 0;
    for i in 0..cases() {
        let case = StressGenerator::case(SEED, i);
        let robot = &case.robot;
        // 4 field directions; every reprogrammable psi at one random value
        let psi0 = (case.field_deg() * 7.0).rem_euclid(360.0) - 180.0;
        let grid = SweepGrid::new(case.field_mt(), 90.0, [psi0, psi0 + 1.0], 1.0).unwrap();
        for &kind in ModelKind::ALL {
            let model = Model::new(kind, robot, &ModelOptions::default()).unwrap();
            let s = sweep::sweep(&model, &grid, false, &|| {}).unwrap();
            assert_eq!(s.samples.len(), 4, "case {i}");
            for p in &s.samples {
                let psi = p.psi_deg.iter().map(|d| d.to_radians()).collect();
                let c = Controls::from_parts(planar_field(grid.field_mt * MT, p.field_deg.to_radians()), psi);
                match solve(&model, &c) {
                    Ok(eq) => {
                        compared += 1;
                        assert_eq!(p.tip_mm, Some(eq.tip.position_mm), "case {i} {kind:?} at {}°", p.field_deg);
                        assert_eq!(p.tip_angle_deg, Some(eq.tip.angle_deg), "case {i} {kind:?}");
                        assert_eq!(p.ok, eq.converged && eq.stable, "case {i} {kind:?}");
                    }
                    Err(e) => assert!(
                        p.tip_mm.is_none() && !p.ok,
                        "case {i} {kind:?}: solve failed ({e}), the sweep point not"
                    ),
                }
            }
        }
    }
    assert!(compared >= 4 * cases(), "{compared} points compared");
}
