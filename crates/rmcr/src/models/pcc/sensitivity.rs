//! The pcc model linearised at an equilibrium for [`crate::sensitivity`]: the energy of
//! `energy.rs` in the node angles θ, its tridiagonal Hessian factored once, and ∂g/∂u from
//! differences of the analytic gradient that are exact (the gradient is affine in the field
//! vector, in every magnet's moment, in every arc's stiffness EI and in the base angle, and
//! a first-degree trigonometric polynomial in every psi).

use super::chain::{Chain, Link, Load, arc_chord};
use super::energy::{factor_tridiagonal, solve_tridiagonal};
use super::{PccModel, PccRoot};
use crate::models::Controls;
use crate::robot::Part;
use crate::sensitivity::{Input, Linearisation, Output, material_key};
use crate::{Error, Result};
use nalgebra::Vector2;

/// The pcc model at one equilibrium.
pub(crate) struct PccLinear<'a> {
    model: &'a PccModel,
    b: Vector2<f64>,
    psi: Vec<f64>,
    dead: f64,
    theta: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    pivots: Vec<f64>,
    ratios: Vec<f64>,
}

impl PccModel {
    /// Linearises the equilibrium `root` at `controls`: fails unless it is one (gradient of
    /// the energy at most 10⁻⁸ of the load scale) and stable.
    pub(crate) fn linearise(&self, root: &PccRoot, controls: &Controls) -> Result<PccLinear<'_>> {
        let b = controls.planar_field("pcc", self.chain.n_modules)?;
        let load = Load { b, psi: &controls.psi, dead: controls.load_factor };
        let n = self.chain.n_arcs;
        let mut theta = vec![0.0; n];
        self.chain.node_angles(root.base_moment, &load, &mut theta);
        let mut lin = PccLinear {
            model: self,
            b,
            psi: controls.psi.clone(),
            dead: controls.load_factor,
            theta,
            diag: vec![0.0; n],
            off: vec![0.0; n],
            pivots: vec![0.0; n],
            ratios: vec![0.0; n],
        };
        let mut grad = vec![0.0; n];
        self.chain.energy_derivatives(&lin.theta, &load, &mut grad, &mut lin.diag, &mut lin.off);
        let scale = lin.scale();
        let residual = crate::numerics::inf_norm(&grad) / scale;
        if !(residual <= 1e-8) {
            return Err(Error::Invalid {
                message: format!(
                    "the pcc state is not an equilibrium at these controls (energy gradient {residual:.1e} of the load scale); solve at these controls first"
                ),
            });
        }
        if !factor_tridiagonal(&lin.diag, &lin.off, 0.0, &mut lin.pivots, &mut lin.ratios) {
            return Err(Error::Invalid {
                message: "sensitivities need a stable equilibrium: the pcc state's Hessian is not positive definite"
                    .into(),
            });
        }
        Ok(lin)
    }
}

impl PccLinear<'_> {
    /// S = EI_max/L + Σ|m||B| (N·m/rad).
    fn scale(&self) -> f64 {
        let chain = &self.model.chain;
        let ei_max = chain.links.iter().fold(0.0_f64, |m, l| if let Link::Arc { ei, .. } = l { m.max(*ei) } else { m });
        let load = Load { b: self.b, psi: &self.psi, dead: self.dead };
        ei_max / self.model.robot.length() + chain.load_scale(&load)
    }

    /// ∇E at θ* for `chain` under field `b` and psi `psi`.
    fn gradient(&self, chain: &Chain, b: Vector2<f64>, psi: &[f64], out: &mut Vec<f64>) {
        let n = self.theta.len();
        out.resize(n, 0.0);
        let (mut d, mut o) = (vec![0.0; n], vec![0.0; n]);
        chain.energy_derivatives(&self.theta, &Load { b, psi, dead: self.dead }, out, &mut d, &mut o);
    }

    /// (g(+) − g(−)) / width into `out`.
    fn difference(
        &self,
        plus: (&Chain, Vector2<f64>, &[f64]),
        minus: (&Chain, Vector2<f64>, &[f64]),
        width: f64,
        out: &mut [f64],
    ) {
        let (mut gp, mut gm) = (Vec::new(), Vec::new());
        self.gradient(plus.0, plus.1, plus.2, &mut gp);
        self.gradient(minus.0, minus.1, minus.2, &mut gm);
        for ((o, p), m) in out.iter_mut().zip(&gp).zip(&gm) {
            *o = (p - m) / width;
        }
    }
}

