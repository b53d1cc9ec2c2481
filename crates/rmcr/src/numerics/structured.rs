//! The Hessian of a chain of elements in their angles: tridiagonal plus a low-rank part
//! whose columns are prefix-structured,
//!
//! H = T + V K Vᵀ,
//!
//! with T tridiagonal (n × n), K symmetric (r × r) and V (n × r) made of columns c that
//! each have a pivot row d_c and an own entry o_c:
//!
//! - an **x column**: V_jc = pₓ(j) for j < d_c, o_c at d_c, 0 beyond;
//! - a **y column**: the same with the second profile p_y;
//! - a **unit column**: o_c at d_c only.
//!
//! Two profile vectors pₓ, p_y are shared by all columns. In a planar chain whose unknowns
//! are element angles θ_j, a point P beyond element j moves by ∂P/∂θ_j = L_j n(θ_j) — the
//! same for every such point — so the position derivatives of every point of interest are
//! x and y columns with pₓ = −L sin θ, p_y = L cos θ, and an angle is a unit column. Terms
//! linear in the positions (gravity, dead forces) and the bending springs go into T;
//! terms of second order in the positions (magnet pairs, contacts, field gradients) into K.
//!
//! [`ChainHessian::cholesky`] factorises H + τI in O(n + r³) without forming H, exactly
//! the dense Cholesky factor in exact arithmetic (`structured_factor.rs` derives it); with
//! [`ChainHessian::set_dense`] the same matrix is formed densely and factorised in O(n³),
//! for checking and comparison.

use super::dense::{DenseSymmetric, dense_mul_vec, dense_smallest_eigenpair};
use super::{ChainFactor, SymmetricMatrix};
use nalgebra::DMatrix;

/// What a low-rank column is below its pivot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// The first profile (pₓ) above the pivot.
    X,
    /// The second profile (p_y) above the pivot.
    Y,
    /// Zero above the pivot.
    Unit,
}

/// One column of V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    /// What it is above its pivot.
    pub kind: ColumnKind,
    /// Its pivot row d_c.
    pub pivot: usize,
    /// Its entry at the pivot.
    pub own: f64,
}

impl Column {
    /// Entry of row `j`, given the profiles there.
    #[inline]
    pub fn entry(&self, j: usize, px: f64, py: f64) -> f64 {
        use std::cmp::Ordering::*;
        match (j.cmp(&self.pivot), self.kind) {
            (Equal, _) => self.own,
            (Less, ColumnKind::X) => px,
            (Less, ColumnKind::Y) => py,
            _ => 0.0,
        }
    }
}

const NONE: u32 = u32::MAX;

/// H = T + V K Vᵀ (see the module notes), assembled term by term and reused.
#[derive(Debug, Clone, Default)]
pub struct ChainHessian {
    n: usize,
    /// Diagonal of T.
    pub(crate) diag: Vec<f64>,
    /// Sub-diagonal of T: `off[j]` = T[j+1, j] (the last entry stays 0).
    pub(crate) off: Vec<f64>,
    /// The two profiles.
    pub(crate) px: Vec<f64>,
    pub(crate) py: Vec<f64>,
    pub(crate) cols: Vec<Column>,
    /// K, `cap` × `cap` row-major; zero outside the leading r × r block.
    core: Vec<f64>,
    cap: usize,
    /// Per pivot row, the first column there and, per column, the next one (lookup).
    head: Vec<u32>,
    next: Vec<u32>,
    dense: bool,
}

impl ChainHessian {
    /// The zero matrix of order `n`.
    pub fn new(n: usize) -> Self {
        ChainHessian {
            n,
            diag: vec![0.0; n],
            off: vec![0.0; n],
            px: vec![0.0; n],
            py: vec![0.0; n],
            cols: Vec::new(),
            core: Vec::new(),
            cap: 0,
            head: vec![NONE; n],
            next: Vec::new(),
            dense: false,
        }
    }

    /// Factorise and analyse densely (O(n³)) instead of by the structure: the same matrix,
    /// for checking and comparison.
    pub fn set_dense(&mut self, dense: bool) {
        self.dense = dense;
    }

    /// Whether [`set_dense`](Self::set_dense) is on.
    pub fn is_dense(&self) -> bool {
        self.dense
    }

    /// Back to zero, keeping the profiles (O(n + r²)).
    pub fn clear(&mut self) {
        self.diag.fill(0.0);
        self.off.fill(0.0);
        let r = self.cols.len();
        for i in 0..r {
            self.core[i * self.cap..i * self.cap + r].fill(0.0);
        }
        for c in &self.cols {
            self.head[c.pivot] = NONE;
        }
        self.cols.clear();
        self.next.clear();
    }

    /// Sets the two profiles.
    pub fn set_profiles(&mut self, px: impl IntoIterator<Item = f64>, py: impl IntoIterator<Item = f64>) {
        for (d, v) in self.px.iter_mut().zip(px) {
            *d = v;
        }
        for (d, v) in self.py.iter_mut().zip(py) {
            *d = v;
        }
    }

