//! Sensitivities of an equilibrium: how the shape and every reported quantity move when a
//! control or a parameter changes, by the implicit function theorem.
//!
//! At a converged, stable equilibrium x*(u) the energy gradient vanishes, g(x*(u), u) = 0,
//! so differentiating in an input u (docs/inverse.md):
//!
//! ```text
//! H dx/du = −∂g/∂u,      dy/du = ∂y/∂x · dx/du + ∂y/∂u
//! ```
//!
//! with H the exact Hessian the model's Newton solver uses (contact barrier and
//! magnet–magnet interaction included) and y a reported quantity (tip pose, module poses,
//! contact forces). Nothing is re-solved: one factorisation of H at x* serves every input.
//!
//! ∂g/∂u comes from the model's analytic gradient: exactly, as the gradient is affine in the
//! field vector, in each magnet's moment and (pcc) in each arc's stiffness, and a
//! first-degree trigonometric polynomial in each psi (for point dipoles), so that a
//! difference of two gradients over any step is the derivative to round-off; the rod's
//! Young's moduli enter the joint stiffnesses analytically. The one exception is the rod's
//! base angle when an element is clamped to it (a module at the base): a central difference
//! of the analytic gradient over 10⁻⁶ rad, relative error below 10⁻¹⁰. The rod's output
//! derivatives are in closed form from its kinematics (contact forces through the barrier
//! and the exact point–segment distance gradients); the pcc model's are a
//! Richardson-extrapolated central difference of the explicit output functions along
//! (dx/du, 1) (no solve), relative error ≲ 10⁻⁹.
//!
//! Near a fold H becomes singular and the sensitivities grow without bound: [`Conditioning`]
//! reports the smallest eigenvalue against the largest and against the robot's own
//! stiffness, and flags the state as near a fold with a message.
//!
//! ```
//! use rmcr::prelude::*;
//! use rmcr::sensitivity::{Input, Output, Sensitivities};
//!
//! let robot = Robot::builtin("paper-rmcr")?;
//! let model = Model::new(ModelKind::Rod, &robot, &ModelOptions::default())?;
//! let controls = Controls::new(&robot).field_mt_deg(4.0, 90.0);
//! let (state, _) = rmcr::models::ramp_from_straight(&model, &controls)?;
//! let s = Sensitivities::all(&model, &state, &controls)?;
//! // d(tip angle)/d(field direction), rad per rad
//! let d = s.get(&Output::TipAngle, &Input::FieldDirection).unwrap();
//! assert!(d > 0.0 && d < 2.0 && !s.conditioning.near_fold);
//! # Ok::<(), rmcr::Error>(())
//! ```

pub(crate) mod driver;
pub mod json;

use crate::models::{Controls, Model, ModelState};
use crate::robot::{Part, Robot};
use crate::{Error, Result};
use nalgebra::DMatrix;

/// A control or a parameter an equilibrium depends on (SI units: T, rad, Pa, A·m²).
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// Magnitude of the uniform field, T.
    FieldMagnitude,
    /// Direction of the uniform field, rad CCW from +x.
    FieldDirection,
    /// psi of a reprogrammable module, rad.
    Psi {
        /// Module name.
        module: String,
        /// Index among the modules, base to tip.
        index: usize,
    },
    /// Young's modulus of every segment of one material, Pa.
    YoungsModulus {
        /// Material name as the robot names it (`inline (SEGMENT)` for a modulus given on a
        /// segment).
        material: String,
    },
    /// Dipole moment magnitude of a module's magnet, A·m².
    Moment {
        /// Module name.
        module: String,
        /// Index among the modules, base to tip.
        index: usize,
    },
    /// Angle of the clamped base, rad.
    BaseAngle,
    /// Current of one pair of the coil system the field comes from (rod model with
    /// background coils), A.
    CoilCurrent {
        /// 0, 1, 2: the x, y, z pair.
        pair: usize,
    },
}

impl Input {
    /// Every control and parameter of `robot`: field magnitude and direction, the psi of
    /// every reprogrammable module, every material's Young's modulus, every magnet's moment,
    /// the base angle.
    pub fn all(robot: &Robot) -> Vec<Input> {
        let mut v = vec![Input::FieldMagnitude, Input::FieldDirection];
        for (index, m) in robot.modules().enumerate() {
            if m.reprogrammable {
                v.push(Input::Psi { module: m.name.clone(), index });
            }
        }
        let mut materials: Vec<String> = Vec::new();
        for p in &robot.parts {
            if let Part::Segment(s) = p {
                let key = material_key(s);
                if !materials.contains(&key) {
                    materials.push(key);
                }
            }
        }
        v.extend(materials.into_iter().map(|material| Input::YoungsModulus { material }));
        for (index, m) in robot.modules().enumerate() {
            v.push(Input::Moment { module: m.name.clone(), index });
        }
        v.push(Input::BaseAngle);
        v
    }

