//! The Cholesky factor of a [`ChainHessian`] H = T + V K Vᵀ (+ τI), computed in the natural
//! order j = 0 … n−1 without forming H: the same factor L as the dense algorithm, in
//! O(n + r³) time and O(n + r²) memory.
//!
//! **Recurrence.** Before step j the trailing block H⁽ʲ⁾ (rows and columns ≥ j) keeps the
//! form T⁽ʲ⁾ + V K⁽ʲ⁾ Vᵀ + e_j (V s)ᵀ + (V s) e_jᵀ: the tridiagonal part with its diagonal
//! entry a_j updated, a modified core K⁽ʲ⁾, and a coupling vector s of row j. With
//! v = V[j, :] and w = K⁽ʲ⁾ v + s, the pivot is p = a_j + v·w + v·s, the column below it is
//! b_j e_{j+1} + V w (b_j = T[j+1, j]), so L[i, j] = (b_j δ_{i,j+1} + V[i]·w)/√p, and
//! eliminating it leaves the same form with
//!
//! K ← K − w wᵀ/p,   s ← −(b_j/p) w,   a_{j+1} ← a_{j+1} − b_j²/p.
//!
//! A column is zero below its pivot, so only columns with pivot ≥ j ("active") matter at
//! step j; sorted by pivot they are a trailing block of K.
//!
//! **Intervals.** Between two pivot rows every active column is a profile column, so
//! v = pₓ(j) X + p_y(j) Y with X, Y the indicators of the active x and y columns, fixed over
//! the interval. Then every w of the interval lies in span G = [K X, K Y, s] (K and s at the
//! interval's start): w_j = G α_j, K⁽ʲ⁾ = K − G A_j Gᵀ with A_j = Σ α α ᵀ/p over the
//! interval's earlier steps, and with μ = (pₓ(j), p_y(j)), R = [X Y]ᵀ G (2 × 3), ρ = Rᵀμ:
//!
//! α_j = (μ, 0) − A_j ρ + β_j,   p_j = a_j + ρ·α_j + ρ·β_j,
//! A ← A + α αᵀ/p,   β ← −(b_j/p) α   (β = e₃ at the start: s = G e₃),
//!
//! three-dimensional work per row; K and s are brought up to date (K − G A Gᵀ, G β) once
//! per interval, and a pivot row is one explicit step of the recurrence (O(r²)). With m
//! pivot rows the factorisation costs O(n + m r²) ⊂ O(n + r³).
//!
//! **Solves.** L[i, k] = (b_k δ_{i,k+1} + V[i]·w_k)/l_k: forward substitution carries
//! z = Σ_k w_k y_k / l_k, backward substitution q = Σ_{i>j} V[i] x_i; inside an interval
//! both are G times (or the indicators times) a three- (two-) vector, so a solve is
//! O(n + m r).

use super::Factor;
use super::SymmetricMatrix;
use super::dense::{DenseCholesky, dot};
use super::structured::{ChainHessian, ColumnKind};
use nalgebra::DMatrix;

/// One run of the factorisation: an interval of profile rows or one pivot row.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block {
    /// Rows `start..end`; active columns `lo..r` (sorted order); G at `g` (3 × (r − lo),
    /// column-major: K X, K Y, s).
    Interval { start: usize, end: usize, lo: usize, g: usize },
    /// Row `row`; active columns `lo..r`; v and w at `vw` (2 × (r − lo)).
    Pivot { row: usize, lo: usize, vw: usize },
}

/// What a solve needs of one row of the factor.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Row {
    /// √p and 1/p (p the pivot).
    l: f64,
    inv_p: f64,
    /// T[j+1, j].
    b: f64,
    /// Profile rows: μ = (pₓ, p_y), α, and c = R α.
    mu: [f64; 2],
    alpha: [f64; 3],
    c: [f64; 2],
}

