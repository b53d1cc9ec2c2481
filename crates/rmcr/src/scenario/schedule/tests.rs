use super::*;
use crate::models::ModelKind;
use crate::scenario::{file, simulate};

const TURN: &str = include_str!("../../../../../examples/scenarios/mrm1-heat-turn.toml");

fn turn() -> Scenario {
    file::from_toml_str(TURN, "mrm1-heat-turn.toml", None).unwrap()
}

fn hcs() -> SourceSet {
    SourceSet::builtin("paper-hcs").unwrap()
}

/// The timeline of `mrm1-heat-turn` at the default slew rates (4 mT/s, 45°/s): the ramp to
/// 4 mT 1 s, heating 8 s, the turn of 60° 4/3 s, the rise of 2 mT 0.5 s, cooling 10 s, the
/// way back (60° and 2 mT: 4/3 s). Rows every 0.05 s; currents make the row's field
/// (G I = B with the coils' centre field per ampere); MRM-1's current is on while heating
/// and held through the turn and the rise, off from the cooling on.
#[test]
fn the_timeline_follows_the_steps_and_the_currents_make_the_field() {
    let s = schedule(&turn(), &hcs(), &ScheduleOptions::default()).unwrap();
    let ends: Vec<(String, f64)> = s.steps.iter().map(|p| (p.name.clone(), p.end_s)).collect();
    let expect = [
        ("start", 1.0),
        ("heat", 9.0),
        ("turn", 9.0 + 4.0 / 3.0),
        ("raise", 9.5 + 4.0 / 3.0),
        ("cool", 19.5 + 4.0 / 3.0),
        ("back", 19.5 + 8.0 / 3.0),
    ];
    for ((n, e), (name, end)) in ends.iter().zip(expect) {
        assert_eq!(n, name);
        assert!((e - end).abs() < 1e-12, "{name}: {e} vs {end}");
    }
    let end: f64 = 19.5 + 8.0 / 3.0;
    assert_eq!(s.rows.len(), (end * 20.0).floor() as usize + 2);
    assert!((s.rows.last().unwrap().t_s - end).abs() < 1e-12);
    assert_eq!(s.modules, vec!["MRM-2".to_string(), "MRM-1".to_string()]);
    let g = hcs().coil_system().unwrap().field_per_ampere();
    for r in &s.rows {
        let i = Vector3::from(r.coil_currents_a);
        let b = g * i / MT;
        for k in 0..3 {
            assert!((b[k] - r.field_mt[k]).abs() < 1e-9, "{r:?}");
        }
        assert!(r.coil_currents_a.iter().zip(&s.max_current_a).all(|(i, m)| i.abs() <= *m));
        let on = r.sma_current_ma[1];
        let heating_or_held = r.t_s >= 1.0 - 1e-12 && r.t_s < 9.5 + 4.0 / 3.0 - 1e-9;
        assert_eq!(on, if heating_or_held { 130.0 } else { 0.0 }, "t {} step {}", r.t_s, r.step);
        assert_eq!(r.sma_current_ma[0], 0.0);
    }
    // 4 mT along +y at t = 1 s: only the y pair, 4/8.99 of its 5 A
    let r = s.rows.iter().find(|r| (r.t_s - 1.0).abs() < 1e-9).unwrap();
    assert!(r.coil_currents_a[0].abs() < 1e-9 && (r.coil_currents_a[1] - 5.0 * 4.0 / 8.99).abs() < 0.01, "{r:?}");
    // the turn interpolates the direction: half way (t = 9 + 2/3 s) at 60°
    let r = s
        .rows
        .iter()
        .min_by(|a, b| (a.t_s - (9.0 + 2.0 / 3.0)).abs().total_cmp(&(b.t_s - (9.0 + 2.0 / 3.0)).abs()))
        .unwrap();
    assert!((r.field_deg - (90.0 - 45.0 * (r.t_s - 9.0))).abs() < 1e-9 && (r.field_magnitude_mt - 4.0).abs() < 1e-12);
    let csv = s.to_csv();
    assert!(csv.starts_with("t_s,step,ix_a,iy_a,iz_a,bx_mt,by_mt,bz_mt,b_mt,field_deg,sma_ma:MRM-2,sma_ma:MRM-1\n"));
    assert_eq!(csv.lines().count(), s.rows.len() + 1);
}

