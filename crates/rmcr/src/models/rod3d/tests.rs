//! Closed forms and the planar rod: torsion, a tip force out of the plane, the Kirchhoff
//! helix, in-plane parity with the `rod` model, obstacles.

use super::chain_rule::Scratch;
use super::energy::Loads;
use super::newton::Rot;
use super::{Load3, Obstacle, Rod3dModel, Rod3dOptions, Spatial};
use crate::magnetics::UniformField;
use crate::models::rod::{RodModel, RodOptions};
use crate::models::{Controls, EventKind, PathModel};
use crate::robot::{Base, DeadLoad, LoadPoint, Magnet, Material, Module, Part, Robot, Segment};
use crate::units::MM;
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;

/// A tube of `length_mm`, outer diameter `od_mm` (solid), E = 1 MPa, optionally magnetised
/// along its axis (A/m).
pub(super) fn segment(name: &str, length_mm: f64, od_mm: f64, magnetization: Option<f64>) -> Part {
    Part::Segment(Segment {
        name: name.into(),
        length: length_mm * MM,
        outer_diameter: od_mm * MM,
        inner_diameter: 0.0,
        material: Material { name: "test".into(), youngs_modulus: 1.0e6, density: 1000.0, poisson_ratio: None },
        magnetization: magnetization.map(|m| crate::robot::Magnetization { magnitude: m, angle: 0.3 }),
    })
}

/// A tiny module (10 nm long) carrying a dipole of `moment` A·m².
pub(super) fn tip_module(name: &str, moment: f64) -> Part {
    Part::Module(Module {
        name: name.into(),
        length: 1e-5 * MM,
        diameter: 1e-5 * MM,
        mass: 1e-4,
        reprogrammable: true,
        psi: 0.0,
        magnet: Magnet { moment, geometry: None },
        reprogramming_axis: None,
        psi_range: None,
    })
}

pub(super) fn robot(parts: Vec<Part>) -> Robot {
    Robot { name: "test".into(), base: Base::default(), parts, loads: vec![] }
}

fn no_contact() -> Rod3dOptions {
    Rod3dOptions::default().with_contact(false)
}

/// A straight rod along +x twisted by a tip magnet: moment along body y (psi = 90° about
/// body z), field along z, so the torque |m||B|cos φ acts about the rod's axis. Equilibrium:
/// GJ φ/L = |m||B| cos φ with GJ = EI/(1 + ν), and the rod stays straight.
#[test]
fn pure_torsion_twist_is_torque_times_length_over_gj() {
    let mut r = robot(vec![segment("s", 30.0, 2.0, None), tip_module("tip", 5e-3)]);
    r.base.angle = 0.0;
    r.parts[1] = match r.parts[1].clone() {
        Part::Module(mut m) => {
            m.psi = 90f64.to_radians();
            Part::Module(m)
        }
        p => p,
    };
    for nu in [0.5, 0.3] {
        let mut spatial = Spatial::from_robot(&r);
        spatial.poisson_ratios[0] = nu;
        let model = Rod3dModel::with_spatial(&r, &spatial, no_contact()).unwrap();
        let b = 2e-3;
        let eq = model.solve_from_straight(Vector3::new(0.0, 0.0, b)).unwrap();
        assert!(eq.converged && eq.stable);
        let Part::Segment(s) = &r.parts[0] else { unreachable!() };
        let gj = s.bending_stiffness() / (1.0 + nu);
        let twist = eq.segments[0].twist_deg_per_mm.to_radians() * 30.0;
        let torque = 5e-3 * b * twist.cos();
        assert!(
            (twist - torque * 30.0 * MM / gj).abs() < 1e-9 * twist,
            "ν {nu}: φ {twist}, TL/GJ {}",
            torque * 30.0 * MM / gj
        );
        assert!(twist > 0.3, "a real twist: {twist}");
        let tip = eq.tip.position_mm;
        assert!((tip[0] - 30.0 - 1e-5).abs() < 1e-9 && tip[1].abs() < 1e-9 && tip[2].abs() < 1e-9, "{tip:?}");
    }
}

