use super::*;
use rmcr::models::ModelKind;
use rmcr::scenario::{self, simulate};

/// A scenario of `steps` (TOML step tables) on the paper's robot at 4 mT, 90°.
fn scenario(model: &str, steps: &str) -> scenario::Scenario {
    let text =
        format!("robot = \"paper-rmcr\"\nmodel = \"{model}\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n{steps}");
    scenario::file::from_toml_str(&text, "<test>", None).unwrap()
}

fn psi_steps(values: &[f64]) -> String {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| format!("[[steps]]\nname = \"s{i}\"\nreprogram = {{ module = \"MRM-1\", to_deg = {v:?} }}\n"))
        .collect()
}

fn follower(kind: ModelKind) -> Follower {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let mut f = Follower::new(kind, &robot).unwrap();
    f.ramp_to(Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
    f
}

/// The follower's moves and a scenario of the same steps end bit for bit in the same
/// state, with the same events at the same control values.
#[test]
fn psi_moves_equal_a_scenario_of_the_same_steps() {
    let values: Vec<f64> = (1..=22).map(|k| -10.0 * k as f64).chain([-225.0]).collect();
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let sim = simulate::run(&scenario(kind.name(), &psi_steps(&values)), kind).unwrap();
        let mut f = follower(kind);
        let mut events = Vec::new();
        for v in &values {
            let to = f.controls().clone().psi_deg("MRM-1", *v).unwrap();
            events.extend(f.set(to).unwrap().events);
        }
        let last = sim.frames.last().unwrap();
        let eq = f.equilibrium();
        assert_eq!(eq.tip.position_mm, last.tip.position_mm, "{kind:?}");
        assert_eq!(eq.tip.angle_deg, last.tip.angle_deg, "{kind:?}");
        for (m, fm) in eq.modules.iter().zip(&last.modules) {
            assert_eq!(m.center_mm, fm.center_mm);
        }
        assert_eq!(events.len(), sim.events.len(), "{kind:?}");
        for (a, b) in events.iter().zip(&sim.events) {
            assert_eq!((a.kind, a.value, &a.control), (b.kind, b.value, &b.control));
        }
    }
}

/// The rod robot's modules attach on the way to −225° (the event the page shows).
#[test]
fn mrm1_to_minus_225_attaches_under_rod() {
    let mut f = follower(ModelKind::Rod);
    let to = f.controls().clone().psi_deg("MRM-1", -225.0).unwrap();
    let step = f.set(to).unwrap();
    assert_eq!(step.increments, 225);
    assert_eq!(step.trace_mm.len(), 225);
    let attach = step.events.iter().find(|e| e.kind == EventKind::Attach).expect("an attach");
    assert_eq!(attach.control, "psi MRM-1");
    assert!(attach.value < 0.0 && attach.value > -225.0, "{}", attach.value);
    assert!(!step.equilibrium.contacts.is_empty());
}

#[test]
fn field_moves_equal_a_scenario() {
    let steps = "[[steps]]\nname = \"a\"\nfield = { to_deg = 30.0 }\n[[steps]]\nname = \"b\"\nfield = { magnitude_mt = 6.5 }\n[[steps]]\nname = \"c\"\nfield = { to_deg = 135.0, magnitude_mt = 2.0 }\n";
    let sim = simulate::run(&scenario("rod", steps), ModelKind::Rod).unwrap();
    let mut f = follower(ModelKind::Rod);
    f.set(f.controls().clone().field_mt_deg(4.0, 30.0)).unwrap();
    f.set(f.controls().clone().field_mt_deg(6.5, 30.0)).unwrap();
    f.set(f.controls().clone().field_mt_deg(2.0, 135.0)).unwrap();
    assert_eq!(f.equilibrium().tip.position_mm, sim.frames.last().unwrap().tip.position_mm);
}

#[test]
fn straight_robot_has_no_field() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let f = Follower::new(ModelKind::Rod, &robot).unwrap();
    assert_eq!(f.controls().magnitude, 0.0);
    let tip = f.equilibrium().tip;
    assert!(tip.position_mm[0].abs() < 1e-9, "{tip:?}");
}

/// Every frame of the paper's sequence (pcc), followed step by step, is the frame
/// `rmcr simulate` writes.
#[test]
fn every_frame_of_the_paper_sequence_is_simulates() {
    let sc = rmcr::scenario::Scenario::builtin("paper-sequence").unwrap();
    let sim = simulate::run(&sc, ModelKind::Pcc).unwrap();
    let robot = sc.robot.clone();
    let resolution = Resolution { angle: sc.resolution, magnitude: sc.resolution_magnitude };
    let mut f = Follower::new(ModelKind::Pcc, &robot).unwrap().with_resolution(resolution).unwrap();
    let mut start = Controls::new(&robot);
    (start.magnitude, start.angle) = (sc.field_magnitude, sc.field_angle);
    f.ramp_to(start).unwrap();
    let mut tips = vec![(f.equilibrium().tip, "start".to_string())];
    for st in &sc.steps {
        let mut to = f.controls().clone();
        match &st.action {
            rmcr::scenario::Action::Reprogram { index, to: p, .. } => to.psi[*index] = *p,
            rmcr::scenario::Action::Field { to_angle, to_magnitude } => {
                to.angle = to_angle.unwrap_or(to.angle);
                to.magnitude = to_magnitude.unwrap_or(to.magnitude);
            }
            other => panic!("{other:?}"),
        }
        f.set_streamed(to, &mut |inc| tips.push((inc.equilibrium.tip, st.name.clone()))).unwrap();
    }
    assert_eq!(tips.len(), sim.frames.len());
    for (i, ((tip, step), frame)) in tips.iter().zip(&sim.frames).enumerate() {
        assert_eq!((tip, step), (&frame.tip, &frame.step), "frame {i}");
    }
}

/// A refused move names what is wrong and leaves the follower where it was.
#[test]
fn a_failing_move_names_what_failed() {
    let mut f = follower(ModelKind::Pcc);
    f.set(f.controls().clone().psi_deg("MRM-1", -30.0).unwrap()).unwrap();
    let before = f.equilibrium();
    let mut to = f.controls().clone();
    to.magnitude = f64::NAN;
    let e = f.set(to).unwrap_err().to_string();
    assert!(e.contains("field magnitude") && e.contains("NaN"), "{e}");
    assert_eq!(f.equilibrium(), before);
    assert_eq!(f.moves(), 1);
}