    /// Sets the profiles at row `j`.
    #[inline]
    pub fn set_profile(&mut self, j: usize, px: f64, py: f64) {
        self.px[j] = px;
        self.py[j] = py;
    }

    /// Profile values (pₓ, p_y) at row `j`.
    #[inline]
    pub fn profiles(&self, j: usize) -> (f64, f64) {
        (self.px[j], self.py[j])
    }

    /// Adds `v` to T[i, j] (|i − j| ≤ 1; symmetric).
    #[inline]
    pub fn add_tridiagonal(&mut self, i: usize, j: usize, v: f64) {
        match i.abs_diff(j) {
            0 => self.diag[i] += v,
            1 => self.off[i.min(j)] += v,
            _ => panic!("T[{i}, {j}] is outside the tridiagonal band"),
        }
    }

    /// Adds `v` to T's diagonal entry `i`.
    #[inline]
    pub fn add_diagonal(&mut self, i: usize, v: f64) {
        self.diag[i] += v;
    }

    /// The index of the column (kind, pivot, own), added (with zero K entries) if new.
    /// Equal columns are the same vector and share one index.
    pub fn column(&mut self, kind: ColumnKind, pivot: usize, own: f64) -> usize {
        let mut c = self.head[pivot];
        while c != NONE {
            let col = &self.cols[c as usize];
            if col.kind == kind && col.own.to_bits() == own.to_bits() {
                return c as usize;
            }
            c = self.next[c as usize];
        }
        let i = self.cols.len();
        if i == self.cap {
            self.grow();
        }
        self.cols.push(Column { kind, pivot, own });
        self.next.push(self.head[pivot]);
        self.head[pivot] = i as u32;
        i
    }

    fn grow(&mut self) {
        let cap = (2 * self.cap).max(8);
        let mut core = vec![0.0; cap * cap];
        let r = self.cols.len();
        for i in 0..r {
            core[i * cap..i * cap + r].copy_from_slice(&self.core[i * self.cap..i * self.cap + r]);
        }
        self.core = core;
        self.cap = cap;
    }

    /// Adds the symmetric block `h` to K at the columns `idx` (K[idx_a, idx_b] += h_ab).
    #[inline]
    pub fn add_core_block<const N: usize>(&mut self, idx: &[usize; N], h: &[[f64; N]; N]) {
        let cap = self.cap;
        for (a, &ia) in idx.iter().enumerate() {
            let row = &mut self.core[ia * cap..ia * cap + cap];
            for (b, &ib) in idx.iter().enumerate() {
                row[ib] += h[a][b];
            }
        }
    }

    /// Order n.
    pub fn order(&self) -> usize {
        self.n
    }

    /// The columns of V.
    pub fn columns(&self) -> &[Column] {
        &self.cols
    }

    /// K[a, b].
    #[inline]
    pub fn core(&self, a: usize, b: usize) -> f64 {
        self.core[a * self.cap + b]
    }

    /// Row `a` of K (length r).
    #[inline]
    pub(crate) fn core_row(&self, a: usize) -> &[f64] {
        &self.core[a * self.cap..a * self.cap + self.cols.len()]
    }

    /// V as a dense n × r matrix.
    pub fn v_dense(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.cols.len(), |j, c| self.cols[c].entry(j, self.px[j], self.py[j]))
    }

    /// H as a dense matrix.
    pub fn to_dense(&self) -> DMatrix<f64> {
        let n = self.n;
        let r = self.cols.len();
        let v = self.v_dense();
        let k = DMatrix::from_fn(r, r, |a, b| self.core(a, b));
        let mut h = &v * k * v.transpose();
        for j in 0..n {
            h[(j, j)] += self.diag[j];
            if j + 1 < n {
                h[(j + 1, j)] += self.off[j];
                h[(j, j + 1)] += self.off[j];
            }
        }
        h
    }

    /// The columns in pivot order (stable), as indices into [`columns`](Self::columns).
    pub(crate) fn pivot_order(&self, perm: &mut Vec<usize>) {
        perm.clear();
        perm.extend(0..self.cols.len());
        perm.sort_by_key(|&c| self.cols[c].pivot);
    }

    /// H's diagonal into `out` in O(n + r²).
    pub fn diagonal(&self, out: &mut [f64]) {
        let (n, r) = (self.n, self.cols.len());
        out[..n].copy_from_slice(&self.diag);
        if r == 0 {
            return;
        }
        let mut perm = Vec::with_capacity(r);
        self.pivot_order(&mut perm);
        // Suffix sums over the sorted columns: S(a) = Σ_{c, c' ≥ a} of K_cc' over x·x, x·y
        // and y·y pairs, and per column the sums of its row over the x and y columns at or
        // beyond a position (for the own × profile cross terms of pivot rows).
        let is = |c: usize, k: ColumnKind| self.cols[perm[c]].kind == k;
        let mut sxx = vec![0.0; r + 1];
        let mut sxy = vec![0.0; r + 1];
        let mut syy = vec![0.0; r + 1];
        for a in (0..r).rev() {
            let row = self.core_row(perm[a]);
            let (mut rx, mut ry) = (0.0, 0.0);
            for b in a + 1..r {
                let kab = row[perm[b]];
                if is(b, ColumnKind::X) {
                    rx += kab;
                } else if is(b, ColumnKind::Y) {
                    ry += kab;
                }
            }
            let kaa = row[perm[a]];
            let (mut xx, mut xy, mut yy) = (sxx[a + 1], sxy[a + 1], syy[a + 1]);
            if is(a, ColumnKind::X) {
                xx += kaa + 2.0 * rx;
                xy += ry;
            } else if is(a, ColumnKind::Y) {
                yy += kaa + 2.0 * ry;
                xy += rx;
            }
            sxx[a] = xx;
            sxy[a] = xy;
            syy[a] = yy;
        }
        let mut lo = 0;
        for (j, o) in out.iter_mut().enumerate().take(n) {
            while lo < r && self.cols[perm[lo]].pivot < j {
                lo += 1;
            }
            let mut hi = lo;
            while hi < r && self.cols[perm[hi]].pivot == j {
                hi += 1;
            }
            let (x, y) = (self.px[j], self.py[j]);
            let mut h = x * x * sxx[hi] + 2.0 * x * y * sxy[hi] + y * y * syy[hi];
            // the columns with their pivot here: own × own and own × profile beyond
            for a in lo..hi {
                let ca = &self.cols[perm[a]];
                let row = self.core_row(perm[a]);
                for b in lo..hi {
                    h += ca.own * row[perm[b]] * self.cols[perm[b]].own;
                }
                let cross: f64 = (hi..r).map(|b| row[perm[b]] * self.cols[perm[b]].entry(j, x, y)).sum();
                h += 2.0 * ca.own * cross;
            }
            *o += h;
        }
    }
}

