//! The exact gradient and Hessian of the 3D energy against finite differences of the energy
//! in the local chart Q exp(ω̂), and stability ⇔ local minimum by perturbation.

use super::chain_rule::Scratch;
use super::energy::Loads;
use super::newton::{Rot, retract_all};
use super::tests::{robot, segment, tip_module};
use super::{Load3, Obstacle, Rod3dModel, Rod3dOptions};
use crate::magnetics::Dipole;
use crate::robot::{LoadPoint, Part};
use crate::units::MM;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::sync::Arc;

fn model_with_everything() -> Rod3dModel {
    let mut mid = tip_module("mrm-1", 4e-3);
    if let Part::Module(m) = &mut mid {
        m.length = 6.0 * MM;
        m.diameter = 3.0 * MM;
    }
    let mut r = robot(vec![
        segment("s1", 12.0, 1.5, None),
        mid,
        segment("s2", 10.0, 1.0, Some(8e3)),
        tip_module("mrm-2", 3e-3),
    ]);
    r.base.angle = 0.3;
    let options =
        Rod3dOptions::default().with_elements_per_mm(0.5).unwrap().with_gravity(Some([0.2, -1.0, 0.4])).unwrap();
    let source =
        Dipole { position: Vector3::new(10.0 * MM, 25.0 * MM, 8.0 * MM), moment: Vector3::new(0.1, -0.3, 0.5) };
    Rod3dModel::new(&r, options)
        .unwrap()
        .with_loads(&[Load3 {
            at: LoadPoint::Tip,
            force: Vector3::new(1e-3, 2e-3, -3e-3),
            moment: Vector3::new(1e-5, -2e-5, 3e-5),
        }])
        .unwrap()
        .with_background(Arc::new(source))
}

/// Energy at `rot` moved by ω (one chart per body).
fn energy_at(model: &Rod3dModel, rot: &[UnitQuaternion<f64>], omega: &[f64], loads: &Loads, ws: &mut Scratch) -> f64 {
    let mut moved: Rot = Vec::new();
    retract_all(rot, omega, 1.0, &mut moved);
    model.evaluate(&moved, loads, ws, false).expect("feasible")
}

fn check_derivatives(model: &Rod3dModel, rot: &[UnitQuaternion<f64>], loads: &Loads, dirs: &[Vec<f64>], tol: f64) {
    let mut ws = Scratch::new(&model.layout);
    model.evaluate(rot, loads, &mut ws, true).expect("feasible");
    let (grad, hess) = (ws.grad.clone(), ws.hess.clone());
    let scale = model.moment_scale(loads);
    let h = 1e-4;
    let add = |a: &[f64], b: &[f64], sa: f64, sb: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| sa * x + sb * y).collect()
    };
    for v in dirs {
        let zero = vec![0.0; v.len()];
        let gv: f64 = grad.iter().zip(v).map(|(g, x)| g * x).sum();
        // fourth-order central difference of the energy along v
        let mut e = |t: f64| energy_at(model, rot, &add(&zero, v, 0.0, t), loads, &mut ws);
        let fd = (8.0 * (e(h) - e(-h)) - (e(2.0 * h) - e(-2.0 * h))) / (12.0 * h);
        assert!((gv - fd).abs() <= tol * scale + 1e-7 * fd.abs(), "gradient: {gv} vs {fd} (scale {scale})");
        for w in dirs {
            let vhw: f64 = (0..v.len()).map(|i| (0..v.len()).map(|j| v[i] * hess[(i, j)] * w[j]).sum::<f64>()).sum();
            let mut e2 = |a: f64, b: f64| energy_at(model, rot, &add(v, w, a, b), loads, &mut ws);
            let fd = (e2(h, h) - e2(h, -h) - e2(-h, h) + e2(-h, -h)) / (4.0 * h * h);
            assert!(
                (vhw - fd).abs() <= 100.0 * tol * scale + 1e-5 * fd.abs(),
                "Hessian: {vhw} vs {fd} (scale {scale})"
            );
        }
    }
    // symmetric by construction of every term
    assert!((hess.clone() - hess.transpose()).amax() <= 1e-12 * hess.amax());
}