    /// Parses `field-mt`, `field-deg`, `psi:NAME`, `youngs_modulus:MATERIAL`, `moment:NAME`,
    /// `base-deg` (the names of the command line) against `robot`.
    pub fn parse(robot: &Robot, text: &str) -> Result<Input> {
        let text = text.trim();
        let (kind, name) = match text.split_once(':') {
            Some((k, n)) => (k.trim(), Some(n.trim())),
            None => (text, None),
        };
        let module = |name: Option<&str>, reprogrammable: bool| -> Result<(String, usize)> {
            let name = name.ok_or_else(|| Error::Invalid {
                message: format!("'{text}' needs a module name, e.g. {kind}:MRM-1"),
            })?;
            let names: Vec<String> = robot.modules().map(|m| m.name.clone()).collect();
            let index = names.iter().position(|n| n == name).ok_or_else(|| Error::UnknownName {
                what: "module",
                name: name.to_string(),
                valid: names.clone(),
            })?;
            if reprogrammable && !robot.modules().nth(index).is_some_and(|m| m.reprogrammable) {
                let reprogrammable = robot.modules().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect();
                return Err(Error::NotReprogrammable { name: name.to_string(), reprogrammable });
            }
            Ok((name.to_string(), index))
        };
        match (kind, name) {
            ("field-mt", None) => Ok(Input::FieldMagnitude),
            ("field-deg", None) => Ok(Input::FieldDirection),
            ("base-deg", None) => Ok(Input::BaseAngle),
            ("psi", n) => module(n, true).map(|(module, index)| Input::Psi { module, index }),
            ("moment", n) => module(n, false).map(|(module, index)| Input::Moment { module, index }),
            ("youngs_modulus", Some(n)) => {
                let valid: Vec<String> = robot
                    .parts
                    .iter()
                    .filter_map(|p| if let Part::Segment(s) = p { Some(material_key(s)) } else { None })
                    .collect();
                match valid.iter().any(|v| v == n) {
                    true => Ok(Input::YoungsModulus { material: n.to_string() }),
                    false => Err(Error::UnknownName { what: "material", name: n.to_string(), valid }),
                }
            }
            _ => Err(Error::UnknownName {
                what: "input",
                name: text.to_string(),
                valid: ["field-mt", "field-deg", "psi:MODULE", "youngs_modulus:MATERIAL", "moment:MODULE", "base-deg"]
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
            }),
        }
    }

    /// The unit the command line and JSON give this input in, as it appears in key names,
    /// and its size in SI: `("mT", 1e-3)`, `("deg", π/180)`, `("kPa", 1e3)`, `("mAm2", 1e-3)`.
    pub fn file_unit(&self) -> (&'static str, f64) {
        match self {
            Input::FieldMagnitude => ("mT", 1e-3),
            Input::FieldDirection | Input::Psi { .. } | Input::BaseAngle => ("deg", 1f64.to_radians()),
            Input::YoungsModulus { .. } => ("kPa", 1e3),
            Input::Moment { .. } => ("mAm2", 1e-3),
            Input::CoilCurrent { .. } => ("A", 1.0),
        }
    }

    /// A short name: `field_magnitude`, `field_direction`, `psi:MRM-1`,
    /// `youngs_modulus:ecoflex-00-30`, `moment:MRM-1`, `base_angle`.
    pub fn name(&self) -> String {
        match self {
            Input::FieldMagnitude => "field_magnitude".into(),
            Input::FieldDirection => "field_direction".into(),
            Input::Psi { module, .. } => format!("psi:{module}"),
            Input::YoungsModulus { material } => format!("youngs_modulus:{material}"),
            Input::Moment { module, .. } => format!("moment:{module}"),
            Input::BaseAngle => "base_angle".into(),
            Input::CoilCurrent { pair } => format!("coil_current:{}", PAIRS.get(*pair).unwrap_or(&"?")),
        }
    }
}

/// The coil pairs' short names, as in [`Input::CoilCurrent`]'s name and the JSON.
pub const PAIRS: [&str; 3] = ["x", "y", "z"];

