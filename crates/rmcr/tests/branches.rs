//! Branch diagrams (docs/branches.md) against what is known: a closed-form fold, the
//! elastica's pitchfork, the paper robot's Step-1 snap, brute-force equilibrium counts.

use rmcr::branches::{self, BranchOptions, Control, Diagram, SpecialKind};
use rmcr::models::{Controls, EventKind, Model, ModelKind, ModelOptions, ModelState, PathModel, ramp_from_straight};
use rmcr::robot::Robot;
use rmcr::robot::file::from_toml_str;
use std::f64::consts::PI;

fn diagram_of(
    robot: &Robot,
    kind: ModelKind,
    controls: &Controls,
    control: &str,
    range: [f64; 2],
    o: &BranchOptions,
) -> Diagram {
    let model = Model::new(kind, robot, &ModelOptions::default()).unwrap();
    let start = ramp_from_straight(&model, controls).unwrap().0;
    let control = Control::parse(control, robot).unwrap();
    branches::diagram(&model, &start, controls, &control, range[0], range[1], o).unwrap()
}

fn folds(d: &Diagram) -> Vec<f64> {
    let mut f: Vec<f64> = d.special.iter().filter(|s| s.kind == SpecialKind::Fold).map(|s| s.point.control).collect();
    f.sort_by(f64::total_cmp);
    f
}

/// One 40 mm silicone rod (E = 1 MPa, 1 mm solid) with a small magnet of moment m at its
/// tip, in a field B along the base tangent: the bending moment is constant, the tip's
/// turn φ solves k φ = m B sin(−ψ − φ) with k = EI/L exactly in both models, and with
/// μ = mB/k > 1 the curve has folds where k = −mB cos(−ψ − φ):
/// φ = ±√(μ² − 1), ψ = ∓(√(μ² − 1) + arccos(−1/μ)) (mod 360°).
fn tip_magnet(mu: f64) -> (Robot, Controls, f64) {
    let ei = 1e6 * PI * 1e-12 / 64.0;
    let k = ei / 0.040;
    let m = mu * k / 4e-3;
    let text = format!(
        r#"name = "tip-magnet"
[[parts]]
kind = "segment"
name = "rod"
length_mm = 40.0
outer_diameter_mm = 1.0
inner_diameter_mm = 0.0
youngs_modulus_mpa = 1.0
[[parts]]
kind = "module"
name = "M"
length_mm = 2.0
diameter_mm = 1.0
mass_g = 0.0
reprogrammable = true
moment_angle_deg = 0.0
moment_a_m2 = {m:e}
"#
    );
    let robot = from_toml_str(&text, "tip-magnet.toml").unwrap();
    let seg = robot.segments().next().unwrap();
    let module = robot.modules().next().unwrap();
    let mu = module.magnet.moment * 4e-3 / (seg.bending_stiffness() / seg.length);
    let controls = Controls::new(&robot).field_mt_deg(4.0, robot.base.angle.to_degrees());
    (robot, controls, mu)
}

#[test]
fn a_tip_magnet_has_its_folds_where_the_closed_form_puts_them() {
    let (robot, controls, mu) = tip_magnet(2.0);
    let f = ((mu * mu - 1.0).sqrt() + (-1.0 / mu).acos()).to_degrees();
    let want = [-f, f - 360.0, 360.0 - f, f];
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let d = diagram_of(&robot, kind, &controls, "psi M", [-360.0, 360.0], &BranchOptions::default());
        let got = folds(&d);
        assert_eq!(got.len(), 4, "{kind:?}: {got:?}");
        let mut want = want.to_vec();
        want.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-8, "{kind:?}: fold at {g}°, closed form {w}° (Δ {:.1e})", g - w);
        }
        // the tip at the fold: φ = ±√(μ² − 1)
        for s in d.special.iter().filter(|s| s.kind == SpecialKind::Fold) {
            let phi = (s.point.tip_angle_deg - 90.0).to_radians();
            assert!((phi.abs() - (mu * mu - 1.0).sqrt()).abs() < 1e-7, "{kind:?}: φ {phi}");
            assert_eq!(s.unstable_before.abs_diff(s.unstable_after), 1);
        }
        // between the folds the branch is unstable (one negative eigenvalue), else stable
        for p in d.branches.iter().flat_map(|b| &b.points) {
            let phi = (p.tip_angle_deg - 90.0).to_radians();
            let h = 1.0 + mu * (-p.control.to_radians() - phi).cos();
            if h.abs() > 1e-6 {
                assert_eq!(p.unstable, usize::from(h < 0.0), "{kind:?}: at psi {} φ {phi}", p.control);
            }
        }
    }
}

