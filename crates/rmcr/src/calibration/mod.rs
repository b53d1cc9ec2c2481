//! Calibration: the material moduli, magnet moments and base angle that make the model match
//! measurements taken along one path.
//!
//! The data ([`CalibrationData`]) are rows of controls and measured tip poses or module
//! centres, in the order they were taken: row 1 is reached from the straight robot by the
//! ramp (`rmcr solve`'s), every later row by following the path from the previous one, so a
//! row's equilibrium is on the branch the robot was on. With the parameters p scaled to
//! z = p/p₀ (moduli, moments; the base angle in degrees) and the residuals
//!
//! ```text
//! rᵢ(z) = yᵢ(model; z) − yᵢ(measured)      (deg, mm; one per measured cell)
//! ```
//!
//! Levenberg–Marquardt ([`crate::numerics::least_squares`]) minimises |r|² with the exact
//! Jacobian dyᵢ/dp of the sensitivities ([`crate::sensitivity`]) at each row's equilibrium.
//! At the optimum, with m measured cells and J's numerical rank k (singular values of J with
//! unit-norm columns above 10⁻⁷ of the largest):
//!
//! ```text
//! s² = |r|²/(m − k),   Cov(z) = s² V Σ⁻² Vᵀ (the pseudo-inverse of JᵀJ),
//! p ± t(0.975, m − k) · se(p),   corr_ij = Cov_ij / √(Cov_ii Cov_jj)
//! ```
//!
//! A direction of (near) zero singular value is a combination of parameters the data cannot
//! see: every parameter with a component above 0.1 in it is reported unidentifiable, without
//! an estimate. One σ is estimated for all residuals (1° weighs as 1 mm).
//!
//! docs/inverse.md has the equations, the CSV header and the limits.

mod data;
#[cfg(test)]
mod tests;

pub use data::{CalibrationData, Measured, Row};

use crate::input::bounds::MAX_INCREMENTS;
use crate::mechanism::fit::{SeededNormal, student_t_975};
use crate::models::{Follower, Model, ModelKind, ModelOptions, Resolution};
use crate::numerics::least_squares::damped_step;
use crate::robot::{Part, Robot};
use crate::sensitivity::{Input, Output, Sensitivities, material_key};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Singular values below this fraction of the largest (of J with unit-norm columns) count as
/// zero: the data cannot see that combination of parameters.
pub const RANK_TOLERANCE: f64 = 1e-7;

/// A fitted parameter, file units (kPa, mA·m², deg).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The parameter.
    pub input: Input,
    /// `kPa`, `mAm2` or `deg`.
    pub unit: &'static str,
    /// The robot file's value.
    pub initial: f64,
    /// The estimate; `None` when the data cannot identify it.
    pub value: Option<f64>,
    /// Its standard error.
    pub std_error: Option<f64>,
    /// Its 95 % interval.
    pub ci95: Option<[f64; 2]>,
}

/// A combination of parameters that the data cannot see.
#[derive(Debug, Clone, PartialEq)]
pub struct Unidentifiable {
    /// The parameters with a component above 0.1 in the direction.
    pub parameters: Vec<String>,
    /// The direction in relative changes (z = p/p₀; the base angle in degrees), unit norm,
    /// one entry per fitted parameter.
    pub direction: Vec<f64>,
}

/// One measured cell at the optimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Measured, file units.
    pub measured: f64,
    /// The model's value.
    pub predicted: f64,
    /// predicted − measured.
    pub residual: f64,
}

/// What [`calibrate`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationResult {
    /// One per fitted parameter, in the order asked.
    pub parameters: Vec<Estimate>,
    /// Correlation of the estimates (`None` for unidentifiable parameters).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The combinations the data cannot see.
    pub unidentifiable: Vec<Unidentifiable>,
    /// The measurement columns.
    pub measured: Vec<Measured>,
    /// Per row (its file line) the cells, `None` where not measured.
    pub rows: Vec<(usize, Vec<Option<Cell>>)>,
    /// Number of measured cells m.
    pub observations: usize,
    /// Numerical rank k of the Jacobian.
    pub rank: usize,
    /// √(|r|²/(m − k)), deg or mm.
    pub sigma: f64,
    /// √(|r|²/m).
    pub rms: f64,
    /// Accepted Levenberg–Marquardt steps.
    pub iterations: usize,
    /// Paths followed (each a full pass over the rows).
    pub evaluations: usize,
    /// Whether the iteration met its stopping test (else it hit the iteration limit).
    pub converged: bool,
}