/// Cholesky factor of a [`ChainHessian`] (or, in its dense mode, a dense factor).
#[derive(Debug, Default)]
pub struct ChainFactor {
    n: usize,
    r: usize,
    rows: Vec<Row>,
    /// Kind of every column, in pivot order.
    kinds: Vec<ColumnKind>,
    blocks: Vec<Block>,
    /// G of the intervals, v and w of the pivot rows.
    store: Vec<f64>,
    /// Scratch: K in pivot order (r × r), s, and the solves' vectors.
    k: Vec<f64>,
    s: Vec<f64>,
    perm: Vec<usize>,
    /// Pivots and own entries of the columns, in pivot order.
    pivots: Vec<usize>,
    owns: Vec<f64>,
    ga: Vec<[f64; 3]>,
    dense: Option<DenseCholesky>,
}

impl Clone for ChainFactor {
    fn clone(&self) -> Self {
        let mut c = ChainFactor::default();
        c.clone_from(self);
        c
    }

    /// Reuses the buffers of `self` (no allocation once they are large enough).
    fn clone_from(&mut self, o: &Self) {
        self.n = o.n;
        self.r = o.r;
        self.rows.clone_from(&o.rows);
        self.kinds.clone_from(&o.kinds);
        self.blocks.clone_from(&o.blocks);
        self.store.clone_from(&o.store);
        self.dense.clone_from(&o.dense);
        // scratch of the factorisation itself: not needed by solves
        self.k.clear();
        self.s.clear();
        self.perm.clear();
        self.pivots.clear();
        self.owns.clear();
        self.ga.clear();
    }
}

impl PartialEq for ChainFactor {
    /// The same factor (scratch ignored).
    fn eq(&self, o: &Self) -> bool {
        (self.n, self.r) == (o.n, o.r)
            && self.rows == o.rows
            && self.kinds == o.kinds
            && self.blocks == o.blocks
            && self.store == o.store
            && self.dense == o.dense
    }
}

