//! Unit tests of the chain's derivatives against finite differences and of the identities
//! the continuation relies on (r' = det H · Π L/EI; the tridiagonal inertia is the dense one's).

use super::chain::{Chain, Load};
use super::energy::min_eigenvalue;
use crate::testkit::{RandomRobot, StressGenerator};
use nalgebra::Vector2;

/// A few hundred random robots with their loads, from the stress generator.
fn cases(n: usize, seed: u64) -> Vec<(Chain, RandomRobot)> {
    let mut g = StressGenerator::new(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let r = g.next_case();
        if let Ok(c) = Chain::new(&r.robot) {
            out.push((c, r));
        }
    }
    out
}

fn load(r: &RandomRobot) -> (Vector2<f64>, Vec<f64>) {
    (Vector2::new(r.field.b.x, r.field.b.y), r.robot.modules().map(|m| m.psi).collect())
}

/// Dense determinant of a small row-major matrix.
fn det(h: &[f64], n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    nalgebra::DMatrix::from_row_slice(n, n, h).determinant()
}

#[test]
fn shooting_derivative_is_the_hessian_determinant_times_the_compliances() {
    for (chain, r) in cases(300, 11) {
        let (b, psi) = load(&r);
        let l = Load { b, psi: &psi, dead: 1.0 };
        let scale = chain.load_scale(&l).max(1e-30);
        for frac in [-0.7, -0.1, 0.0, 0.3, 0.9] {
            let m0 = frac * scale;
            let rm = chain.sweep(m0, &l).derivative;
            let h = chain.arc_hessian(m0, &l);
            let n = chain.n_arcs;
            let compliances: f64 = chain
                .links
                .iter()
                .filter_map(|k| match *k {
                    super::chain::Link::Arc { ei, length, .. } => Some(length / ei),
                    _ => None,
                })
                .product();
            let expected = det(&h, n) * compliances;
            // both can be huge (products of k = mBL/EI): compare relatively, with the
            // round-off of the determinant's largest term as the floor
            let terms: f64 = (0..n).map(|i| h[i * n + i].abs()).product::<f64>() * compliances;
            assert!(
                (rm - expected).abs() <= 1e-8 * (rm.abs() + terms.max(1.0)),
                "{}: r' = {rm}, det H · ΠL/EI = {expected}",
                r.robot.name
            );
        }
    }
}

#[test]
fn tridiagonal_inertia_matches_the_dense_arc_hessian() {
    let mut unstable = 0;
    for (chain, r) in cases(300, 12) {
        let (b, psi) = load(&r);
        let l = Load { b, psi: &psi, dead: 1.0 };
        let scale = chain.load_scale(&l).max(1e-30);
        for frac in [-0.5, 0.0, 0.2, 0.8] {
            let m0 = frac * scale;
            let h = chain.arc_hessian(m0, &l);
            let n = chain.n_arcs;
            let lam = min_eigenvalue(&h, n);
            let top = (0..n).map(|i| h[i * n + i].abs()).fold(0.0, f64::max);
            if lam.abs() <= 1e-9 * top {
                continue; // too close to singular for either to decide
            }
            let m = nalgebra::DMatrix::from_row_slice(n, n, &h);
            let negative = m.symmetric_eigenvalues().iter().filter(|e| **e < 0.0).count();
            let (neg, _) = chain.inertia(m0, &l);
            assert_eq!(neg, negative, "{}: inertia {neg} vs {negative} negative eigenvalues", r.robot.name);
            unstable += usize::from(neg > 0);
        }
    }
    assert!(unstable > 50, "the cases must include unstable shapes ({unstable})");
}

#[test]
fn energy_gradient_and_hessian_match_finite_differences_and_vanish_at_roots() {
    for (chain, r) in cases(200, 13) {
        let (b, psi) = load(&r);
        let l = Load { b, psi: &psi, dead: 1.0 };
        let n = chain.n_arcs;
        let scale = chain.load_scale(&l).max(1e-30);
        let mut theta = vec![0.0; n];
        chain.node_angles(0.3 * scale, &l, &mut theta);
        let (mut g, mut d, mut o) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let e = chain.energy_derivatives(&theta, &l, &mut g, &mut d, &mut o);
        assert!((e - chain.energy(&theta, &l)).abs() <= 1e-12 * e.abs().max(1e-30));
        let gs = g.iter().fold(0.0_f64, |m, x| m.max(x.abs())) + chain.stiffest;
        for k in 0..n {
            let h = 1e-6;
            let mut tp = theta.clone();
            tp[k] += h;
            let mut tm = theta.clone();
            tm[k] -= h;
            let fd = (chain.energy(&tp, &l) - chain.energy(&tm, &l)) / (2.0 * h);
            // the difference quotient's round-off is ~ε|E|/h
            assert!((fd - g[k]).abs() <= 1e-6 * gs + 1e-8 * e.abs(), "{}: ∂E/∂θ_{k} {} vs fd {fd}", r.robot.name, g[k]);
            let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
            let (mut dd, mut oo) = (vec![0.0; n], vec![0.0; n]);
            chain.energy_derivatives(&tp, &l, &mut gp, &mut dd, &mut oo);
            chain.energy_derivatives(&tm, &l, &mut gm, &mut dd, &mut oo);
            let hs =
                d.iter().fold(0.0_f64, |m, x| m.max(x.abs())) + 1e-8 * gp.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for i in 0..n {
                let fd = (gp[i] - gm[i]) / (2.0 * h);
                let exact = if i == k {
                    d[k]
                } else if i + 1 == k {
                    o[i]
                } else if k + 1 == i {
                    o[k]
                } else {
                    0.0
                };
                assert!((fd - exact).abs() <= 1e-5 * hs, "{}: H[{i}][{k}] {exact} vs fd {fd}", r.robot.name);
            }
        }
        // at a root of the shooting equation the gradient vanishes, and the base moment is
        // recovered from the shape
        let model = super::PccModel::new(&r.robot, super::PccOptions::default()).unwrap();
        if let Ok(root) = model.newton_load(&l, 0.0) {
            chain.node_angles(root.base_moment, &l, &mut theta);
            chain.energy_derivatives(&theta, &l, &mut g, &mut d, &mut o);
            let gmax = g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let sens = chain.sensitivity(root.base_moment, &l) * scale;
            if sens < 1e6 {
                assert!(gmax <= 1e-8 * (scale + chain.stiffest), "{}: |∇E| = {gmax} at a root", r.robot.name);
                let m0 = chain.base_moment_of(&theta, &l);
                assert!((m0 - root.base_moment).abs() <= 1e-9 * scale, "{}", r.robot.name);
            }
        }
    }
}