/// The SI value of parameter `input` in `robot`.
pub fn parameter_value(robot: &Robot, input: &Input) -> Result<f64> {
    match input {
        Input::YoungsModulus { material } => robot
            .parts
            .iter()
            .find_map(|p| match p {
                Part::Segment(s) if material_key(s) == *material => Some(s.material.youngs_modulus),
                _ => None,
            })
            .ok_or_else(|| Error::Invalid { message: format!("no segment of material '{material}'") }),
        Input::Moment { index, module } => robot
            .modules()
            .nth(*index)
            .map(|m| m.magnet.moment)
            .ok_or_else(|| Error::Invalid { message: format!("no module '{module}'") }),
        Input::BaseAngle => Ok(robot.base.angle),
        other => Err(not_a_parameter(other)),
    }
}

fn not_a_parameter(input: &Input) -> Error {
    Error::Invalid {
        message: format!(
            "'{}' is a control, not a parameter: calibration fits youngs_modulus:MATERIAL, moment:MODULE, base-deg",
            input.name()
        ),
    }
}

/// `robot` with the parameters `inputs` set to `values` (SI).
pub fn with_parameters(robot: &Robot, inputs: &[Input], values: &[f64]) -> Result<Robot> {
    let mut r = robot.clone();
    for (input, v) in inputs.iter().zip(values) {
        match input {
            Input::YoungsModulus { material } => {
                for p in r.parts.iter_mut() {
                    if let Part::Segment(s) = p
                        && material_key(s) == *material
                    {
                        s.material.youngs_modulus = *v;
                    }
                }
            }
            Input::Moment { index, .. } => {
                let i = r
                    .parts
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| matches!(p, Part::Module(_)))
                    .nth(*index)
                    .map(|(i, _)| i);
                if let Some(Part::Module(m)) = i.map(|i| &mut r.parts[i]) {
                    m.magnet.moment = *v;
                }
            }
            Input::BaseAngle => r.base.angle = *v,
            other => return Err(not_a_parameter(other)),
        }
    }
    Ok(r)
}

/// The scale s of a parameter (z = p/s), SI: its initial value (moduli, moments) or 1°.
fn scale(input: &Input, initial: f64) -> f64 {
    match input {
        Input::BaseAngle => 1f64.to_radians(),
        _ => initial.abs(),
    }
}

/// The problem: robot, model, data, parameters.
struct Problem<'a> {
    kind: ModelKind,
    options: &'a ModelOptions,
    robot: &'a Robot,
    data: &'a CalibrationData,
    inputs: &'a [Input],
    scales: Vec<f64>,
}

/// The model's values at every measured cell (row major, measured columns), with the
/// Jacobian in z when asked.
struct Evaluation {
    predicted: Vec<Vec<Option<f64>>>,
    r: DVector<f64>,
    j: Option<DMatrix<f64>>,
}