impl SymmetricMatrix for ChainHessian {
    type Factor = ChainFactor;

    fn dim(&self) -> usize {
        self.n
    }

    fn max_abs_diagonal(&self) -> f64 {
        let mut d = vec![0.0; self.n];
        self.diagonal(&mut d);
        d.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// y = (T + V K Vᵀ) x in O(n + r²).
    fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let (n, r) = (self.n, self.cols.len());
        for j in 0..n {
            let mut v = self.diag[j] * x[j];
            if j + 1 < n {
                v += self.off[j] * x[j + 1];
            }
            if j > 0 {
                v += self.off[j - 1] * x[j - 1];
            }
            y[j] = v;
        }
        if r == 0 {
            return;
        }
        // Vᵀx from prefix sums of the profiles against x
        let mut sx = vec![0.0; n + 1];
        let mut sy = vec![0.0; n + 1];
        for j in 0..n {
            sx[j + 1] = sx[j] + self.px[j] * x[j];
            sy[j + 1] = sy[j] + self.py[j] * x[j];
        }
        let vtx: Vec<f64> = self
            .cols
            .iter()
            .map(|c| {
                let above = match c.kind {
                    ColumnKind::X => sx[c.pivot],
                    ColumnKind::Y => sy[c.pivot],
                    ColumnKind::Unit => 0.0,
                };
                above + c.own * x[c.pivot]
            })
            .collect();
        let g: Vec<f64> = (0..r).map(|a| super::dense::dot(self.core_row(a), &vtx)).collect();
        // V g: per row, the profile times the sum of g over the x (y) columns whose pivot
        // lies beyond it, plus own entries at pivots
        let mut gx = vec![0.0; n + 1];
        let mut gy = vec![0.0; n + 1];
        for (c, gc) in self.cols.iter().zip(&g) {
            match c.kind {
                ColumnKind::X => gx[c.pivot] += gc,
                ColumnKind::Y => gy[c.pivot] += gc,
                ColumnKind::Unit => {}
            }
            y[c.pivot] += c.own * gc;
        }
        let (mut ax, mut ay) = (0.0, 0.0);
        for j in (0..n).rev() {
            // columns with pivot > j contribute their profile at j
            y[j] += self.px[j] * ax + self.py[j] * ay;
            ax += gx[j];
            ay += gy[j];
        }
    }

    fn cholesky(&self, shift: f64, factor: &mut ChainFactor) -> Result<(), f64> {
        if self.dense {
            return factor.factorise_dense(&self.to_dense(), shift);
        }
        factor.factorise(self, shift)
    }

    fn smallest_eigenpair(&self) -> (f64, Vec<f64>) {
        if self.dense {
            return dense_smallest_eigenpair(&self.to_dense());
        }
        super::eigen::smallest(self)
    }
}

impl ChainHessian {
    /// The dense copy as a [`DenseSymmetric`].
    pub fn to_dense_symmetric(&self) -> DenseSymmetric {
        DenseSymmetric(self.to_dense())
    }

    /// y = H x through the dense copy (tests).
    pub fn mul_vec_dense(&self, x: &[f64], y: &mut [f64]) {
        dense_mul_vec(&self.to_dense(), x, y)
    }
}