/// The schedule written as a scenario of coil and heat steps on paper-hcs (centred on the
/// robot) and followed by `simulate` ends where the original (ideal uniform field) ends:
/// tip angle within 0.3° and position within 0.3 mm (observed 0.12°, 0.10 mm: the coils'
/// field is within about 1 % of the centre field over the robot), MRM-1's psi within 0.3°
/// (observed −20.62° against −20.72°), the same contact state, and every frame converged and stable.
#[test]
fn the_schedule_as_a_scenario_reproduces_the_end_state() {
    let original = turn();
    let s = schedule(&original, &hcs(), &ScheduleOptions::default()).unwrap();
    let text = s.to_scenario_toml(&original, "paper-hcs", robot_centre_mm(&original.robot)).unwrap();
    let played = file::from_toml_str(&text, "schedule.toml", None).unwrap();
    assert!(played.drive.is_some() && played.steps.len() == original.steps.len());
    let a = simulate::run(&original, ModelKind::Rod).unwrap();
    let b = simulate::run(&played, ModelKind::Rod).unwrap();
    let (fa, fb) = (a.frames.last().unwrap(), b.frames.last().unwrap());
    let psi = |f: &crate::scenario::SimFrame| f.modules.iter().find(|m| m.name == "MRM-1").unwrap().psi_deg;
    let d_angle = (fa.tip.angle_deg - fb.tip.angle_deg).abs();
    let d_pos = (fa.tip.position_mm[0] - fb.tip.position_mm[0]).hypot(fa.tip.position_mm[1] - fb.tip.position_mm[1]);
    assert!(d_angle < 0.3 && d_pos < 0.3, "tip {d_angle}° {d_pos} mm");
    assert!((psi(fa) - psi(fb)).abs() < 0.3, "psi {} vs {}", psi(fa), psi(fb));
    assert_eq!(fa.in_contact, fb.in_contact);
    assert!(b.frames.iter().all(|f| f.converged && f.stable));
    // MRM-1 did turn and come back part of the way: the heat steps ran
    assert!(b.heat[0].psi_peak_deg < -90.0, "{:?}", b.heat[0]);
    assert_eq!(a.events.len(), b.events.len());
}

/// Limits: a field the coils cannot make names the row, the step, the pair and its limit;
/// a heating current outside the SMA's range names the step; a scenario already driven by
/// sources is refused.
#[test]
fn limits_and_unschedulable_steps_are_named() {
    let high = TURN.replace("magnitude_mt = 6.0", "magnitude_mt = 11.0");
    let sc = file::from_toml_str(&high, "high.toml", None).unwrap();
    let e = refused(schedule(&sc, &hcs(), &ScheduleOptions::default()));
    assert!(e.contains("step 'raise'") && e.contains("row ") && e.contains("x pair") && e.contains("limit"), "{e}");
    let o = ScheduleOptions { sma_range_ma: [0.0, 100.0], ..ScheduleOptions::default() };
    let e = refused(schedule(&turn(), &hcs(), &o));
    assert!(e.contains("step 'heat'") && e.contains("130 mA") && e.contains("0–100 mA"), "{e}");
    let e = refused(schedule(&Scenario::builtin("paper-hcs-sequence").unwrap(), &hcs(), &ScheduleOptions::default()));
    assert!(e.contains("already driven"), "{e}");
    for bad in [
        ScheduleOptions { rate_hz: 0.0, ..ScheduleOptions::default() },
        ScheduleOptions { rotation_deg_per_s: f64::NAN, ..ScheduleOptions::default() },
        ScheduleOptions { sma_range_ma: [10.0, 5.0], ..ScheduleOptions::default() },
    ] {
        assert!(schedule(&turn(), &hcs(), &bad).is_err());
    }
    let uniform =
        SourceSet::from_toml_str("[[sources]]\nkind = \"uniform\"\nb_mt = [0.0, 4.0, 0.0]\n", "u.toml").unwrap();
    assert!(schedule(&turn(), &uniform, &ScheduleOptions::default()).is_err(), "no coil system");
}

