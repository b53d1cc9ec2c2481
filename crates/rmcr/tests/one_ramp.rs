//! One ramp from the straight robot: `rmcr solve` ([`rmcr::models::solve`]), a one-point
//! workspace sweep and a one-step scenario land on the same equilibrium, under both models.
//! Before this, the sweep ramped the field alone (in 0.5 mT steps) while `solve` also ramped
//! interaction and gravity, and a scenario's frame 0 ramped the field in its own increments.

use rmcr::models::{Controls, Model, ModelKind, ModelOptions, solve};
use rmcr::robot::Robot;
use rmcr::scenario::sweep::{self, SweepGrid};
use rmcr::scenario::{Action, Scenario, Step, simulate};
use rmcr::units::MT;

/// The paper's robot with both magnets at psi −90°, 4 mT at 90° — a strongly bent shape.
fn setup() -> (Robot, Controls) {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let c =
        Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -90.0).unwrap().psi_deg("MRM-2", -90.0).unwrap();
    (robot, c)
}

#[test]
fn solve_a_one_point_sweep_and_a_one_step_scenario_agree() {
    let (robot, controls) = setup();
    for &kind in ModelKind::ALL {
        let model = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
        let eq = solve(&model, &controls).unwrap();
        assert!(eq.converged && eq.stable, "{kind:?}");
        assert!((eq.tip.angle_deg - 90.0).abs() > 30.0, "{kind:?}: a bent shape, tip {}", eq.tip.angle_deg);

        // The sweep point at 90° with both psi at −90° (a 90° grid over psi ∈ [−90°, 0°)).
        let grid = SweepGrid::new(4.0, 90.0, [-90.0, 0.0], 1.0).unwrap();
        let s = sweep::run(&robot, kind, &grid, false, &|| {}).unwrap();
        let p = s.samples.iter().find(|p| p.field_deg == 90.0 && p.psi_deg == vec![-90.0, -90.0]).unwrap();
        assert!(p.ok, "{kind:?}");
        assert_eq!(p.tip_mm.unwrap(), eq.tip.position_mm, "{kind:?}: sweep tip position");
        assert_eq!(p.tip_angle_deg.unwrap(), eq.tip.angle_deg, "{kind:?}: sweep tip angle");

        // A scenario with these initial controls and one step that holds them.
        let mut scenario = Scenario::builtin("paper-sequence").unwrap();
        scenario.robot = robot.clone().with_psi_deg("MRM-1", -90.0).unwrap().with_psi_deg("MRM-2", -90.0).unwrap();
        (scenario.field_magnitude, scenario.field_angle) = (4.0 * MT, 90f64.to_radians());
        scenario.steps = vec![Step {
            name: "hold".into(),
            action: Action::Field { to_angle: Some(90f64.to_radians()), to_magnitude: None },
        }];
        let sim = simulate::run(&scenario, kind).unwrap();
        assert_eq!(sim.frames.len(), 2, "{kind:?}");
        for f in &sim.frames {
            assert_eq!(f.tip, eq.tip, "{kind:?}: frame {} tip", f.index);
            for (m, e) in f.modules.iter().zip(&eq.modules) {
                assert_eq!((m.center_mm, m.axis_angle_deg), (e.center_mm, e.axis_angle_deg), "{kind:?}: {}", m.name);
            }
        }
        // The ramp's events (the rod's) are the scenario's frame-0 events.
        let ramp_events: Vec<_> = sim.events.iter().filter(|e| e.step == "start").map(|e| e.kind).collect();
        assert_eq!(ramp_events, eq.events.iter().map(|e| e.kind).collect::<Vec<_>>(), "{kind:?}");
    }
}