/// The equilibria of a diagram at one control value: where its branches cross it, with
/// the stability of the nearer point.
fn crossings(d: &Diagram, at: f64) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    for b in &d.branches {
        for w in b.points.windows(2) {
            let (p, q) = (&w[0], &w[1]);
            if (p.control - at) * (q.control - at) < 0.0 {
                let r = (at - p.control) / (q.control - p.control);
                let tip = p.tip_angle_deg + r * (q.tip_angle_deg - p.tip_angle_deg);
                out.push((tip, if r < 0.5 { p.unstable } else { q.unstable }));
            }
        }
    }
    out
}

#[test]
fn equilibria_at_fixed_controls_match_a_brute_force_count() {
    let (robot, controls, mu) = tip_magnet(2.0);
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let d = diagram_of(&robot, ModelKind::Rod, &controls, "psi M", [-360.0, 360.0], &BranchOptions::default());
    for psi in [-180.0_f64, -100.0, 175.0] {
        let found = crossings(&d, psi);
        // every root of k φ = m B sin(−ψ − φ): a fine scan of φ ∈ [−μ, μ] (|φ| ≤ μ)
        let f = |phi: f64| phi - mu * (-psi.to_radians() - phi).sin();
        let n = 200_000;
        let roots: Vec<f64> = (0..n)
            .map(|i| -mu - 1e-3 + (2.0 * mu + 2e-3) * i as f64 / n as f64)
            .collect::<Vec<_>>()
            .windows(2)
            .filter(|w| f(w[0]) * f(w[1]) < 0.0)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect();
        assert_eq!(found.len(), roots.len(), "psi {psi}: diagram {found:?}, roots {roots:?}");
        // the stable ones: minimised from many random starts (a fixed-seed LCG)
        let c = controls.clone().psi_deg("M", psi).unwrap();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut minima: Vec<f64> = Vec::new();
        let ModelState::Rod(straight) = model.straight() else { unreachable!() };
        let Model::Rod(rod) = &model else { unreachable!() };
        for _ in 0..60 {
            let turn = (2.0 * rand() - 1.0) * 1.5 * PI;
            let mut s = straight.clone();
            let n = s.theta.len();
            for (k, t) in s.theta.iter_mut().enumerate() {
                *t += turn * (k as f64 + 0.5) / n as f64 + 0.3 * (rand() - 0.5);
            }
            let Ok(eq) = rod.solve(&s, &c) else { continue };
            if !eq.stable {
                continue;
            }
            let tip = eq.theta.last().unwrap().to_degrees();
            if !minima.iter().any(|m| (m - tip).abs() < 1e-4) {
                minima.push(tip);
            }
        }
        let stable: Vec<f64> = found.iter().filter(|(_, u)| *u == 0).map(|(t, _)| *t).collect();
        assert_eq!(stable.len(), minima.len(), "psi {psi}: diagram's stable {stable:?}, random starts {minima:?}");
        for m in &minima {
            assert!(stable.iter().any(|t| (t - m).abs() < 0.5), "psi {psi}: minimum at tip {m}° not in {stable:?}");
        }
    }
}

