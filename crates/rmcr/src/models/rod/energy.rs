//! Total potential energy of the discretised rod with its exact gradient and Hessian in the
//! element angles: bending, magnets in the applied field, magnetised segments, gravity and
//! dead loads; interaction and contact terms live in their own files and use the same
//! [`Scratch::add_local`] chain rule (`chain_rule.rs`, which also derives it). Bending and
//! every term linear in the positions are tridiagonal, every term of second order in the
//! positions adds a low-rank block (`numerics::structured`).

use super::RodModel;
use super::discretization::{ElementKind, Frames, Layout};
use super::jet::Jet;
use crate::magnetics::{FieldSource, planar_torque};
use crate::models::EnergySplit;
use crate::numerics::structured::ChainHessian;
use crate::numerics::{ChainFactor, Level, newton};
use crate::units::STANDARD_GRAVITY;
use nalgebra::{Vector2, Vector3};

/// The controls and the load factor of one evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Loads<'a> {
    /// Uniform field, T.
    pub b: Vector2<f64>,
    /// Body-frame psi per module, rad.
    pub psi: &'a [f64],
    /// Multiplies every load but the uniform field (interaction, background source,
    /// gravity, dead loads): 1 except during the load ramp from straight.
    pub factor: f64,
    /// A source of this path point acting besides the model's background (scenarios that
    /// drive coils or move magnets), scaled by `factor` like the background.
    pub extra: Option<&'a dyn FieldSource>,
}

pub(crate) use super::chain_rule::Local;

/// Reused buffers of one solve (no allocation inside Newton iterations).
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    pub nodes: Frames,
    pub grad: Vec<f64>,
    /// T + V K Vᵀ in the element angles (`numerics::structured`): bending and every term
    /// linear in the positions in T, terms of second order in the positions in K.
    pub hess: ChainHessian,
    /// The Newton solver's buffers; after a converged solve, the Hessian's factor.
    pub solver: newton::Buffers<ChainFactor>,
    force_sum: Vec<Vector2<f64>>,
    force_own: Vec<Vector2<f64>>,
    /// Point gradients acting on every unknown below the one they sit on.
    pub(super) beyond: Vec<Vector2<f64>>,
    /// Split of the last evaluation, J.
    pub split: EnergySplit,
    /// Total energy of the last evaluation, J.
    pub energy: f64,
    /// Smallest surface gap of the last evaluation, m (∞ without contact).
    pub min_gap: f64,
    /// What the current evaluation computes.
    pub(super) level: Level,
    /// Newton iterations (chord steps included) spent with this scratch space: the work of a
    /// path, checked against its budget.
    pub work: usize,
    /// Residual of the last minimisation, converged or not.
    pub last_residual: f64,
}

impl Scratch {
    pub fn new(layout: &Layout) -> Self {
        let (n, ne) = (layout.n_dof, layout.elements.len());
        Scratch {
            nodes: Frames { nodes: Vec::with_capacity(ne + 1), tangents: Vec::with_capacity(ne) },
            grad: vec![0.0; n],
            hess: ChainHessian::new(n),
            solver: newton::Buffers::default(),
            force_sum: vec![Vector2::zeros(); ne],
            force_own: vec![Vector2::zeros(); ne],
            beyond: vec![Vector2::zeros(); n],
            split: EnergySplit::default(),
            energy: 0.0,
            min_gap: f64::INFINITY,
            level: Level::Value,
            work: 0,
            last_residual: f64::NAN,
        }
    }

    /// Whether the current evaluation computes the Hessian.
    #[inline]
    pub(super) fn hessian_on(&self) -> bool {
        self.level == Level::Hessian
    }
}

impl RodModel {
    /// Energy (J) at `theta`; with `derivatives`, also the gradient and Hessian into `ws`.
    /// `None` when the state is infeasible (bodies interpenetrate).
    pub(crate) fn evaluate(&self, theta: &[f64], loads: &Loads, ws: &mut Scratch, derivatives: bool) -> Option<f64> {
        self.evaluate_at(theta, loads, ws, if derivatives { Level::Hessian } else { Level::Value })
    }

    /// Energy (J) at `theta` with what `level` asks for into `ws`; `None` when the state is
    /// infeasible (bodies interpenetrate).
    pub(crate) fn evaluate_at(&self, theta: &[f64], loads: &Loads, ws: &mut Scratch, level: Level) -> Option<f64> {
        self.evaluate_terms(theta, loads, ws, level, self.options.contact)
    }

