//! The paper's kinematic model (§II-D, eqs. 6–9): 2D piecewise constant curvature.
//!
//! In a uniform field a magnet feels a torque only (eq. 1 with ∇B = 0), so the bending
//! moment is piecewise constant and every flexible segment is an exact circular arc of
//! curvature κ_i = M_i/(E_i I_i); modules are rigid rods. The unknown is the base moment
//! M_0 (κ_1 = M_0/EI_1), found by shooting with the free-tip condition M_tip = 0 (eq. 9).
//!
//! Instead of the paper's `fmincon`, a root is polished by a safeguarded Newton iteration
//! with the exact derivative (`numerics::scalar`). Which root the robot is in depends on
//! how it got there: [`PccModel::follow_roots`] traces the equilibrium along a path of
//! controls by pseudo-arclength continuation in the node angles (`arclength`, on the
//! energy of `energy`), releases the robot past the point where its branch loses
//! stability by an energy descent (`descent`), and [`solve_from_straight`] ramps the field
//! up from zero ([`crate::models::ramp_from_straight`]), so the branch is always the one connected to the straight robot (see
//! `docs/pcc-model.md`).
//!
//! [`PathModel`](crate::models::PathModel) and the SI queries of the magnets are in
//! `path_model.rs`.

mod arclength;
pub(crate) mod branches;
mod chain;
mod descent;
mod energy;
mod path;
mod path_model;
pub(crate) mod sensitivity;
#[cfg(test)]
mod tests;

pub use path::{Jump, PathResult};

use super::{Controls, Equilibrium, FrameDetail, ModuleState, SegmentState, TipPose};
use crate::magnetics::{UniformField, planar_torque};
use crate::numerics::scalar::{ScalarProblem, ScalarSolver};
use crate::robot::{Part, Robot};
use crate::units::MM;
use crate::{Error, Result};
use chain::{Chain, Link, Load, arc_chord};
use nalgebra::Vector2;

/// Solver settings, validated when set (the same style as [`RodOptions`](super::rod::RodOptions)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PccOptions {
    /// Convergence tolerance on |M_tip| relative to the load scale Σ|m||B|.
    tolerance: f64,
    /// Newton iterations per solve.
    max_iterations: usize,
    /// Largest continuation step: a fraction of the path, and the largest arclength of a
    /// step along the equilibrium curve (see `docs/pcc-model.md`).
    max_step: f64,
    /// Smallest continuation step (arclength) before the path follower gives up with an
    /// error: below it no step stays on the branch, which only a singular point can cause.
    min_step: f64,
    /// Largest change of any link angle in one continuation step, rad: two equilibria whose
    /// shapes differ by more are not taken for neighbours on one branch.
    max_turn: f64,
    /// Largest spacing of the centreline polyline, mm.
    centerline_spacing_mm: f64,
}

impl Default for PccOptions {
    /// Tolerance 1e-12, 60 Newton iterations, continuation steps 1e-10 … 0.25 (arclength), link turns ≤ 0.25 rad per step,
    /// centreline every 0.5 mm.
    fn default() -> Self {
        PccOptions {
            tolerance: 1e-12,
            max_iterations: 60,
            max_step: 0.25,
            min_step: 1e-10,
            max_turn: 0.25,
            centerline_spacing_mm: 0.5,
        }
    }
}

