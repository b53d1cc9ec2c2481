//! Random robots of the stress run's kind (see `rmcr::testkit`): sanity checks on every
//! result and the pcc/rod oracle.
//!
//! CI runs the first `RMCR_STRESS_CASES` cases (default 300) of seed 2024; the full run is
//! `RMCR_STRESS_CASES=3000 cargo test -p rmcr --release --test stress -- --nocapture`
//! (see docs/testing.md), which also prints the agreement statistics and the rod's
//! convergence count with interaction and contact.

use rmcr::magnetics::UniformField;
use rmcr::models::pcc::{self, PccOptions};
use rmcr::models::rod::{self, RodOptions};
use rmcr::models::{Controls, Equilibrium, Model, ModelKind, ModelOptions};
use rmcr::robot::Robot;
use rmcr::testkit::{StressGenerator, pcc_rod_agreement};

const SEED: u64 = 2024;

/// Rod elements per mm of the oracle: its tip angle is exact at any element length (see
/// `rmcr::testkit` oracle docs), its tip position within the chord bound.
const ROD_ELEMENTS_PER_MM: f64 = 0.5;

fn cases() -> usize {
    std::env::var("RMCR_STRESS_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(300)
}

/// The sanity checks every equilibrium must pass; a description of the first failure.
fn sanity(robot: &Robot, eq: &Equilibrium, chord_spacing_mm: Option<f64>) -> Result<(), String> {
    // centreline length equals the robot's (pcc samples its arcs: the polyline is short by
    // at most Σ L (κh)²/24 with h the spacing)
    let polyline: f64 = eq.centerline_mm.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    let length = robot.length() * 1e3;
    let slack = match chord_spacing_mm {
        Some(h) => {
            let segs = robot.segments().zip(&eq.segments);
            segs.map(|(s, st)| s.length * 1e3 * (st.curvature_per_mm * h).powi(2) / 24.0).sum::<f64>() * 1.01
        }
        None => 0.0,
    };
    if !((polyline - length).abs() <= slack + 1e-9 * length) {
        return Err(format!("centreline {polyline} mm vs robot {length} mm (slack {slack})"));
    }
    // stable ⇔ smallest eigenvalue > 0
    if let Some(lam) = eq.min_eigenvalue
        && eq.stable != (lam > 0.0)
    {
        return Err(format!("stable = {} but smallest eigenvalue {lam}", eq.stable));
    }
    // moment angle = axis angle + psi
    for (m, st) in robot.modules().zip(&eq.modules) {
        let want = st.axis_angle_deg + m.psi.to_degrees();
        if (st.moment_angle_deg - want).abs() > 1e-9 * want.abs().max(1.0) {
            return Err(format!("{}: moment angle {} ≠ axis {} + psi", m.name, st.moment_angle_deg, st.axis_angle_deg));
        }
    }
    Ok(())
}

/// Zero field, no interaction: the straight robot, tip at base + L along the base angle.
fn straight(robot: &Robot, eq: &Equilibrium) -> Result<(), String> {
    let (s, c) = robot.base.angle.sin_cos();
    let l = robot.length() * 1e3;
    let want = [robot.base.position.x * 1e3 + l * c, robot.base.position.y * 1e3 + l * s];
    let d = (eq.tip.position_mm[0] - want[0]).hypot(eq.tip.position_mm[1] - want[1]);
    if d > 1e-9 * l || (eq.tip.angle_deg - robot.base.angle.to_degrees()).abs() > 1e-9 {
        return Err(format!("not straight in zero field: tip {:?} vs {want:?}", eq.tip));
    }
    Ok(())
}

#[test]
fn random_robots_pass_the_sanity_checks_and_pcc_agrees_with_the_rod() {
    let n = cases();
    let spacing = PccOptions::default().centerline_spacing_mm();
    let (mut both, mut disagree, mut failures) = (0, 0, Vec::new());
    let mut worst = (0.0_f64, 0usize);
    let (mut angles, mut positions) = (Vec::new(), Vec::new());
    for i in 0..n {
        let case = StressGenerator::case(SEED, i);
        let robot = &case.robot;
        let zero = UniformField::from_mt_deg(0.0, 0.0);
        let p0 = pcc::solve_from_straight(robot, &zero, &PccOptions::default()).unwrap();
        straight(robot, &p0).and_then(|_| sanity(robot, &p0, Some(spacing))).unwrap_or_else(|e| failures.push((i, e)));
        let opts = RodOptions::default().with_interaction(false).with_contact(false);
        let opts = opts.with_elements_per_mm(ROD_ELEMENTS_PER_MM).unwrap();
        let r0 = rod::solve_from_straight(robot, &zero, &opts).unwrap();
        straight(robot, &r0).and_then(|_| sanity(robot, &r0, None)).unwrap_or_else(|e| failures.push((i, e)));
        match pcc_rod_agreement(robot, &case.field, ROD_ELEMENTS_PER_MM) {
            Ok(a) => {
                both += 1;
                for (eq, h) in [(&a.pcc, Some(spacing)), (&a.rod, None)] {
                    if !(eq.converged && eq.stable) {
                        failures.push((i, format!("{} not converged and stable", eq.model)));
                    }
                    sanity(robot, eq, h).unwrap_or_else(|e| failures.push((i, format!("{}: {e}", eq.model))));
                }
                angles.push(a.angle_deg);
                positions.push(a.position_mm - a.bound_mm);
                if a.angle_deg > worst.0 {
                    worst = (a.angle_deg, i);
                }
                if !a.agrees(1e-4, 1e-6, robot.length() * 1e3) {
                    disagree += 1;
                    failures.push((
                        i,
                        format!(
                            "pcc {:.4}° vs rod {:.4}° ({:.2e}°), tip {:.2e} mm apart (bound {:.2e}); {} mT at {:.1}°",
                            a.pcc.tip.angle_deg,
                            a.rod.tip.angle_deg,
                            a.angle_deg,
                            a.position_mm,
                            a.bound_mm,
                            case.field_mt(),
                            case.field_deg()
                        ),
                    ));
                }
            }
            Err(e) => failures.push((i, format!("solve failed: {e}"))),
        }
    }
    eprintln!(
        "{n} random robots: both solved {both}, disagree {disagree}, worst tip-angle difference {:.3e}° (case {})",
        worst.0, worst.1
    );
    let quantile = |v: &mut Vec<f64>, q: f64| {
        v.sort_by(f64::total_cmp);
        v.get(((v.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(f64::NAN)
    };
    eprintln!(
        "tip-angle difference (deg): median {:.2e}, 99 % {:.2e}; tip distance minus the chord bound (mm): median {:.2e}, max {:.2e}",
        quantile(&mut angles, 0.5),
        quantile(&mut angles, 0.99),
        quantile(&mut positions, 0.5),
        quantile(&mut positions, 1.0)
    );
    for (i, f) in failures.iter().take(40) {
        eprintln!("  case {i}: {f}");
    }
    assert!(failures.is_empty(), "{} failures of {n} random robots", failures.len());
}

/// The rod with magnet–magnet interaction and contact (the default options, as `rmcr solve
/// --model rod`) converges to a stable equilibrium on all but at most 1 in 600 random robots
/// (the target: ≥ 2,995 of 3,000), and every failure names what failed.
#[test]
fn the_rod_with_interaction_and_contact_converges_on_random_robots() {
    let n = cases();
    let t0 = std::time::Instant::now();
    let (mut failures, mut slowest) = (Vec::new(), (0.0_f64, 0usize));
    for i in 0..n {
        let case = StressGenerator::case(SEED, i);
        let t = std::time::Instant::now();
        let solved = Model::new(ModelKind::Rod, &case.robot, &ModelOptions::default())
            .and_then(|m| rmcr::models::solve(&m, &Controls::from_parts(case.controls().b, case.controls().psi)));
        let dt = t.elapsed().as_secs_f64();
        if dt > slowest.0 {
            slowest = (dt, i);
        }
        match solved {
            Ok(eq) if eq.converged && eq.stable => {}
            Ok(eq) => failures
                .push((i, format!("converged {} stable {} (residual {:.2e})", eq.converged, eq.stable, eq.residual))),
            Err(e) => {
                let message = e.to_string();
                assert!(!message.is_empty() && !message.contains("NaN"), "case {i}: {message}");
                failures.push((i, message));
            }
        }
    }
    eprintln!(
        "rod with interaction and contact: {} of {n} random robots converged and stable, {:.1} s in all, slowest {:.2} s (case {})",
        n - failures.len(),
        t0.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
    for (i, f) in &failures {
        eprintln!("  case {i}: {f}");
    }
    assert!(failures.len() * 600 <= n, "{} of {n} random robots failed under the rod", failures.len());
}
