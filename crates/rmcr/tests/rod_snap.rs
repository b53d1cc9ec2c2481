//! Regression tests of the rod model's snaps (docs/rod-model.md, "Snaps").

use rmcr::models::{EventKind, ModelKind};
use rmcr::robot::file::from_toml_str;
use rmcr::scenario::Scenario;
use rmcr::scenario::simulate;

/// paper-rmcr with Segment-2 of Young's modulus `e_mpa` instead of Ecoflex 00-30.
fn stiffer_segment_2(e_mpa: f64) -> rmcr::robot::Robot {
    let text = include_str!("../../../examples/robots/paper-rmcr.toml");
    let (head, tail) = text.split_once("name = \"Segment-2\"").expect("paper-rmcr has Segment-2");
    let tail = tail.replacen("material = \"ecoflex-00-30\"", &format!("youngs_modulus_mpa = {e_mpa}"), 1);
    from_toml_str(&format!("{head}name = \"Segment-2\"{tail}"), "eco02.toml").unwrap()
}

/// With Segment-2 at 0.2 MPa, Step-4 of the paper's sequence with Step-2 as printed
/// (`paper-sequence-as-written`, MRM-1 psi −225° → 0 after MRM-2 went to +45°) ends its
/// branch at psi ≈ −119.4°: MRM-1 snaps onto MRM-2 and the two roll along each other into
/// the new equilibrium. That descent used to crawl at nanometre gaps into Newton's iteration
/// limit ("rod Newton did not converge after 200 iterations"), ending the simulation.
#[test]
fn snap_that_rolls_two_modules_into_contact_converges() {
    let mut scenario = Scenario::builtin("paper-sequence-as-written").unwrap();
    scenario.robot = stiffer_segment_2(0.2);
    let sim = simulate::run(&scenario, ModelKind::Rod).unwrap();
    assert!(sim.summary.all_converged_stable);
    let in_step_4: Vec<_> = sim.events.iter().filter(|e| e.step == "Step-4").collect();
    let first = in_step_4.first().expect("Step-4 has events");
    assert_eq!((first.kind, first.control.as_str()), (EventKind::Snap, "psi MRM-1"));
    assert!((first.value + 119.37).abs() < 0.05, "snap at psi {}", first.value);
    let attach = in_step_4.iter().find(|e| e.kind == EventKind::Attach).expect("MRM-1 attaches in the snap");
    assert_eq!(attach.value, first.value);
    // The state after the snap is the contact: the modules touch and nothing penetrates.
    assert!(sim.frames[first.frame].in_contact);
    assert!(sim.summary.min_module_gap_mm.unwrap() > -1e-3);
}
