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
    PlanStart::straight(robot, 4.0, 90.0, Resolution::from_deg_mt(5.0, 0.5).unwrap()).unwrap()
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
        eprintln!(
            "  {:?} {:.2} s tip {:.2} {:?} events {}",
            m.action,
            m.cost_s,
            m.tip.angle_deg,
            m.contacts,
            m.events.len()
        );
    }
    assert!(p.reached(), "{:?}", p.stop);
    assert!(p.attached && p.error_deg.abs() <= 0.01, "{p:?}");
}

/// The plan's scenario file, read back and simulated as `rmcr simulate` does, ends at the
/// plan's tip (to round-off) with the modules in contact.
#[test]
fn the_plans_scenario_file_simulates_to_the_target() {
    let robot = paper(Some([-225.0, 0.0]));
    let s = start(&robot);
    let p = plan(rod(&robot), &s, &attached_300(&robot), &PlanOptions::default()).unwrap();
    assert!(p.reached());
    let mut sc = p.scenario(&s);
    sc.name = "plan-test".into();
    let text = scenario_toml(&sc, "paper-rmcr", "rod", &["a test".into()]);
    let read = crate::scenario::file::from_toml_str(&text, "<plan>", None).unwrap();
    assert_eq!(read.steps.len(), p.moves.len());
    let sim = crate::scenario::simulate::run(&read, ModelKind::Rod).unwrap();
    let last = sim.frames.last().unwrap();
    assert!((last.tip.angle_deg - 300.0).abs() <= 0.01, "{:?}", last.tip);
    assert!((last.tip.angle_deg - p.tip.angle_deg).abs() < 1e-9, "{:?} vs {:?}", last.tip, p.tip);
    assert!(last.in_contact && last.converged && last.stable);
    assert!(sim.summary.all_converged_stable);
}

/// With snaps forbidden the plan, if any, meets none; reported either way.
#[test]
fn forbidden_snaps_are_not_on_the_plan() {
    let robot = paper(Some([-225.0, 0.0]));
    let o = PlanOptions { snaps: SnapPolicy::Forbid, ..PlanOptions::default() };
    let p = plan(rod(&robot), &start(&robot), &attached_300(&robot), &o).unwrap();
    eprintln!(
        "forbid: {:?} {:.2} s err {:.2} attached {} edges {}",
        p.stop, p.total_s, p.error_deg, p.attached, p.edges
    );
    assert_eq!(p.snaps().count(), 0);
    assert!(p.reached() || p.stop == PlanStop::Exhausted, "{:?}", p.stop);
    // the default reports the snap its plan takes
    let q = plan(rod(&robot), &start(&robot), &attached_300(&robot), &PlanOptions::default()).unwrap();
    assert!(q.snaps().count() >= 1);
}

/// A target no lattice path reaches: the lattice is searched to the end and the closest node
/// reported (psi kept within 10° of straight: the modules cannot come together).
#[test]
fn an_unreachable_target_exhausts_the_lattice() {
    let robot = paper(Some([-10.0, 0.0]));
    let p = plan(rod(&robot), &start(&robot), &attached_300(&robot), &PlanOptions::default()).unwrap();
    assert_eq!(p.stop, PlanStop::Exhausted);
    assert!(!p.attached && !p.moves.is_empty());
    // every lattice point was reached: 13 field directions × 2 × 2 psi values
    assert!(p.nodes >= 13 * 4, "{}", p.nodes);
}

#[test]
fn bad_targets_and_options_are_refused() {
    let robot = paper(None);
    let t = Target::new(300.0, None).unwrap();
    let e = PlanTarget::new(&robot, t.clone(), vec!["MRM-9".into(), "MRM-1".into()]).unwrap_err().to_string();
    assert!(e.contains("MRM-9") && e.contains("MRM-2"), "{e}");
    let e = PlanTarget::new(&robot, t.clone(), vec!["MRM-1".into()]).unwrap_err().to_string();
    assert!(e.contains("at least two"), "{e}");
    let e = PlanTarget::new(&robot, t.clone(), vec!["MRM-1".into(), "MRM-1".into()]).unwrap_err().to_string();
    assert!(e.contains("twice"), "{e}");
    let target = PlanTarget::new(&robot, t, vec![]).unwrap();
    for o in [
        PlanOptions { field_step_deg: 0.0, ..PlanOptions::default() },
        PlanOptions { psi_step_deg: f64::NAN, ..PlanOptions::default() },
        PlanOptions { slew_deg_per_s: -1.0, ..PlanOptions::default() },
        PlanOptions { field_span_deg: 10.0, ..PlanOptions::default() },
        PlanOptions { max_edges: 0, ..PlanOptions::default() },
        PlanOptions { max_edges: 10_000_000, ..PlanOptions::default() },
        PlanOptions { field_step_deg: 1e-6, ..PlanOptions::default() },
    ] {
        assert!(plan(rod(&robot), &start(&robot), &target, &o).is_err(), "{o:?}");
    }
    assert!(PlanStart::straight(&robot, f64::NAN, 90.0, Resolution::default()).is_err());
    let heated = Scenario::builtin("paper-sequence-heated").unwrap();
    let e = PlanStart::from_scenario(&heated).unwrap_err().to_string();
    assert!(e.contains("reprogram or field"), "{e}");
}

