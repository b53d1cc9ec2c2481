//! The structured factorisation, product, diagonal and eigenpair against the dense ones on
//! random chain Hessians.

use super::dense::{DenseCholesky, dense_smallest_eigenpair};
use super::structured::{ChainHessian, ColumnKind};
use super::{ChainFactor, Factor, SymmetricMatrix};
use proptest::prelude::*;

/// A random H = T + V K Vᵀ of order `n` from `seed` values in [−1, 1]: bending-like T
/// (diagonal `stiff` ± noise), profiles, `r` columns with random kinds, pivots (some
/// shared, some duplicated) and a random symmetric K.
fn random_hessian(n: usize, r: usize, stiff: f64, seed: &[f64]) -> ChainHessian {
    let mut it = seed.iter().copied().cycle();
    let mut next = move || it.next().unwrap_or(0.0);
    let mut h = ChainHessian::new(n);
    let px: Vec<f64> = (0..n).map(|_| next()).collect();
    let py: Vec<f64> = (0..n).map(|_| next()).collect();
    h.set_profiles(px, py);
    for j in 0..n {
        h.add_diagonal(j, 2.0 * stiff + 0.3 * next());
        if j + 1 < n {
            h.add_tridiagonal(j + 1, j, -stiff + 0.1 * next());
        }
    }
    let mut idx: Vec<usize> = Vec::new();
    for c in 0..r {
        let kind = match ((next() + 1.0) * 1.5) as usize {
            0 => ColumnKind::X,
            1 => ColumnKind::Y,
            _ => ColumnKind::Unit,
        };
        // a few pivots repeat: columns of one element share it
        let pivot = if c > 0 && next() > 0.5 {
            h.columns()[idx[c - 1]].pivot
        } else {
            (((next() + 1.0) * 0.5 * n as f64) as usize).min(n - 1)
        };
        idx.push(h.column(kind, pivot, next()));
    }
    for a in 0..idx.len() {
        for b in 0..=a {
            let v = next();
            if a == b {
                h.add_core_block(&[idx[a]], &[[v]]);
            } else {
                h.add_core_block(&[idx[a], idx[b]], &[[0.0, v], [v, 0.0]]);
            }
        }
    }
    h
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn product_and_diagonal_equal_the_dense_ones(
        n in 1usize..30, r in 0usize..12, seed in proptest::collection::vec(-1.0f64..1.0, 97),
    ) {
        let h = random_hessian(n, r, 3.0, &seed);
        let dense = h.to_dense();
        let x: Vec<f64> = (0..n).map(|i| seed[(3 * i + 1) % seed.len()]).collect();
        let mut y = vec![0.0; n];
        h.mul_vec(&x, &mut y);
        let want = &dense * nalgebra::DVector::from_column_slice(&x);
        let scale = dense.abs().max().max(1.0);
        for i in 0..n {
            prop_assert!((y[i] - want[i]).abs() <= 1e-12 * scale * n as f64, "Hx[{i}] {} vs {}", y[i], want[i]);
        }
        let mut d = vec![0.0; n];
        h.diagonal(&mut d);
        for i in 0..n {
            prop_assert!((d[i] - dense[(i, i)]).abs() <= 1e-12 * scale, "H[{i},{i}] {} vs {}", d[i], dense[(i, i)]);
        }
    }

    #[test]
    fn structured_cholesky_equals_the_dense_one(
        n in 1usize..30, r in 0usize..12, stiff in 0.01f64..5.0,
        seed in proptest::collection::vec(-1.0f64..1.0, 97),
        rel in -1.0f64..1.0,
    ) {
        let h = random_hessian(n, r, stiff, &seed);
        let dense = h.to_dense();
        let (lmin, _) = dense_smallest_eigenpair(&dense);
        let scale = dense.abs().max().max(1e-12);
        // shifts around the boundary of definiteness, never within round-off of it
        let shift = -lmin + rel * scale;
        prop_assume!((lmin + shift).abs() > 1e-7 * scale);
        let mut fs = ChainFactor::default();
        let mut fd = DenseCholesky::default();
        let s = h.cholesky(shift, &mut fs);
        let d = fd.factorise(&dense, shift);
        prop_assert_eq!(s.is_ok(), d.is_ok(), "verdict: structured {:?}, dense {:?}, λ_min + shift = {}", s, d, lmin + shift);
        match (s, d) {
            (Ok(()), Ok(())) => {
                let b: Vec<f64> = (0..n).map(|i| seed[(5 * i + 2) % seed.len()]).collect();
                let (mut xs, mut xd) = (b.clone(), b.clone());
                fs.solve_in_place(&mut xs);
                fd.solve_in_place(&mut xd);
                // both solve (H + τI) x = b to round-off times the condition number
                let cond = (scale * n as f64) / (lmin + shift);
                let tol = 1e-13 * cond * max_abs(&xd).max(1e-300);
                for i in 0..n {
                    prop_assert!((xs[i] - xd[i]).abs() <= tol, "x[{i}] {} vs {} (cond {cond:.1e})", xs[i], xd[i]);
                }
            }
            (Err(bs), Err(bd)) => {
                // both are valid bounds (λ_min(H + τI) ≤ −δ) and the same one
                prop_assert!(lmin + shift <= -bs * (1.0 - 1e-9) + 1e-12 * scale, "bound {bs} vs λ {}", lmin + shift);
                prop_assert!((bs - bd).abs() <= 1e-7 * bd.abs().max(1e-9 * scale), "bound {bs} vs dense {bd}");
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn smallest_eigenpair_equals_the_dense_one(
        n in 1usize..60, r in 0usize..10, stiff in 0.01f64..5.0,
        seed in proptest::collection::vec(-1.0f64..1.0, 97),
    ) {
        let h = random_hessian(n, r, stiff, &seed);
        let dense = h.to_dense();
        let (want, _) = dense_smallest_eigenpair(&dense);
        let (got, v) = h.smallest_eigenpair();
        let scale = dense.abs().max().max(1e-12);
        prop_assert!((got - want).abs() <= 1e-9 * scale, "λ {got} vs dense {want}");
        // v is a unit eigenvector: ‖Hv − λv‖ small
        let mut hv = vec![0.0; n];
        h.mul_vec(&v, &mut hv);
        let res = hv.iter().zip(&v).map(|(a, b)| (a - got * b).powi(2)).sum::<f64>().sqrt();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        prop_assert!((norm - 1.0).abs() < 1e-12);
        prop_assert!(res <= 1e-5 * scale, "residual {res}");
    }
}

#[test]
fn dense_mode_factorises_the_same_matrix() {
    let seed: Vec<f64> = (0..97).map(|i| ((i * 37 % 97) as f64 / 48.5) - 1.0).collect();
    let mut h = random_hessian(20, 8, 2.0, &seed);
    let b: Vec<f64> = (0..20).map(|i| (i as f64).cos()).collect();
    let mut f = ChainFactor::default();
    h.cholesky(50.0, &mut f).unwrap();
    let mut xs = b.clone();
    f.solve_in_place(&mut xs);
    h.set_dense(true);
    h.cholesky(50.0, &mut f).unwrap();
    let mut xd = b;
    f.solve_in_place(&mut xd);
    assert!(xs.iter().zip(&xd).all(|(a, b)| (a - b).abs() < 1e-10 * b.abs().max(1.0)), "{xs:?} vs {xd:?}");
}
