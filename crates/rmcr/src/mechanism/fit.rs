//! Least-squares fits of spring stiffness against length (paper §IV-B, Fig. 8).
//!
//! Eq. (2) makes a spring's stiffness inversely proportional to its number of turns, hence to
//! its length, so the paper fits `y = a/x` to measured stiffnesses (a = 48.54, R² = 0.9937,
//! RMSE 0.22 with MATLAB's curve fitting tool). This module fits that model and two others,
//! reports 95 % confidence intervals, R² and RMSE, and reads the data from CSV with errors that
//! name the row and column.
//!
//! Definitions (as MATLAB's tool reports them): SSE = Σ(yᵢ − ŷᵢ)², R² = 1 − SSE/SST with SST
//! about the mean of y, RMSE = √(SSE/(n − p)) for p parameters, and confidence intervals
//! `θ ± t(0.975, n − p)·se(θ)` from the covariance `s²(JᵀJ)⁻¹` at the optimum.

use crate::error::Readable;
use crate::{Error, Result};
use serde::Serialize;

/// A model family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FitModel {
    /// `y = a / x` (the paper's stiffness model), needs x > 0.
    Inverse,
    /// `y = a + b x`.
    Linear,
    /// `y = a x^b`, needs x > 0 and (for the starting guess) y > 0.
    Power,
}

impl FitModel {
    /// Parameter names, in order.
    pub fn parameter_names(self) -> &'static [&'static str] {
        match self {
            FitModel::Inverse => &["a"],
            FitModel::Linear | FitModel::Power => &["a", "b"],
        }
    }

    /// The formula, for reports.
    pub fn formula(self) -> &'static str {
        match self {
            FitModel::Inverse => "y = a/x",
            FitModel::Linear => "y = a + b*x",
            FitModel::Power => "y = a*x^b",
        }
    }

    /// Model value at `x` for parameters `p`.
    pub fn eval(self, p: &[f64], x: f64) -> f64 {
        match self {
            FitModel::Inverse => p[0] / x,
            FitModel::Linear => p[0] + p[1] * x,
            FitModel::Power => p[0] * x.powf(p[1]),
        }
    }

    /// Gradient of the model value with respect to the parameters.
    fn gradient(self, p: &[f64], x: f64) -> [f64; 2] {
        match self {
            FitModel::Inverse => [1.0 / x, 0.0],
            FitModel::Linear => [1.0, x],
            FitModel::Power => {
                let xb = x.powf(p[1]);
                [xb, p[0] * xb * x.ln()]
            }
        }
    }
}

/// One fitted parameter with its 95 % confidence interval.
#[derive(Debug, Clone, Serialize)]
pub struct FitParameter {
    /// Name (`a`, `b`).
    pub name: &'static str,
    /// Best estimate.
    pub value: f64,
    /// Standard error.
    pub std_error: f64,
    /// Lower bound of the 95 % confidence interval.
    pub ci95_low: f64,
    /// Upper bound of the 95 % confidence interval.
    pub ci95_high: f64,
}

/// Result of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// Model family.
    pub model: FitModel,
    /// The formula.
    pub formula: &'static str,
    /// Fitted parameters.
    pub parameters: Vec<FitParameter>,
    /// Coefficient of determination.
    pub r_squared: f64,
    /// Root-mean-square error √(SSE/(n − p)), in y's unit.
    pub rmse: f64,
    /// Sum of squared residuals.
    pub sse: f64,
    /// Number of points.
    pub n: usize,
    /// Gauss–Newton iterations (0 for the closed-form linear models).
    pub iterations: usize,
}

