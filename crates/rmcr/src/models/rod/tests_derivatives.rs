//! Analytic gradient and Hessian of the rod energy against finite differences, and the
//! dipole-pair interaction against the magnetics module (docs/validation.md, dipole field and pair force).

use super::energy::{Loads, Scratch};
use super::interaction::pair_energy;
use super::*;
use crate::magnetics::{Dipole, dipole};
use nalgebra::Vector3;
use proptest::prelude::*;

/// paper-rmcr with everything on: gravity, a dead load, a magnetised tip segment and a
/// non-uniform background dipole.
fn loaded_model() -> RodModel {
    let mut robot = Robot::builtin("paper-rmcr").unwrap();
    if let Part::Segment(s) = &mut robot.parts[4] {
        s.magnetization = Some(crate::robot::Magnetization { magnitude: 5e4, angle: 0.3 });
    }
    robot.loads.push(crate::robot::DeadLoad {
        at: LoadPoint::ArcLength(30.0 * MM),
        force: Vector2::new(1e-3, -2e-3),
        moment: 2e-5,
    });
    let opts = RodOptions::default().with_gravity(Some([0.3, -1.0])).unwrap();
    let bg = Dipole { position: Vector3::new(0.03, 0.04, 0.0), moment: Vector3::new(0.0, 0.5, 0.0) };
    RodModel::new(&robot, opts).unwrap().with_background(Arc::new(bg))
}

