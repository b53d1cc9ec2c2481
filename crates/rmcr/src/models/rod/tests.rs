//! Tests of the rod model against closed forms, the pcc model and published values.

use super::*;
use crate::magnetics::UniformField;
use crate::models::pcc::{self, PccOptions};
use crate::models::{Event, EventKind, PathModel};

pub(crate) fn controls(b_mt: f64, field_deg: f64, psi_deg: &[f64]) -> Controls {
    let a = field_deg.to_radians();
    let b = Vector2::new(a.cos(), a.sin()) * b_mt * 1e-3;
    Controls::from_parts(nalgebra::Vector3::new(b.x, b.y, 0.0), psi_deg.iter().map(|p| p.to_radians()).collect())
}

/// (field_deg, psi MRM-2, psi MRM-1) along the paper's five steps, 1° apart.
pub(crate) fn paper_path() -> Vec<(&'static str, f64, f64, f64)> {
    paper_path_with(45.0)
}

/// [`paper_path`] with MRM-2's Step-2 target `psi2` (degrees).
pub(crate) fn paper_path_with(psi2: f64) -> Vec<(&'static str, f64, f64, f64)> {
    let mut out = vec![("start", 90.0, 0.0, 0.0)];
    let mut push = |name, f0: f64, f1: f64, p20: f64, p21: f64, p10: f64, p11: f64| {
        let n = [(f1 - f0).abs(), (p21 - p20).abs(), (p11 - p10).abs()].iter().fold(0.0_f64, |a, b| a.max(*b)).ceil()
            as usize;
        for k in 1..=n {
            let t = k as f64 / n as f64;
            out.push((name, f0 + t * (f1 - f0), p20 + t * (p21 - p20), p10 + t * (p11 - p10)));
        }
    };
    push("Step-1", 90.0, 90.0, 0.0, 0.0, 0.0, -225.0);
    push("Step-2", 90.0, 90.0, 0.0, psi2, -225.0, -225.0);
    push("Step-3", 90.0, 0.0, psi2, psi2, -225.0, -225.0);
    push("Step-3", 0.0, 180.0, psi2, psi2, -225.0, -225.0);
    push("Step-3", 180.0, 90.0, psi2, psi2, -225.0, -225.0);
    push("Step-4", 90.0, 90.0, psi2, psi2, -225.0, 0.0);
    push("Step-5", 90.0, 90.0, psi2, 0.0, 0.0, 0.0);
    out
}

/// Diagnostic run of the paper's sequence with stiffness multipliers from the environment
/// (RMCR_EXPLORE_E_ECOFLEX, RMCR_EXPLORE_E_DRAGON); prints the events and tip angles.
#[test]
#[ignore = "diagnostic printout, not a check"]
fn explore_paper_sequence() {
    let scale = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(1.0);
    let mut robot = Robot::builtin("paper-rmcr").unwrap();
    for p in &mut robot.parts {
        if let Part::Segment(s) = p {
            s.material.youngs_modulus *= if s.material.name == "ecoflex-00-30" {
                scale("RMCR_EXPLORE_E_ECOFLEX")
            } else {
                scale("RMCR_EXPLORE_E_DRAGON")
            };
        }
    }
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let path = paper_path_with(
        scale("RMCR_EXPLORE_STEP2_DEG").clamp(-360.0, 360.0)
            * if std::env::var("RMCR_EXPLORE_STEP2_DEG").is_ok() { 1.0 } else { 45.0 },
    );
    let (events, reports) = drive(&model, &path);
    for (k, name, e) in &events {
        let p = path[k + 1];
        println!(
            "{name} (field {:.0}, psi2 {:.0}, psi1 {:.0}): {:?} tip {:.1} -> {:.1}, d {:?}",
            p.1, p.2, p.3, e.kind, e.tip_before.angle_deg, e.tip_after.angle_deg, e.module_distance_mm
        );
    }
    for step in ["Step-1", "Step-2", "Step-3", "Step-4", "Step-5"] {
        let tips: Vec<f64> = reports.iter().filter(|r| r.0 == step).map(|r| r.1.tip.angle_deg).collect();
        let last = reports.iter().rfind(|r| r.0 == step).unwrap();
        println!(
            "{step}: tip {:.1}..{:.1}, end {:.1}, contacts at end {:?}",
            tips.iter().cloned().fold(f64::INFINITY, f64::min),
            tips.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            last.1.tip.angle_deg,
            last.1.contacts.iter().map(|c| format!("{}-{} {:.1} mN", c.a, c.b, c.normal_force_mn)).collect::<Vec<_>>()
        );
    }
}

