use super::*;
use crate::models::{Controls, ModelKind, ModelOptions};
use crate::robot::Robot;

fn model(kind: ModelKind) -> (Robot, Model) {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let m = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
    (robot, m)
}

fn free(robot: &Robot, names: &[&str]) -> Vec<Input> {
    names.iter().map(|n| Input::parse(robot, n).unwrap()).collect()
}

/// Follows a solution's path with a fresh follower (not the library's check) and returns
/// the tip at its end.
fn refollow(m: &Model, path: &[Setpoint]) -> TipPose {
    let mut f = Follower::new(m.clone()).unwrap();
    f.ramp_to_setpoint(&path[0]).unwrap();
    for w in &path[1..] {
        f.follow_to(w, &mut |_| {}).unwrap();
    }
    f.equilibrium().tip
}

/// Pick controls, solve, take the tip as the target: the inverse finds controls whose
/// followed path meets it, under both models, with and without a position target.
#[test]
fn round_trip_from_straight() {
    for (kind, names, position) in [
        (ModelKind::Pcc, &["field-deg"][..], false),
        (ModelKind::Rod, &["field-deg"][..], false),
        (ModelKind::Pcc, &["field-deg", "field-mt", "psi:MRM-1"][..], true),
        (ModelKind::Rod, &["field-deg", "field-mt"][..], true),
    ] {
        let (robot, m) = model(kind);
        let truth = Controls::new(&robot).field_mt_deg(3.0, 30.0).psi_deg("MRM-1", -60.0).unwrap();
        let eq = crate::models::solve(&m, &truth).unwrap();
        let target = Target::new(eq.tip.angle_deg, position.then_some(eq.tip.position_mm)).unwrap();
        let guess = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -60.0).unwrap();
        let start = IkStart::straight(m.clone(), Resolution::default(), &guess).unwrap();
        let result = solve(&start, &free(&robot, names), &target, &IkOptions::default()).unwrap();
        assert!(!result.solutions.is_empty(), "{kind:?} {names:?}: {:?}", result.attempts);
        assert!(result.closest.is_none());
        for s in &result.solutions {
            let tip = refollow(&m, &s.path);
            let (deg, mm) = target.errors(&tip);
            assert!(deg.abs() <= 0.0101, "{kind:?} {names:?}: {deg}° off");
            assert!(mm.is_none_or(|mm| mm <= 0.0101), "{kind:?} {names:?}: {mm:?} mm off");
            assert_eq!(tip, s.checked_tip);
            // the solution's controls are within the bounds
            let b = s.attempt.setpoint.magnitude / MT;
            assert!((0.0..=8.0).contains(&b), "{b} mT");
        }
    }
}