impl PccOptions {
    /// Convergence tolerance on |M_tip| relative to the load scale Σ|m||B| (0 < tol < 1e-3).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance < 1e-3) {
            return Err(Error::out_of_range("pcc tolerance", tolerance, "0 < tolerance < 1e-3"));
        }
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Newton iteration limit per solve (≥ 1).
    pub fn with_max_iterations(mut self, n: usize) -> Result<Self> {
        if n == 0 {
            return Err(Error::out_of_range("pcc max iterations", 0.0, "≥ 1"));
        }
        self.max_iterations = n;
        Ok(self)
    }

    /// Largest and smallest continuation step as fractions of a path (0 < min < max ≤ 1);
    /// below the smallest the branch has folded and the state jumps.
    pub fn with_steps(mut self, max_step: f64, min_step: f64) -> Result<Self> {
        if !(max_step > 0.0 && max_step <= 1.0) {
            return Err(Error::out_of_range("pcc max continuation step", max_step, "0 < step ≤ 1"));
        }
        if !(min_step > 0.0 && min_step < max_step) {
            return Err(Error::out_of_range("pcc min continuation step", min_step, "0 < min < max step"));
        }
        self.max_step = max_step;
        self.min_step = min_step;
        Ok(self)
    }

    /// Largest spacing of the reported centreline polyline, mm (0.01–10).
    pub fn with_centerline_spacing_mm(mut self, spacing: f64) -> Result<Self> {
        if !(spacing.is_finite() && (0.01..=10.0).contains(&spacing)) {
            return Err(Error::out_of_range("pcc centreline spacing (mm)", spacing, "0.01 ≤ spacing ≤ 10"));
        }
        self.centerline_spacing_mm = spacing;
        Ok(self)
    }

    /// Relative convergence tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
    /// Newton iteration limit.
    pub fn max_iterations(&self) -> usize {
        self.max_iterations
    }
    /// Largest continuation step, as a fraction of the path.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }
    /// Smallest continuation step.
    pub fn min_step(&self) -> f64 {
        self.min_step
    }
    /// Largest centreline spacing, mm.
    pub fn centerline_spacing_mm(&self) -> f64 {
        self.centerline_spacing_mm
    }
}

/// A root of the shooting equation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PccRoot {
    /// Base bending moment M_0 in N·m (the shooting unknown).
    pub base_moment: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// |M_tip| / load scale at the root.
    pub residual: f64,
    /// Met the tolerance: |M_tip| ≤ tolerance × load scale, or, where the shooting is so
    /// steep that round-off in M_0 alone leaves more at the tip, M_0 known to a few ulps
    /// of the load scale (a Newton step |M_tip / r'| ≤ 32 ε S).
    pub converged: bool,
    /// Second variation positive definite.
    pub stable: bool,
}

impl PccRoot {
    /// The unloaded straight robot (M_0 = 0), an exact, stable equilibrium without loads.
    pub const STRAIGHT: PccRoot =
        PccRoot { base_moment: 0.0, iterations: 0, residual: 0.0, converged: true, stable: true };
}

/// The PCC model of one robot, ready to solve many equilibria.
#[derive(Debug, Clone)]
pub struct PccModel {
    robot: Robot,
    chain: Chain,
    options: PccOptions,
}