    /// [`evaluate_at`](Self::evaluate_at) with the contact barrier (and its feasibility
    /// check) included or left out: the sensitivities differentiate the gradient in inputs
    /// the barrier does not depend on, where it cancels.
    pub(crate) fn evaluate_terms(
        &self,
        theta: &[f64],
        loads: &Loads,
        ws: &mut Scratch,
        level: Level,
        contact: bool,
    ) -> Option<f64> {
        let contact = contact && self.options.contact;
        let layout = &self.layout;
        layout.nodes(theta, &mut ws.nodes);
        ws.min_gap = f64::INFINITY;
        if contact {
            ws.min_gap = self.min_gap(&ws.nodes)?;
        }
        ws.level = level;
        let derivatives = level >= Level::Gradient;
        if derivatives {
            ws.grad.fill(0.0);
            if ws.hessian_on() {
                ws.hess.clear();
                ws.hess.set_dense(self.options.dense_hessian);
            }
            ws.start_chain(layout);
        }
        let mut split = EnergySplit { elastic: self.bending(theta, ws, derivatives), ..Default::default() };
        split.field = self.uniform_field(loads, ws, derivatives);
        let (gravity, dead) = self.linear_loads(theta, loads, ws, derivatives);
        split.gravity = gravity;
        split.loads = dead;
        if let Some(src) = &self.background {
            split.field += self.background_field(src.as_ref(), theta, loads, ws, derivatives);
        }
        if let Some(src) = loads.extra {
            split.field += self.background_field(src, theta, loads, ws, derivatives);
        }
        if self.options.interaction {
            split.interaction = self.interaction(theta, loads, ws, derivatives);
        }
        if contact {
            split.contact = self.contact_energy(ws, derivatives);
        }
        if derivatives {
            ws.finish_chain();
        }
        ws.split = split;
        let total = split.elastic + split.field + split.interaction + split.gravity + split.loads + split.contact;
        ws.energy = total;
        total.is_finite().then_some(total)
    }

    /// Σ c_j (θ_b − θ_a)²/2 over the joints (θ_a the clamp angle at the base).
    fn bending(&self, theta: &[f64], ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for j in &layout.joints {
            let da = j.a.and_then(|a| layout.elements[a].dof);
            let db = layout.elements[j.b].dof;
            let ta = j.a.map_or(layout.base_angle, |a| layout.angle(theta, a));
            let d = layout.angle(theta, j.b) - ta;
            e += 0.5 * j.stiffness * d * d;
            if derivatives {
                if let Some(b) = db {
                    ws.grad[b] += j.stiffness * d;
                }
                if let Some(a) = da {
                    ws.grad[a] -= j.stiffness * d;
                }
                if ws.hessian_on() {
                    if let Some(b) = db {
                        ws.hess.add_diagonal(b, j.stiffness);
                    }
                    if let Some(a) = da {
                        ws.hess.add_diagonal(a, j.stiffness);
                        if let Some(b) = db {
                            ws.hess.add_tridiagonal(a, b, -j.stiffness);
                        }
                    }
                }
            }
        }
        e
    }

    /// −m·B of every module magnet and magnetised element in the uniform field; depends on
    /// the element's own angle only.
    fn uniform_field(&self, loads: &Loads, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let b = loads.b;
        if b == Vector2::zeros() {
            return 0.0;
        }
        let mut e = 0.0;
        for (i, el) in layout.elements.iter().enumerate() {
            let (moment, body_angle) = match el.kind {
                ElementKind::Module { module } => (layout.modules[module].moment, loads.psi[module]),
                ElementKind::Flexible { magnetization: Some((ma, angle)), .. } => (ma * el.length, angle),
                _ => continue,
            };
            // t(θ + β) from the cached t(θ)
            let t = ws.nodes.tangents[i];
            let (sb, cb) = body_angle.sin_cos();
            let (s, c) = (t.y * cb + t.x * sb, t.x * cb - t.y * sb);
            let mb = moment * (c * b.x + s * b.y);
            e -= mb;
            if derivatives && let Some(d) = el.dof {
                // dE/dφ = −τ = −|m|(cos φ b_y − sin φ b_x); d²E/dφ² = m·B
                ws.grad[d] -= planar_torque(moment, Vector2::new(c, s), &b);
                if ws.hessian_on() {
                    ws.hess.add_diagonal(d, mb);
                }
            }
        }
        e
    }