/// The costs: away from rest at the heating rate, toward it at the cooling rate, through it
/// both.
#[test]
fn psi_costs_heat_away_from_rest_and_cool_back() {
    let r = [10.0, 20.0];
    assert_eq!(psi_cost(0.0, -45.0, 0.0, r), 4.5);
    assert_eq!(psi_cost(-45.0, 0.0, 0.0, r), 2.25);
    assert_eq!(psi_cost(-20.0, 20.0, 0.0, r), 1.0 + 2.0);
    let (axis, i0) = psi_axis(-30.0, [-225.0, 0.0], 45.0);
    assert_eq!(axis, vec![-225.0, -210.0, -165.0, -120.0, -75.0, -30.0, 0.0]);
    assert_eq!(i0, 5);
}

/// Part 4: the reach of MRM-1 heated on the robot (the default MRM, 130 mA for 8 s, rod,
/// 4 mT) is about −117°, and the planner's default SMA rates are that heat step's.
/// Planning with that reach for both modules against the paper's −225°: what each reaches.
#[test]
fn the_derived_reach_and_planning_with_it() {
    let robot = paper(None);
    let s = start(&robot);
    let model = rod(&robot);
    let r = reach::derive(&model, &s, "MRM-1", &reach::Heating::default()).unwrap();
    eprintln!("{r:?}");
    assert!((r.peak_deg + 117.0).abs() < 1.5, "{r:?}");
    assert_eq!(r.range_deg[1], 0.0);
    assert!((r.heat_rate_deg_per_s / HEAT_RATE_DEG_PER_S - 1.0).abs() < 0.01, "{r:?}");
    assert!((r.cool_rate_deg_per_s / COOL_RATE_DEG_PER_S - 1.0).abs() < 0.01, "{r:?}");
    let r2 = reach::derive(&model, &s, "MRM-2", &reach::Heating::default()).unwrap();
    eprintln!("{r2:?}");
    let (derived, applied) = reach::with_reach(&robot, &[r.clone(), r2.clone()]).unwrap();
    assert_eq!(applied, vec![true, true]);
    // an explicit range wins
    let (mut kept, applied) = reach::with_reach(&paper(Some([-225.0, 0.0])), std::slice::from_ref(&r)).unwrap();
    assert_eq!(applied, vec![false]);
    assert_eq!(kept.module_mut("MRM-1").unwrap().psi_range.unwrap()[0], (-225f64).to_radians());
    let o = PlanOptions {
        module_rates: vec![
            ("MRM-1".into(), [r.heat_rate_deg_per_s, r.cool_rate_deg_per_s]),
            ("MRM-2".into(), [r2.heat_rate_deg_per_s, r2.cool_rate_deg_per_s]),
        ],
        ..PlanOptions::default()
    };
    let p = plan(rod(&derived), &start(&derived), &attached_300(&derived), &o).unwrap();
    eprintln!(
        "derived: {:?} {:.2} s tip {:.2} attached {} edges {}",
        p.stop, p.total_s, p.tip.angle_deg, p.attached, p.edges
    );
    for m in &p.moves {
        eprintln!("  {:?} {:.2} s tip {:.2} {:?}", m.action, m.cost_s, m.tip.angle_deg, m.contacts);
    }
    // IK keeps to the derived range too: free psi of MRM-1 toward the paper's curl (tip 291°
    // at −225°) stops at the reach
    let ik_start = IkStart::straight(
        rod(&derived),
        Resolution::from_deg_mt(5.0, 0.5).unwrap(),
        &crate::models::Controls::new(&derived).field_mt_deg(4.0, 90.0),
    )
    .unwrap();
    let free = [Input::parse(&derived, "psi:MRM-1").unwrap()];
    let ik = inverse::solve(
        &ik_start,
        &free,
        &Target::new(291.0, None).unwrap(),
        &IkOptions { starts: 1, ..IkOptions::default() },
    )
    .unwrap();
    let closest = ik.closest.expect("unreachable within the reach");
    assert!(closest.values[0] >= r.range_deg[0] - 1e-9, "{closest:?}");
    eprintln!("ik within the reach: {:?}, tip {:.2}", closest.stop, closest.tip.angle_deg);
    // every psi on the plan inside the derived range
    for m in &p.moves {
        if let Move::Reprogram { to_deg, .. } = m.action {
            assert!(to_deg >= r.range_deg[0].min(r2.range_deg[0]) - 1e-9, "{to_deg}");
        }
    }
}