impl PccModel {
    /// Compiles `robot`; fails for robots the PCC model cannot represent exactly.
    pub fn new(robot: &Robot, options: PccOptions) -> Result<Self> {
        Ok(PccModel { robot: robot.clone(), chain: Chain::new(robot)?, options })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The shooting map of eq. (9): the moment left at the free tip, r(M_0) in N·m, and its
    /// exact derivative dr/dM_0, for base moment `m0` (N·m).
    pub fn shooting_residual(&self, m0: f64, b: &Vector2<f64>, psi: &[f64]) -> Result<(f64, f64)> {
        self.check_psi(psi)?;
        let sw = self.chain.sweep(m0, &Load { b: *b, psi, dead: 1.0 });
        Ok((sw.residual, sw.derivative))
    }

    /// Load scale Σ|m_j||B| + Σ|M_dead| in N·m, the bound on |M_0| and the scale of the
    /// relative tolerance.
    pub fn load_scale(&self, b: &Vector2<f64>) -> f64 {
        self.chain.load_scale(&Load { b: *b, psi: &[], dead: 1.0 })
    }

    /// Newton on the shooting equation from `guess` (N·m); no fallback. Hot path.
    pub fn newton(&self, b: &Vector2<f64>, psi: &[f64], guess: f64) -> Result<PccRoot> {
        self.newton_load(&Load { b: *b, psi, dead: 1.0 }, guess)
    }

    pub(crate) fn newton_load(&self, l: &Load, guess: f64) -> Result<PccRoot> {
        self.check_load(l)?;
        let scale = self.chain.load_scale(l);
        if scale == 0.0 {
            return Ok(PccRoot::STRAIGHT);
        }
        let problem = Shooting { chain: &self.chain, load: l, scale };
        match self.solver(scale).newton(&problem, guess) {
            Ok(r) => Ok(self.root(r.x, r.iterations, l)),
            Err(stalled) => Err(Error::NoConvergence {
                solver: "pcc Newton",
                residual: stalled.at.value.abs() / scale,
                iterations: stalled.at.iterations,
                detail: format!("on the shooting equation (eq. 9): {}", stalled.reason.describe()),
            }),
        }
    }

    /// The scalar solver of the shooting equation at load scale `scale`: |r| ≤ tol·S (or a
    /// Newton step within 32 ε S, the round-off of M_0), steps at most a quarter of the
    /// admissible interval [−S, S].
    fn solver(&self, scale: f64) -> ScalarSolver {
        ScalarSolver::new(self.options.tolerance * scale)
            .and_then(|s| s.with_x_tolerance(32.0 * f64::EPSILON * scale))
            .and_then(|s| s.with_max_iterations(self.options.max_iterations.max(1)))
            .and_then(|s| s.with_max_step(0.25 * scale))
            .expect("tolerance and scale are positive and finite")
    }

    /// Any stable root near `guess`, as a last resort when no path is known: Newton, then
    /// a bracketing scan of the admissible interval |M_0| ≤ Σ|m||B| outward from `guess`
    /// for the nearest stable root (or the nearest root at all). Which root that is depends
    /// on the guess, not on how the robot got there: path following
    /// ([`PccModel::follow_branch`], [`PathModel::follow`]) never uses it.
    pub fn solve_near(&self, b: &Vector2<f64>, psi: &[f64], guess: f64) -> Result<PccRoot> {
        let l = Load { b: *b, psi, dead: 1.0 };
        match self.newton_load(&l, guess) {
            Ok(r) if r.stable => Ok(r),
            first => self.scan(&l, guess).or_else(|e| first.map_err(|_| e)),
        }
    }

    /// Bracketing scan: the nearest stable root to `guess`, or the nearest root at all.
    fn scan(&self, l: &Load, guess: f64) -> Result<PccRoot> {
        self.check_load(l)?;
        let scale = self.chain.load_scale(l);
        if scale == 0.0 {
            return Ok(PccRoot::STRAIGHT);
        }
        let problem = Shooting { chain: &self.chain, load: l, scale };
        let samples = 2000;
        let mut unstable: Option<PccRoot> = None;
        for (lo, hi) in ScalarSolver::scan(&problem, -scale, scale, guess, samples) {
            let Ok(r) = self.solver(scale).bracketed(&problem, lo, hi) else { continue };
            let root = self.root(r.x, r.iterations, l);
            if root.stable {
                return Ok(root);
            }
            unstable.get_or_insert(root);
        }
        unstable.ok_or(Error::NoConvergence {
            solver: "pcc bracketing scan",
            residual: f64::NAN,
            iterations: samples,
            detail: "no sign change of the tip moment over the admissible interval".into(),
        })
    }

    /// The root report of base moment `m0` under `l`: residual, convergence, stability.
    fn root(&self, m0: f64, iterations: usize, l: &Load) -> PccRoot {
        let sw = self.chain.sweep(m0, l);
        let scale = self.chain.load_scale(l);
        let (residual, converged) = if scale > 0.0 {
            (sw.residual.abs() / scale, self.solver(scale).converged(sw.residual, sw.derivative))
        } else {
            (sw.residual.abs(), sw.residual == 0.0)
        };
        PccRoot { base_moment: m0, iterations, residual, converged, stable: self.chain.inertia(m0, l).0 == 0 }
    }

    fn check_load(&self, l: &Load) -> Result<()> {
        self.check_psi(l.psi)?;
        crate::magnetics::check_applied_field(&l.b)
    }

    fn check_psi(&self, psi: &[f64]) -> Result<()> {
        if psi.len() != self.chain.n_modules {
            return Err(Error::Invalid {
                message: format!("{} psi values given for {} modules", psi.len(), self.chain.n_modules),
            });
        }
        if let Some(p) = psi.iter().find(|p| !p.is_finite()) {
            return Err(Error::out_of_range("psi (rad)", *p, "a finite angle"));
        }
        Ok(())
    }

    /// How far (rad, the largest node angle) round-off of the base moment alone can move
    /// the shape of `root`: |∂θ/∂M_0|·32 ε S. Strongly loaded magnets in series amplify a
    /// change of the base moment at every one, so for such robots the reported shape is
    /// only this precise (and the solvers refuse beyond 10⁻³ rad).
    pub fn shape_round_off(&self, root: &PccRoot, b: &Vector2<f64>, psi: &[f64]) -> f64 {
        let l = Load { b: *b, psi, dead: 1.0 };
        self.chain.sensitivity(root.base_moment, &l) * 32.0 * f64::EPSILON * self.chain.load_scale(&l)
    }

    /// The moment balance at every module, τ_j − (M⁻ − M⁺), and at the tip, M_tip, in N·m.
    /// Zero (to the tolerance) at an equilibrium.
    pub fn moment_balance(&self, root: &PccRoot, b: &Vector2<f64>, psi: &[f64]) -> Vec<f64> {
        let l = Load { b: *b, psi, dead: 1.0 };
        let (moments, angles) = self.chain.moments_and_angles(root.base_moment, &l);
        let mut out = Vec::new();
        let mut before = root.base_moment;
        for ((link, m_after), theta) in self.chain.links.iter().zip(&moments).zip(&angles) {
            if let Link::Rigid { moment, module, .. } = *link {
                let (s, c) = (theta + psi[module]).sin_cos();
                // τ = (m × B)_z, computed afresh from the module's pose
                let tau = planar_torque(moment, Vector2::new(c, s), b);
                out.push(tau - (before - m_after));
            }
            before = *m_after;
        }
        out.push(before);
        out
    }

    /// The full report for a root (docs/json.md, `rmcr solve`).
    pub fn equilibrium(&self, root: &PccRoot, b: &Vector2<f64>, psi: &[f64]) -> Equilibrium {
        self.equilibrium_load(root, &Load { b: *b, psi, dead: 1.0 })
    }

    /// [`equilibrium`](Self::equilibrium) under the loads `l` (dead moments scaled).
    pub(crate) fn equilibrium_load(&self, root: &PccRoot, l: &Load) -> Equilibrium {
        self.report_load(root, l, FrameDetail::FULL, true)
    }

    /// The report under the loads `l`, with the centreline when `detail` asks for it and
    /// the smallest eigenvalue of the arcs' Hessian when `eigenvalue` (a frame takes its
    /// stability from the root, which the path's own analysis set).
    pub(crate) fn report_load(&self, root: &PccRoot, l: &Load, detail: FrameDetail, eigenvalue: bool) -> Equilibrium {
        let (psi, l) = (l.psi, *l);
        let (moments, angles) = self.chain.moments_and_angles(root.base_moment, &l);
        let spacing = self.options.centerline_spacing_mm * MM;
        let mut p = self.chain.base_position;
        let mut centerline = if detail.centerline { vec![to_mm(&p)] } else { Vec::new() };
        let mut modules = Vec::new();
        // per part: (Σ κ L, Σ L) of its arcs
        let mut bent = vec![(0.0, 0.0); self.robot.parts.len()];
        let mut m_in = root.base_moment;
        let mut theta = self.chain.base_angle;
        for (link, (m_out, &theta0)) in self.chain.links.iter().zip(moments.iter().zip(&angles)) {
            match *link {
                Link::Arc { ei, length, part } => {
                    let kappa = m_in / ei;
                    if detail.centerline {
                        let n = ((length / spacing).ceil() as usize).max(2);
                        for k in 1..=n {
                            let sl = length * k as f64 / n as f64;
                            centerline.push(to_mm(&(p + arc_chord(theta0, kappa, sl))));
                        }
                    }
                    p += arc_chord(theta0, kappa, length);
                    theta = theta0 + kappa * length;
                    bent[part].0 += kappa * length;
                    bent[part].1 += length;
                }
                Link::Rigid { length, module, part, .. } => {
                    let t = Vector2::new(theta0.cos(), theta0.sin());
                    modules.push(ModuleState {
                        name: self.robot.parts[part].name().to_string(),
                        center_mm: to_mm(&(p + t * (0.5 * length))),
                        axis_angle_deg: theta0.to_degrees(),
                        moment_angle_deg: (theta0 + psi[module]).to_degrees(),
                    });
                    p += t * length;
                    theta = theta0;
                    if detail.centerline {
                        centerline.push(to_mm(&p));
                    }
                }
                Link::Torque { .. } => {}
            }
            m_in = *m_out;
        }
        let segments = self
            .robot
            .parts
            .iter()
            .zip(&bent)
            .filter_map(|(part, &(kl, l))| match part {
                Part::Segment(s) => Some(SegmentState { name: s.name.clone(), curvature_per_mm: kl / l * MM }),
                Part::Module(_) => None,
            })
            .collect();
        let min_eigenvalue = eigenvalue
            .then(|| energy::min_eigenvalue(&self.chain.arc_hessian(root.base_moment, &l), self.chain.n_arcs) / 1e-3);
        Equilibrium {
            model: "pcc".into(),
            converged: root.converged,
            stable: root.stable,
            iterations: root.iterations,
            residual: root.residual,
            min_eigenvalue,
            tip: TipPose { position_mm: to_mm(&p), angle_deg: theta.to_degrees() },
            modules,
            segments,
            centerline_mm: centerline,
            contacts: Vec::new(),
            energy_mj: None,
            events: Vec::new(),
        }
    }
}

/// The shooting equation (eq. 9) as a scalar problem: r(M_0) = M_tip and r'(M_0) from one
/// sweep; every root lies in [−S, S], S the load scale.
struct Shooting<'a> {
    chain: &'a Chain,
    load: &'a Load<'a>,
    scale: f64,
}