    /// Gravity and dead loads: potentials linear in positions, −F·P (and −M θ for moments).
    /// The gradient is −n_i·(l_i ΣF_beyond + Σ a F_own), found with one suffix sum.
    fn linear_loads(&self, theta: &[f64], loads: &Loads, ws: &mut Scratch, derivatives: bool) -> (f64, f64) {
        let layout = &self.layout;
        let ne = layout.elements.len();
        ws.force_sum[..ne].fill(Vector2::zeros());
        ws.force_own[..ne].fill(Vector2::zeros());
        let mut e_gravity = 0.0;
        let mut e_loads = 0.0;
        let mut any = false;
        if let Some(dir) = self.options.gravity {
            let g = dir * STANDARD_GRAVITY * loads.factor;
            for (i, el) in layout.elements.iter().enumerate() {
                let mass = match el.kind {
                    ElementKind::Flexible { mass_per_length, .. } => mass_per_length * el.length,
                    ElementKind::Module { module } => layout.modules[module].mass,
                };
                let f = g * mass;
                let p = layout.point(&ws.nodes, i, 0.5 * el.length);
                e_gravity -= f.dot(&p);
                ws.force_sum[i] += f;
                ws.force_own[i] += f * (0.5 * el.length);
                any = true;
            }
        }
        for load in &self.dead_loads {
            let f = load.force * loads.factor;
            let p = layout.point(&ws.nodes, load.element, load.offset);
            e_loads -= f.dot(&p) + load.moment * loads.factor * layout.angle(theta, load.element);
            ws.force_sum[load.element] += f;
            ws.force_own[load.element] += f * load.offset;
            if derivatives && let Some(d) = layout.elements[load.element].dof {
                ws.grad[d] -= load.moment * loads.factor;
            }
            any = true;
        }
        if derivatives && any {
            let mut beyond = Vector2::zeros();
            for i in (0..ne).rev() {
                let el = &layout.elements[i];
                let arm = beyond * el.length + ws.force_own[i];
                beyond += ws.force_sum[i];
                let Some(d) = el.dof else { continue };
                let t = ws.nodes.tangents[i];
                ws.grad[d] -= Vector2::new(-t.y, t.x).dot(&arm);
                if ws.hessian_on() {
                    ws.hess.add_diagonal(d, t.dot(&arm));
                }
            }
        }
        (e_gravity, e_loads)
    }

    /// −m·B(P) of every magnet in the optional non-uniform background source, exact in the
    /// magnet's position and angle (torque and gradient force).
    fn background_field(
        &self,
        src: &dyn FieldSource,
        theta: &[f64],
        loads: &Loads,
        ws: &mut Scratch,
        derivatives: bool,
    ) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for (i, el) in layout.elements.iter().enumerate() {
            let (moment, body_angle) = match el.kind {
                ElementKind::Module { module } => (layout.modules[module].moment, loads.psi[module]),
                ElementKind::Flexible { magnetization: Some((ma, angle)), .. } => (ma * el.length, angle),
                _ => continue,
            };
            let a = 0.5 * el.length;
            let p = layout.point(&ws.nodes, i, a);
            let p3 = Vector3::new(p.x, p.y, 0.0);
            let sample = src.sample(&p3);
            let second = if derivatives && ws.hessian_on() {
                src.second_derivatives(&p3)
            } else {
                [nalgebra::Matrix3::zeros(); 3]
            };
            let bj = |c: usize| {
                let mut j = Jet::<3>::constant(sample.b[c]);
                j.g[0] = sample.gradient[(c, 0)];
                j.g[1] = sample.gradient[(c, 1)];
                if derivatives {
                    for r in 0..2 {
                        for s in 0..2 {
                            j.h[r][s] = second[c][(r, s)];
                        }
                    }
                }
                j
            };
            let phi = Jet::<3>::var(layout.angle(theta, i) + body_angle, 2);
            let (s, c) = phi.sin_cos();
            let en = -(c * bj(0) + s * bj(1)) * (moment * loads.factor);
            e += if derivatives {
                ws.add_local(layout, &[Local::X(i, a), Local::Y(i, a), Local::Angle(i)], &en)
            } else {
                en.v
            };
        }
        e
    }
}
