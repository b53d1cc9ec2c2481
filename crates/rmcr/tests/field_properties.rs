//! Property tests of every closed-form source: Maxwell (∇·B = 0 and ∇×B = 0 away from
//! currents and magnetisation surfaces, from the analytic gradient), the analytic gradient
//! against central differences of B, the second derivatives against central differences of
//! the gradient, and the force on a dipole against −∇ of its energy −m·B.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use rmcr::magnetics::{
    CurrentLoop, CylinderMagnet, FieldSource, Frame, HelmholtzPair, HelmholtzSystem, Superposition, force,
};
use std::sync::Arc;

const MM: f64 = 1e-3;

fn loop_source() -> CurrentLoop {
    CurrentLoop::new(20.0 * MM, 25, 1.3, Vector3::new(1.0, -2.0, 0.5) * MM, Vector3::new(0.3, -0.2, 1.0)).unwrap()
}

fn ring_source() -> CylinderMagnet {
    CylinderMagnet::new(
        3.0 * MM,
        1.0 * MM,
        3.3 * MM,
        Vector3::new(0.5, 0.7, -1.0),
        Vector3::new(0.2, 0.1, -0.3) * MM,
        Vector3::new(-0.2, 1.0, 0.4),
    )
    .unwrap()
}

fn cylinder_source() -> CylinderMagnet {
    CylinderMagnet::new(4.0 * MM, 0.0, 2.0 * MM, Vector3::new(1.1, 0.0, 0.4), Vector3::zeros(), Vector3::z()).unwrap()
}

/// Distance in local units from the loop's wire.
fn wire_distance(l: &CurrentLoop, p: &Vector3<f64>) -> f64 {
    let q = l.frame.to_local(p);
    ((q.x.hypot(q.y) - l.radius).powi(2) + q.z * q.z).sqrt()
}

/// Distance from the magnet's surfaces (side walls and faces), metres.
fn surface_distance(m: &CylinderMagnet, p: &Vector3<f64>) -> f64 {
    let q = m.frame().to_local(p);
    let rho = q.x.hypot(q.y);
    let h = m.height() / 2.0;
    let mut d = f64::INFINITY;
    for a in [m.outer_radius(), m.inner_radius()] {
        if a > 0.0 {
            let dz = (q.z.abs() - h).max(0.0);
            d = d.min(((rho - a).powi(2) + dz * dz).sqrt());
        }
    }
    let dr = (rho - m.outer_radius()).max(0.0).max(m.inner_radius() - rho);
    d.min(((q.z.abs() - h).powi(2) + dr * dr).sqrt())
}

/// `floor` (T/m) is the absolute accuracy of the gradient entries: rounding for coils
/// (~10⁻¹² of B/size) and, for magnets, the ~10⁻¹⁰ |J|/a agreement of the axis series
/// with the closed forms near the axis of the smaller cylinder.
fn check_maxwell(s: &dyn FieldSource, p: &Vector3<f64>, floor: f64) -> Result<(), TestCaseError> {
    let g = s.sample(p).gradient;
    let tol = 1e-9 * g.norm() + floor;
    prop_assert!(g.trace().abs() <= tol, "∇·B = {} (|∇B| = {}) at {p:?}", g.trace(), g.norm());
    let curl = g - g.transpose();
    prop_assert!(curl.norm() <= tol, "∇×B ≠ 0 at {p:?}: {curl}");
    Ok(())
}

/// Magnets: |J| / smallest radius.
fn magnet_floor(m: &CylinderMagnet) -> f64 {
    let a = if m.inner_radius() > 0.0 { m.inner_radius() } else { m.outer_radius() };
    1e-9 * m.polarization().norm() / a
}

/// `step` is the finite-difference step (m; the points ±step and ±2 step are sampled); `size` is the source's size (m), which sets
/// an absolute floor |B|/size^n for derivatives that vanish by symmetry; `b_floor` (T) is
/// the absolute accuracy of B (for magnets ~10⁻¹² |J|: cancellation near the axis).
fn check_derivatives(
    s: &dyn FieldSource,
    p: &Vector3<f64>,
    step: f64,
    size: f64,
    b_floor: f64,
) -> Result<(), TestCaseError> {
    let sample = s.sample(p);
    let h = s.second_derivatives(p);
    prop_assert!(
        (sample.b - s.field(p)).norm() <= 1e-10 * sample.b.norm() + b_floor,
        "field() and sample() disagree: {} vs {}",
        sample.b,
        s.field(p)
    );
    let bn = sample.b.norm();
    let gscale = sample.gradient.norm() + 1e-8 * bn / size;
    let hscale = h.iter().map(|m| m.norm()).fold(0.0, f64::max) + 1e-4 * bn / (size * size);
    for j in 0..3 {
        let mut dp = Vector3::zeros();
        dp[j] = step;
        // Fourth-order central differences: near a loop's axis the second derivatives vary
        // on a scale well below the source's size, where the second-order error of the plain
        // central difference reached the tolerance (a proptest case at ρ = 0.05 a).
        let (sp, sm) = (s.sample(&(p + dp)), s.sample(&(p - dp)));
        let (sp2, sm2) = (s.sample(&(p + 2.0 * dp)), s.sample(&(p - 2.0 * dp)));
        let fd_b = (8.0 * (sp.b - sm.b) - (sp2.b - sm2.b)) / (12.0 * step);
        let fd_g: Matrix3<f64> = (8.0 * (sp.gradient - sm.gradient) - (sp2.gradient - sm2.gradient)) / (12.0 * step);
        for i in 0..3 {
            let e = (sample.gradient[(i, j)] - fd_b[i]).abs();
            prop_assert!(
                e <= 1e-5 * gscale,
                "∂B{i}/∂x{j}: analytic {} vs FD {} at {p:?}",
                sample.gradient[(i, j)],
                fd_b[i]
            );
            for k in 0..3 {
                let e = (h[i][(k, j)] - fd_g[(i, k)]).abs();
                prop_assert!(e <= 1e-5 * hscale, "∂²B{i}/∂x{k}∂x{j}: {} vs FD {} at {p:?}", h[i][(k, j)], fd_g[(i, k)]);
            }
        }
    }
    Ok(())
}