/// The name a segment's material goes by as an [`Input`]: its name, or
/// `inline (SEGMENT)` for a modulus given on the segment itself.
pub(crate) fn material_key(s: &crate::robot::Segment) -> String {
    match s.material.name.as_str() {
        "inline" => format!("inline ({})", s.name),
        n => n.to_string(),
    }
}

/// A reported quantity of an equilibrium (SI units: m, rad, N).
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// Tip position x, m.
    TipX,
    /// Tip position y, m.
    TipY,
    /// Tip tangent angle, rad.
    TipAngle,
    /// Centre x of a module, m.
    ModuleX(usize),
    /// Centre y of a module, m.
    ModuleY(usize),
    /// Axis angle of a module, rad.
    ModuleAxis(usize),
    /// Moment direction of a module (axis angle + psi), rad.
    ModuleMoment(usize),
    /// Normal force of an active contact between two bodies, N (summed over the body pair as
    /// in the equilibrium report).
    ContactForce {
        /// First body.
        a: String,
        /// Second body.
        b: String,
    },
}

impl Output {
    /// The file unit of this output (mm, deg, mN) and how many of it make one SI unit.
    pub fn file_unit(&self) -> (&'static str, f64) {
        match self {
            Output::TipX | Output::TipY | Output::ModuleX(_) | Output::ModuleY(_) => ("mm", 1e3),
            Output::TipAngle | Output::ModuleAxis(_) | Output::ModuleMoment(_) => ("deg", 1f64.to_degrees()),
            Output::ContactForce { .. } => ("mN", 1e3),
        }
    }
}

/// How close the equilibrium is to losing stability.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditioning {
    /// Smallest eigenvalue of the Hessian in the model's unknowns, N·m/rad² (rod: an
    /// inverse-iteration estimate, an upper bound).
    pub min_eigenvalue: f64,
    /// Largest eigenvalue, N·m/rad² (rod: the largest diagonal entry, a lower bound).
    pub max_eigenvalue: f64,
    /// λ_max/λ_min: how much the linear solve can amplify relative errors.
    pub condition_number: f64,
    /// λ_min over the robot's own stiffness scale S = EI_max/L + Σ|m||B| (N·m/rad):
    /// about 1 far from a fold, → 0 at one. Mesh-independent, unlike the condition number.
    pub fold_margin: f64,
    /// Whether `fold_margin` is below [`FOLD_MARGIN`]: the sensitivities hold only for
    /// very small changes and grow without bound at the fold.
    pub near_fold: bool,
    /// What near a fold means for this state, when it is.
    pub message: Option<String>,
}

/// The fold margin below which a state is reported near a fold: the softest mode is a
/// thousand times softer than the robot as a whole.
pub const FOLD_MARGIN: f64 = 1e-3;

impl Conditioning {
    pub(crate) fn new(min: f64, max: f64, scale: f64) -> Conditioning {
        let fold_margin = if scale > 0.0 { min / scale } else { f64::INFINITY };
        let near_fold = fold_margin < FOLD_MARGIN;
        let message = near_fold.then(|| {
            format!(
                "near a fold: the softest mode is {:.1e} of the robot's stiffness (below {FOLD_MARGIN:.0e}); the sensitivities grow without bound as it vanishes and hold only for very small changes",
                fold_margin
            )
        });
        Conditioning {
            min_eigenvalue: min,
            max_eigenvalue: max,
            condition_number: max / min,
            fold_margin,
            near_fold,
            message,
        }
    }
}

/// The derivatives of an equilibrium's state and reported quantities with respect to
/// inputs, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivities {
    /// The inputs, one column each.
    pub inputs: Vec<Input>,
    /// The reported quantities, one row each of [`jacobian`](Self::jacobian).
    pub outputs: Vec<Output>,
    /// d(output)/d(input), outputs × inputs, SI units.
    pub jacobian: DMatrix<f64>,
    /// d(unknown)/d(input), the model's unknowns (rod: element angles; pcc: node angles,
    /// rad) × inputs.
    pub state: DMatrix<f64>,
    /// The conditioning of the Hessian at the state.
    pub conditioning: Conditioning,
}