impl ScalarProblem for Shooting<'_> {
    #[inline]
    fn value_and_derivative(&self, m0: f64) -> (f64, f64) {
        let sw = self.chain.sweep(m0, self.load);
        (sw.residual, sw.derivative)
    }

    fn bracket(&self) -> Option<(f64, f64)> {
        Some((-self.scale, self.scale))
    }
}

fn to_mm(p: &Vector2<f64>) -> [f64; 2] {
    [p.x / MM, p.y / MM]
}

/// In-plane field vector (T) of a uniform field.
pub fn planar(field: &UniformField) -> Vector2<f64> {
    Vector2::new(field.b.x, field.b.y)
}

/// The equilibrium reached by ramping `field` and any dead moments up from zero with the
/// robot's own psi values, starting from the straight robot (`rmcr solve`): a thin wrapper of
/// [`crate::models::solve`] for this model.
pub fn solve_from_straight(robot: &Robot, field: &UniformField, options: &PccOptions) -> Result<Equilibrium> {
    let model = PccModel::new(robot, *options)?;
    crate::models::solve(&model, &Controls::new(robot).field(field.b))
}

/// The model and the root of [`solve_from_straight`] (the one ramp from straight).
pub(crate) fn ramp_from_straight(
    robot: &Robot,
    field: &UniformField,
    options: &PccOptions,
) -> Result<(PccModel, PccRoot)> {
    let model = PccModel::new(robot, *options)?;
    let (root, _) = crate::models::ramp_from_straight(&model, &Controls::new(robot).field(field.b))?;
    Ok((model, root))
}