impl Linearisation for PccLinear<'_> {
    fn x(&self) -> &[f64] {
        &self.theta
    }

    fn gradient_rate(&mut self, input: &Input, out: &mut [f64]) -> Result<()> {
        let chain = &self.model.chain;
        let (b, psi) = (self.b, self.psi.as_slice());
        let bn = b.norm();
        match input {
            Input::FieldMagnitude | Input::FieldDirection => {
                if bn == 0.0 {
                    return Err(Error::Invalid { message: "field sensitivities need a non-zero field".into() });
                }
                // affine in the field vector: any step is exact; ∂b/∂α = |B| ê_α
                let (dir, factor) = match input {
                    Input::FieldMagnitude => (b / bn, 1.0),
                    _ => (Vector2::new(-b.y, b.x) / bn, bn),
                };
                let s = 0.5 * bn;
                self.difference((chain, b + dir * s, psi), (chain, b - dir * s, psi), 2.0 * s / factor, out);
            }
            Input::Psi { index, .. } => {
                // a first-degree trigonometric polynomial in psi: the quarter-turn difference is exact
                let (mut p, mut m) = (psi.to_vec(), psi.to_vec());
                p[*index] += std::f64::consts::FRAC_PI_2;
                m[*index] -= std::f64::consts::FRAC_PI_2;
                self.difference((chain, b, &p), (chain, b, &m), 2.0, out);
            }
            Input::YoungsModulus { material } => {
                let robot = &self.model.robot;
                let mut modulus = None;
                let scaled = |f: f64, modulus: &mut Option<f64>| {
                    let mut c = chain.clone();
                    for link in c.links.iter_mut() {
                        if let Link::Arc { ei, part, .. } = link
                            && let Part::Segment(s) = &robot.parts[*part]
                            && material_key(s) == *material
                        {
                            *ei *= f;
                            *modulus = Some(s.material.youngs_modulus);
                        }
                    }
                    c
                };
                let (p, m) = (scaled(1.5, &mut modulus), scaled(0.5, &mut modulus));
                let e = modulus.ok_or_else(|| unknown_material(material))?;
                self.difference((&p, b, psi), (&m, b, psi), e, out);
            }
            Input::Moment { index, .. } => {
                let moment = chain
                    .links
                    .iter()
                    .find_map(|l| match l {
                        Link::Rigid { moment, module, .. } if module == index => Some(*moment),
                        _ => None,
                    })
                    .ok_or_else(|| crate::models::no_module(*index, chain.n_modules))?;
                let h = if moment > 0.0 { 0.5 * moment } else { 1e-3 };
                let with = |m: f64| {
                    let mut c = chain.clone();
                    for link in c.links.iter_mut() {
                        if let Link::Rigid { moment, module, .. } = link
                            && module == index
                        {
                            *moment = m;
                        }
                    }
                    c
                };
                let (p, m) = (with(moment + h), with(moment - h));
                self.difference((&p, b, psi), (&m, b, psi), 2.0 * h, out);
            }
            Input::CoilCurrent { .. } => {
                return Err(Error::Invalid {
                    message: "the pcc model takes the uniform field only; coil-current sensitivities need --model rod with --sources".into(),
                });
            }
            Input::BaseAngle => {
                // affine in the base angle (it enters the first arc's bending only)
                let (mut p, mut m) = (chain.clone(), chain.clone());
                p.base_angle += 0.5;
                m.base_angle -= 0.5;
                self.difference((&p, b, psi), (&m, b, psi), 1.0, out);
            }
        }
        Ok(())
    }

    fn solve(&self, b: &mut [f64]) {
        solve_tridiagonal(&self.pivots, &self.ratios, b);
    }

    fn mul(&self, x: &[f64], y: &mut [f64]) {
        let n = x.len();
        for k in 0..n {
            let mut v = self.diag[k] * x[k];
            if k > 0 {
                v += self.off[k - 1] * x[k - 1];
            }
            if k + 1 < n {
                v += self.off[k] * x[k + 1];
            }
            y[k] = v;
        }
    }

    fn spectrum(&self) -> (f64, f64, f64) {
        let n = self.theta.len();
        let h = nalgebra::DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => self.diag[i],
            1 => self.off[i.min(j)],
            _ => 0.0,
        });
        let eig = h.symmetric_eigenvalues();
        let min = eig.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = eig.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (min, max, self.scale())
    }

    fn outputs(&self) -> Vec<Output> {
        let mut v = vec![Output::TipX, Output::TipY, Output::TipAngle];
        for k in 0..self.model.chain.n_modules {
            v.extend([Output::ModuleX(k), Output::ModuleY(k), Output::ModuleAxis(k), Output::ModuleMoment(k)]);
        }
        v
    }

    fn evaluate_outputs(&self, x: &[f64], input: &Input, t: f64, out: &mut Vec<f64>) {
        let chain = &self.model.chain;
        let mut at = chain.base_angle + if *input == Input::BaseAngle { t } else { 0.0 };
        let mut p = chain.base_position;
        let mut k = 0;
        let mut modules = Vec::with_capacity(4 * chain.n_modules);
        for link in &chain.links {
            match *link {
                Link::Arc { length, .. } => {
                    let th = x[k];
                    p += arc_chord(at, (th - at) / length, length);
                    at = th;
                    k += 1;
                }
                Link::Rigid { length, module, .. } => {
                    let tangent = Vector2::new(at.cos(), at.sin());
                    let c = p + tangent * (0.5 * length);
                    let psi = self.psi[module]
                        + match input {
                            Input::Psi { index, .. } if *index == module => t,
                            _ => 0.0,
                        };
                    modules.extend([c.x, c.y, at, at + psi]);
                    p += tangent * length;
                }
                Link::Torque { .. } => {}
            }
        }
        out.clear();
        out.extend([p.x, p.y, at]);
        out.extend(modules);
    }

    fn output_step(&self, v: &[f64], input: &Input) -> f64 {
        let direct = matches!(input, Input::Psi { .. } | Input::BaseAngle);
        crate::sensitivity::driver::angle_step(v, direct, 1e-4)
    }
}

fn unknown_material(material: &str) -> Error {
    Error::Invalid { message: format!("no segment of the robot is of material '{material}'") }
}