/// The same tip force in the plane (planar rod, along +x) and out of it (rod3d, along +z):
/// the 3D centreline is the planar one turned by −90° about the base axis (+y).
#[test]
fn out_of_plane_tip_force_equals_the_planar_solution_rotated() {
    let mut planar = robot(vec![segment("s1", 20.0, 1.5, None), segment("s2", 15.0, 1.0, None)]);
    let f = 2e-3;
    planar.loads = vec![DeadLoad { at: LoadPoint::Tip, force: Vector2::new(f, 0.0), moment: 0.0 }];
    let eq2 =
        crate::models::rod::solve_from_straight(&planar, &UniformField { b: Vector3::zeros() }, &RodOptions::default())
            .unwrap();
    let mut bare = planar.clone();
    bare.loads.clear();
    let model = Rod3dModel::new(&bare, no_contact())
        .unwrap()
        .with_loads(&[Load3 { at: LoadPoint::Tip, force: Vector3::new(0.0, 0.0, f), moment: Vector3::zeros() }])
        .unwrap();
    let eq3 = model.solve_from_straight(Vector3::zeros()).unwrap();
    assert!(eq3.converged && eq3.stable);
    assert!(eq2.tip.position_mm[0] > 5.0, "a large deflection: {:?}", eq2.tip);
    for (p2, p3) in eq2.centerline_mm.iter().zip(&eq3.centerline_mm) {
        assert!(p3[0].abs() < 1e-9 && (p3[1] - p2[1]).abs() < 1e-9 && (p3[2] - p2[0]).abs() < 1e-9, "{p2:?} {p3:?}");
    }
}

/// The discrete helix (every joint the same rotation, body curvature u = (u₁, 0, u₃)) under
/// the Kirchhoff rod's end wrench: force n = Q (GJ − EI) u₁ u (constant, along the helix
/// axis), moment m = Q C u at the tip, C = diag(GJ, EI, EI). The residual of every element's
/// balance but the first falls as l² (second-order consistent); the
/// first carries the clamp's half spring, whose moment is that of s = l/4 instead of s = 0
/// (an O(l) local defect, as in the planar rod, with an O(l²) effect on the shape).
#[test]
fn kirchhoff_helix_is_an_equilibrium_under_its_closed_form_end_wrench() {
    let (u1, u3) = (30.0, 50.0); // 1/m: twist and curvature
    let mut residuals = Vec::new();
    for epm in [1.0, 2.0] {
        let mut r = robot(vec![segment("s", 100.0, 2.0, None)]);
        r.base.angle = 0.0;
        let opts = no_contact().with_elements_per_mm(epm).unwrap();
        let model0 = Rod3dModel::new(&r, opts).unwrap();
        let layout = &model0.layout;
        let Part::Segment(s) = &r.parts[0] else { unreachable!() };
        let (ei, gj) = (s.bending_stiffness(), s.bending_stiffness() / 1.5);
        let u = Vector3::new(u1, 0.0, u3);
        let l = layout.elements[0].length;
        let rot: Rot =
            (0..layout.n_bodies).map(|k| UnitQuaternion::from_scaled_axis(u * ((k as f64 + 0.5) * l))).collect();
        // the end wrench at s = L, in the frame of the continuum helix there
        let q_end = UnitQuaternion::from_scaled_axis(u * 0.1);
        let force = q_end * (u * (u1 * (gj - ei)));
        let moment = q_end * Vector3::new(gj * u.x, ei * u.y, ei * u.z);
        let model = model0.with_loads(&[Load3 { at: LoadPoint::Tip, force, moment: Vector3::zeros() }]).unwrap();
        let mut ws = Scratch::new(&model.layout);
        let loads = Loads { b: Vector3::zeros(), psi: &[], factor: 1.0, extra: None };
        model.evaluate(&rot, &loads, &mut ws, true).unwrap();
        // the dead moment on the last element: generalised force Q_lastᵀ M
        let last = model.layout.n_bodies - 1;
        let m_body = rot[last].inverse() * moment;
        for c in 0..3 {
            ws.grad[3 * last + c] -= m_body[c];
        }
        let scale = moment.norm();
        let first = crate::models::rod::newton::inf_norm(&ws.grad[..3]) / scale;
        let rest = crate::models::rod::newton::inf_norm(&ws.grad[3..]) / scale;
        // the clamp defect: (l/4)|t × n| at most
        assert!(first <= 0.3 * l * force.norm() / scale, "{first}");
        residuals.push(rest);
    }
    assert!(residuals[0] < 3e-5, "{residuals:?}");
    let rate = residuals[0] / residuals[1];
    assert!((3.5..4.5).contains(&rate), "second order: {residuals:?}");
}