#[test]
fn gradient_rate_matches_finite_differences_in_the_path_parameter() {
    for (chain, r) in cases(200, 14) {
        let (b, psi) = load(&r);
        let n = chain.n_arcs;
        // a path turning the field and every psi and scaling the dead moments
        let rot = Vector2::new(-b.y, b.x);
        let at = |s: f64| (b + rot * s, psi.iter().map(|p| p + 0.7 * s).collect::<Vec<_>>(), 1.0 + 0.5 * s);
        let rate_psi = vec![0.7; psi.len()];
        let rate = Load { b: rot, psi: &rate_psi, dead: 0.5 };
        let scale = chain.load_scale(&Load { b, psi: &psi, dead: 1.0 }).max(1e-30);
        let (p0, p1, p2) = at(0.3);
        let l = Load { b: p0, psi: &p1, dead: p2 };
        let mut theta = vec![0.0; n];
        chain.node_angles(0.2 * scale, &l, &mut theta);
        let mut exact = vec![0.0; n];
        chain.gradient_rate(&theta, &l, &rate, &mut exact);
        let grad_at = |s: f64| {
            let (a, b, c) = at(s);
            let (mut g, mut d, mut o) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            chain.energy_derivatives(&theta, &Load { b: a, psi: &b, dead: c }, &mut g, &mut d, &mut o);
            g
        };
        let h = 1e-6;
        let (gp, gm) = (grad_at(0.3 + h), grad_at(0.3 - h));
        // the difference's round-off: ε times the elastic moments, which a wound shape makes large
        let moments = chain.stiffest * theta.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for k in 0..n {
            let fd = (gp[k] - gm[k]) / (2.0 * h);
            let tol = 1e-6 * scale + 1e-8 * moments;
            assert!((fd - exact[k]).abs() <= tol, "{}: ∂g_{k}/∂s {} vs fd {fd}", r.robot.name, exact[k]);
        }
    }
}

/// The example of the stress run: pcc used to report tip −62.69° "converged, stable"; the
/// branch connected to the straight robot (the rod without interaction and contact, and an
/// independent continuation) ends at 246.22°.
#[test]
fn paper_rmcr_example_stays_on_the_branch_of_the_straight_robot() {
    use crate::magnetics::UniformField;
    use crate::robot::Robot;
    let robot = Robot::builtin("paper-rmcr")
        .unwrap()
        .with_psi_deg("MRM-1", 144.3)
        .unwrap()
        .with_psi_deg("MRM-2", -139.2)
        .unwrap();
    let field = UniformField::from_mt_deg(4.0, 53.6);
    let eq = super::solve_from_straight(&robot, &field, &super::PccOptions::default()).unwrap();
    assert!(eq.converged && eq.stable, "{eq:?}");
    assert!((eq.tip.angle_deg - 246.225).abs() < 0.01, "tip {}°", eq.tip.angle_deg);
    // ramping the field across 3.3–3.35 mT (where the old follower jumped) meets no fold:
    // the ramp to 3.4 mT reports no snap and stays near 241°
    let model = super::PccModel::new(&robot, super::PccOptions::default()).unwrap();
    let psi: Vec<f64> = robot.modules().map(|m| m.psi).collect();
    let b3 = UniformField::from_mt_deg(3.4, 53.6).b;
    let b = super::planar(&UniformField::from_mt_deg(3.4, 53.6));
    let path = model
        .follow_roots(super::PccRoot::STRAIGHT, &|s| crate::models::Controls::from_parts(b3 * s, psi.clone()))
        .unwrap();
    assert!(path.jumps.is_empty(), "{:?}", path.jumps);
    let tip = model.equilibrium(&path.end, &b, &psi).tip.angle_deg;
    assert!((tip - 241.5).abs() < 1.0, "tip at 3.4 mT {tip}°");
}