#[test]
fn rod_agrees_with_pcc_without_interaction_contact_gravity() {
    let opts = RodOptions::default().with_interaction(false).with_contact(false);
    for (p2, p1) in [(0.0, -90.0), (45.0, -225.0), (-60.0, 30.0)] {
        let robot =
            Robot::builtin("paper-rmcr").unwrap().with_psi_deg("MRM-2", p2).unwrap().with_psi_deg("MRM-1", p1).unwrap();
        let field = UniformField::from_mt_deg(4.0, 90.0);
        let rod = solve_from_straight(&robot, &field, &opts).unwrap();
        let pcc = pcc::solve_from_straight(&robot, &field, &PccOptions::default()).unwrap();
        assert!(rod.converged && rod.stable);
        assert!(
            (rod.tip.angle_deg - pcc.tip.angle_deg).abs() < 0.01,
            "psi ({p2}, {p1}): rod {} pcc {}",
            rod.tip.angle_deg,
            pcc.tip.angle_deg
        );
        for (a, b) in rod.modules.iter().zip(&pcc.modules) {
            assert!((a.axis_angle_deg - b.axis_angle_deg).abs() < 0.01);
        }
        for (a, b) in rod.segments.iter().zip(&pcc.segments) {
            assert!(
                (a.curvature_per_mm - b.curvature_per_mm).abs() < 1e-6,
                "{} {}",
                a.curvature_per_mm,
                b.curvature_per_mm
            );
        }
    }
}

/// A straight cantilever: one solid segment of length `l_mm`, optionally magnetised
/// along its axis, then (optionally) a tiny tip module carrying a dipole.
pub(crate) fn cantilever(l_mm: f64, magnetization: Option<f64>, tip_moment: Option<f64>) -> Robot {
    use crate::robot::{Base, Magnet, Magnetization, Material, Module, Segment};
    let mut parts = vec![Part::Segment(Segment {
        name: "rod".into(),
        length: l_mm * MM,
        outer_diameter: 1.0 * MM,
        inner_diameter: 0.0,
        material: Material { name: "test".into(), youngs_modulus: 1.0e6, density: 1000.0, poisson_ratio: None },
        magnetization: magnetization.map(|m| Magnetization { magnitude: m, angle: 0.0 }),
    })];
    if let Some(m) = tip_moment {
        parts.push(Part::Module(Module {
            name: "tip".into(),
            length: 1e-5 * MM,
            diameter: 1e-5 * MM,
            mass: 0.0,
            reprogrammable: true,
            psi: 0.0,
            magnet: Magnet { moment: m, geometry: None },
            reprogramming_axis: None,
            psi_range: None,
        }));
    }
    Robot { name: "cantilever".into(), base: Base::default(), parts, loads: vec![] }
}

fn ei_of(robot: &Robot) -> f64 {
    robot.segments().next().map(|s| s.bending_stiffness()).unwrap_or(f64::NAN)
}