fn random_dirs(n: usize, seed: &[f64]) -> Vec<Vec<f64>> {
    (0..3).map(|k| (0..n).map(|i| seed[(i * 7 + k * 13) % seed.len()] - 0.5 + 0.01 * (k as f64)).collect()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Bending, torsion, uniform field with psi about the reprogramming axis, the dipole
    /// source's torque and gradient force, magnetised segment, interaction, gravity, a dead
    /// force and moment, at random 3D states.
    #[test]
    fn gradient_and_hessian_match_finite_differences(
        seed in proptest::collection::vec(0.0..1.0f64, 64),
        b in proptest::array::uniform3(-5e-3..5e-3f64),
        psi in proptest::array::uniform2(-3.0..3.0f64),
    ) {
        let model = model_with_everything().with_contact_off_for_test();
        let n = model.layout.n_bodies;
        let rot: Rot = (0..n).map(|k| {
            let w = Vector3::new(seed[k % 64] - 0.5, seed[(k + 17) % 64] - 0.5, seed[(k + 33) % 64] - 0.5) * 0.6;
            model.layout.base_q * UnitQuaternion::from_scaled_axis(w * (k as f64 + 1.0).sqrt())
        }).collect();
        let loads = Loads { b: Vector3::from(b), psi: &psi, factor: 0.7, extra: None };
        check_derivatives(&model, &rot, &loads, &random_dirs(3 * n, &seed), 1e-7);
    }
}

impl Rod3dModel {
    fn with_contact_off_for_test(mut self) -> Self {
        self.pairs.clear();
        self.update_thinnest();
        self
    }
}

/// Barrier terms of a plane, a sphere and a vessel wall, all within the barrier's reach.
#[test]
fn contact_barrier_derivatives_match_finite_differences() {
    let r = robot(vec![segment("s1", 30.0, 1.0, None), tip_module("tip", 1e-3)]);
    let options = Rod3dOptions::default().with_barrier(1.0, 1.0).unwrap();
    // The straight robot runs along +y from the origin (the planar default).
    let model = Rod3dModel::new(&r, options)
        .unwrap()
        .with_obstacles(vec![
            Obstacle::Plane { name: "floor".into(), point: Vector3::new(0.0, 0.0, -0.9 * MM), normal: Vector3::z() },
            Obstacle::Sphere { name: "ball".into(), centre: Vector3::new(3.1 * MM, 10.0 * MM, 0.0), radius: 2.0 * MM },
            Obstacle::Vessel {
                name: "vessel".into(),
                centreline: vec![Vector3::new(0.2 * MM, -5.0 * MM, 0.0), Vector3::new(0.0, 50.0 * MM, 0.3 * MM)],
                radius: 1.3 * MM,
            },
        ])
        .unwrap();
    let n = model.layout.n_bodies;
    let rot: Rot = (0..n)
        .map(|k| {
            model.layout.base_q
                * UnitQuaternion::from_scaled_axis(Vector3::new(0.01, 0.0002 * k as f64, -0.0001 * k as f64))
        })
        .collect();
    let loads = Loads { b: Vector3::zeros(), psi: &[0.0], factor: 1.0, extra: None };
    let mut ws = Scratch::new(&model.layout);
    model.evaluate(&rot, &loads, &mut ws, true).expect("feasible");
    assert!(ws.split.contact > 0.0, "some barrier is active");
    let seed: Vec<f64> = (0..64).map(|i| ((i * 37 % 64) as f64) / 64.0).collect();
    check_derivatives(&model, &rot, &loads, &random_dirs(3 * n, &seed), 1e-7);
}

/// At an equilibrium the Hessian in the chart ω is the Riemannian one: positive definite
/// exactly when every small perturbation Q exp(εv̂) raises the energy, and along the
/// softest mode E(ε) − E₀ = ½λε² + O(ε³).
#[test]
fn stability_from_the_hessian_matches_perturbations() {
    // A tip magnet along the rod in a field along −axis: the straight rod is an
    // equilibrium, stable below the buckling field and unstable above it.
    let r = robot(vec![segment("s1", 30.0, 1.0, None), tip_module("tip", 5e-3)]);
    let model = Rod3dModel::new(&r, Rod3dOptions::default().with_contact(false)).unwrap();
    for (b, stable) in [(1e-4, true), (2e-2, false)] {
        let loads = Loads { b: Vector3::new(0.0, -b, 0.0), psi: &[0.0], factor: 1.0, extra: None };
        let rot = model.layout.straight();
        let mut ws = Scratch::new(&model.layout);
        let e0 = model.evaluate(&rot, &loads, &mut ws, true).unwrap();
        assert!(crate::models::rod::newton::inf_norm(&ws.grad) < 1e-15, "an equilibrium");
        let (lam, v) = Rod3dModel::softest_mode(&ws);
        assert_eq!(lam > 0.0, stable);
        let eps = 1e-3;
        let de = energy_at(&model, &rot, &v.iter().map(|x| eps * x).collect::<Vec<_>>(), &loads, &mut ws) - e0;
        assert!(
            (de - 0.5 * lam * eps * eps).abs() < 1e-3 * (lam * eps * eps).abs(),
            "{de} vs {}",
            0.5 * lam * eps * eps
        );
        assert_eq!(de > 0.0, stable);
        if stable {
            for k in 0..20 {
                let w: Vec<f64> = (0..v.len()).map(|i| ((i * 31 + k * 17) % 11) as f64 - 5.0).collect();
                let de = energy_at(&model, &rot, &w.iter().map(|x| 1e-4 * x).collect::<Vec<_>>(), &loads, &mut ws) - e0;
                assert!(de > 0.0);
            }
        }
    }
}