/// The message of an error that must happen (without printing a large Ok value).
fn refused<T>(r: crate::Result<T>) -> String {
    match r {
        Ok(_) => panic!("should be refused"),
        Err(e) => e.to_string(),
    }
}

/// A plan made by the planner (paper-rmcr, rod, from straight at 4 mT; tip at 220° with the
/// field kept within 60° of its start, so MRM-1 must be reprogrammed twice: −45°, −90°)
/// is scheduled: each reprogram step becomes a 130 mA heat step that delivers its psi to
/// within one stick–slip slide (observed −43.98° and −89.65°), with a hold current below
/// the heating current after it. The schedule's scenario (paper-hcs coils, heat steps),
/// simulated, ends at the plan's end: tip within 1.5° and 1.5 mm (observed 0.15°, 0.1 mm),
/// MRM-1's psi within 1.5°, no contact as in the plan.
#[test]
fn a_plan_is_scheduled_and_its_schedule_reaches_the_plans_end() {
    use crate::models::{Model, ModelOptions, Resolution};
    use crate::planning::{PlanOptions, PlanStart, PlanTarget, plan};
    let robot = crate::robot::Robot::builtin("paper-rmcr").unwrap();
    let start = PlanStart::straight(&robot, 4.0, 90.0, Resolution::from_deg_mt(5.0, 0.5).unwrap()).unwrap();
    let target = PlanTarget::new(&robot, crate::inverse::Target::new(220.0, None).unwrap(), vec![]).unwrap();
    let options = PlanOptions { field_span_deg: 60.0, ..PlanOptions::default() };
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let p = plan(model, &start, &target, &options).unwrap();
    assert!(p.reached(), "{:?}", p.stop);
    let planned = p.scenario(&start);
    let asked: Vec<f64> = planned
        .steps
        .iter()
        .filter_map(|s| match s.action {
            Action::Reprogram { to, .. } => Some(to.to_degrees()),
            _ => None,
        })
        .collect();
    assert_eq!(asked.len(), 2, "{planned:?}");
    let s = schedule(&planned, &hcs(), &ScheduleOptions::default()).unwrap();
    assert_eq!(s.reprograms.len(), 2);
    for (r, a) in s.reprograms.iter().zip(&asked) {
        assert!((r.target_deg - a).abs() < 1e-9 && (r.reached_deg - a).abs() < 1.5, "{r:?}");
        assert!(r.current_ma == 130.0 && r.duration_s > 0.0 && r.hold_ma > 50.0 && r.hold_ma < 130.0, "{r:?}");
    }
    // MRM-1's column: 130 mA while a reprogram heats, the hold current after it
    let col = s.modules.iter().position(|m| m == "MRM-1").unwrap();
    let last = s.steps.iter().find(|p| p.name == s.reprograms[1].step).unwrap();
    let after = s.rows.iter().find(|r| r.t_s > last.end_s + 1e-9).unwrap();
    assert!((after.sma_current_ma[col] - s.reprograms[1].hold_ma).abs() < 1e-9, "{after:?}");
    let during = s.rows.iter().find(|r| r.t_s > last.start_s + 0.1 && r.t_s < last.end_s).unwrap();
    assert_eq!(during.sma_current_ma[col], 130.0);

    let text = s.to_scenario_toml(&planned, "paper-hcs", robot_centre_mm(&planned.robot)).unwrap();
    let played = file::from_toml_str(&text, "schedule.toml", None).unwrap();
    let a = simulate::run(&planned, ModelKind::Rod).unwrap();
    let b = simulate::run(&played, ModelKind::Rod).unwrap();
    let (fa, fb) = (a.frames.last().unwrap(), b.frames.last().unwrap());
    assert!((fa.tip.angle_deg - p.tip.angle_deg).abs() < 1e-6, "the plan's scenario ends at the plan's end");
    let psi = |f: &crate::scenario::SimFrame| f.modules.iter().find(|m| m.name == "MRM-1").unwrap().psi_deg;
    let d_angle = (fa.tip.angle_deg - fb.tip.angle_deg).abs();
    let d_pos = (fa.tip.position_mm[0] - fb.tip.position_mm[0]).hypot(fa.tip.position_mm[1] - fb.tip.position_mm[1]);
    assert!(d_angle < 1.5 && d_pos < 1.5, "tip {d_angle}° {d_pos} mm");
    assert!((psi(fa) - psi(fb)).abs() < 1.5, "psi {} vs {}", psi(fa), psi(fb));
    assert_eq!(fa.in_contact, fb.in_contact);
    assert!(b.frames.iter().all(|f| f.converged && f.stable));
}