impl Problem<'_> {
    fn values(&self, z: &[f64]) -> Vec<f64> {
        z.iter().zip(&self.scales).map(|(z, s)| z * s).collect()
    }

    fn evaluate(&self, z: &[f64], jacobian: bool) -> Result<Evaluation> {
        let robot = with_parameters(self.robot, self.inputs, &self.values(z))?;
        let model = Model::new(self.kind, &robot, self.options)?;
        let mut f = Follower::new(model)?.with_resolution(Resolution::default()).with_label("calibration");
        let m: usize = self.data.rows.iter().map(|r| r.values.iter().flatten().count()).sum();
        let mut r = DVector::zeros(m);
        let mut j = jacobian.then(|| DMatrix::zeros(m, self.inputs.len()));
        let mut predicted = Vec::with_capacity(self.data.rows.len());
        let mut at = 0;
        for (k, row) in self.data.rows.iter().enumerate() {
            let step = match k {
                0 => f.ramp_to_setpoint(&row.setpoint),
                _ => f.follow_to(&row.setpoint, &mut |_| {}),
            };
            let unreachable = |e: Error| Error::Input {
                file: self.data.file.clone(),
                line: Some(row.line),
                key: format!("row {}", k + 1),
                message: format!("the robot cannot follow the path to this row: {e}"),
            };
            step.map_err(unreachable)?;
            let eq = f.equilibrium();
            let sens = match &j {
                Some(_) => Some(
                    Sensitivities::of(f.model(), f.model_state(), f.controls(), self.inputs).map_err(unreachable)?,
                ),
                None => None,
            };
            let mut row_pred = Vec::with_capacity(row.values.len());
            for (col, measured) in self.data.measured.iter().zip(&row.values) {
                let y = match col.output {
                    Output::TipAngle => eq.tip.angle_deg,
                    Output::TipX => eq.tip.position_mm[0],
                    Output::TipY => eq.tip.position_mm[1],
                    Output::ModuleX(i) => eq.modules[i].center_mm[0],
                    Output::ModuleY(i) => eq.modules[i].center_mm[1],
                    _ => unreachable!("data columns are tip and module positions"),
                };
                row_pred.push(Some(y));
                let Some(v) = measured else { continue };
                r[at] = y - v;
                if let (Some(j), Some(s)) = (j.as_mut(), &sens) {
                    let per = col.unit().1;
                    for (c, (input, sc)) in self.inputs.iter().zip(&self.scales).enumerate() {
                        j[(at, c)] = s.get(&col.output, input).unwrap_or(0.0) * per * sc;
                    }
                }
                at += 1;
            }
            predicted.push(row_pred);
        }
        Ok(Evaluation { predicted, r, j })
    }
}

/// Options of [`calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationOptions {
    /// Most accepted steps (default 50).
    pub max_iterations: usize,
    /// Stop when a step lowers |r|² by less than this fraction (default 1e-10).
    pub cost_tolerance: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions { max_iterations: 50, cost_tolerance: 1e-10 }
    }
}

fn check_inputs(inputs: &[Input]) -> Result<()> {
    if inputs.is_empty() {
        return Err(Error::Invalid { message: "nothing to fit: name at least one parameter".into() });
    }
    for (i, input) in inputs.iter().enumerate() {
        if !matches!(input, Input::YoungsModulus { .. } | Input::Moment { .. } | Input::BaseAngle) {
            return Err(not_a_parameter(input));
        }
        if inputs[..i].contains(input) {
            return Err(Error::Invalid { message: format!("'{}' is fitted twice", input.name()) });
        }
    }
    Ok(())
}

/// Refuses data whose path takes more than [`MAX_INCREMENTS`] increments (1° and 0.1 mT, as
/// the rows are followed), naming the first row beyond the limit.
fn check_work(data: &CalibrationData) -> Result<()> {
    let res = Resolution::default();
    let mut total = 0.0;
    for (k, row) in data.rows.iter().enumerate() {
        total += match k {
            // The first row is reached by the ramp from straight: one path.
            0 => 1.0,
            _ => data.rows[k - 1].setpoint.increments(&row.setpoint, &res) as f64,
        };
        if total > MAX_INCREMENTS {
            return Err(Error::Input {
                file: data.file.clone(),
                line: (row.line > 0).then_some(row.line),
                key: format!("row {}", k + 1),
                message: format!(
                    "the robot cannot be followed to this row within the work limit: the path up to here takes about {total:.0} increments of 1° and 0.1 mT, more than {MAX_INCREMENTS:.0}"
                ),
            });
        }
    }
    Ok(())
}

