//! Total potential energy of the 3D rod with its exact gradient and Hessian in the body
//! rotation increments at ω = 0 (docs/rod3d.md, "Energy"): bending and torsion, magnets in
//! the uniform field and in any field source, magnetised segments, dipole–dipole
//! interaction, gravity and dead loads. Contact lives in `contact.rs`.

use super::Rod3dModel;
use super::chain_rule::Scratch;
use super::layout::Kind;
use super::rotation::{QJet, body_vector_derivatives, body_vector_jet};
use crate::magnetics::FieldSource;
use crate::models::EnergySplit;
use crate::models::rod::jet::Jet;
use crate::units::{MU0, STANDARD_GRAVITY};
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The controls and load factor of one evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Loads<'a> {
    /// Uniform field, T.
    pub b: Vector3<f64>,
    /// Psi per module, rad.
    pub psi: &'a [f64],
    /// Multiplies every load but the uniform field: 1 except on the ramp from straight.
    pub factor: f64,
    /// A source of this path point acting besides the background.
    pub extra: Option<&'a dyn FieldSource>,
}

impl Rod3dModel {
    /// Body-frame moment direction of module `m` at psi: R(axis, ψ) e₁.
    pub(crate) fn moment_direction(&self, m: usize, psi: f64) -> Vector3<f64> {
        let axis = self.layout.modules[m].axis;
        let (s, c) = psi.sin_cos();
        Vector3::x() * c + axis.cross(&Vector3::x()) * s
    }