/// Fits `model` to the points `(x[i], y[i])` by least squares.
pub fn fit(model: FitModel, x: &[f64], y: &[f64]) -> Result<FitReport> {
    let p = model.parameter_names().len();
    if x.len() != y.len() {
        return Err(Error::Invalid { message: format!("{} x values but {} y values", x.len(), y.len()) });
    }
    let n = x.len();
    if n <= p {
        return Err(Error::Invalid {
            message: format!("{} needs more than {p} points for confidence intervals, got {n}", model.formula()),
        });
    }
    if let Some((i, v)) = x.iter().chain(y).enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::Invalid { message: format!("value #{} ({v}) is not finite", i % n + 1) });
    }
    if matches!(model, FitModel::Inverse | FitModel::Power)
        && let Some((i, v)) = x.iter().enumerate().find(|(_, v)| **v <= 0.0)
    {
        return Err(Error::Invalid {
            message: format!("point {}: x = {}, but {} needs x > 0", i + 1, Readable(*v), model.formula()),
        });
    }
    let (params, iterations) = match model {
        FitModel::Inverse => {
            let sxx: f64 = x.iter().map(|x| 1.0 / (x * x)).sum();
            let sxy: f64 = x.iter().zip(y).map(|(x, y)| y / x).sum();
            (vec![sxy / sxx], 0)
        }
        FitModel::Linear => (linear_ls(x, y)?, 0),
        FitModel::Power => power_ls(x, y)?,
    };
    let sse: f64 = x.iter().zip(y).map(|(x, y)| (y - model.eval(&params, *x)).powi(2)).sum();
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|y| (y - mean).powi(2)).sum();
    let dof = (n - p) as f64;
    let s2 = sse / dof;
    let cov = covariance(model, &params, x)?;
    let t = student_t_975(n - p);
    let parameters = model
        .parameter_names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let se = (s2 * cov[i][i]).sqrt();
            FitParameter {
                name,
                value: params[i],
                std_error: se,
                ci95_low: params[i] - t * se,
                ci95_high: params[i] + t * se,
            }
        })
        .collect::<Vec<FitParameter>>();
    let finite = |p: &FitParameter| [p.value, p.std_error, p.ci95_low, p.ci95_high].iter().all(|v| v.is_finite());
    if !(sse.is_finite() && sst.is_finite() && parameters.iter().all(finite)) {
        return Err(Error::Invalid {
            message: "the fit overflows in double precision (the data span too many orders of magnitude); rescale the columns".into(),
        });
    }
    let r_squared = if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN };
    if !r_squared.is_finite() {
        return Err(Error::Invalid { message: "all y values are equal: R² is undefined".into() });
    }
    Ok(FitReport { model, formula: model.formula(), parameters, r_squared, rmse: s2.sqrt(), sse, n, iterations })
}

fn linear_ls(x: &[f64], y: &[f64]) -> Result<Vec<f64>> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|x| (x - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return Err(Error::Invalid { message: "all x values are equal: the slope is undefined".into() });
    }
    let sxy: f64 = x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let b = sxy / sxx;
    Ok(vec![my - b * mx, b])
}

/// `y = a x^b` by damped Gauss–Newton from the log–log line.
fn power_ls(x: &[f64], y: &[f64]) -> Result<(Vec<f64>, usize)> {
    if let Some((i, v)) = y.iter().enumerate().find(|(_, v)| **v <= 0.0) {
        return Err(Error::Invalid {
            message: format!("point {}: y = {v}, but y = a*x^b is fitted here for y > 0", i + 1),
        });
    }
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let l = linear_ls(&lx, &ly)?;
    let mut p = vec![l[0].exp(), l[1]];
    let sse = |p: &[f64]| -> f64 { x.iter().zip(y).map(|(x, y)| (y - FitModel::Power.eval(p, *x)).powi(2)).sum() };
    let mut cur = sse(&p);
    let mut lambda = 1e-3;
    for it in 1..=200 {
        let (mut a, mut g) = ([[0.0; 2]; 2], [0.0; 2]);
        for (xi, yi) in x.iter().zip(y) {
            let j = FitModel::Power.gradient(&p, *xi);
            let r = yi - FitModel::Power.eval(&p, *xi);
            for r_ in 0..2 {
                g[r_] += j[r_] * r;
                for c in 0..2 {
                    a[r_][c] += j[r_] * j[c];
                }
            }
        }
        loop {
            let m = [[a[0][0] * (1.0 + lambda), a[0][1]], [a[1][0], a[1][1] * (1.0 + lambda)]];
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det.abs() < 1e-300 {
                return Err(Error::Invalid { message: "power fit: singular normal equations".into() });
            }
            let dp = [(m[1][1] * g[0] - m[0][1] * g[1]) / det, (m[0][0] * g[1] - m[1][0] * g[0]) / det];
            let trial = vec![p[0] + dp[0], p[1] + dp[1]];
            let t = sse(&trial);
            if t.is_finite() && t <= cur {
                let done = (cur - t) <= 1e-14 * cur.max(1e-300)
                    || dp.iter().zip(&p).all(|(d, v)| d.abs() <= 1e-12 * v.abs().max(1.0));
                p = trial;
                cur = t;
                lambda = (lambda * 0.3).max(1e-12);
                if done {
                    return Ok((p, it));
                }
                break;
            }
            lambda *= 10.0;
            if lambda > 1e12 {
                return Ok((p, it));
            }
        }
    }
    Err(Error::NoConvergence {
        solver: "power-law fit", residual: cur, iterations: 200, detail: "Gauss–Newton".into()
    })
}

/// `(JᵀJ)⁻¹` at the optimum (1×1 or 2×2).
fn covariance(model: FitModel, p: &[f64], x: &[f64]) -> Result<[[f64; 2]; 2]> {
    let mut a = [[0.0; 2]; 2];
    for xi in x {
        let j = model.gradient(p, *xi);
        for r in 0..2 {
            for c in 0..2 {
                a[r][c] += j[r] * j[c];
            }
        }
    }
    if model == FitModel::Inverse {
        return Ok([[1.0 / a[0][0], 0.0], [0.0, 0.0]]);
    }
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if det.abs() <= 1e-300 {
        return Err(Error::Invalid { message: "the parameters are not identifiable from these x values".into() });
    }
    Ok([[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]])
}