/// The paper's Step-1–3 is a lattice path to the target (MRM-1 0 → −225° in 45° steps at
/// 4 mT, then the field 90° → 150°: tip within the window of 300°, the modules attached),
/// and the plan found is no slower on the same clock (Dijkstra: the fastest lattice path).
#[test]
fn the_plan_is_no_slower_than_the_papers_step_1_to_3() {
    let robot = paper(Some([-225.0, 0.0]));
    let s = start(&robot);
    let target = attached_300(&robot);
    let o = PlanOptions::default();
    let mut f = s.follower(rod(&robot)).unwrap();
    let mut cost = 0.0;
    let mut sp = f.setpoint().clone();
    for k in 1..=5 {
        let (a, b) = (-45.0 * (k - 1) as f64, -45.0 * k as f64);
        sp.psi[1] = b.to_radians();
        f.follow_to(&sp, &mut |_| {}).unwrap();
        cost += psi_cost(a, b, 0.0, [o.heat_rate_deg_per_s, o.cool_rate_deg_per_s]);
    }
    for to in [120.0f64, 150.0] {
        sp.angle = to.to_radians();
        f.follow_to(&sp, &mut |_| {}).unwrap();
        cost += 30.0 / o.slew_deg_per_s;
    }
    let tip = f.equilibrium().tip;
    let contacts = contacts_of(&f);
    assert!((tip.angle_deg - 300.0).abs() <= o.window_deg, "{tip:?}");
    assert!(target.attached_in(&module_contacts(&robot, &contacts)), "{contacts:?}");
    let p = plan(rod(&robot), &s, &target, &o).unwrap();
    let lattice: f64 = p.moves.iter().filter(|m| !m.refined).map(|m| m.cost_s).sum();
    assert!(lattice <= cost + 1e-9, "plan {lattice} s vs the paper's {cost} s");
    assert!(p.total_s < cost, "{} vs {cost}", p.total_s);
}

/// The field magnitude as a lattice axis: with psi held (ranges of one value) and the field
/// within 30° of its start, a tip angle that the robot takes only at 8 mT and 120° (0.5°
/// window, no refinement) is not reachable on the default lattice (magnitude fixed at the
/// start's 4 mT) and is reached with `field_mt_values` = 2, 6, 8 — through a magnitude
/// move costing |ΔB| / 8 mT/s; the plan's scenario, simulated, ends at the plan's tip.
#[test]
fn a_target_reachable_only_at_another_field_magnitude() {
    let mut robot = Robot::builtin("paper-rmcr").unwrap();
    for name in ["MRM-1", "MRM-2"] {
        robot.module_mut(name).unwrap().psi_range = Some([0.0, 0.0]);
    }
    let s = start(&robot);
    let mut f = s.follower(rod(&robot)).unwrap();
    let mut sp = f.setpoint().clone();
    sp.angle = 120f64.to_radians();
    f.follow_to(&sp, &mut |_| {}).unwrap();
    sp.magnitude = 8.0 * MT;
    f.follow_to(&sp, &mut |_| {}).unwrap();
    let goal = f.equilibrium().tip.angle_deg;
    let target = PlanTarget::new(&robot, Target::new(goal, None).unwrap(), vec![]).unwrap();
    let o = PlanOptions { field_span_deg: 30.0, refine: false, window_deg: 0.5, ..PlanOptions::default() };
    let p = plan(rod(&robot), &s, &target, &o).unwrap();
    assert_eq!(p.stop, PlanStop::Exhausted, "{p:?}");
    assert!(p.error_deg.abs() > 0.5, "{}", p.error_deg);
    let o = PlanOptions { field_mt_values: vec![2.0, 6.0, 8.0], ..o };
    let p = plan(rod(&robot), &s, &target, &o).unwrap();
    assert!(p.reached(), "{:?}", p.stop);
    assert!(p.error_deg.abs() <= 0.5, "{}", p.error_deg);
    assert_eq!(p.axes.last().unwrap(), &("field-mt".to_string(), vec![2.0, 4.0, 6.0, 8.0]));
    let mags: Vec<&PlanMove> =
        p.moves.iter().filter(|m| matches!(m.action, Move::Field { magnitude_mt: Some(_), .. })).collect();
    assert!(!mags.is_empty(), "{:?}", p.moves);
    assert!(mags.iter().all(|m| (m.cost_s - 2.0 / 8.0).abs() < 1e-12), "one 2 mT lattice step each: {mags:?}");
    let sim = crate::scenario::simulate::run(&p.scenario(&s), ModelKind::Rod).unwrap();
    let end = sim.frames.last().unwrap();
    assert!((end.tip.angle_deg - p.tip.angle_deg).abs() < 1e-9, "{} vs {}", end.tip.angle_deg, p.tip.angle_deg);
    let bad = PlanOptions { field_mt_values: vec![9.0], ..PlanOptions::default() };
    assert!(bad.check().unwrap_err().to_string().contains("lattice field magnitude"));
}
