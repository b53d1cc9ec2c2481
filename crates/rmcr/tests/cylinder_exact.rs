//! Cylinder and ring magnets against independent references: the on-axis closed form
//! (docs/validation.md, cylinder on the axis), brute-force quadrature of the equivalent surface currents (axial
//! part) and surface charges (transverse part), and the dipole far field.

use nalgebra::Vector3;
use rmcr::magnetics::{CurrentLoop, CylinderMagnet, FieldSource, dipole::dipole_field};
use rmcr::units::MU0;
use std::f64::consts::PI;

const MM: f64 = 1e-3;

fn paper_ring(j: Vector3<f64>) -> CylinderMagnet {
    CylinderMagnet::new(3.0 * MM, 1.0 * MM, 3.3 * MM, j, Vector3::zeros(), Vector3::z()).unwrap()
}

/// Axial part as a stack of current loops: sheet current J/μ0 on each cylindrical surface.
fn axial_by_loops(a_out: f64, a_in: f64, h: f64, j: f64, p: &Vector3<f64>) -> Vector3<f64> {
    let n = 4000;
    let dz = h / n as f64;
    let mut b = Vector3::zeros();
    for (a, sign) in [(a_out, 1.0), (a_in, -1.0)] {
        if a == 0.0 {
            continue;
        }
        for i in 0..n {
            let z = -h / 2.0 + (i as f64 + 0.5) * dz;
            let l = CurrentLoop::new(a, 1, sign * j / MU0 * dz, Vector3::new(0.0, 0.0, z), Vector3::z()).unwrap();
            b += l.field(p);
        }
    }
    b
}

/// Transverse part (J along x) from the surface charge σ = M cos φ' on each side wall:
/// μ0 H = (J/4π) ∫∫ cos φ' (r − r')/|r − r'|³ a dφ' dz', plus J inside the material.
fn transverse_by_charges(a_out: f64, a_in: f64, h: f64, j: f64, p: &Vector3<f64>) -> Vector3<f64> {
    let (nphi, nz) = (720, 900);
    let (dphi, dz) = (2.0 * PI / nphi as f64, h / nz as f64);
    let mut b = Vector3::zeros();
    for (a, sign) in [(a_out, 1.0), (a_in, -1.0)] {
        if a == 0.0 {
            continue;
        }
        for i in 0..nphi {
            let phi = (i as f64 + 0.5) * dphi;
            for k in 0..nz {
                let z = -h / 2.0 + (k as f64 + 0.5) * dz;
                let d = p - Vector3::new(a * phi.cos(), a * phi.sin(), z);
                b += d * (sign * j / (4.0 * PI) * phi.cos() * a * dphi * dz / d.norm().powi(3));
            }
        }
    }
    let rho = p.x.hypot(p.y);
    if p.z.abs() < h / 2.0 && rho < a_out && rho > a_in {
        b.x += j;
    }
    b
}

#[test]
fn on_axis_closed_form_validation_case_9() {
    let cyl = CylinderMagnet::new(3.0 * MM, 0.0, 3.3 * MM, Vector3::new(0.0, 0.0, 1.3), Vector3::zeros(), Vector3::z())
        .unwrap();
    let ring = paper_ring(Vector3::new(0.0, 0.0, 1.3));
    for z_mm in [-12.0, -1.0, 0.0, 0.7, 1.65 + 1e-6, 2.5, 8.0] {
        let z = z_mm * MM;
        let (a, h) = (1.5 * MM, 1.65 * MM);
        let f = |a: f64| (z + h) / ((z + h).powi(2) + a * a).sqrt() - (z - h) / ((z - h).powi(2) + a * a).sqrt();
        let bc = cyl.field(&Vector3::new(0.0, 0.0, z));
        assert!((bc.z - 0.65 * f(a)).abs() < 1e-13, "cylinder at z = {z_mm} mm");
        let br = ring.field(&Vector3::new(0.0, 0.0, z));
        assert!((br.z - 0.65 * (f(a) - f(0.5 * MM))).abs() < 1e-13, "ring at z = {z_mm} mm");
        assert!((br.z - ring.on_axis_axial(z)).abs() < 1e-13);
    }
}

#[test]
fn axial_ring_matches_stacked_current_loops_off_axis() {
    let ring = paper_ring(Vector3::new(0.0, 0.0, 1.3));
    for p_mm in [[2.5, 0.0, 0.3], [1.0, 0.7, 0.2], [0.3, 0.1, 2.5], [4.0, -3.0, -5.0], [0.1, 0.25, -1.0]] {
        let p = Vector3::from(p_mm) * MM;
        let exact = ring.field(&p);
        let reference = axial_by_loops(1.5 * MM, 0.5 * MM, 3.3 * MM, 1.3, &p);
        assert!(
            (exact - reference).norm() < 2e-6 * reference.norm().max(1e-3),
            "at {p_mm:?} mm: {exact:?} vs {reference:?}"
        );
    }
}