/// The paper's robot under a field out of its plane bends out of the plane, converges and
/// is stable; turning the field about the base axis turns the shape with it.
#[test]
fn an_out_of_plane_field_turns_the_planar_shape_about_the_base_axis() {
    let r = robot(vec![segment("s1", 20.0, 1.5, None), tip_module("tip", 4e-3)]);
    let model = Rod3dModel::new(&r, no_contact()).unwrap();
    let b = 3e-3;
    let a = model.solve_from_straight(Vector3::new(b, 0.0, 0.0)).unwrap();
    let c = model.solve_from_straight(Vector3::new(0.0, 0.0, b)).unwrap();
    for (p, q) in a.centerline_mm.iter().zip(&c.centerline_mm) {
        assert!((p[0] - q[2]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9 && q[0].abs() < 1e-9 && p[2].abs() < 1e-12);
    }
    assert!(c.tip.position_mm[2] > 5.0);
}

fn random_planar_robot(seed: &[f64]) -> (Robot, usize) {
    let pick = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * seed[i % seed.len()];
    let n_modules = 1 + (seed[0] * 2.0) as usize;
    let mut parts = Vec::new();
    for k in 0..n_modules {
        parts.push(segment(&format!("s{k}"), pick(3 * k + 1, 8.0, 22.0), pick(3 * k + 2, 1.0, 2.5), None));
        parts.push(Part::Module(Module {
            name: format!("m{k}"),
            length: pick(3 * k + 3, 4.0, 8.0) * MM,
            diameter: 2.5 * MM,
            mass: 2e-4,
            reprogrammable: true,
            psi: 0.0,
            magnet: Magnet { moment: pick(3 * k + 4, 1e-3, 4e-3), geometry: None },
            reprogramming_axis: None,
            psi_range: None,
        }));
    }
    parts.push(segment("tip", pick(20, 4.0, 12.0), 1.2, None));
    let mut r = robot(parts);
    r.base.angle = pick(21, -1.0, 2.5);
    (r, n_modules)
}

/// The planar rod's element angles as rod3d body frames, R_z(θ).
fn planar_rotations(theta: &[f64]) -> Rot {
    theta.iter().map(|t| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *t)).collect()
}

/// rod3d's energy (J), gradient ∞-norm and softest Hessian mode at `rot` under in-plane `c`.
fn energy_and_softest_mode(model: &Rod3dModel, rot: &[UnitQuaternion<f64>], c: &Controls) -> (f64, f64, f64, Vec<f64>) {
    let mut ws = Scratch::new(&model.layout);
    let loads = Loads { b: Vector3::new(c.b.x, c.b.y, 0.0), psi: &c.psi, factor: 1.0, extra: None };
    let e = model.evaluate(rot, &loads, &mut ws, true).expect("a feasible state");
    let g = crate::numerics::inf_norm(&ws.grad);
    let (lambda, v) = Rod3dModel::softest_mode(&ws);
    (e, g, lambda, v)
}

/// How far a rod3d state is from the x–y plane: the largest |z| of a node (mm) and
/// 1 − d₃·e_z of an element frame.
fn out_of_plane(model: &Rod3dModel, rot: &[UnitQuaternion<f64>]) -> f64 {
    let mut f = super::layout::Frames::default();
    model.layout.frames(rot, &mut f);
    let z = f.nodes.iter().fold(0.0_f64, |m, p| m.max(p.z.abs() / MM));
    f.q.iter().fold(z, |m, q| m.max(1.0 - q[(2, 2)]))
}

/// Where an in-plane comparison of the two rods ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Parity {
    /// Equal to 1e-9 at every piece's end up to s = 1.
    ToTheEnd,
    /// Equal to 1e-9 up to `agreed`; at the end of the next piece the planar branch had
    /// snapped or its state was unstable in 3D (smallest eigenvalue `lambda` of rod3d's
    /// Hessian there, N·m/rad²), and rod3d was on another stable branch.
    Parted { agreed: f64, lambda: f64, planar_snapped: bool },
}