/// Two-sided 95 % quantile t(0.975, ν) of Student's t distribution: tabulated for ν ≤ 30
/// (computed by integrating the density, 6 decimals), the Cornish–Fisher expansion about the
/// normal quantile beyond (error below 10⁻⁵ there).
pub fn student_t_975(nu: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706205, 4.302653, 3.182446, 2.776445, 2.570582, 2.446912, 2.364624, 2.306004, 2.262157, 2.228139, 2.200985,
        2.178813, 2.160369, 2.144787, 2.131450, 2.119905, 2.109816, 2.100922, 2.093024, 2.085963, 2.079614, 2.073873,
        2.068658, 2.063899, 2.059539, 2.055529, 2.051831, 2.048407, 2.045230, 2.042272,
    ];
    if nu == 0 {
        return f64::INFINITY;
    }
    if nu <= 30 {
        return TABLE[nu - 1];
    }
    let z: f64 = 1.959_963_984_540_054;
    let v = nu as f64;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * v)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * v.powi(3))
}

/// Two columns read from a CSV file.
#[derive(Debug, Clone)]
pub struct XyData {
    /// Name of the x column.
    pub x_name: String,
    /// Name of the y column.
    pub y_name: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
}

/// Reads two numeric columns from CSV text. The first non-comment line is the header; lines
/// starting with `#` and blank lines are skipped. `x_col`/`y_col` name the columns (default:
/// the first and second). Errors name the file, line and column. With `positive_x`, x ≤ 0 is an
/// error (the inverse and power models).
pub fn read_xy_csv(
    text: &str,
    file: &str,
    x_col: Option<&str>,
    y_col: Option<&str>,
    positive_x: bool,
) -> Result<XyData> {
    let err = |line: Option<usize>, key: &str, message: String| Error::Input {
        file: file.to_string(),
        line,
        key: key.to_string(),
        message,
    };
    let mut lines =
        text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines
        .next()
        .ok_or_else(|| err(None, "", "no header line: expected e.g. 'length_mm,stiffness_mn_per_mm'".into()))?;
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let find = |want: Option<&str>, default: usize, role: &str| -> Result<usize> {
        match want {
            Some(w) => names.iter().position(|n| n == w).ok_or_else(|| {
                err(Some(hline), w, format!("no column '{w}' for {role}; the header has: {}", names.join(", ")))
            }),
            None if names.len() > default => Ok(default),
            None => Err(err(
                Some(hline),
                "",
                format!(
                    "missing column: {role} is column {} but the header has {} column(s)",
                    default + 1,
                    names.len()
                ),
            )),
        }
    };
    let (xi, yi) = (find(x_col, 0, "x")?, find(y_col, 1, "y")?);
    let mut data = XyData { x_name: names[xi].clone(), y_name: names[yi].clone(), x: vec![], y: vec![] };
    for (line, row) in lines {
        let cells: Vec<&str> = row.split(',').map(str::trim).collect();
        let get = |i: usize| -> Result<f64> {
            let name = &names[i];
            let cell = cells
                .get(i)
                .ok_or_else(|| err(Some(line), name, format!("missing cell: the row has {} column(s)", cells.len())))?;
            let v: f64 = cell.parse().map_err(|_| err(Some(line), name, format!("'{cell}' is not a number")))?;
            if v.is_finite() { Ok(v) } else { Err(err(Some(line), name, format!("'{cell}' is not finite"))) }
        };
        let (x, y) = (get(xi)?, get(yi)?);
        if positive_x && x <= 0.0 {
            return Err(err(Some(line), &names[xi], format!("x = {}: the model needs x > 0", Readable(x))));
        }
        data.x.push(x);
        data.y.push(y);
    }
    if data.x.is_empty() {
        return Err(err(None, "", "no data rows after the header".into()));
    }
    Ok(data)
}

/// A deterministic pseudo-random normal sequence (SplitMix64 + Box–Muller), for synthetic data
/// that is the same on every machine.
#[derive(Debug, Clone)]
pub struct SeededNormal {
    state: u64,
}

impl SeededNormal {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        SeededNormal { state: seed }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Synthetic stiffness data `y = a/x + N(0, sigma²)` at the given x, from `seed`.
/// This is not measured data; the report labels it so.
pub fn synthetic_inverse(a: f64, x: &[f64], sigma: f64, seed: u64) -> Vec<f64> {
    let mut rng = SeededNormal::new(seed);
    x.iter().map(|x| a / x + sigma * rng.normal()).collect()
}

#[cfg(test)]
mod tests;