fn paper_diagram(from: f64, to: f64, options: &BranchOptions) -> Diagram {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    diagram_of(&robot, ModelKind::Rod, &controls, "psi MRM-1", [from, to], options)
}

#[test]
fn the_paper_robots_step_1_snap_is_the_fold_of_its_branch() {
    // simulate's snap: Step-1, MRM-1 psi 0 → −225° at 4 mT along +y
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let start = ramp_from_straight(&model, &controls).unwrap().0;
    let path = |s: f64| controls.clone().psi_deg("MRM-1", -225.0 * s).unwrap();
    let (_, events) = model.follow(&start, &path).unwrap();
    let snap = events.iter().find(|e| e.kind == EventKind::Snap).expect("Step-1 snaps");
    let snap_psi = -225.0 * snap.at;
    let coarse = paper_diagram(-250.0, 0.0, &BranchOptions::default());
    let fine = paper_diagram(-250.0, 0.0, &BranchOptions::default().with_steps(0.03, 1e-9).unwrap());
    let first = |d: &Diagram| {
        d.special
            .iter()
            .filter(|s| s.kind == SpecialKind::Fold && s.unstable_before == 0)
            .map(|s| s.point.control)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (a, b) = (first(&coarse), first(&fine));
    assert!((a - b).abs() < 1e-8, "fold at {a}° and {b}° with two steps (Δ {:.1e})", a - b);
    // simulate locates the end of its branch to 1e-6 of the path (2.3e-4°)
    assert!((a - snap_psi).abs() < 5e-4, "fold at {a}°, simulate's snap at {snap_psi}°");
    assert!((a + 217.6).abs() < 0.1, "{a}");
}

/// `rmcr branches --start SCENARIO`: the branch through the state a scenario ends in. From
/// the paper sequence up to Step-3c (modules attached), the diagram along MRM-1's psi
/// starts at the simulation's last frame and its branch folds (stable → unstable) where the
/// paper sequence's Step-4 detaches the modules.
#[test]
fn a_branch_from_a_scenarios_end_starts_at_its_last_frame_and_folds_where_step_4_detaches() {
    use rmcr::scenario::{Scenario, file, follow, simulate};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenarios/paper-sequence-attached.toml");
    let attached = file::from_path(&path).unwrap();
    let model = simulate::model(&attached, ModelKind::Rod).unwrap();
    let sim = simulate::simulate(&model, &attached).unwrap();
    let last = sim.frames.last().unwrap();
    assert!(last.in_contact, "the scenario ends with the modules attached");
    let f = follow::follower_at_end(model.clone(), &attached).unwrap();
    let control = Control::parse("psi MRM-1", &attached.robot).unwrap();
    let d = branches::diagram(&model, f.model_state(), f.controls(), &control, -225.0, 0.0, &BranchOptions::default())
        .unwrap();
    assert_eq!(d.start, -225.0);
    let p = &d.start_point;
    assert!((p.tip_angle_deg - last.tip.angle_deg).abs() < 1e-6, "{} vs {}", p.tip_angle_deg, last.tip.angle_deg);
    for k in 0..2 {
        assert!((p.tip_mm[k] - last.tip.position_mm[k]).abs() < 1e-6, "{:?} vs {:?}", p.tip_mm, last.tip.position_mm);
    }
    assert_eq!(p.unstable, 0);
    // paper-sequence's Step-4 (MRM-1 −225° → 0 from this state) detaches at the fold
    let full = Scenario::builtin("paper-sequence").unwrap();
    let run = simulate::run(&full, ModelKind::Rod).unwrap();
    let detach =
        run.events.iter().find(|e| e.kind == EventKind::Detach && e.step == "Step-4").expect("Step-4 detaches");
    let fold = d
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::Fold && s.branch == 0 && s.unstable_before == 0)
        .expect("the attached branch's fold");
    assert!(
        (fold.point.control - detach.value).abs() < 5e-4,
        "fold at {}°, detach at {}°",
        fold.point.control,
        detach.value
    );
    assert!((fold.point.control + 136.4).abs() < 0.1, "{}", fold.point.control);
    // and simulate's Step-4 snap names that fold
    let snap = run.events.iter().find(|e| e.kind == EventKind::Snap && e.step == "Step-4").unwrap();
    let named = snap.fold.expect("the Step-4 snap's fold");
    assert!((named.value - fold.point.control).abs() < 1e-6, "{named:?} vs {}", fold.point.control);
    assert!((named.tip_angle_deg - fold.point.tip_angle_deg).abs() < 1e-4, "{named:?} vs {:?}", fold.point);
}