    /// Energy (J) at `rot`; with `derivatives`, the gradient and Hessian at ω = 0 into `ws`.
    /// `None` when the state is infeasible (interpenetration) or the energy not finite.
    pub(crate) fn evaluate(
        &self,
        rot: &[UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
        derivatives: bool,
    ) -> Option<f64> {
        let layout = &self.layout;
        layout.frames(rot, &mut ws.frames);
        ws.min_gap = f64::INFINITY;
        if self.has_contact() {
            ws.min_gap = self.min_gap(&ws.frames)?;
        }
        if derivatives {
            ws.start();
        }
        let mut split = EnergySplit { elastic: self.bending(rot, ws, derivatives)?, ..Default::default() };
        split.field = self.uniform_field(loads, ws, derivatives);
        let (gravity, dead) = self.linear_loads(rot, loads, ws, derivatives);
        split.gravity = gravity;
        split.loads = dead;
        if let Some(src) = &self.background {
            split.field += self.source_field(src.as_ref(), loads, ws, derivatives);
        }
        if let Some(src) = loads.extra {
            split.field += self.source_field(src, loads, ws, derivatives);
        }
        if self.options.interaction {
            split.interaction = self.interaction(loads, ws, derivatives);
        }
        if self.has_contact() {
            split.contact = self.contact_energy(ws, derivatives);
        }
        if derivatives {
            ws.finish(layout);
        }
        ws.split = split;
        let total = split.elastic + split.field + split.interaction + split.gravity + split.loads + split.contact;
        ws.energy = total;
        total.is_finite().then_some(total)
    }

    /// Energy and gradient only (the Hessian in `ws` is left incomplete).
    pub(crate) fn evaluate_gradient(
        &self,
        rot: &[UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
    ) -> Option<f64> {
        ws.gradient_only = true;
        let e = self.evaluate(rot, loads, ws, true);
        ws.gradient_only = false;
        e
    }

    /// Σ_joints ½ φᵀ C φ, φ = log(Q_aᵀ Q_b) the relative rotation vector in the body frame
    /// (the same in a's and b's frames), C = diag(GJ, EI, EI)/ℓ. `None` when a joint turns
    /// by π or more (log is not defined there).
    fn bending(&self, rot: &[UnitQuaternion<f64>], ws: &mut Scratch, derivatives: bool) -> Option<f64> {
        let layout = &self.layout;
        let mut e = 0.0;
        for j in &layout.joints {
            let qa = j.a.map_or(layout.base_q, |a| layout.frame(rot, a));
            let qb = layout.frame(rot, j.b);
            let mut p0 = qa.inverse() * qb;
            if p0.w < 0.0 {
                p0 = UnitQuaternion::new_unchecked(-p0.into_inner());
            }
            if !(p0.w > 1e-6) {
                return None;
            }
            let c = j.stiffness;
            let ba = j.a.and_then(|a| layout.elements[a].body);
            let bb = layout.elements[j.b].body;
            if !derivatives {
                let phi = super::rotation::log(&p0);
                e += 0.5 * (c.x * phi.x * phi.x + c.y * phi.y * phi.y + c.z * phi.z * phi.z);
                continue;
            }
            let p = QJet::<6>::exp_at_zero(0).conj().mul(&QJet::constant(&p0)).mul(&QJet::exp_at_zero(3));
            let phi = p.log();
            let en = (phi[0] * phi[0] * c.x + phi[1] * phi[1] * c.y + phi[2] * phi[2] * c.z) * 0.5;
            e += en.v;
            for (slot, body) in [(0, ba), (1, bb)] {
                let Some(b) = body else { continue };
                for r in 0..3 {
                    ws.grad[3 * b + r] += en.g[3 * slot + r];
                }
            }
            if ws.gradient_only {
                continue;
            }
            for (s1, b1) in [(0, ba), (1, bb)] {
                let Some(b1) = b1 else { continue };
                for (s2, b2) in [(0, ba), (1, bb)] {
                    let Some(b2) = b2 else { continue };
                    for r in 0..3 {
                        for c in 0..3 {
                            ws.hess[(3 * b1 + r, 3 * b2 + c)] += en.h[3 * s1 + r][3 * s2 + c];
                        }
                    }
                }
            }
        }
        Some(e)
    }

    /// −m·B of every module magnet and magnetised element in the uniform field; depends on
    /// the body's own rotation only.
    fn uniform_field(&self, loads: &Loads, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let b = loads.b;
        if b == Vector3::zeros() {
            return 0.0;
        }
        let mut e = 0.0;
        for (i, el) in layout.elements.iter().enumerate() {
            let (moment, v) = match el.kind {
                Kind::Module { module } => {
                    (layout.modules[module].moment, self.moment_direction(module, loads.psi[module]))
                }
                Kind::Flexible { magnetization: Some((ma, dir)), .. } => (ma * el.length, dir),
                _ => continue,
            };
            let q = &ws.frames.q[i];
            e -= moment * (q * v).dot(&b);
            if derivatives && let Some(body) = el.body {
                let (g, h) = body_vector_derivatives(q, &v, &(-moment * b));
                ws.add_rotation(body, &g, &h);
            }
        }
        e
    }

    /// Gravity and dead loads: −F·P at points, and −M·φ for dead moments, φ the world
    /// rotation vector of the element from the straight robot (exact for rotations about a
    /// fixed axis; see docs/rod3d.md).
    fn linear_loads(
        &self,
        rot: &[UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
        derivatives: bool,
    ) -> (f64, f64) {
        let layout = &self.layout;
        let (mut e_gravity, mut e_loads) = (0.0, 0.0);
        if let Some(dir) = self.options.gravity {
            let g = dir * STANDARD_GRAVITY * loads.factor;
            for (i, el) in layout.elements.iter().enumerate() {
                let mass = match el.kind {
                    Kind::Flexible { mass_per_length, .. } => mass_per_length * el.length,
                    Kind::Module { module } => layout.modules[module].mass,
                };
                let f = g * mass;
                e_gravity -= f.dot(&layout.point(&ws.frames, i, 0.5 * el.length));
                if derivatives {
                    ws.add_point_gradient(i, 0.5 * el.length, &(-f));
                }
            }
        }
        for load in &self.dead_loads {
            let f = load.force * loads.factor;
            e_loads -= f.dot(&layout.point(&ws.frames, load.element, load.offset));
            if derivatives {
                ws.add_point_gradient(load.element, load.offset, &(-f));
            }
            if load.moment == Vector3::zeros() {
                continue;
            }
            let m = load.moment * loads.factor;
            let q = layout.frame(rot, load.element);
            let mut rel = q * layout.base_q.inverse();
            if rel.w < 0.0 {
                rel = UnitQuaternion::new_unchecked(-rel.into_inner());
            }
            if !derivatives {
                e_loads -= m.dot(&super::rotation::log(&rel));
                continue;
            }
            // φ(ω) = log(Q exp(ω̂) Q_refᵀ)
            let qj = QJet::<3>::constant(&q).mul(&QJet::exp_at_zero(0)).mul(&QJet::constant(&layout.base_q.inverse()));
            let phi = qj.log();
            let en = -(phi[0] * m.x + phi[1] * m.y + phi[2] * m.z);
            e_loads += en.v;
            if let Some(b) = layout.elements[load.element].body {
                ws.add_jet(layout, &[], &[Some(b)], &en);
            }
        }
        (e_gravity, e_loads)
    }

    /// −m·B(P) of every magnet (and magnetised element) in a non-uniform source: torque and
    /// gradient force, with the source's exact second derivatives in the Hessian.
    fn source_field(&self, src: &dyn FieldSource, loads: &Loads, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for (i, el) in layout.elements.iter().enumerate() {
            let (moment, v) = match el.kind {
                Kind::Module { module } => {
                    (layout.modules[module].moment, self.moment_direction(module, loads.psi[module]))
                }
                Kind::Flexible { magnetization: Some((ma, dir)), .. } => (ma * el.length, dir),
                _ => continue,
            };
            let a = 0.5 * el.length;
            let p = layout.point(&ws.frames, i, a);
            let q = ws.frames.q[i];
            let scale = moment * loads.factor;
            if !derivatives {
                e -= scale * (q * v).dot(&src.field(&p));
                continue;
            }
            let sample = src.sample(&p);
            let second = if ws.gradient_only { [nalgebra::Matrix3::zeros(); 3] } else { src.second_derivatives(&p) };
            let m = body_vector_jet::<6>(&q, &v, scale, 3);
            let mut en = Jet::<6>::constant(0.0);
            for c in 0..3 {
                let mut bj = Jet::<6>::constant(sample.b[c]);
                for r in 0..3 {
                    bj.g[r] = sample.gradient[(c, r)];
                    for s in 0..3 {
                        bj.h[r][s] = second[c][(r, s)];
                    }
                }
                en = en - m[c] * bj;
            }
            e += en.v;
            ws.add_jet(layout, &[(i, a)], &[el.body], &en);
        }
        e
    }

    /// Σ over module pairs of the point-dipole energy
    /// U = μ0/(4π)[m₁·m₂/r³ − 3(m₁·r)(m₂·r)/r⁵], r = x₂ − x₁, as a jet in both magnets'
    /// positions and rotations (forces and torques are −∇U by construction).
    fn interaction(&self, loads: &Loads, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        let k = MU0 / (4.0 * PI) * loads.factor;
        for (i, mi) in layout.modules.iter().enumerate() {
            for (j, mj) in layout.modules.iter().enumerate().skip(i + 1) {
                let (ei, ej) = (mi.element, mj.element);
                let (ai, aj) = (0.5 * layout.elements[ei].length, 0.5 * layout.elements[ej].length);
                let (vi, vj) = (self.moment_direction(i, loads.psi[i]), self.moment_direction(j, loads.psi[j]));
                let (qi, qj) = (ws.frames.q[ei], ws.frames.q[ej]);
                let (pi, pj) = (layout.point(&ws.frames, ei, ai), layout.point(&ws.frames, ej, aj));
                if !derivatives {
                    e += crate::magnetics::dipole::interaction_energy(
                        &(qi * vi * mi.moment),
                        &(qj * vj * mj.moment),
                        &(pj - pi),
                    ) * loads.factor;
                    continue;
                }
                let m1 = body_vector_jet::<12>(&qi, &vi, mi.moment, 6);
                let m2 = body_vector_jet::<12>(&qj, &vj, mj.moment, 9);
                let r: [Jet<12>; 3] = std::array::from_fn(|c| Jet::var(pj[c], 3 + c) - Jet::var(pi[c], c));
                let dot = |a: &[Jet<12>; 3], b: &[Jet<12>; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                let inv_r = dot(&r, &r).sqrt().recip();
                let inv_r3 = inv_r * inv_r * inv_r;
                let inv_r5 = inv_r3 * inv_r * inv_r;
                let en = (dot(&m1, &m2) * inv_r3 - dot(&m1, &r) * dot(&m2, &r) * inv_r5 * 3.0) * k;
                e += en.v;
                let (bi, bj) = (layout.elements[ei].body, layout.elements[ej].body);
                ws.add_jet(layout, &[(ei, ai), (ej, aj)], &[bi, bj], &en);
            }
        }
        e
    }
}