/// Fits `inputs` (parameters of `robot`, starting from its values) to `data` with the model
/// `kind`; see the module's docs.
pub fn calibrate(
    kind: ModelKind,
    options: &ModelOptions,
    robot: &Robot,
    data: &CalibrationData,
    inputs: &[Input],
    lm: &CalibrationOptions,
) -> Result<CalibrationResult> {
    check_inputs(inputs)?;
    check_work(data)?;
    let initial: Vec<f64> = inputs.iter().map(|i| parameter_value(robot, i)).collect::<Result<_>>()?;
    let scales: Vec<f64> = inputs.iter().zip(&initial).map(|(i, v)| scale(i, *v)).collect();
    if let Some((i, _)) = inputs.iter().zip(&scales).find(|(_, s)| !(**s > 0.0 && s.is_finite())) {
        return Err(Error::Invalid { message: format!("'{}' starts at zero: nothing to scale the fit by", i.name()) });
    }
    let p = Problem { kind, options, robot, data, inputs, scales };
    let mut z: Vec<f64> = initial.iter().zip(&p.scales).map(|(v, s)| v / s).collect();
    let mut at = p.evaluate(&z, true)?;
    let m = at.r.len();
    if m <= inputs.len() {
        return Err(Error::Invalid {
            message: format!("{m} measured values for {} parameters: a fit with intervals needs more", inputs.len()),
        });
    }
    let (mut lambda, mut iterations, mut evaluations, mut converged) = (1e-3, 0, 1, false);
    'outer: while iterations < lm.max_iterations {
        let j = at.j.as_ref().expect("evaluated with its Jacobian");
        let cost = at.r.norm_squared();
        loop {
            if lambda > 1e12 {
                converged = true; // no step lowers the cost: a minimum to the damping's resolution
                break 'outer;
            }
            let Some(d) = damped_step(j, &at.r, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = z.iter().zip(d.iter()).map(|(z, d)| z + d).collect();
            // moduli and moments stay positive (and within a factor of 20 of the file's)
            let positive =
                inputs.iter().zip(&trial).all(|(i, t)| matches!(i, Input::BaseAngle) || (0.05..=20.0).contains(t));
            let next = match positive {
                true => {
                    evaluations += 1;
                    p.evaluate(&trial, true).ok()
                }
                false => None,
            };
            match next {
                Some(e) if e.r.norm_squared() < cost => {
                    let drop = (cost - e.r.norm_squared()) / cost.max(f64::MIN_POSITIVE);
                    z = trial;
                    at = e;
                    iterations += 1;
                    lambda = (lambda / 3.0).max(1e-12);
                    if drop < lm.cost_tolerance || d.amax() < 1e-10 {
                        converged = true;
                        break 'outer;
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
    }
    statistics(&p, &z, at, iterations, evaluations, converged, &initial)
}

fn statistics(
    p: &Problem,
    z: &[f64],
    at: Evaluation,
    iterations: usize,
    evaluations: usize,
    converged: bool,
    initial: &[f64],
) -> Result<CalibrationResult> {
    let j = at.j.expect("evaluated with its Jacobian");
    let (m, n) = j.shape();
    let norms: Vec<f64> = (0..n).map(|c| j.column(c).norm()).collect();
    let mut js = j.clone();
    for (c, nrm) in norms.iter().enumerate() {
        if *nrm > 0.0 {
            js.column_mut(c).unscale_mut(*nrm);
        }
    }
    let svd = js.svd(false, true);
    let vt = svd.v_t.expect("V asked for");
    let smax = svd.singular_values.max();
    let mut null = Vec::new();
    let mut cov_s = DMatrix::zeros(n, n);
    for (k, sv) in svd.singular_values.iter().enumerate() {
        let v = vt.row(k).transpose();
        if *sv > RANK_TOLERANCE * smax && smax > 0.0 {
            cov_s += &v * v.transpose() / (sv * sv);
        } else {
            null.push(v);
        }
    }
    // a column of zero sensitivity is its own null direction
    let rank = n - null.len();
    let cost = at.r.norm_squared();
    let dof = m - rank;
    let s2 = cost / dof as f64;
    let t = student_t_975(dof);
    // back from unit-norm columns to z: Cov_z = D⁻¹ Cov_s D⁻¹
    let cov: DMatrix<f64> = DMatrix::from_fn(n, n, |a, b| {
        let d = norms[a] * norms[b];
        if d > 0.0 { s2 * cov_s[(a, b)] / d } else { f64::NAN }
    });
    let unseen: Vec<bool> = (0..n).map(|c| norms[c] == 0.0 || null.iter().any(|v| v[c].abs() > 0.1)).collect();
    let unidentifiable = null
        .iter()
        .map(|v| {
            // in z units: the null direction of the scaled matrix, unscaled
            let mut d: Vec<f64> = (0..n).map(|c| if norms[c] > 0.0 { v[c] / norms[c] } else { v[c] }).collect();
            let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            d.iter_mut().for_each(|x| *x /= len);
            let sign = if d.iter().copied().fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a }) < 0.0 {
                -1.0
            } else {
                1.0
            };
            d.iter_mut().for_each(|x| *x *= sign);
            let parameters = (0..n).filter(|c| v[*c].abs() > 0.1).map(|c| p.inputs[c].name()).collect();
            Unidentifiable { parameters, direction: d }
        })
        .collect();
    let parameters = p
        .inputs
        .iter()
        .enumerate()
        .map(|(c, input)| {
            let (unit, per) = input.file_unit();
            let to_file = p.scales[c] / per;
            let (value, std_error, ci95) = match unseen[c] {
                true => (None, None, None),
                false => {
                    let v = z[c] * to_file;
                    let se = cov[(c, c)].sqrt() * to_file;
                    (Some(v), Some(se), Some([v - t * se, v + t * se]))
                }
            };
            Estimate { input: input.clone(), unit, initial: initial[c] / per, value, std_error, ci95 }
        })
        .collect();
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| (!unseen[a] && !unseen[b]).then(|| cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt()))
                .collect()
        })
        .collect();
    let rows = p
        .data
        .rows
        .iter()
        .zip(&at.predicted)
        .map(|(row, pred)| {
            let cells = row
                .values
                .iter()
                .zip(pred)
                .map(|(v, y)| match (v, y) {
                    (Some(v), Some(y)) => Some(Cell { measured: *v, predicted: *y, residual: y - v }),
                    _ => None,
                })
                .collect();
            (row.line, cells)
        })
        .collect();
    Ok(CalibrationResult {
        parameters,
        correlation,
        unidentifiable,
        measured: p.data.measured.clone(),
        rows,
        observations: m,
        rank,
        sigma: s2.sqrt(),
        rms: (cost / m as f64).sqrt(),
        iterations,
        evaluations,
        converged,
    })
}