/// Follows `ramp` with both rods in `pieces` equal pieces (the same path for both) and
/// compares them after every piece: positions, angles, contacts, stability and the events
/// of the piece, all within 1e-9 (mm, °, path parameter). The comparison ends where the
/// planar branch ends in 3D: a planar snap, or a planar state that rod3d's Hessian finds
/// unstable (out of the plane). rod3d leaving the plane while the planar state is stable
/// in 3D is an error, as is either model failing.
fn compare_in_plane(
    planar: &RodModel,
    spatial: &Rod3dModel,
    ramp: &dyn Fn(f64) -> Controls,
    pieces: usize,
) -> std::result::Result<Parity, String> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9;
    let (mut s2, mut s3) = (planar.straight(), PathModel::straight(spatial));
    let mut agreed = 0.0;
    for k in 0..pieces {
        let (a, z) = (k as f64 / pieces as f64, (k + 1) as f64 / pieces as f64);
        let piece = |s: f64| ramp(a + (z - a) * s);
        let (n2, ev2) = planar.follow(&s2, &piece).map_err(|e| format!("planar rod at s = {z}: {e}"))?;
        let (n3, ev3) = spatial.follow(&s3, &piece).map_err(|e| format!("rod3d at s = {z}: {e}"))?;
        (s2, s3) = (n2, n3);
        let at = ramp(z);
        let e2 = planar.report(&s2, &at).map_err(|e| format!("planar report at s = {z}: {e}"))?;
        let e3 = spatial.report(&s3, &at).map_err(|e| format!("rod3d report at s = {z}: {e}"))?;
        if !(e2.converged && e3.converged && e3.stable) {
            return Err(format!("s = {z}: converged {} {}, rod3d stable {}", e2.converged, e3.converged, e3.stable));
        }
        let rot = planar_rotations(&s2.theta);
        if rot.len() != s3.rotations.len() {
            return Err(format!("{} planar unknowns, {} rod3d bodies", rot.len(), s3.rotations.len()));
        }
        let (_, _, lambda, _) = energy_and_softest_mode(spatial, &rot, &at);
        let planar_snapped = ev2.iter().any(|e| e.kind == EventKind::Snap);
        let departure = out_of_plane(spatial, &s3.rotations);
        if planar_snapped || !(lambda > 0.0) || departure > 1e-9 {
            if !(planar_snapped || lambda <= 0.0) {
                return Err(format!(
                    "s = {z}: rod3d left the plane by {departure:e} while the planar state is stable in 3D (λ_min {lambda:e})"
                ));
            }
            return Ok(Parity::Parted { agreed, lambda, planar_snapped });
        }
        if e2.stable != e3.stable || !close(e2.tip.angle_deg, e3.tip.angle_deg) {
            return Err(format!("s = {z}: tip {:?} {:?}, stable {} {}", e2.tip, e3.tip, e2.stable, e3.stable));
        }
        for (p, q) in e2.centerline_mm.iter().zip(&e3.centerline_mm) {
            if !(close(p[0], q[0]) && close(p[1], q[1])) {
                return Err(format!("s = {z}: node {p:?} {q:?}"));
            }
        }
        for (m2, m3) in e2.modules.iter().zip(&e3.modules) {
            if !(close(m2.axis_angle_deg, m3.axis_angle_deg) && close(m2.moment_angle_deg, m3.moment_angle_deg)) {
                return Err(format!("s = {z}: module {m2:?} {m3:?}"));
            }
        }
        if e2.contacts.len() != e3.contacts.len() || ev2.len() != ev3.len() {
            return Err(format!("s = {z}: contacts {:?} {:?}, events {ev2:?} {ev3:?}", e2.contacts, e3.contacts));
        }
        for (p, q) in ev2.iter().zip(&ev3) {
            if !(p.kind == q.kind && close(p.at, q.at) && close(p.tip_after.angle_deg, q.tip_after.angle_deg)) {
                return Err(format!("s = {z}: events {p:?} {q:?}"));
            }
        }
        agreed = z;
    }
    Ok(Parity::ToTheEnd)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// In-plane loading (field in the x–y plane, psi about +z) gives the planar rod's answer
    /// along the same path — positions, angles, contacts and events within 1e-9, with
    /// interaction and contact on — for as long as the planar branch is an equilibrium
    /// that is stable in 3D.
    ///
    /// Why the comparison can end before s = 1: an in-plane state that is stable in the
    /// plane can be unstable out of it. A magnet turned by psi about body z lies across its
    /// module, so twisting the rod (GJ = EI/(1 + ν), softer than bending) turns the moment
    /// out of the plane; once the moment has more than a right angle to the field, that
    /// lowers the field energy faster than the twist stores it, and rod3d's smallest
    /// eigenvalue crosses zero on the planar branch (a supercritical pitchfork: the planar
    /// rod, confined to the plane, cannot see it). rod3d then leaves the plane continuously,
    /// without a snap, and may come back to another in-plane equilibrium of lower energy
    /// (`a_planar_branch_unstable_out_of_the_plane_is_left_by_rod3d` shows such a robot).
    /// Both rods therefore follow the ramp in the same 20 pieces; after each, the planar
    /// state is checked in 3D (the smallest eigenvalue of rod3d's Hessian there), and the
    /// comparison ends at the first piece where the planar rod snapped or its state is
    /// unstable in 3D. rod3d leaving the plane where the planar state is stable in 3D
    /// fails the test.
    #[test]
    fn in_plane_loading_gives_the_planar_rods_answers(
        seed in proptest::collection::vec(0.0..1.0f64, 24),
        b_mt in 0.5..3.0f64,
        b_deg in -180.0..180.0f64,
        psi_deg in proptest::collection::vec(-120.0..120.0f64, 2),
    ) {
        let (r, n) = random_planar_robot(&seed);
        let planar = RodModel::new(&r, RodOptions::default().with_elements_per_mm(0.5).unwrap()).unwrap();
        let spatial = Rod3dModel::new(&r, Rod3dOptions::default().with_elements_per_mm(0.5).unwrap().with_self_contact(false)).unwrap();
        let b = nalgebra::Vector3::new(b_deg.to_radians().cos(), b_deg.to_radians().sin(), 0.0) * b_mt * 1e-3;
        let psi: Vec<f64> = psi_deg[..n].iter().map(|p| p.to_radians()).collect();
        let ramp = |s: f64| Controls::from_parts(b * s.min(0.5) * 2.0, psi.iter().map(|p| p * (2.0 * s - 1.0).max(0.0)).collect());
        if let Err(e) = compare_in_plane(&planar, &spatial, &ramp, 20) {
            return Err(TestCaseError::fail(e));
        }
    }
}