/// `simulate` names, at each snap, the fold it fell from: the paper sequence's Step-1 snap
/// at the fold `rmcr branches` finds (rod), and the tip magnet's snap at its closed-form
/// fold (rod and pcc); the other events have none.
#[test]
fn simulates_snaps_name_the_fold_they_fell_from() {
    use rmcr::scenario::{Action, Scenario, Step, simulate};
    let paper = Scenario::builtin("paper-sequence").unwrap();
    let run = simulate::run(&paper, ModelKind::Rod).unwrap();
    let snap = run.events.iter().find(|e| e.kind == EventKind::Snap && e.step == "Step-1").expect("Step-1 snaps");
    let fold = snap.fold.expect("the Step-1 snap's fold");
    let d = paper_diagram(-250.0, 0.0, &BranchOptions::default());
    let want = d.special.iter().find(|s| s.kind == SpecialKind::Fold && s.unstable_before == 0).unwrap();
    assert!((fold.value - want.point.control).abs() < 1e-6, "{fold:?} vs {:?}", want.point);
    assert!((fold.value + 217.6).abs() < 0.1 && (snap.value - fold.value).abs() < 5e-4, "{fold:?} {}", snap.value);
    assert!(run.events.iter().filter(|e| e.kind != EventKind::Snap).all(|e| e.fold.is_none()));
    // the tip magnet turned from psi 0 to −225° snaps at ψ = −(√(μ² − 1) + arccos(−1/μ))
    let (robot, _, mu) = tip_magnet(2.0);
    let f = -((mu * mu - 1.0).sqrt() + (-1.0 / mu).acos()).to_degrees();
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let scenario = Scenario {
            name: "tip-magnet-turn".into(),
            robot: robot.clone(),
            model: kind,
            resolution: 1f64.to_radians(),
            resolution_magnitude: 1e-4,
            field_magnitude: 4e-3,
            field_angle: robot.base.angle,
            steps: vec![Step {
                name: "turn".into(),
                action: Action::Reprogram { module: "M".into(), index: 0, to: (-225f64).to_radians() },
            }],
            drive: None,
            resolution_length: 1e-3,
            interaction: rmcr::models::rod::InteractionModel::Dipole,
            obstacles: Vec::new(),
        };
        let run = simulate::run(&scenario, kind).unwrap();
        let snaps: Vec<_> = run.events.iter().filter(|e| e.kind == EventKind::Snap).collect();
        assert_eq!(snaps.len(), 1, "{kind:?}: {:?}", run.events);
        let fold = snaps[0].fold.expect("the snap's fold");
        assert!((fold.value - f).abs() < 1e-8, "{kind:?}: fold at {}°, closed form {f}°", fold.value);
        let phi = (fold.tip_angle_deg - 90.0).to_radians();
        assert!((phi.abs() - (mu * mu - 1.0).sqrt()).abs() < 1e-7, "{kind:?}: φ {phi}");
    }
}

/// K(p), the complete elliptic integral of the first kind of modulus p, by the
/// arithmetic–geometric mean.
fn elliptic_k(p: f64) -> f64 {
    let (mut a, mut g) = (1.0_f64, (1.0 - p * p).sqrt());
    for _ in 0..40 {
        (a, g) = (0.5 * (a + g), (a * g).sqrt());
    }
    PI / (2.0 * a)
}

