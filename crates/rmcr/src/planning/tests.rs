use super::*;
use crate::models::{ModelKind, ModelOptions};

fn paper(range: Option<[f64; 2]>) -> Robot {
    let mut r = Robot::builtin("paper-rmcr").unwrap();
    if let Some([lo, hi]) = range {
        for name in ["MRM-1", "MRM-2"] {
            r.module_mut(name).unwrap().psi_range = Some([lo.to_radians(), hi.to_radians()]);
        }
    }
    r
}

fn rod(robot: &Robot) -> Model {
    Model::new(ModelKind::Rod, robot, &ModelOptions::default()).unwrap()
}

fn start(robot: &Robot) -> PlanStart {
    PlanStart::straight(robot, 4.0, 90.0, Resolution::default()).unwrap()
}

fn attached_300(robot: &Robot) -> PlanTarget {
    PlanTarget::new(robot, Target::new(300.0, None).unwrap(), vec!["MRM-1".into(), "MRM-2".into()]).unwrap()
}

/// The paper's range: tip at 300° with MRM-1 and MRM-2 attached is planned from straight,
/// and the plan's scenario, simulated, ends there with the modules in contact.
#[test]
fn plans_tip_300_attached_on_the_paper_robot() {
    let robot = paper(Some([-225.0, 0.0]));
    let s = start(&robot);
    let target = attached_300(&robot);
    let p = plan(rod(&robot), &s, &target, &PlanOptions::default()).unwrap();
    eprintln!("{:?} {} s, {} nodes {} edges", p.stop, p.total_s, p.nodes, p.edges);
    for m in &p.moves {
        eprintln!("  {:?} {:.2} s tip {:.2} {:?} events {}", m.action, m.cost_s, m.tip.angle_deg, m.contacts, m.events.len());
    }
    assert!(p.reached(), "{:?}", p.stop);
    assert!(p.attached && p.error_deg.abs() <= 0.01, "{p:?}");
}