/// The robot of the case that first showed the planar rod and rod3d parting (one module
/// with its magnet turned 81.5° across it, 1.84 mT at −35.6°): the planar branch loses
/// stability out of the plane near s = 0.62 of the ramp, with no fold in the plane. rod3d
/// agrees with the planar rod to 1e-9 up to there, then leaves the plane without a snap
/// and ends at another in-plane equilibrium (tip at 208.2° against the planar −45.6°) of
/// lower energy; the planar end state is an equilibrium of the 3D energy too, but a saddle
/// whose unstable mode is out of the plane.
#[test]
fn a_planar_branch_unstable_out_of_the_plane_is_left_by_rod3d() {
    let mut r = robot(vec![
        segment("s0", 8.0 + 14.0 * 0.920817702729993, 1.0, None),
        Part::Module(Module {
            name: "m0".into(),
            length: 4.0 * MM,
            diameter: 2.5 * MM,
            mass: 2e-4,
            reprogrammable: true,
            psi: 0.0,
            magnet: Magnet { moment: 1e-3 + 3e-3 * 0.9097869537269258, geometry: None },
            reprogramming_axis: None,
            psi_range: None,
        }),
        segment("tip", 4.0, 1.2, None),
    ]);
    r.base.angle = -1.0 + 3.5 * 0.8488851991071886;
    let planar = RodModel::new(&r, RodOptions::default().with_elements_per_mm(0.5).unwrap()).unwrap();
    let opts = Rod3dOptions::default().with_elements_per_mm(0.5).unwrap().with_self_contact(false);
    let spatial = Rod3dModel::new(&r, opts).unwrap();
    let (b_deg, b_mt, psi_deg) = (-35.589292547417976f64, 1.8386007428381972, 81.47545782271325f64);
    let b = nalgebra::Vector3::new(b_deg.to_radians().cos(), b_deg.to_radians().sin(), 0.0) * b_mt * 1e-3;
    let ramp =
        |s: f64| Controls::from_parts(b * s.min(0.5) * 2.0, vec![psi_deg.to_radians() * (2.0 * s - 1.0).max(0.0)]);
    // equal along the same path until the planar branch turns unstable in 3D
    match compare_in_plane(&planar, &spatial, &ramp, 40).unwrap() {
        Parity::Parted { agreed, lambda, planar_snapped } => {
            assert!(!planar_snapped && lambda < 0.0 && (0.6..0.65).contains(&agreed), "{agreed} {lambda}");
        }
        p => panic!("the branches were expected to part: {p:?}"),
    }
    // the whole ramp in one path, as a user would follow it
    let (s2, ev2) = planar.follow(&planar.straight(), &ramp).unwrap();
    let (s3, ev3) = spatial.follow(&PathModel::straight(&spatial), &ramp).unwrap();
    assert!(ev2.is_empty() && ev3.is_empty(), "no snap in either: {ev2:?} {ev3:?}");
    let end = ramp(1.0);
    let (e2, e3) = (planar.report(&s2, &end).unwrap(), spatial.report(&s3, &end).unwrap());
    assert!(e2.stable && e3.stable);
    assert!(
        (e2.tip.angle_deg + 45.6).abs() < 0.1 && (e3.tip.angle_deg - 208.2).abs() < 0.1,
        "{:?} {:?}",
        e2.tip,
        e3.tip
    );
    // the planar end state in 3D: an equilibrium, unstable along an out-of-plane mode
    // (body rotations about d₁ and d₂ only), above rod3d's end state in energy
    let (energy2, g2, lambda, mode) = energy_and_softest_mode(&spatial, &planar_rotations(&s2.theta), &end);
    let (energy3, _, lambda3, _) = energy_and_softest_mode(&spatial, &s3.rotations, &end);
    assert!(g2 < 1e-15 && lambda < 0.0 && lambda3 > 0.0, "|∇E| {g2:e}, λ {lambda:e} {lambda3:e}");
    assert!(mode.chunks(3).all(|w| w[2].abs() < 1e-9), "the unstable mode is out of the plane: {mode:?}");
    assert!(energy3 < energy2, "rod3d ends lower: {energy3:e} J against {energy2:e} J");
    assert!(out_of_plane(&spatial, &s3.rotations) < 1e-9, "back in the plane");
    // halfway through the psi ramp rod3d is far out of the plane
    let (mid, _) = spatial.follow(&PathModel::straight(&spatial), &|s| ramp(0.7 * s)).unwrap();
    assert!(out_of_plane(&spatial, &mid.rotations) > 0.5, "{}", out_of_plane(&spatial, &mid.rotations));
}