#[test]
fn elastica_table_case_4() {
    // Bisshopp & Drucker (1945); Mattiasson (1981) Table 1: (α, w/L, 1 − x/L).
    let table = [(1.0, 0.30172, 0.05643), (2.0, 0.49346, 0.16064), (5.0, 0.71379, 0.38763), (10.0, 0.81061, 0.55500)];
    let l = 50.0 * MM;
    for (alpha, w, x) in table {
        let mut robot = cantilever(50.0, None, None);
        let p = alpha * ei_of(&robot) / (l * l);
        // base tangent +y; load along +x, perpendicular to it
        robot.loads.push(crate::robot::DeadLoad { at: LoadPoint::Tip, force: Vector2::new(p, 0.0), moment: 0.0 });
        let eq = solve_from_straight(&robot, &UniformField::from_mt_deg(0.0, 0.0), &RodOptions::default()).unwrap();
        assert!(eq.converged && eq.stable);
        let [tx, ty] = eq.tip.position_mm;
        let (w_rod, x_rod) = (tx / 50.0, 1.0 - ty / 50.0);
        assert!((w_rod - w).abs() < 1e-3, "α = {alpha}: w/L {w_rod} vs {w}");
        assert!((x_rod - x).abs() < 1e-3, "α = {alpha}: 1 − x/L {x_rod} vs {x}");
    }
}

#[test]
fn end_moment_closes_a_circle_case_1() {
    let mut robot = cantilever(50.0, None, None);
    let ei = ei_of(&robot);
    let m = std::f64::consts::PI * ei / (50.0 * MM); // half circle: tip angle π
    robot.loads.push(crate::robot::DeadLoad { at: LoadPoint::Tip, force: Vector2::zeros(), moment: m });
    let eq = solve_from_straight(&robot, &UniformField::from_mt_deg(0.0, 0.0), &RodOptions::default()).unwrap();
    assert!((eq.tip.angle_deg - 270.0).abs() < 1e-6, "tip angle {}", eq.tip.angle_deg);
    // a half circle of diameter 2L/π: tip at (−2L/π, 0)
    assert!((eq.tip.position_mm[0] + 100.0 / std::f64::consts::PI).abs() < 0.02);
    assert!(eq.tip.position_mm[1].abs() < 0.02);
}

#[test]
fn tip_magnet_in_uniform_field_case_2() {
    // k = mBL/EI = 1, field perpendicular to the base tangent (+x for a base along +y).
    let probe = cantilever(50.0, None, Some(1.0));
    let (ei, l, b) = (ei_of(&probe), 50.0 * MM, 5e-3);
    let m = ei / (b * l);
    let robot = cantilever(50.0, None, Some(m));
    let eq = solve_from_straight(&robot, &UniformField::from_mt_deg(5.0, 0.0), &RodOptions::default()).unwrap();
    let theta = 90.0 - eq.tip.angle_deg; // rotation toward the field, degrees
    assert!((theta.to_radians() - 0.7390851).abs() < 1e-5, "tip rotation {theta}°");
    let [x, y] = eq.tip.position_mm;
    assert!((y / 50.0 - 0.91141).abs() < 2e-4 && (x / 50.0 - 0.35302).abs() < 2e-4, "tip ({x}, {y})");
}