/// Checks ws.grad and ws.hess at `theta` against central differences.
fn check_derivatives(model: &RodModel, theta: &[f64], loads: &Loads, h: f64) -> std::result::Result<(), String> {
    let n = theta.len();
    let mut ws = Scratch::new(&model.layout);
    model.evaluate(theta, loads, &mut ws, true).ok_or("infeasible")?;
    let (g, hs) = (ws.grad.clone(), ws.hess.to_dense());
    let gscale = g.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-9);
    let hscale = hs.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut t = theta.to_vec();
    for i in 0..n {
        t[i] = theta[i] + h;
        let ep = model.evaluate(&t, loads, &mut ws, true).ok_or("infeasible +h")?;
        let gp = ws.grad.clone();
        t[i] = theta[i] - h;
        let em = model.evaluate(&t, loads, &mut ws, true).ok_or("infeasible −h")?;
        let gm = ws.grad.clone();
        t[i] = theta[i];
        let fd = (ep - em) / (2.0 * h);
        if (fd - g[i]).abs() > 1e-6 * gscale {
            return Err(format!("gradient {i}: analytic {} fd {fd}", g[i]));
        }
        for j in 0..n {
            let fdh = (gp[j] - gm[j]) / (2.0 * h);
            if (fdh - hs[(j, i)]).abs() > 1e-6 * hscale {
                return Err(format!("hessian ({j},{i}): analytic {} fd {fdh}", hs[(j, i)]));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn gradient_and_hessian_match_finite_differences(
        curl in -0.04f64..0.04,
        noise in proptest::collection::vec(-0.3f64..0.3, 64),
        psi2 in -3.0f64..3.0,
        psi1 in -3.0f64..3.0,
        field in 0.0f64..std::f64::consts::TAU,
    ) {
        let model = loaded_model();
        let n = model.unknowns();
        let theta: Vec<f64> = (0..n).map(|i| model.layout.base_angle + curl * i as f64 + noise[i % 64]).collect();
        let psi = [psi2, psi1];
        let loads = Loads { b: Vector2::new(field.cos(), field.sin()) * 4e-3, psi: &psi, factor: 0.8, extra: None };
        let mut ws = Scratch::new(&model.layout);
        prop_assume!(model.evaluate(&theta, &loads, &mut ws, false).is_some());
        prop_assert!(check_derivatives(&model, &theta, &loads, 1e-6).is_ok(), "{:?}", check_derivatives(&model, &theta, &loads, 1e-6));
    }

    #[test]
    fn interaction_forces_and_torques_are_minus_the_energy_gradient(
        x1 in -0.01f64..0.01, y1 in -0.01f64..0.01,
        r in 0.005f64..0.03, dir in 0.0f64..std::f64::consts::TAU,
        a1 in 0.0f64..std::f64::consts::TAU, a2 in 0.0f64..std::f64::consts::TAU,
    ) {
        let (m1, m2) = (0.021, 0.018);
        let p1 = [x1, y1];
        let p2 = [x1 + r * dir.cos(), y1 + r * dir.sin()];
        let u = pair_energy(p1, p2, a1, a2, m1, m2);
        // against central differences of the energy itself
        let h = 1e-8;
        let mut args = [p1[0], p1[1], p2[0], p2[1], a1, a2];
        for k in 0..6 {
            let e = |a: &[f64; 6]| pair_energy([a[0], a[1]], [a[2], a[3]], a[4], a[5], m1, m2).v;
            args[k] += h;
            let ep = e(&args);
            args[k] -= 2.0 * h;
            let em = e(&args);
            args[k] += h;
            let fd = (ep - em) / (2.0 * h);
            prop_assert!((fd - u.g[k]).abs() <= 1e-6 * u.g.iter().fold(0.0_f64, |m, x| m.max(x.abs())), "{k}: {fd} vs {}", u.g[k]);
        }
        // against the closed-form force and torque of the magnetics module (case 6)
        let v1 = Vector3::new(m1 * a1.cos(), m1 * a1.sin(), 0.0);
        let v2 = Vector3::new(m2 * a2.cos(), m2 * a2.sin(), 0.0);
        let rv = Vector3::new(p2[0] - p1[0], p2[1] - p1[1], 0.0);
        let f2 = dipole::interaction_force(&v1, &v2, &rv);
        let tau2 = v2.cross(&dipole::dipole_field(&v1, &rv)).z;
        let fs = f2.norm().max(1e-12);
        prop_assert!((-u.g[2] - f2.x).abs() < 1e-9 * fs && (-u.g[3] - f2.y).abs() < 1e-9 * fs);
        prop_assert!((-u.g[5] - tau2).abs() < 1e-9 * tau2.abs().max(fs * r));
        // identities: F1 = −F2 and τ1 + τ2 + (r × F2) = 0
        prop_assert!((u.g[0] + u.g[2]).abs() < 1e-12 * fs && (u.g[1] + u.g[3]).abs() < 1e-12 * fs);
        let (tau1, tau2) = (-u.g[4], -u.g[5]);
        let r_cross_f2 = rv.x * (-u.g[3]) - rv.y * (-u.g[2]);
        prop_assert!((tau1 + tau2 + r_cross_f2).abs() < 1e-9 * fs * r);
    }
}

#[test]
fn coaxial_pair_attracts_with_closed_form_force() {
    // F = 3μ0 m²/(2π r⁴) along the axis (docs/validation.md, dipole field and pair force)
    let (m, r) = (0.02145, 0.01);
    let u = pair_energy([0.0, 0.0], [r, 0.0], 0.0, 0.0, m, m);
    let f = 3.0 * crate::units::MU0 * m * m / (2.0 * std::f64::consts::PI * r.powi(4));
    assert!((u.g[2] - f).abs() < 1e-12 * f, "dU/dx2 = {} vs {f}", u.g[2]);
}

#[test]
fn contact_barrier_derivatives_match_finite_differences() {
    // Bend Segment-2 of paper-rmcr uniformly until MRM-1's capsule comes within the
    // barrier reach of MRM-2's (or the rod), then check the derivatives there.
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let seg2 = 2;
    let shape = |beta: f64| -> Vec<f64> {
        let mut theta = model.layout.straight();
        let n2 = model.layout.elements.iter().filter(|e| e.part == seg2).count();
        let mut k = 0;
        for e in &model.layout.elements {
            let Some(d) = e.dof else { continue };
            if e.part == seg2 {
                k += 1;
                theta[d] += beta * (k as f64 - 0.5) / n2 as f64;
            } else if e.part > seg2 {
                theta[d] += beta;
            }
        }
        theta
    };
    let mut ws = Scratch::new(&model.layout);
    let gap = |beta: f64, ws: &mut Scratch| {
        let th = shape(beta);
        model.layout.nodes(&th, &mut ws.nodes);
        model.min_gap(&ws.nodes).unwrap_or(-1.0)
    };
    let target = 0.5 * model.barrier.reach;
    let (mut lo, mut hi) = (0.0, 2.0 * std::f64::consts::PI);
    assert!(gap(lo, &mut ws) > target && gap(hi, &mut ws) < target);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if gap(mid, &mut ws) > target { lo = mid } else { hi = mid }
    }
    let theta = shape(lo);
    let psi = [0.0, 0.0];
    let loads = Loads { b: Vector2::new(0.0, 4e-3), psi: &psi, factor: 1.0, extra: None };
    model.evaluate(&theta, &loads, &mut ws, false).unwrap();
    assert!(ws.split.contact > 0.0, "the barrier is active");
    check_derivatives(&model, &theta, &loads, 1e-8).unwrap();
}