/// The paper's robot in the paper's Step-1 up to psi(MRM-1) = −90° at 4 mT (no fold on the
/// way), with interaction and contact: rod3d gives the planar rod's answer.
#[test]
fn paper_step_one_in_plane_gives_the_planar_rods_answer() {
    let r = Robot::builtin("paper-rmcr").unwrap();
    let planar = RodModel::new(&r, RodOptions::default()).unwrap();
    let spatial = Rod3dModel::new(&r, Rod3dOptions::default().with_self_contact(false)).unwrap();
    let b = nalgebra::Vector3::new(0.0, 4e-3, 0.0);
    let ramp = |s: f64| Controls::from_parts(b * s, vec![0.0, 0.0]);
    let turn = |s: f64| Controls::from_parts(b, vec![0.0, (-90.0 * s).to_radians()]);
    let (s2, _) = planar.follow(&planar.straight(), &ramp).unwrap();
    let (s2, ev2) = planar.follow(&s2, &turn).unwrap();
    let (s3, _) = spatial.follow(&PathModel::straight(&spatial), &ramp).unwrap();
    let (s3, ev3) = spatial.follow(&s3, &turn).unwrap();
    let (e2, e3) = (planar.report(&s2, &turn(1.0)).unwrap(), spatial.report(&s3, &turn(1.0)).unwrap());
    assert!(e2.converged && e3.converged && e2.stable && e3.stable);
    assert_eq!(ev2.len(), ev3.len());
    assert!((e2.tip.angle_deg - e3.tip.angle_deg).abs() < 1e-9, "{:?} {:?}", e2.tip, e3.tip);
    for (p, q) in e2.centerline_mm.iter().zip(&e3.centerline_mm) {
        assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9, "{p:?} {q:?}");
    }
    assert!((e2.tip.angle_deg - 90.0).abs() > 20.0, "a real bend: {:?}", e2.tip);
}

/// A heavy horizontal rod sagging onto a floor: contact force reported on the floor, never
/// a penetration, and the force below the weight.
#[test]
fn a_rod_sagging_onto_a_floor_rests_on_it_without_penetrating() {
    let mut r = robot(vec![segment("s", 40.0, 1.5, None), tip_module("tip", 0.0)]);
    r.base.angle = 0.0;
    let opts = Rod3dOptions::default().with_gravity(Some([0.0, 0.0, -1.0])).unwrap();
    let floor =
        Obstacle::Plane { name: "floor".into(), point: Vector3::new(0.0, 0.0, -2.0 * MM), normal: Vector3::z() };
    let model = Rod3dModel::new(&r, opts).unwrap().with_obstacles(vec![floor]).unwrap();
    let eq = model.solve_from_straight(Vector3::zeros()).unwrap();
    assert!(eq.converged && eq.stable);
    let c = &eq.obstacle_contacts;
    assert_eq!(c.len(), 1, "{c:?}");
    let weight_mn =
        1000.0 * std::f64::consts::PI / 4.0 * (1.5 * MM).powi(2) * 0.04 * 9.80665 * 1e3 + 1e-4 * 9.80665 * 1e3;
    assert!(c[0].normal_force_mn > 0.05 * weight_mn && c[0].normal_force_mn < weight_mn, "{c:?} vs weight {weight_mn}");
    assert!(c[0].gap_mm > 0.0 && c[0].gap_mm < 0.1, "{c:?}");
    let json = serde_json::to_string(&eq).unwrap();
    for key in ["\"quaternion\"", "\"tangent\"", "\"obstacle_contacts\"", "\"frames\"", "\"centerline_mm\""] {
        assert!(json.contains(key), "{key}");
    }
}

