//! Tests of the rod model against closed forms, the pcc model and published values.

use super::*;
use crate::models::EventKind;
use crate::models::pcc::{self, PccOptions};

pub(crate) fn controls(b_mt: f64, field_deg: f64, psi_deg: &[f64]) -> Controls {
    let a = field_deg.to_radians();
    Controls { b: Vector2::new(a.cos(), a.sin()) * b_mt * 1e-3, psi: psi_deg.iter().map(|p| p.to_radians()).collect() }
}

/// (field_deg, psi MRM-2, psi MRM-1) along the paper's five steps, 1° apart.
pub(crate) fn paper_path() -> Vec<(&'static str, f64, f64, f64)> {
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
    push("Step-2", 90.0, 90.0, 0.0, 45.0, -225.0, -225.0);
    push("Step-3", 90.0, 0.0, 45.0, 45.0, -225.0, -225.0);
    push("Step-3", 0.0, 180.0, 45.0, 45.0, -225.0, -225.0);
    push("Step-3", 180.0, 90.0, 45.0, 45.0, -225.0, -225.0);
    push("Step-4", 90.0, 90.0, 45.0, 45.0, -225.0, 0.0);
    push("Step-5", 90.0, 90.0, 45.0, 0.0, 0.0, 0.0);
    out
}

#[test]
#[ignore]
fn explore_paper_sequence() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let model = RodModel::new(&robot, RodOptions::default()).unwrap();
    let path = paper_path();
    let mut state = model.straight();
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ca = controls(4.0, a.1, &[a.2, a.3]);
        let cb = controls(4.0, b.1, &[b.2, b.3]);
        let (ca2, cb2) = (ca.clone(), cb.clone());
        let p = move |s: f64| Controls { b: ca2.b * (1.0 - s) + cb2.b * s, psi: ca2.psi.iter().zip(&cb2.psi).map(|(x, y)| x * (1.0 - s) + y * s).collect() };
        let (next, events) = model.follow(&state, &p).unwrap();
        state = next;
        let eq = model.report(&state, &cb);
        let d = (Vector2::new(eq.modules[0].center_mm[0], eq.modules[0].center_mm[1])
            - Vector2::new(eq.modules[1].center_mm[0], eq.modules[1].center_mm[1]))
        .norm();
        println!(
            "{} f={:.0} p2={:.0} p1={:.0} tip={:.2} d={:.2} it={} eig={:.3e} contacts={:?} ev={:?}",
            b.0, b.1, b.2, b.3, eq.tip.angle_deg, d, eq.iterations, eq.min_eigenvalue,
            eq.contacts.iter().map(|c| (c.a.clone(), c.b.clone(), c.normal_force_mn)).collect::<Vec<_>>(),
            events.iter().map(|e| e.kind).collect::<Vec<_>>()
        );
    }
}

#[test]
fn rod_agrees_with_pcc_without_interaction_contact_gravity() {
    let opts = RodOptions::default().with_interaction(false).with_contact(false);
    for (p2, p1) in [(0.0, -90.0), (45.0, -225.0), (-60.0, 30.0)] {
        let robot = Robot::builtin("paper-rmcr").unwrap().with_psi_deg("MRM-2", p2).unwrap().with_psi_deg("MRM-1", p1).unwrap();
        let field = UniformField::from_mt_deg(4.0, 90.0);
        let rod = solve_from_straight(&robot, &field, &opts).unwrap();
        let pcc = pcc::solve_from_straight(&robot, &field, &PccOptions::default()).unwrap();
        assert!(rod.converged && rod.stable);
        assert!((rod.tip.angle_deg - pcc.tip.angle_deg).abs() < 0.01, "psi ({p2}, {p1}): rod {} pcc {}", rod.tip.angle_deg, pcc.tip.angle_deg);
        let _ = EventKind::Snap;
    }
}