/// A 50 mm hard-magnetic rod (magnetised along its axis, 100 kA/m) clamped along +y in a
/// field along −y: with λ = M A B L²/EI the straight rod is an equilibrium for every B,
/// stable below λ = π²/4 (the Euler column's θ″ + λ sin θ = 0, θ(0) = 0, θ′(L) = 0), where
/// it buckles either way onto the elastica with tip angle α, √λ = K(sin(α/2)).
#[test]
fn the_hard_magnetic_rods_pitchfork_is_a_branch_point_with_the_elastica_beyond() {
    let text = r#"name = "hard-magnetic-rod"
[[parts]]
kind = "segment"
name = "rod"
length_mm = 50.0
outer_diameter_mm = 1.0
inner_diameter_mm = 0.0
youngs_modulus_mpa = 1.0
magnetization_ka_per_m = 100.0
magnetization_angle_deg = 0.0
"#;
    let robot = from_toml_str(text, "hard-magnetic-rod.toml").unwrap();
    let seg = robot.segments().next().unwrap();
    let per_mt = 1e5 * seg.area() * seg.length * seg.length / seg.bending_stiffness() * 1e-3;
    let controls = Controls::new(&robot).field_mt_deg(0.3, -90.0);
    let d = diagram_of(&robot, ModelKind::Rod, &controls, "field-mt", [0.1, 3.0], &BranchOptions::default());
    let bps: Vec<_> = d.special.iter().filter(|s| s.kind == SpecialKind::BranchPoint).collect();
    assert_eq!(bps.len(), 1, "{:?}", d.special);
    let lambda = bps[0].point.control * per_mt;
    let lc = PI * PI / 4.0;
    assert!((lambda / lc - 1.0).abs() < 1e-3, "branch point at λ = {lambda}, π²/4 = {lc}");
    assert_eq!((bps[0].unstable_before, bps[0].unstable_after), (0, 1));
    // the other branch: both buckled halves, stable, on the elastica
    let other: Vec<_> = d.branches.iter().filter(|b| b.from_special == Some(0)).collect();
    assert_eq!(other.len(), 1, "{} branches", d.branches.len());
    let (mut left, mut right, mut checked) = (false, false, 0);
    for p in &other[0].points {
        let alpha = (p.tip_angle_deg - 90.0).to_radians();
        if alpha.abs() < 0.1 {
            continue;
        }
        left |= alpha < 0.0;
        right |= alpha > 0.0;
        let want = elliptic_k((0.5 * alpha.abs()).sin()).powi(2);
        let got = p.control * per_mt;
        assert!((got / want - 1.0).abs() < 2e-3, "tip angle {alpha}: λ {got}, elastica {want}");
        assert_eq!(p.unstable, 0, "buckled at λ {got}");
        checked += 1;
    }
    assert!(left && right && checked > 20, "{checked} points, left {left}, right {right}");
    // the straight branch beyond the branch point has one negative eigenvalue
    for p in d.branches[0].points.iter().filter(|p| p.control * per_mt > 1.01 * lc) {
        assert!((p.tip_angle_deg - 90.0).abs() < 1e-6 && p.unstable == 1, "{p:?}");
    }
}

