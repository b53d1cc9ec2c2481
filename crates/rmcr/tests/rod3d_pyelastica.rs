//! rod3d against a PyElastica 3D run: a hard-magnetic rod bent and twisted by a field out of
//! its plane. The reference data come from `scripts/reference/pyelastica_magnetic_rod.py`
//! (PyElastica 1.0.0; Cosserat rod with shear and extension stiffened 100×, damped
//! dynamics run to rest); see the script for the case and docs/rod3d.md for the tolerance.

use nalgebra::Vector3;
use rmcr::models::rod3d::{Rod3dModel, Rod3dOptions};
use rmcr::robot::{Base, Magnetization, Material, Part, Robot, Segment};
use rmcr::units::MM;

#[derive(serde::Deserialize)]
struct Reference {
    n_elements: usize,
    max_node_speed_m_per_s: f64,
    centerline_mm: Vec<[f64; 3]>,
    tip_mm: [f64; 3],
}

#[test]
fn a_hard_magnetic_rod_under_an_out_of_plane_field_matches_pyelastica() {
    let text = include_str!("data/pyelastica_magnetic_rod.json");
    let reference: Reference = serde_json::from_str(text).expect("reference JSON");
    assert!(reference.max_node_speed_m_per_s < 1e-4, "the reference run is at rest");
    let robot = Robot {
        name: "magnetic-rod".into(),
        base: Base::default(),
        parts: vec![Part::Segment(Segment {
            name: "rod".into(),
            length: 40.0 * MM,
            outer_diameter: 2.0 * MM,
            inner_diameter: 0.0,
            material: Material { name: "E1".into(), youngs_modulus: 1e6, density: 1000.0, poisson_ratio: Some(0.5) },
            magnetization: Some(Magnetization { magnitude: 20e3, angle: 30f64.to_radians() }),
        })],
        loads: vec![],
    };
    let options = Rod3dOptions::default().with_elements_per_mm(2.0).unwrap().with_contact(false);
    let model = Rod3dModel::new(&robot, options).unwrap();
    let eq = model.solve_from_straight(Vector3::new(4e-3, 0.0, 6e-3)).unwrap();
    assert!(eq.converged && eq.stable);
    let tip = eq.tip.position_mm;
    let d = (0..3).map(|i| (tip[i] - reference.tip_mm[i]).powi(2)).sum::<f64>().sqrt();
    // PyElastica's discretisation (80 elements), residual shear and extension and the
    // remaining motion against rmcr's at 2 elements/mm: within 0.5 % of the length.
    assert!(d < 0.2, "tip {tip:?} vs PyElastica {:?}: {d} mm", reference.tip_mm);
    assert!(tip[2].abs() > 5.0 && tip[0].abs() > 1.0, "out of the plane: {tip:?}");
    // PyElastica's nodes sit on rmcr's (s = k/2 mm)
    assert_eq!(reference.n_elements, 80);
    for (k, p) in reference.centerline_mm.iter().enumerate() {
        let q = eq.centerline_mm[k];
        let e = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
        assert!(e < 0.2, "node {k}: {p:?} vs {q:?}");
    }
}
