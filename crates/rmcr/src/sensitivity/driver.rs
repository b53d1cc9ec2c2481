//! The implicit-function step shared by every model: dx/du = −H⁻¹ ∂g/∂u, then the output
//! derivatives along (dx/du, 1).

use super::{Conditioning, Input, Linearisation, Sensitivities};
use crate::Result;
use nalgebra::DMatrix;

/// The sensitivities of the linearised equilibrium `lin` to `inputs`.
pub(super) fn run<L: Linearisation>(lin: &mut L, inputs: &[Input]) -> Result<Sensitivities> {
    let n = lin.x().len();
    let outputs = lin.outputs();
    let mut state = DMatrix::zeros(n, inputs.len());
    let mut jacobian = DMatrix::zeros(outputs.len(), inputs.len());
    let mut v = vec![0.0; n];
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    let mut xs = vec![0.0; n];
    let (mut rhs, mut hv, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (j, input) in inputs.iter().enumerate() {
        lin.gradient_rate(input, &mut v)?;
        rhs.copy_from_slice(&v);
        lin.solve(&mut v);
        // one step of iterative refinement: the stiff contact directions carry little of v
        // and the most of its round-off (without active contact the factor's own round-off
        // is far below the tests' 10⁻⁵, and the step is left out)
        if lin.refine() {
            lin.mul(&v, &mut hv);
            for k in 0..n {
                r[k] = rhs[k] - hv[k];
            }
            lin.solve(&mut r);
            for k in 0..n {
                v[k] += r[k];
            }
        }
        v.iter_mut().for_each(|x| *x = -*x);
        state.column_mut(j).copy_from_slice(&v);
        if outputs.is_empty() {
            continue;
        }
        if lin.all_rates_exact() {
            let mut column = vec![0.0; outputs.len()];
            lin.exact_rates(&v, input, &mut column);
            jacobian.column_mut(j).copy_from_slice(&column);
            continue;
        }
        // Richardson: D = (4 D(h/2) − D(h)) / 3, D(h) the central difference over ±h
        let h = lin.output_step(&v, input);
        let mut central = |h: f64| -> Vec<f64> {
            let x = lin.x();
            for k in 0..n {
                xs[k] = x[k] + h * v[k];
            }
            lin.evaluate_outputs(&xs, input, h, &mut plus);
            for k in 0..n {
                xs[k] = x[k] - h * v[k];
            }
            lin.evaluate_outputs(&xs, input, -h, &mut minus);
            plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * h)).collect()
        };
        let coarse = central(h);
        let fine = central(0.5 * h);
        let mut column: Vec<f64> = fine.iter().zip(&coarse).map(|(f, c)| (4.0 * f - c) / 3.0).collect();
        lin.exact_rates(&v, input, &mut column);
        jacobian.column_mut(j).copy_from_slice(&column);
    }
    let (min, max, scale) = lin.spectrum();
    Ok(Sensitivities {
        inputs: inputs.to_vec(),
        outputs,
        jacobian,
        state,
        conditioning: Conditioning::new(min, max, scale),
    })
}

/// The output step for a direction `v` of unknowns (rad per unit input) and an input that
/// the outputs may also depend on directly: moves of at most `rad` radians.
pub(crate) fn angle_step(v: &[f64], direct: bool, rad: f64) -> f64 {
    let most = v.iter().fold(if direct { 1.0 } else { 0.0 }, |m: f64, x| m.max(x.abs()));
    if most > 0.0 { rad / most } else { 1.0 }
}