/// The tip magnet's folds followed in the field direction A: k φ = m B sin(A − 90° − ψ − φ)
/// folds where A − 90° − ψ = ±(√(μ² − 1) + arccos(−1/μ)) (mod 360°), lines of slope one in
/// the (psi, field direction) plane.
#[test]
fn the_tip_magnets_fold_curves_in_the_field_direction_are_the_closed_form_lines() {
    let (robot, controls, mu) = tip_magnet(2.0);
    let c = ((mu * mu - 1.0).sqrt() + (-1.0 / mu).acos()).to_degrees();
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let model = Model::new(kind, &robot, &ModelOptions::default()).unwrap();
        let start = ramp_from_straight(&model, &controls).unwrap().0;
        let psi = Control::parse("psi M", &robot).unwrap();
        let field = Control::parse("field-deg", &robot).unwrap();
        let curves = branches::fold_curves(
            &model,
            &start,
            &controls,
            (&psi, -300.0, 300.0),
            (&field, 60.0, 120.0),
            2.0,
            &BranchOptions::default(),
        )
        .unwrap();
        assert_eq!(curves.curves.len(), 4, "{kind:?}");
        for curve in &curves.curves {
            assert_eq!(curve.points.len(), 31, "{kind:?}: {:?}", curve.ends);
            for p in &curve.points {
                let off = p.control2 - 90.0 - p.control;
                let err = [c, -c]
                    .iter()
                    .map(|s| {
                        let d = (off - s).rem_euclid(360.0);
                        d.min(360.0 - d)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    err < 1e-8,
                    "{kind:?}: fold at psi {} field {}: off the line by {err:.1e}°",
                    p.control,
                    p.control2
                );
            }
        }
    }
}

/// The paper robot's four folds along MRM-1's psi (0° to 360°) followed in MRM-2's psi over
/// ±12°: every curve is followed over the whole range (none lost, in particular the folds at
/// 300.8° and 318.7° that move 2° per degree of MRM-2), is continuous, and at sampled values
/// of MRM-2 its point is a fold of the one-parameter diagram there (stability changing by
/// one across it) within 10⁻⁶°.
#[test]
fn the_paper_robots_fold_curves_are_continuous_and_are_the_diagrams_folds() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default()).unwrap();
    let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
    let start = ramp_from_straight(&model, &controls).unwrap().0;
    let c1 = Control::parse("psi MRM-1", &robot).unwrap();
    let c2 = Control::parse("psi MRM-2", &robot).unwrap();
    let o = BranchOptions::default();
    let f = branches::fold_curves(&model, &start, &controls, (&c1, 0.0, 360.0), (&c2, -12.0, 12.0), 2.0, &o).unwrap();
    assert_eq!(f.curves.len(), 4);
    for c in &f.curves {
        assert_eq!(c.ends, [branches::FoldEnd::Range; 2], "{c:?}");
        assert_eq!(c.points.len(), 13, "{c:?}");
        for w in c.points.windows(2) {
            assert!((w[1].control2 - w[0].control2 - 2.0).abs() < 1e-9, "{w:?}");
            // the folds at 300.8° and 318.7° speed up toward their cusp (at MRM-2 ≈ 18°)
            assert!((w[1].control - w[0].control).abs() < 15.0, "a jump along the curve: {w:?}");
            assert!((w[1].tip_angle_deg - w[0].tip_angle_deg).abs() < 3.0, "a jump along the curve: {w:?}");
        }
    }
    for v in [-12.0, 8.0] {
        let at = controls.clone().psi_deg("MRM-2", v).unwrap();
        let d = diagram_of(&robot, ModelKind::Rod, &at, "psi MRM-1", [0.0, 360.0], &o);
        for c in &f.curves {
            let p = c.points.iter().find(|p| (p.control2 - v).abs() < 1e-9).unwrap();
            let s = d
                .special
                .iter()
                .filter(|s| s.kind == SpecialKind::Fold)
                .min_by(|a, b| (a.point.control - p.control).abs().total_cmp(&(b.point.control - p.control).abs()))
                .unwrap();
            assert!(
                (s.point.control - p.control).abs() < 1e-6,
                "MRM-2 {v}: curve at {}, diagram's fold {}",
                p.control,
                s.point.control
            );
            assert!((s.point.tip_angle_deg - p.tip_angle_deg).abs() < 1e-4, "{p:?} {s:?}");
            assert_eq!(s.unstable_before.abs_diff(s.unstable_after), 1, "{s:?}");
        }
    }
}