/// Noise of synthetic data: standard deviations of the angle (deg) and position (mm)
/// measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// σ of angle columns, deg.
    pub deg: f64,
    /// σ of position columns, mm.
    pub mm: f64,
    /// Seed of the pseudo-random sequence (the same data on every machine).
    pub seed: u64,
}

/// Synthetic data: `rows` (controls along one path; their values are ignored) measured on
/// `robot` with `inputs` set to `truth` (SI), plus Gaussian noise.
pub fn synthesize(
    kind: ModelKind,
    options: &ModelOptions,
    robot: &Robot,
    template: &CalibrationData,
    inputs: &[Input],
    truth: &[f64],
    noise: Noise,
) -> Result<CalibrationData> {
    let true_robot = with_parameters(robot, inputs, truth)?;
    let p = Problem { kind, options, robot: &true_robot, data: template, inputs: &[], scales: vec![] };
    let e = p.evaluate(&[], false)?;
    let mut rng = SeededNormal::new(noise.seed);
    let mut out = template.clone();
    for (row, pred) in out.rows.iter_mut().zip(&e.predicted) {
        for ((v, y), col) in row.values.iter_mut().zip(pred).zip(&template.measured) {
            if v.is_some() {
                let sigma = if col.unit().0 == "deg" { noise.deg } else { noise.mm };
                *v = y.map(|y| y + sigma * rng.normal());
            }
        }
    }
    Ok(out)
}