fn point(range_mm: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-range_mm..range_mm).prop_map(|a| Vector3::from(a) * MM)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn loop_obeys_maxwell_and_its_derivatives_are_exact(p in point(50.0)) {
        let l = loop_source();
        prop_assume!(wire_distance(&l, &p) > 1.0 * MM);
        check_maxwell(&l, &p, 1e-12 * l.on_axis(0.0) / l.radius)?;
        check_derivatives(&l, &p, 1e-3 * wire_distance(&l, &p), l.radius, 0.0)?;
    }

    #[test]
    fn ring_obeys_maxwell_and_its_derivatives_are_exact(p in point(8.0)) {
        let m = ring_source();
        prop_assume!(surface_distance(&m, &p) > 0.1 * MM);
        check_maxwell(&m, &p, magnet_floor(&m))?;
        check_derivatives(&m, &p, 1e-3 * surface_distance(&m, &p), m.outer_radius(), 1e-11 * m.polarization().norm())?;
    }

    #[test]
    fn cylinder_obeys_maxwell_and_its_derivatives_are_exact(p in point(8.0)) {
        let m = cylinder_source();
        prop_assume!(surface_distance(&m, &p) > 0.1 * MM);
        check_maxwell(&m, &p, magnet_floor(&m))?;
        check_derivatives(&m, &p, 1e-3 * surface_distance(&m, &p), m.outer_radius(), 1e-11 * m.polarization().norm())?;
    }

    #[test]
    fn coil_system_obeys_maxwell_in_its_workspace(p in point(40.0), b in prop::array::uniform3(-8e-3..8e-3f64)) {
        let mut sys = HelmholtzSystem::new(Frame::default(), [0.1, 0.12, 0.14], [200, 240, 280], [10.0; 3]).unwrap();
        sys.set_field(&Vector3::from(b)).unwrap();
        check_maxwell(&sys, &p, 1e-12 * Vector3::from(b).norm() / 0.1)?;
        // 0.1 mm: the fourth-order difference's truncation is ~10⁻⁶ there, while a 1 µm step
        // is round-off bound at ~10⁻⁴ of the small second derivatives near the centre.
        check_derivatives(&sys, &p, 0.1 * MM, 0.1, 0.0)?;
    }

    #[test]
    fn force_on_a_dipole_in_a_loop_field_is_minus_energy_gradient(p in point(30.0), m in prop::array::uniform3(-0.05..0.05f64)) {
        let l = loop_source();
        prop_assume!(wire_distance(&l, &p) > 2.0 * MM);
        let m = Vector3::from(m);
        let f = force(&m, &l.sample(&p));
        let energy = |q: &Vector3<f64>| -m.dot(&l.field(q));
        let h = 1e-6 * MM;
        for j in 0..3 {
            let mut dp = Vector3::zeros();
            dp[j] = h;
            let fd = -(energy(&(p + dp)) - energy(&(p - dp))) / (2.0 * h);
            prop_assert!((f[j] - fd).abs() <= 1e-6 * f.norm() + 1e-18, "F{j} = {} vs −∂U/∂x{j} = {fd}", f[j]);
        }
    }
}

#[test]
fn superposition_is_the_sum_and_shares_sources() {
    let l: Arc<dyn FieldSource> = Arc::new(loop_source());
    let r: Arc<dyn FieldSource> = Arc::new(ring_source());
    let pair = HelmholtzPair::new(0.05, 10, 1.0, Vector3::zeros(), Vector3::x()).unwrap();
    let sum = Superposition::new().with(pair);
    let mut sum = sum;
    sum.push(l.clone());
    sum.push(r.clone());
    let p = Vector3::new(4.0, -3.0, 6.0) * MM;
    let expect = pair.sample(&p) + l.sample(&p) + r.sample(&p);
    let got = sum.sample(&p);
    assert!((got.b - expect.b).norm() < 1e-15 * expect.b.norm());
    assert!((got.gradient - expect.gradient).norm() < 1e-14 * expect.gradient.norm());
    assert!(!sum.is_uniform());
}