thread_local! {
    /// The solves' running r-vector (z or q), reused.
    static WORK: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl ChainFactor {
    /// Dense factor of `a + shift·I` (the dense mode of [`ChainHessian`]).
    pub(crate) fn factorise_dense(&mut self, a: &DMatrix<f64>, shift: f64) -> Result<(), f64> {
        self.n = a.nrows();
        self.dense.get_or_insert_with(DenseCholesky::default).factorise(a, shift)
    }

    /// Factorises `h + shift·I` (see the module notes); `Err(δ)` as
    /// [`SymmetricMatrix::cholesky`].
    pub(crate) fn factorise(&mut self, h: &ChainHessian, shift: f64) -> Result<(), f64> {
        self.dense = None;
        let n = h.order();
        let r = h.columns().len();
        self.n = n;
        self.r = r;
        self.rows.clear();
        self.rows.extend(h.off.iter().map(|&b| Row { b, ..Row::default() }));
        self.blocks.clear();
        self.store.clear();
        h.pivot_order(&mut self.perm);
        let cols = h.columns();
        self.kinds.clear();
        self.kinds.extend(self.perm.iter().map(|&c| cols[c].kind));
        self.owns.clear();
        self.owns.extend(self.perm.iter().map(|&c| cols[c].own));
        self.pivots.clear();
        self.pivots.extend(self.perm.iter().map(|&c| cols[c].pivot));
        self.k.resize(r * r, 0.0);
        for (a, &pa) in self.perm.iter().enumerate() {
            let row = h.core_row(pa);
            for (b, &pb) in self.perm.iter().enumerate() {
                self.k[a * r + b] = row[pb];
            }
        }
        self.s.clear();
        self.s.resize(r, 0.0);
        let mut a_next = h.diag.first().copied().unwrap_or(0.0) + shift;
        let mut j = 0;
        let mut lo = 0;
        while j < n {
            while lo < r && self.pivots[lo] < j {
                lo += 1;
            }
            if lo < r && self.pivots[lo] == j {
                let mut hi = lo;
                while hi < r && self.pivots[hi] == j {
                    hi += 1;
                }
                a_next = match self.pivot_row(h, j, lo, hi, a_next, shift) {
                    Ok(a) => a,
                    Err(d) => return Err(self.bound(h, j, d)),
                };
                j += 1;
                lo = hi;
            } else {
                let end = if lo < r { self.pivots[lo] } else { n };
                a_next = match self.interval(h, j, end, lo, a_next, shift) {
                    Ok(a) => a,
                    Err((row, d)) => return Err(self.bound(h, row, d)),
                };
                j = end;
            }
        }
        Ok(())
    }

    /// One explicit step at pivot row `j` (columns `lo..hi` have their pivot here);
    /// returns the next row's updated diagonal, or `Err(p)` for a pivot p ≤ 0.
    fn pivot_row(&mut self, h: &ChainHessian, j: usize, lo: usize, hi: usize, a: f64, shift: f64) -> Result<f64, f64> {
        let r = self.r;
        let m = r - lo;
        let (x, y) = h.profiles(j);
        let vw = self.store.len();
        self.store.resize(vw + 2 * m, 0.0);
        let (v, w) = self.store[vw..].split_at_mut(m);
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = match self.kinds[lo + i] {
                _ if lo + i < hi => self.owns[lo + i],
                ColumnKind::X => x,
                ColumnKind::Y => y,
                ColumnKind::Unit => 0.0,
            };
        }
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = dot(&self.k[(lo + i) * r + lo..(lo + i + 1) * r], v) + self.s[lo + i];
        }
        let p = a + dot(v, w) + dot(v, &self.s[lo..]);
        if !(p > 0.0) {
            self.store.truncate(vw);
            return Err(p);
        }
        let inv = 1.0 / p;
        self.rows[j].l = p.sqrt();
        self.rows[j].inv_p = inv;
        self.blocks.push(Block::Pivot { row: j, lo, vw });
        for i in 0..m {
            let wi = w[i] * inv;
            let row = &mut self.k[(lo + i) * r + lo..(lo + i + 1) * r];
            for (kk, wk) in row.iter_mut().zip(w.iter()) {
                *kk -= wi * wk;
            }
        }
        let bj = self.rows[j].b;
        for (si, wi) in self.s[lo..].iter_mut().zip(w.iter()) {
            *si = -bj * inv * wi;
        }
        Ok(h.diag.get(j + 1).map_or(0.0, |d| d + shift - bj * bj * inv))
    }

    /// The profile rows `start..end` (active columns `lo..r`); returns the updated
    /// diagonal of row `end`, or `Err((row, p))` for a pivot p ≤ 0.
    fn interval(
        &mut self,
        h: &ChainHessian,
        start: usize,
        end: usize,
        lo: usize,
        mut a: f64,
        shift: f64,
    ) -> Result<f64, (usize, f64)> {
        let r = self.r;
        let m = r - lo;
        let g = self.store.len();
        self.store.resize(g + 3 * m, 0.0);
        {
            let (gx, rest) = self.store[g..].split_at_mut(m);
            let (gy, gs) = rest.split_at_mut(m);
            for i in 0..m {
                let row = &self.k[(lo + i) * r + lo..(lo + i + 1) * r];
                let (mut sx, mut sy) = (0.0, 0.0);
                for (kk, kind) in row.iter().zip(&self.kinds[lo..]) {
                    match kind {
                        ColumnKind::X => sx += kk,
                        ColumnKind::Y => sy += kk,
                        ColumnKind::Unit => {}
                    }
                }
                gx[i] = sx;
                gy[i] = sy;
                gs[i] = self.s[lo + i];
            }
        }
        let mut rr = [[0.0; 3]; 2];
        for (i, kind) in self.kinds[lo..].iter().enumerate() {
            let p = match kind {
                ColumnKind::X => 0,
                ColumnKind::Y => 1,
                ColumnKind::Unit => continue,
            };
            for (c, col) in rr[p].iter_mut().enumerate() {
                *col += self.store[g + c * m + i];
            }
        }
        let mut amat = [[0.0; 3]; 3];
        let mut beta = [0.0, 0.0, 1.0];
        for j in start..end {
            let (x, y) = h.profiles(j);
            let rho: [f64; 3] = std::array::from_fn(|c| x * rr[0][c] + y * rr[1][c]);
            let alpha: [f64; 3] = std::array::from_fn(|c| {
                let e = [x, y, 0.0][c];
                e - (amat[c][0] * rho[0] + amat[c][1] * rho[1] + amat[c][2] * rho[2]) + beta[c]
            });
            let p = a + dot3(&rho, &alpha) + dot3(&rho, &beta);
            if !(p > 0.0) {
                self.blocks.push(Block::Interval { start, end: j, lo, g });
                return Err((j, p));
            }
            let inv = 1.0 / p;
            let row = &mut self.rows[j];
            row.l = p.sqrt();
            row.inv_p = inv;
            row.mu = [x, y];
            row.alpha = alpha;
            row.c = [dot3(&rr[0], &alpha), dot3(&rr[1], &alpha)];
            for (c, row) in amat.iter_mut().enumerate() {
                for (d, v) in row.iter_mut().enumerate() {
                    *v += alpha[c] * alpha[d] * inv;
                }
            }
            let bj = self.rows[j].b;
            beta = alpha.map(|v| -bj * inv * v);
            a = h.diag.get(j + 1).map_or(0.0, |d| d + shift - bj * bj * inv);
        }
        self.blocks.push(Block::Interval { start, end, lo, g });
        // K ← K − G A Gᵀ and s ← G β on the active block
        let gm = &self.store[g..g + 3 * m];
        self.ga.clear();
        self.ga.extend(
            (0..m).map(|i| -> [f64; 3] { std::array::from_fn(|d| (0..3).map(|c| gm[c * m + i] * amat[c][d]).sum()) }),
        );
        for (i, gai) in self.ga.iter().enumerate() {
            let row = &mut self.k[(lo + i) * r + lo..(lo + i + 1) * r];
            for (k, kk) in row.iter_mut().enumerate() {
                *kk -= gai[0] * gm[k] + gai[1] * gm[m + k] + gai[2] * gm[2 * m + k];
            }
        }
        for i in 0..m {
            self.s[lo + i] = beta[0] * gm[i] + beta[1] * gm[m + i] + beta[2] * gm[2 * m + i];
        }
        Ok(a)
    }

    /// The shift bound of a failed factorisation at row j with pivot d ≤ 0: for the
    /// leading block [[A₁₁, a], [aᵀ, ·]] of H + τI, x = (−A₁₁⁻¹a, 1) has xᵀ(H + τI)x = d,
    /// so λ_min ≤ d/|x|² (as the dense kernel's bound).
    fn bound(&self, h: &ChainHessian, j: usize, d: f64) -> f64 {
        if d.is_nan() {
            return f64::INFINITY;
        }
        let n = self.n;
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let mut col = vec![0.0; n];
        h.mul_vec(&e, &mut col);
        let mut z = col[..j].to_vec();
        self.forward(&mut z, j);
        self.backward(&mut z, j);
        -d / (1.0 + z.iter().map(|v| v * v).sum::<f64>())
    }

    /// Solves L y = x for the leading `m` rows, in place.
    fn forward(&self, x: &mut [f64], m: usize) {
        WORK.with_borrow_mut(|work| {
            work.clear();
            work.resize(self.r, 0.0);
            self.forward_with(x, m, work)
        })
    }

    fn forward_with(&self, x: &mut [f64], m: usize, z: &mut [f64]) {
        let r = self.r;
        let mut prev = 0.0;
        for block in &self.blocks {
            match *block {
                Block::Interval { start, end, lo, g } => {
                    if start >= m {
                        break;
                    }
                    let k = r - lo;
                    let mut pi = [0.0; 2];
                    for (zc, kind) in z[lo..].iter().zip(&self.kinds[lo..]) {
                        match kind {
                            ColumnKind::X => pi[0] += zc,
                            ColumnKind::Y => pi[1] += zc,
                            ColumnKind::Unit => {}
                        }
                    }
                    // ζ = Σ α f over the interval's rows so far, and [X Y]ᵀG ζ = Σ c f as acc
                    let mut zeta = [0.0; 3];
                    let mut acc = [0.0; 2];
                    for (xj, row) in x[start..end.min(m)].iter_mut().zip(&self.rows[start..]) {
                        let [mx, my] = row.mu;
                        let vz = mx * (pi[0] + acc[0]) + my * (pi[1] + acc[1]);
                        let f = (*xj - prev - vz) * row.inv_p;
                        *xj = f * row.l;
                        for (zt, al) in zeta.iter_mut().zip(&row.alpha) {
                            *zt += al * f;
                        }
                        acc[0] += row.c[0] * f;
                        acc[1] += row.c[1] * f;
                        prev = row.b * f;
                    }
                    let gm = &self.store[g..g + 3 * k];
                    for (i, zc) in z[lo..].iter_mut().enumerate() {
                        *zc += zeta[0] * gm[i] + zeta[1] * gm[k + i] + zeta[2] * gm[2 * k + i];
                    }
                }
                Block::Pivot { row: j, lo, vw } => {
                    if j >= m {
                        break;
                    }
                    let k = r - lo;
                    let (v, w) = self.store[vw..vw + 2 * k].split_at(k);
                    let row = &self.rows[j];
                    let f = (x[j] - prev - dot(v, &z[lo..])) * row.inv_p;
                    x[j] = f * row.l;
                    for (zc, wi) in z[lo..].iter_mut().zip(w) {
                        *zc += wi * f;
                    }
                    prev = row.b * f;
                }
            }
        }
    }

    /// Solves Lᵀ x = y for the leading `m` rows, in place.
    fn backward(&self, x: &mut [f64], m: usize) {
        WORK.with_borrow_mut(|work| {
            work.clear();
            work.resize(self.r, 0.0);
            self.backward_with(x, m, work)
        })
    }

    fn backward_with(&self, x: &mut [f64], m: usize, q: &mut [f64]) {
        let r = self.r;
        let mut next = 0.0;
        for block in self.blocks.iter().rev() {
            match *block {
                Block::Interval { start, end, lo, g } => {
                    if start >= m {
                        continue;
                    }
                    let k = r - lo;
                    let gm = &self.store[g..g + 3 * k];
                    let gamma: [f64; 3] = std::array::from_fn(|c| dot(&gm[c * k..(c + 1) * k], &q[lo..]));
                    let mut nu = [0.0; 2];
                    for j in (start..end.min(m)).rev() {
                        let row = &self.rows[j];
                        let wq = dot3(&row.alpha, &gamma) + row.c[0] * nu[0] + row.c[1] * nu[1];
                        let bj = if j + 1 < m { row.b } else { 0.0 };
                        let xj = (x[j] * row.l - bj * next - wq) * row.inv_p;
                        x[j] = xj;
                        nu[0] += row.mu[0] * xj;
                        nu[1] += row.mu[1] * xj;
                        next = xj;
                    }
                    for (qc, kind) in q[lo..].iter_mut().zip(&self.kinds[lo..]) {
                        match kind {
                            ColumnKind::X => *qc += nu[0],
                            ColumnKind::Y => *qc += nu[1],
                            ColumnKind::Unit => {}
                        }
                    }
                }
                Block::Pivot { row: j, lo, vw } => {
                    if j >= m {
                        continue;
                    }
                    let k = r - lo;
                    let (v, w) = self.store[vw..vw + 2 * k].split_at(k);
                    let row = &self.rows[j];
                    let bj = if j + 1 < m { row.b } else { 0.0 };
                    let xj = (x[j] * row.l - bj * next - dot(w, &q[lo..])) * row.inv_p;
                    x[j] = xj;
                    for (qc, vi) in q[lo..].iter_mut().zip(v) {
                        *qc += vi * xj;
                    }
                    next = xj;
                }
            }
        }
    }
}

#[inline(always)]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Factor for ChainFactor {
    fn dim(&self) -> usize {
        self.n
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        if let Some(d) = &self.dense {
            return d.solve_in_place(b);
        }
        self.forward(b, self.n);
        self.backward(b, self.n);
    }
}