#[test]
fn transverse_ring_matches_surface_charge_quadrature() {
    let ring = paper_ring(Vector3::new(1.3, 0.0, 0.0));
    for p_mm in
        [[2.5, 0.4, 0.3], [1.0, 0.1, 0.2], [0.02, 0.01, 2.5], [-4.0, -3.0, 5.0], [0.0, 0.3, 0.0], [0.06, 0.02, 0.4]]
    {
        let p = Vector3::from(p_mm) * MM;
        let exact = ring.field(&p);
        let reference = transverse_by_charges(1.5 * MM, 0.5 * MM, 3.3 * MM, 1.3, &p);
        assert!(
            (exact - reference).norm() < 1e-4 * reference.norm().max(1e-3),
            "at {p_mm:?} mm: {exact:?} vs {reference:?}"
        );
    }
}

#[test]
fn tilted_polarisation_is_the_sum_of_its_parts() {
    let j = Vector3::new(0.6, -0.5, 1.0);
    let tilted = paper_ring(j);
    let parts =
        [Vector3::new(0.6, 0.0, 0.0), Vector3::new(0.0, -0.5, 0.0), Vector3::new(0.0, 0.0, 1.0)].map(paper_ring);
    for p_mm in [[2.0, 1.0, 0.5], [0.01, 0.0, 3.0], [0.2, -1.0, -0.3]] {
        let p = Vector3::from(p_mm) * MM;
        let sum: Vector3<f64> = parts.iter().map(|m| m.field(&p)).sum();
        assert!((tilted.field(&p) - sum).norm() < 1e-12 * sum.norm());
    }
}

#[test]
fn far_field_tends_to_the_dipole_like_one_over_z_squared() {
    // docs/validation.md, cylinder on the axis: about 1.5 % at 10 mm for the paper's ring.
    let ring = paper_ring(Vector3::new(0.0, 0.0, 1.3));
    let m = ring.moment();
    let err = |z_mm: f64| {
        let p = Vector3::new(0.0, 0.0, z_mm * MM);
        let d = dipole_field(&m, &p).z;
        (ring.field(&p).z - d).abs() / d
    };
    let e10 = err(10.0);
    assert!((0.012..0.018).contains(&e10), "error at 10 mm = {e10}");
    // Doubling the distance quarters the error, up to the next (1/z⁴) term of the
    // multipole series, which is still 9 % of the error at 10 mm and 2 % at 20 mm.
    let ratio = err(20.0) / e10;
    assert!((ratio - 0.25).abs() < 0.03, "ratio {ratio}");
    let ratio = err(40.0) / err(20.0);
    assert!((ratio - 0.25).abs() < 0.008, "ratio {ratio}");
    // Off axis too, the relative error shrinks like 1/r².
    let off = |r_mm: f64| {
        let p = Vector3::new(0.6, 0.3, 0.5).normalize() * r_mm * MM;
        let d = dipole_field(&m, &p);
        (ring.field(&p) - d).norm() / d.norm()
    };
    assert!((off(40.0) / off(20.0) - 0.25).abs() < 0.02);
}

#[test]
fn edges_and_axis_never_give_nan() {
    let ring = paper_ring(Vector3::new(0.7, 0.2, 1.1));
    for p_mm in [
        [1.5, 0.0, 1.65],
        [0.5, 0.0, -1.65],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.65],
        [1.5, 0.0, 0.0],
        [0.5, 0.0, 0.2],
        [0.0, 1.5, 1.65],
    ] {
        let p = Vector3::from(p_mm) * MM;
        let s = ring.sample(&p);
        let h = ring.second_derivatives(&p);
        assert!(s.b.iter().chain(s.gradient.iter()).all(|x| x.is_finite()), "at {p_mm:?}: {s:?}");
        assert!(h.iter().all(|m| m.iter().all(|x| x.is_finite())), "second derivatives at {p_mm:?}");
    }
    let s = ring.sample(&Vector3::new(1.5 * MM, 0.0, 1.65 * MM));
    assert_eq!(s.b, Vector3::zeros(), "documented value on an edge circle");
}

#[test]
fn axis_series_join_the_closed_forms() {
    for j in [Vector3::new(0.0, 0.0, 1.3), Vector3::new(1.3, 0.0, 0.0), Vector3::new(0.0, 1.3, 0.0)] {
        let ring = CylinderMagnet::new(3.0 * MM, 0.0, 3.3 * MM, j, Vector3::zeros(), Vector3::z()).unwrap();
        for r0 in [1e-2, 0.015] {
            for z_mm in [-3.0, 0.4, 1.0, 5.0] {
                for phi in [0.2f64, 1.3, 2.9] {
                    let r = r0 * 1.5 * MM;
                    let at = |f: f64| Vector3::new(r * f * phi.cos(), r * f * phi.sin(), z_mm * MM);
                    let (a, b) = (ring.sample(&at(1.0 - 1e-9)), ring.sample(&at(1.0 + 1e-9)));
                    let scale = a.b.norm().max(1e-3);
                    assert!(
                        (a.b - b.b).norm() < 1e-7 * scale,
                        "B jump, J = {j:?}, ρ/a = {r0}, z = {z_mm}: {:?} vs {:?}",
                        a.b,
                        b.b
                    );
                    assert!(
                        (a.gradient - b.gradient).norm() < 1e-5 * scale / MM,
                        "∇B jump, J = {j:?}, ρ/a = {r0}, z = {z_mm}: {} vs {}",
                        a.gradient,
                        b.gradient
                    );
                }
            }
        }
    }
}