/// θ'' + λ sin(φ − θ) = 0, θ(0) = 0, θ'(1) = 0: RK4 shooting on θ'(0) with bisection.
/// Returns θ(1) on the branch with θ'(0) of the sign of `sign`.
fn hard_magnetic_shooting(lambda: f64, phi: f64, sign: f64) -> f64 {
    let n = 2000;
    let run = |q: f64| {
        let (mut th, mut dth) = (0.0_f64, q);
        let h = 1.0 / n as f64;
        let f = |t: f64| -lambda * (phi - t).sin();
        for _ in 0..n {
            let (k1t, k1d) = (dth, f(th));
            let (k2t, k2d) = (dth + 0.5 * h * k1d, f(th + 0.5 * h * k1t));
            let (k3t, k3d) = (dth + 0.5 * h * k2d, f(th + 0.5 * h * k2t));
            let (k4t, k4d) = (dth + h * k3d, f(th + h * k3t));
            th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
            dth += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        }
        (th, dth)
    };
    // scan from 0 outward for the first sign change of θ'(1)
    let mut lo = 1e-9 * sign;
    let mut flo = run(lo).1;
    let mut hi = lo;
    for k in 1..4000 {
        hi = sign * k as f64 * 0.005;
        if run(hi).1.signum() != flo.signum() {
            break;
        }
        lo = hi;
        flo = run(lo).1;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if run(mid).1.signum() == flo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    run(0.5 * (lo + hi)).0
}

fn hard_magnetic_rod(lambda: f64, field_deg_from_base: f64) -> Equilibrium {
    let magnetization = 1.0e5;
    let probe = cantilever(50.0, Some(magnetization), None);
    let seg = probe.segments().next().cloned().unwrap();
    let l = seg.length;
    let b = lambda * seg.bending_stiffness() / (magnetization * seg.area() * l * l);
    // base tangent at 90°: field at 90° − φ bends the rod clockwise toward it
    let field = UniformField::from_mt_deg(b * 1e3, 90.0 - field_deg_from_base);
    solve_from_straight(&probe, &field, &RodOptions::default()).unwrap()
}

#[test]
fn hard_magnetic_elastica_case_5() {
    for (lambda, phi) in [(1.0, 90.0), (3.0, 90.0), (2.0, 135.0)] {
        let eq = hard_magnetic_rod(lambda, phi);
        let rod = (90.0 - eq.tip.angle_deg).to_radians();
        let shot = hard_magnetic_shooting(lambda, phi.to_radians(), 1.0);
        assert!((rod - shot).abs() < 1e-3 * shot.abs().max(1.0), "λ {lambda}, φ {phi}: rod {rod} shooting {shot}");
    }
}

#[test]
fn hard_magnetic_buckling_at_pi_squared_over_four() {
    let lc = std::f64::consts::PI.powi(2) / 4.0;
    // below: the straight rod is stable; above: it buckles onto the shooting branch
    let below = hard_magnetic_rod(0.98 * lc, 180.0);
    assert!(below.stable && (below.tip.angle_deg - 90.0).abs() < 1e-9 && below.min_eigenvalue.is_some_and(|l| l > 0.0));
    let above = hard_magnetic_rod(1.3 * lc, 180.0);
    assert!(above.stable);
    let rod = (90.0 - above.tip.angle_deg).to_radians();
    let shot = hard_magnetic_shooting(1.3 * lc, std::f64::consts::PI, rod.signum());
    assert!(shot.abs() > 0.5 && (rod - shot).abs() < 2e-3, "rod {rod} shooting {shot}");
    // discrete critical load: the straight state's smallest eigenvalue changes sign within 1 %
    let eig_straight = |lambda: f64| {
        let robot = cantilever(50.0, Some(1.0e5), None);
        let seg = robot.segments().next().cloned().unwrap();
        let b = lambda * seg.bending_stiffness() / (1.0e5 * seg.area() * seg.length * seg.length);
        let model = RodModel::new(&robot, RodOptions::default()).unwrap();
        let c = Controls::from_parts(nalgebra::Vector3::new(0.0, -b, 0.0), vec![]);
        model.equilibrium(&model.straight(), &c).unwrap().min_eigenvalue.unwrap()
    };
    assert!(eig_straight(0.99 * lc) > 0.0 && eig_straight(1.01 * lc) < 0.0);
}

/// Events with the increment index and step name, and (step name, report, clearance mm)
/// after every increment.
type Driven = (Vec<(usize, &'static str, Event)>, Vec<(&'static str, Equilibrium, f64)>);

/// Follows `path` (field deg, psi MRM-2, psi MRM-1 per point) one increment per
/// `follow` call, as the scenario engine does; returns the events (with the index of the
/// increment) and the reports after every increment.
pub(crate) fn drive(model: &RodModel, path: &[(&'static str, f64, f64, f64)]) -> Driven {
    let mut state = model.straight();
    let mut events = Vec::new();
    let mut reports = Vec::new();
    for (k, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let ca = controls(4.0, a.1, &[a.2, a.3]);
        let cb = controls(4.0, b.1, &[b.2, b.3]);
        let cb2 = cb.clone();
        let p = move |s: f64| {
            Controls::from_parts(
                ca.b * (1.0 - s) + cb2.b * s,
                ca.psi.iter().zip(&cb2.psi).map(|(x, y)| x * (1.0 - s) + y * s).collect(),
            )
        };
        let (next, ev) = model.follow(&state, &p).unwrap_or_else(|e| panic!("{} at {:?}: {e}", b.0, b));
        state = next;
        events.extend(ev.into_iter().map(|e| (k, b.0, e)));
        let clearance = model.clearance_mm(&state);
        reports.push((b.0, model.report(&state, &cb).unwrap(), clearance));
    }
    (events, reports)
}

#[test]
fn two_modules_snap_together_attach_and_detach_when_magnetisation_turns_away() {
    // paper-rmcr, 4 mT at 90°: MRM-1 turned 0 → −225° curls the robot until the modules'
    // attraction snaps them together (snap + attach); turning MRM-2 to +45° then turns its
    // moment away from MRM-1's and they separate (detach).
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let path: Vec<_> =
        paper_path().into_iter().filter(|p| p.0 == "start" || p.0 == "Step-1" || p.0 == "Step-2").collect();
    let (events, reports) = drive(&model, &path);
    let kinds: Vec<_> = events.iter().map(|(k, name, e)| (*k, *name, e.kind)).collect();
    let attach =
        events.iter().find(|(_, n, e)| *n == "Step-1" && e.kind == EventKind::Attach).expect("attach in Step-1");
    assert!(events.iter().any(|(k, n, e)| *n == "Step-1" && e.kind == EventKind::Snap && *k == attach.0), "{kinds:?}");
    let d = attach.2.module_distance_mm.unwrap();
    assert!(d > 6.0 && d < 15.0, "module centre distance at contact {d} mm");
    let detach =
        events.iter().find(|(_, n, e)| *n == "Step-2" && e.kind == EventKind::Detach).expect("detach in Step-2");
    assert!(detach.0 > attach.0);
    // every solved state converged, and nothing penetrates (clearance > −1 µm)
    for (name, eq, clearance) in &reports {
        assert!(eq.converged, "{name}: not converged");
        assert!(*clearance > -1e-3, "{name}: clearance {clearance} mm");
    }
    // Step-size independence: the whole of Step-1 in a single `follow` call finds the same
    // snap/attach, at the same control value to within the 1° resolution.
    let c0 = controls(4.0, 90.0, &[0.0, 0.0]);
    let c1 = controls(4.0, 90.0, &[0.0, -225.0]);
    let (_, ev) = model
        .follow(&model.straight(), &|s| Controls::from_parts(c0.b, vec![0.0, c0.psi[1] * (1.0 - s) + c1.psi[1] * s]))
        .unwrap();
    let one = ev.iter().find(|e| e.kind == EventKind::Attach).expect("attach in one call");
    assert!(ev.iter().any(|e| e.kind == EventKind::Snap));
    let psi_one = -225.0 * one.at;
    let psi_inc = -(attach.0 as f64 + attach.2.at);
    assert!((psi_one - psi_inc).abs() < 1.0, "attach at psi {psi_one}° (one call) vs {psi_inc}° (1° increments)");
}

/// Drives the paper's five steps (docs/scenarios.md) at 1° increments with MRM-2's Step-2
/// target `psi2` and checks the paper's narrative: a curl in Step-1, attached at the end
/// of Step-2, no detach in Step-3, a detach in Step-4, the final tip within 1° of the start.
fn paper_narrative(psi2: f64) -> std::result::Result<(), String> {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let (events, reports) = drive(&model, &paper_path_with(psi2));
    let tip0 = 90.0;
    let curl = reports.iter().filter(|r| r.0 == "Step-1").map(|r| (r.1.tip.angle_deg - tip0).abs()).fold(0.0, f64::max);
    if curl < 90.0 {
        return Err(format!("Step-1 turns the tip by only {curl}°"));
    }
    let mut attached = false;
    for (_, n, e) in events.iter().filter(|(_, n, _)| *n == "Step-1" || *n == "Step-2") {
        match e.kind {
            EventKind::Attach => attached = true,
            EventKind::Detach => attached = false,
            EventKind::Snap => {}
        }
        if e.kind == EventKind::Detach {
            return Err(format!("detach in {n} at {:.3} of an increment", e.at));
        }
    }
    if !attached {
        return Err("not attached at the end of Step-2".into());
    }
    if events.iter().any(|(_, n, e)| *n == "Step-3" && e.kind == EventKind::Detach) {
        return Err("detach in Step-3".into());
    }
    if !events.iter().any(|(_, n, e)| *n == "Step-4" && e.kind == EventKind::Detach) {
        return Err("no detach in Step-4".into());
    }
    let last = &reports.last().unwrap().1;
    if (last.tip.angle_deg - tip0).abs() > 1.0 {
        return Err(format!("final tip angle {}°", last.tip.angle_deg));
    }
    for (name, eq, clearance) in &reports {
        if !(eq.converged && *clearance > -1e-3) {
            return Err(format!("{name}: converged {} clearance {clearance} mm", eq.converged));
        }
    }
    Ok(())
}

/// The paper's sequence with Step-2 as its text prints it (built-in `paper-sequence-as-written`,
/// MRM-2 psi 0 → +45°)
/// does not give the paper's narrative with the default physics, and this test pins what
/// the model does instead: the modules attach during Step-1 (snap at psi ≈ −218°) and
/// separate during Step-2 (psi ≈ +26°). Step-1 curls the robot counter-clockwise and leaves
/// MRM-1 on the −x side of MRM-2; turning MRM-2's moment counter-clockwise makes the field
/// tilt MRM-2 clockwise, away from MRM-1, and turns its moment away from the attracting
/// orientation. This holds for 2× changes of either modulus; see docs/rod-model.md,
/// "The paper's sequence".
#[test]
fn paper_sequence_as_specified_separates_in_step_2() {
    let e = paper_narrative(45.0).unwrap_err();
    assert!(e.starts_with("detach in Step-2"), "{e}");
}

/// The same sequence with MRM-2 turned toward MRM-1 in Step-2 (psi 0 → −45°, the built-in
/// `paper-sequence`): the paper's narrative holds — attach in Step-1, held through Steps
/// 2–3 (≈ 117 mN contact force), detach in Step-4, final tip within 1°. Kept as a
/// regression test of the rod model's snap/attach/detach machinery along a long path;
/// the reading is discussed in docs/scenarios.md.
#[test]
fn paper_sequence_with_mrm2_turned_clockwise() {
    paper_narrative(-45.0).unwrap();
}

#[test]
fn bad_options_and_controls_are_refused_with_their_names() {
    let e = RodOptions::default().with_elements_per_mm(0.0).unwrap_err().to_string();
    assert!(e.contains("elements per mm"), "{e}");
    let e = RodOptions::default().with_gravity(Some([0.0, 0.0])).unwrap_err().to_string();
    assert!(e.contains("gravity"), "{e}");
    let e = RodOptions::default().with_tolerance(0.1).unwrap_err().to_string();
    assert!(e.contains("tolerance"), "{e}");
    let e = RodOptions::default().with_barrier(5.0, 1.0).unwrap_err().to_string();
    assert!(e.contains("barrier reach"), "{e}");
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let e = model.solve(&model.straight(), &controls(4.0, 90.0, &[0.0])).unwrap_err().to_string();
    assert!(e.contains("1 psi values given for 2 modules"), "{e}");
    let e = model.solve(&model.straight(), &controls(4.0, 90.0, &[0.0, f64::NAN])).unwrap_err().to_string();
    assert!(e.contains("psi"), "{e}");
}

#[test]
fn warm_started_solves_take_few_newton_iterations() {
    // Pins solver effort: 1° of reprogramming from an equilibrium converges in ≤ 4 steps.
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let (state, _) = model.follow(&model.straight(), &|s| controls(4.0, 90.0, &[0.0, -90.0 * s])).unwrap();
    let next = model.solve(&state, &controls(4.0, 90.0, &[0.0, -91.0])).unwrap();
    assert!(next.stable && next.residual <= 1e-9);
    assert!((1..=4).contains(&next.iterations), "{} iterations", next.iterations);
    // an equilibrium is recognised as converged without a step
    assert_eq!(model.solve(&next, &controls(4.0, 90.0, &[0.0, -91.0])).unwrap().iterations, 0);
}
