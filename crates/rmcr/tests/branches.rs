//! Branch diagrams (docs/branches.md) against what is known: a closed-form fold, the
//! elastica's pitchfork, the paper robot's Step-1 snap, brute-force equilibrium counts.

use rmcr::branches::{self, BranchOptions, Control, Diagram, SpecialKind};
use rmcr::models::{Controls, Model, ModelKind, ModelOptions, ramp_from_straight};
use rmcr::robot::Robot;

fn paper_diagram(from: f64, to: f64, options: &BranchOptions) -> Diagram {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let start = ramp_from_straight(&model, &controls).unwrap().0;
    let control = Control::parse("psi MRM-1", &robot).unwrap();
    branches::diagram(&model, &start, &controls, &control, from, to, options).unwrap()
}

#[test]
fn explore_paper() {
    let d = paper_diagram(-360.0, 360.0, &BranchOptions::default());
    for b in &d.branches {
        println!("branch {} points, ends {:?}", b.points.len(), b.ends);
        for p in b.points.iter().step_by(5) {
            println!("  {:10.4} {:10.4} {}", p.control, p.tip_angle_deg, p.unstable);
        }
    }
    for s in &d.special {
        println!("{:?} at {:.10} tip {:.4} {}->{}", s.kind, s.point.control, s.point.tip_angle_deg, s.unstable_before, s.unstable_after);
    }
    println!("iterations {}", d.iterations);
}