/// A cantilever along +x with a tip magnet along its axis, the field against it: the
/// straight state is an equilibrium for every field; it buckles at the field B* where the
/// smallest eigenvalue of its Hessian (found by bisection) crosses zero. At B* the energy
/// is quartic along the buckling mode (+|m|B θ⁴/24 of the field energy), so the straight
/// state is a degenerate minimum: stable, although no unshifted Cholesky factor exists to
/// round-off, and a start off it along the mode converges (the residual falls below the
/// tolerance while the shifted Newton step stays above 10⁻⁷ rad). Above B* it is a saddle.
#[test]
fn a_degenerate_minimum_at_a_pitchfork_is_converged_and_stable() {
    let mut r = robot(vec![segment("s", 20.0, 1.0, None), tip_module("tip", 2e-3)]);
    r.base.angle = 0.0;
    let model = Rod3dModel::new(&r, no_contact()).unwrap();
    let straight = model.straight().rotations;
    let mut ws = Scratch::new(&model.layout);
    let loads = |b: f64| Loads { b: Vector3::new(-b, 0.0, 0.0), psi: &[0.0], factor: 1.0, extra: None };
    let mut softest = |b: f64| {
        model.evaluate(&straight, &loads(b), &mut ws, true).unwrap();
        assert_eq!(crate::numerics::inf_norm(&ws.grad), 0.0, "straight is an equilibrium");
        let diag = (0..ws.hess.nrows()).fold(0.0_f64, |m, i| m.max(ws.hess[(i, i)].abs()));
        let (lambda, mode) = Rod3dModel::softest_mode(&ws);
        (lambda, mode, diag)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    assert!(softest(hi).0 < 0.0, "buckled at 1 T");
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if softest(mid).0 > 0.0 { lo = mid } else { hi = mid }
    }
    // just past B*: the smallest eigenvalue 10⁻¹² of the largest diagonal entry below zero,
    // zero to round-off but with no unshifted Cholesky factor
    let diag = softest(hi).2;
    let slope = (softest(hi).0 - softest(1.01 * hi).0) / (0.01 * hi);
    let b_star = hi + 1e-12 * diag / slope;
    let (lambda, mode, _) = softest(b_star);
    assert!(lambda < 0.0 && lambda > -1e-10 * diag, "λ {lambda:e}, diagonal {diag:e}");
    let mut ws = Scratch::new(&model.layout);
    let at = loads(b_star);
    let m = model.minimise(&straight, &at, &mut ws).unwrap();
    assert!(m.stable && m.iterations == 0, "straight at B* = {b_star} T (λ {lambda:e}): {m:?}");
    let vmax = mode.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let mut start = Vec::new();
    super::newton::retract_all(&straight, &mode, 1e-3 / vmax, &mut start);
    let m = model.minimise(&start, &at, &mut ws).expect("converges from a start off the degenerate minimum");
    let off = |rot: &[UnitQuaternion<f64>]| super::newton::max_rotation(rot, &straight);
    assert!(m.stable && m.residual <= model.options.tolerance, "{m:?}");
    assert!(off(&m.rot) < 1e-3, "moved toward the straight state: {} rad off", off(&m.rot));
    let m = model.minimise(&straight, &loads(1.01 * b_star), &mut ws).unwrap();
    assert!(!m.stable, "above B* straight is a saddle");
}

/// The planar view takes the load factor: following to load factor ½ reaches the
/// equilibrium under half the dead load, and its report there is converged (before, the
/// factor was ignored and the full load applied).
#[test]
fn the_planar_view_scales_the_loads_by_the_load_factor() {
    let with = |force: f64| {
        let mut r = robot(vec![segment("s1", 20.0, 1.5, None), segment("s2", 15.0, 1.0, None)]);
        r.loads = vec![DeadLoad { at: LoadPoint::Tip, force: Vector2::new(force, 0.0), moment: 0.0 }];
        r
    };
    let (full, half) =
        (Rod3dModel::new(&with(2e-3), no_contact()).unwrap(), Rod3dModel::new(&with(1e-3), no_contact()).unwrap());
    let c = Controls::from_parts(Vector3::zeros(), vec![]);
    let (a, _) = PathModel::follow(&full, &full.straight(), &|s| c.scaled(0.5 * s)).unwrap();
    let (b, _) = PathModel::follow(&half, &half.straight(), &|s| c.scaled(s)).unwrap();
    let at_half = c.clone().with_load_factor(0.5).unwrap();
    let (ra, rb) = (PathModel::report(&full, &a, &at_half).unwrap(), PathModel::report(&half, &b, &c).unwrap());
    assert!(rb.tip.position_mm[0] > 2.0, "a visible deflection: {:?}", rb.tip);
    assert!(ra.converged && ra.stable, "{ra:?}");
    for (p, q) in ra.tip.position_mm.iter().zip(&rb.tip.position_mm) {
        assert!((p - q).abs() < 1e-9, "{:?} vs {:?}", ra.tip, rb.tip);
    }
    // at full loads the same state is far from equilibrium
    assert!(!PathModel::report(&full, &a, &c).unwrap().converged);
    assert!(PathModel::follow(&full, &a, &|_| c.clone().with_load_factor(1.5).unwrap_or(c.clone())).is_ok());
    let mut bad = c.clone();
    bad.load_factor = 1.5;
    assert!(PathModel::follow(&full, &a, &|_| bad.clone()).is_err());
}