impl Sensitivities {
    /// The sensitivities to every input of the robot ([`Input::all`]); for a rod model whose
    /// field comes from a coil system ([`RodModel::with_background_coils`](crate::models::rod::RodModel::with_background_coils))
    /// also to each pair's current — and then, with no uniform field in the controls, to
    /// the currents instead of the uniform field's magnitude and direction.
    pub fn all(model: &Model, state: &ModelState, controls: &Controls) -> Result<Sensitivities> {
        let mut inputs = Input::all(crate::models::PathModel::robot(model));
        if let Model::Rod(m) = model
            && m.coils().is_some()
        {
            if controls.magnitude() == 0.0 {
                inputs.retain(|i| !matches!(i, Input::FieldMagnitude | Input::FieldDirection));
            }
            let at = inputs.iter().position(|i| matches!(i, Input::Psi { .. } | Input::YoungsModulus { .. }));
            let at = at.unwrap_or(inputs.len());
            for pair in (0..3).rev() {
                inputs.insert(at, Input::CoilCurrent { pair });
            }
        }
        Self::of(model, state, controls, &inputs)
    }

    /// The sensitivities to `inputs` of the equilibrium `state` at `controls`. Fails for a
    /// state that is not a converged, stable equilibrium at these controls, a field direction
    /// asked of a zero field, and the rod's exact ring interaction (whose Hessian is the
    /// dipole one, not exact).
    pub fn of(model: &Model, state: &ModelState, controls: &Controls, inputs: &[Input]) -> Result<Sensitivities> {
        if inputs.contains(&Input::FieldDirection) && controls.magnitude() == 0.0 {
            return Err(Error::Invalid {
                message: "the sensitivity to the field direction needs a non-zero field".into(),
            });
        }
        match (model, state) {
            (Model::Pcc(m), ModelState::Pcc(s)) => driver::run(&mut m.linearise(s, controls)?, inputs),
            (Model::Rod(m), ModelState::Rod(s)) => driver::run(&mut m.linearise(s, controls)?, inputs),
            (Model::Rod3d(_), _) => Err(Error::Invalid {
                message: "sensitivities are not offered for the rod3d model yet (its implicit derivatives need \
                          the 3D Hessian's linearisation); use the rod or pcc model"
                    .into(),
            }),
            _ => Err(Error::Invalid { message: "the state belongs to another model than the one given".into() }),
        }
    }

    /// d(`output`)/d(`input`) in file units (mm, deg, mN per mT, deg, kPa, mA·m²), if both
    /// are present.
    pub fn get_in_file_units(&self, output: &Output, input: &Input) -> Option<f64> {
        Some(self.get(output, input)? * output.file_unit().1 * input.file_unit().1)
    }

    /// d(`output`)/d(`input`) in SI, if both are present.
    pub fn get(&self, output: &Output, input: &Input) -> Option<f64> {
        let r = self.outputs.iter().position(|o| o == output)?;
        let c = self.inputs.iter().position(|i| i == input)?;
        Some(self.jacobian[(r, c)])
    }
}

/// What a model offers the sensitivity driver at one equilibrium: the factored Hessian,
/// ∂g/∂u, and the output functions.
pub(crate) trait Linearisation {
    /// The equilibrium's unknowns x*.
    fn x(&self) -> &[f64];
    /// ∂g/∂u of `input` at x* into `out` (N·m per SI unit of the input).
    fn gradient_rate(&mut self, input: &Input, out: &mut [f64]) -> Result<()>;
    /// Solves H v = b in place.
    fn solve(&self, b: &mut [f64]);
    /// y = H x.
    fn mul(&self, x: &[f64], y: &mut [f64]);
    /// Smallest and largest eigenvalue of H, and the stiffness scale S (N·m/rad).
    fn spectrum(&self) -> (f64, f64, f64);
    /// The reported quantities, in the order of [`outputs`](Self::outputs).
    fn outputs(&self) -> Vec<Output>;
    /// The reported quantities at unknowns `x` with `input` moved by `t` (only inputs that
    /// the outputs depend on directly: psi, base angle), into `out`.
    fn evaluate_outputs(&self, x: &[f64], input: &Input, t: f64, out: &mut Vec<f64>);
    /// Whether the solves need a step of iterative refinement (stiff contact directions,
    /// whose round-off the refinement removes). Default: true.
    fn refine(&self) -> bool {
        true
    }
    /// Whether [`exact_rates`](Self::exact_rates) gives every output (then no differences
    /// are taken). Default: false.
    fn all_rates_exact(&self) -> bool {
        false
    }
    /// Overwrites in `column` (d(output)/d(input) by differences) the outputs the model
    /// differentiates in closed form along (`v`, 1). Default: none.
    fn exact_rates(&self, v: &[f64], input: &Input, column: &mut [f64]) {
        let _ = (v, input, column);
    }
    /// The largest step t along (`v`, 1) the output differences may take (rad-scale moves,
    /// contact gaps kept within 1 %).
    fn output_step(&self, v: &[f64], input: &Input) -> f64;
}

#[cfg(test)]
mod tests;