/// The paper's sequence: with Step-1 within MRM-1's reach (−100° instead of −225°) every
/// reprogram step is scheduled — Step-1 and Step-2 (MRM-2 to −45°, inside its reach of
/// about −47°) heat to within 1.5°, Step-4 and Step-5 (back to 0°) cool until the SMAS is
/// cold, ending a few degrees short of rest where friction holds the housing (observed
/// −8.3° and −1.0°), with no hold current. As written, Step-1 (−225°) is beyond the reach
/// at 130 mA and is refused naming the step, the target and the reach (≈ −126° in 30 s);
/// a psi on the far side of rest is refused too.
#[test]
fn the_paper_sequence_is_scheduled_within_the_reach_and_refused_beyond_it() {
    let text = Scenario::builtin_text("paper-sequence").unwrap().replace("to_deg = -225.0", "to_deg = -100.0");
    let sc = file::from_toml_str(&text, "paper-sequence-100.toml", None).unwrap();
    let s = schedule(&sc, &hcs(), &ScheduleOptions::default()).unwrap();
    let names: Vec<&str> = s.reprograms.iter().map(|r| r.step.as_str()).collect();
    assert_eq!(names, ["Step-1", "Step-2", "Step-4", "Step-5"]);
    for r in &s.reprograms[..2] {
        assert!((r.reached_deg - r.target_deg).abs() < 1.5 && r.current_ma == 130.0 && r.hold_ma > 0.0, "{r:?}");
    }
    for r in &s.reprograms[2..] {
        assert!(r.target_deg == 0.0 && r.current_ma == 0.0 && r.hold_ma == 0.0, "{r:?}");
        assert!(r.reached_deg < 0.0 && r.reached_deg > -10.0 && r.duration_s > 1.0, "{r:?}");
    }
    let e = refused(schedule(&Scenario::builtin("paper-sequence").unwrap(), &hcs(), &ScheduleOptions::default()));
    assert!(e.contains("step 'Step-1'") && e.contains("-225°") && e.contains("beyond the module's reach"), "{e}");
    let reach: f64 = e.split("turns it to ").nth(1).unwrap().split('°').next().unwrap().parse().unwrap();
    assert!((-135.0..-110.0).contains(&reach), "{e}");
    let far = text.replace("to_deg = -100.0", "to_deg = 30.0");
    let sc = file::from_toml_str(&far, "far.toml", None).unwrap();
    let e = refused(schedule(&sc, &hcs(), &ScheduleOptions::default()));
    assert!(e.contains("step 'Step-1'") && e.contains("30°") && e.contains("psi ≤ 0°"), "{e}");
}