/// The paper's Step-1 (4 mT along +y, psi of MRM-1 turned from 0 in 1° increments, as the
/// `paper-sequence` scenario) with both rods: rod3d gives the planar rod's answer in the
/// plane to 10⁻⁹ up to −179° (10⁻⁷ at the neutral point −180°), where the planar branch turns unstable out of the plane (the
/// smallest eigenvalue of rod3d's Hessian at the planar state crosses zero: a pitchfork of
/// the mirror symmetry x → −x, psi → −psi, which maps −180° to itself); at −181° the planar
/// state is a 3D saddle and rod3d has snapped through 3D onto the mirrored planar branch, a
/// stable state of lower energy (the snap whose descent used to stall, docs/rod3d.md
/// "Speed").
#[test]
fn paper_step_one_parts_from_the_planar_rod_where_the_plane_turns_unstable() {
    let r = Robot::builtin("paper-rmcr").unwrap();
    let planar = RodModel::new(&r, RodOptions::default()).unwrap();
    let spatial = Rod3dModel::new(&r, Rod3dOptions::default().with_self_contact(false)).unwrap();
    let b = nalgebra::Vector3::new(0.0, 4e-3, 0.0);
    let at = |deg: f64| Controls::from_parts(b, vec![0.0, deg.to_radians()]);
    let ramp = |s: f64| Controls::from_parts(b * s, vec![0.0, 0.0]);
    let (mut s2, _) = planar.follow(&planar.straight(), &ramp).unwrap();
    let (mut s3, _) = spatial.follow(&PathModel::straight(&spatial), &ramp).unwrap();
    let mut mirror: Option<crate::models::TipPose> = None;
    for k in 1..=181 {
        let (from, to) = (1.0 - k as f64, -(k as f64));
        let path = |s: f64| at(from + (to - from) * s);
        let (n2, ev2) = planar.follow(&s2, &path).unwrap();
        let (n3, _) = spatial.follow(&s3, &path).unwrap();
        let (e2, e3) = (planar.report(&n2, &at(to)).unwrap(), spatial.report(&n3, &at(to)).unwrap());
        let (energy2, _, lambda, _) = energy_and_softest_mode(&spatial, &planar_rotations(&n2.theta), &at(to));
        // at −180° the softest mode is neutral (λ = 0 to round-off): stable is not decided there
        assert!(ev2.is_empty() && e2.stable && e3.converged && (e3.stable || k == 180), "psi {to}°: {e3:?}");
        if k <= 180 {
            // at the neutral point the energy is quartic along the soft mode: located to 1e-7
            let tol = if k == 180 { 1e-7 } else { 1e-9 };
            assert!((e2.tip.angle_deg - e3.tip.angle_deg).abs() < tol, "psi {to}°: {:?} {:?}", e2.tip, e3.tip);
            assert!(out_of_plane(&spatial, &n3.rotations) < 1e-9, "psi {to}°");
            assert!(lambda > -1e-15, "psi {to}°: the planar state is unstable in 3D, λ = {lambda:e}");
        } else {
            assert!(lambda < -1e-9, "psi {to}°: λ = {lambda:e}");
            // rod3d snapped through 3D onto the mirror image (x → −x, psi → −psi) of the
            // planar branch: the planar state at +181° ≡ −179° mirrored, back in the plane
            let m = mirror.as_ref().expect("the planar state at −179°");
            let [x, y] = e3.tip.position_mm;
            assert!((x + m.position_mm[0]).abs() < 1e-6 && (y - m.position_mm[1]).abs() < 1e-6, "{m:?} {:?}", e3.tip);
            assert!(((180.0 - m.angle_deg) - e3.tip.angle_deg).abs() < 1e-6, "{m:?} {:?}", e3.tip);
            assert!(out_of_plane(&spatial, &n3.rotations) < 1e-9);
            let (energy3, _, lambda3, _) = energy_and_softest_mode(&spatial, &n3.rotations, &at(to));
            assert!(energy3 < energy2 && lambda3 > 0.0, "{energy3} {energy2} {lambda3}");
        }
        if k == 179 {
            mirror = Some(e2.tip);
        }
        (s2, s3) = (n2, n3);
    }
}