/// With the position given too and only the field direction free, the one-dimensional
/// family meets the angle and the position at the true controls: the field direction comes
/// back.
#[test]
fn recovers_the_field_direction() {
    let (robot, m) = model(ModelKind::Pcc);
    let truth = Controls::new(&robot).field_mt_deg(4.0, 20.0);
    let eq = crate::models::solve(&m, &truth).unwrap();
    let target = Target::new(eq.tip.angle_deg, Some(eq.tip.position_mm)).unwrap();
    let start = IkStart::straight(m, Resolution::default(), &Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
    let options = IkOptions { starts: 1, ..IkOptions::default() };
    let result = solve(&start, &free(&robot, &["field-deg"]), &target, &options).unwrap();
    let s = &result.solutions[0];
    assert!((s.attempt.values[0] - 20.0).abs() < 0.05, "{:?}", s.attempt.values);
    assert_eq!(s.path_kind, PathKind::Direct);
}

/// A start from an equilibrium (not straight): every path begins with a move from there.
#[test]
fn from_a_bent_state() {
    let (robot, m) = model(ModelKind::Rod);
    let mut f = Follower::new(m.clone()).unwrap();
    f.ramp_to(&Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
    f.set(&f.controls().clone().psi_deg("MRM-1", -90.0).unwrap()).unwrap();
    let start = IkStart::at(&f);
    let here = f.equilibrium().tip.angle_deg;
    let target = Target::new(here + 20.0, None).unwrap();
    let result = solve(&start, &free(&robot, &["field-deg"]), &target, &IkOptions::default()).unwrap();
    assert!(!result.solutions.is_empty(), "{:?}", result.attempts);
    for s in &result.solutions {
        let mut g = f.clone();
        for w in &s.path {
            g.follow_to(w, &mut |_| {}).unwrap();
        }
        assert!((g.equilibrium().tip.angle_deg - target.tip_angle_deg).abs() <= 0.0101);
    }
}

/// A tip angle beyond what the field magnitude can bend to (the field along +x turns the
/// tip toward 0°, never to −80°) is reported unreachable, with the closest pose and the
/// field's upper bound as what stopped it.
#[test]
fn unreachable_targets_name_what_stops_them() {
    let (robot, m) = model(ModelKind::Pcc);
    let start = IkStart::straight(m, Resolution::default(), &Controls::new(&robot).field_mt_deg(2.0, 0.0)).unwrap();
    let target = Target::new(-80.0, None).unwrap();
    let options = IkOptions { starts: 2, ..IkOptions::default() };
    let result = solve(&start, &free(&robot, &["field-mt"]), &target, &options).unwrap();
    assert!(result.solutions.is_empty());
    let closest = result.closest.expect("the closest pose");
    assert!(closest.error_deg > 50.0, "{closest:?}");
    match &closest.stop {
        Stop::Bound { control, side, value, .. } => {
            assert_eq!((control.as_str(), *side, *value), ("field-mt", "upper", 8.0));
        }
        s => panic!("{s:?}"),
    }
    assert!((closest.values[0] - 8.0).abs() < 1e-9);
    assert!(closest.stop.describe().contains("upper bound of field-mt"));
}

/// A module's psi_range_deg bounds its psi.
#[test]
fn psi_keeps_to_the_modules_range() {
    let mut robot = Robot::builtin("paper-rmcr").unwrap();
    let i = robot.parts.iter().position(|p| p.name() == "MRM-1").unwrap();
    if let crate::robot::Part::Module(m) = &mut robot.parts[i] {
        m.psi_range = Some([(-40f64).to_radians(), 0.0]);
    }
    let m = Model::new(ModelKind::Pcc, &robot, &ModelOptions::default()).unwrap();
    let c = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    // MRM-1 at −90° gives this angle; −40° is as far as the range goes
    let mut beyond = c.clone();
    beyond.psi[1] = (-90f64).to_radians();
    let far = Target::new(crate::models::solve(&m, &beyond).unwrap().tip.angle_deg, None).unwrap();
    let start = IkStart::straight(m, Resolution::default(), &c).unwrap();
    let result = solve(&start, &free(&robot, &["psi:MRM-1"]), &far, &IkOptions::default()).unwrap();
    for a in &result.attempts {
        assert!((-40.0 - 1e-9..=1e-9).contains(&a.values[0]), "{:?}", a.values);
    }
    assert!(result.solutions.is_empty(), "{:?}", result.solutions);
    let c = result.closest.unwrap();
    assert!(matches!(&c.stop, Stop::Bound { side: "lower", value, .. } if *value == -40.0), "{:?}", c.stop);
}

#[test]
fn bad_input_is_refused_with_what_is_wrong() {
    let (robot, m) = model(ModelKind::Pcc);
    let start = IkStart::straight(m, Resolution::default(), &Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
    let t = Target::new(100.0, None).unwrap();
    let o = IkOptions::default();
    let msg = |r: Result<IkResult>| r.unwrap_err().to_string();
    assert!(msg(solve(&start, &[], &t, &o)).contains("no free control"));
    let e = msg(solve(&start, &free(&robot, &["youngs_modulus:ecoflex-00-30"]), &t, &o));
    assert!(e.contains("parameter, not a control"), "{e}");
    let e = msg(solve(&start, &free(&robot, &["field-deg", "field-deg"]), &t, &o));
    assert!(e.contains("freed twice"), "{e}");
    assert!(Target::new(f64::NAN, None).is_err());
    assert!(Target::new(1.0, Some([0.0, f64::INFINITY])).is_err());
    let e =
        msg(solve(&start, &free(&robot, &["field-mt"]), &t, &IkOptions { field_range_mt: [5.0, 2.0], ..o.clone() }));
    assert!(e.contains("field range"), "{e}");
    assert!(solve(&start, &free(&robot, &["field-mt"]), &t, &IkOptions { starts: 0, ..o.clone() }).is_err());
    let bz = Controls::new(&robot).field(nalgebra::Vector3::new(0.0, 1e-3, 1e-3));
    let (_, m) = model(ModelKind::Pcc);
    assert!(IkStart::straight(m, Resolution::default(), &bz).is_err());
}

/// The fold stop: with only MRM-1's psi free (range 0 … −225°) at 4 mT, a target tip of
/// 277° lies in the gap the Step-1 snap jumps (the branch ends at psi ≈ −217.56° with the
/// tip near 275.5°; past the fold the robot snaps to ≈ 289°, farther from the target).
/// Steps toward the target meet the snap and are undone: the attempt stops at the fold, on
/// the branch before it. (280° is reached, through the snap: on the attached branch with
/// psi back at ≈ −183°.)
#[test]
fn a_target_behind_a_snap_stops_at_the_fold() {
    let mut robot = Robot::builtin("paper-rmcr").unwrap();
    robot.module_mut("MRM-1").unwrap().psi_range = Some([(-225f64).to_radians(), 0.0]);
    let m = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let start = IkStart::straight(m, Resolution::default(), &Controls::new(&robot).field_mt_deg(4.0, 90.0)).unwrap();
    let target = Target::new(277.0, None).unwrap();
    let r = solve(&start, &free(&robot, &["psi:MRM-1"]), &target, &IkOptions { starts: 1, ..IkOptions::default() })
        .unwrap();
    assert!(r.solutions.is_empty());
    let c = r.closest.expect("the closest attempt");
    assert!(matches!(c.stop, Stop::Fold { snapped: true, .. }), "{:?} at psi {:?}, tip {:?}", c.stop, c.values, c.tip);
    assert!(c.stop.describe().contains("fold"));
    // it stands on the branch before the snap: no contact yet, psi short of the snap
    assert!(c.values[0] > -218.0 && c.values[0] < -210.0, "{:?}", c.values);
    assert!(c.tip.angle_deg < 276.5 && c.error_deg < -0.5, "{:?}", c.tip);
}
