//! The chain rule from local energies to the element angles.
//!
//! A point of the rod is P = x_base + Σ_{i<k} l_i t(θ_i) + a t(θ_k), so ∂P/∂θ_i = w_i n(θ_i)
//! and ∂²P/∂θ_i² = −w_i t(θ_i) (no mixed terms), with t = (cos, sin), n = (−sin, cos),
//! w_i = l_i for i < k and a for i = k. A local energy e of a few points and angles adds
//! J∇e to the gradient and J∇²eJᵀ + diag(∇_P e · ∂²P) to the Hessian, J being the n × N
//! Jacobian of its local variables.
//!
//! J has a structure worth using. Call *special* the unknown that carries a local
//! variable's own element (where the weight is a partial length, or an angle variable
//! sits). On every unknown d below it, the row of J is u_d·(X, Y): u_d = L_d n(θ_d) (L_d the
//! length of d's elements), X, Y the indicators of the x and y variables. So
//!
//! - the gradient and the diagonal term need, per point, only its special unknown and a
//!   "force beyond" that one suffix sum per evaluation spreads over the unknowns below it
//!   ([`Scratch::finish_chain`]);
//! - each column of J is an x column, a y column or a unit column of a
//!   [`ChainHessian`](crate::numerics::structured::ChainHessian) with the profiles
//!   pₓ = u_x, p_y = u_y and its own entry at the special unknown, so J∇²eJᵀ is ∇²e added
//!   to the Hessian's small core K at those columns — O(N²) per term, whatever the number
//!   of unknowns. Columns that are the same vector (the same point in two terms) share one
//!   index.

use super::discretization::Layout;
use super::energy::Scratch;
use super::jet::Jet;
use crate::numerics::structured::ColumnKind;
use nalgebra::Vector2;

/// A local variable of a term: a coordinate of a point on the rod, or an element angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Local {
    /// x of the point `offset` along element `element`.
    X(usize, f64),
    /// y of that point.
    Y(usize, f64),
    /// Angle of element `element`.
    Angle(usize),
}

impl Scratch {
    /// Starts an evaluation with derivatives: u_d from the tangents, no force beyond.
    pub(crate) fn start_chain(&mut self, layout: &Layout) {
        for d in 0..self.grad.len() {
            let t = self.nodes.tangents[layout.dof_first[d]];
            let l = layout.dof_length[d];
            self.hess.set_profile(d, -l * t.y, l * t.x);
        }
        self.beyond.fill(Vector2::zeros());
    }

    /// Ends an evaluation with derivatives: spreads the forces beyond over the unknowns
    /// below them (gradient u_d·F and diagonal −L_d t_d·F).
    pub(crate) fn finish_chain(&mut self) {
        let n = self.grad.len();
        let hessian = self.hessian_on();
        let mut f = Vector2::<f64>::zeros();
        for d in (0..n).rev() {
            if f != Vector2::zeros() {
                let (ux, uy) = self.hess.profiles(d);
                self.grad[d] += ux * f.x + uy * f.y;
                if hessian {
                    // −L (cos, sin)·F = −(u_y F_x − u_x F_y)
                    self.hess.add_diagonal(d, -(uy * f.x - ux * f.y));
                }
            }
            f += self.beyond[d];
        }
    }

    /// Adds a local energy (its jet over `vars`) to the gradient and Hessian; returns its
    /// value. Needs [`Scratch::start_chain`] before and [`Scratch::finish_chain`] after.
    pub fn add_local<const N: usize>(&mut self, layout: &Layout, vars: &[Local; N], e: &Jet<N>) -> f64 {
        let hessian = self.hessian_on();
        // Per variable: its column of the Hessian's core (None: fixed with the clamp).
        let mut cols = [usize::MAX; N];
        for (c, var) in vars.iter().enumerate() {
            match *var {
                Local::X(k, a) | Local::Y(k, a) => {
                    let Some(d) = layout.elements[k].dof else { continue };
                    let is_x = matches!(var, Local::X(..));
                    // the point's arc from the start of its unknown's elements
                    let w = a + (layout.dof_first[d]..k).map(|i| layout.elements[i].length).sum::<f64>();
                    let t = self.nodes.tangents[k];
                    let g = e.g[c];
                    let (j, second) = if is_x { (-w * t.y, -w * t.x) } else { (w * t.x, -w * t.y) };
                    self.grad[d] += g * j;
                    if is_x {
                        self.beyond[d].x += g
                    } else {
                        self.beyond[d].y += g
                    }
                    if hessian {
                        self.hess.add_diagonal(d, g * second);
                        let kind = if is_x { ColumnKind::X } else { ColumnKind::Y };
                        cols[c] = self.hess.column(kind, d, j);
                    }
                }
                Local::Angle(k) => {
                    let Some(d) = layout.elements[k].dof else { continue };
                    self.grad[d] += e.g[c];
                    if hessian {
                        cols[c] = self.hess.column(ColumnKind::Unit, d, 1.0);
                    }
                }
            }
        }
        if hessian {
            self.add_core(&cols, &e.h);
        }
        e.v
    }

    /// ∇²e into the core at `cols` (entries of clamped variables, `usize::MAX`, dropped).
    fn add_core<const N: usize>(&mut self, cols: &[usize; N], h: &[[f64; N]; N]) {
        if cols.iter().all(|&c| c != usize::MAX) {
            return self.hess.add_core_block(cols, h);
        }
        let mut idx = [0; N];
        let mut sub = [[0.0; N]; N];
        let mut m = 0;
        if cols.iter().all(|&c| c == usize::MAX) {
            return;
        }
        for (a, &ca) in cols.iter().enumerate() {
            if ca == usize::MAX {
                continue;
            }
            idx[m] = ca;
            let mut k = 0;
            for (b, &cb) in cols.iter().enumerate() {
                if cb != usize::MAX {
                    sub[m][k] = h[a][b];
                    k += 1;
                }
            }
            m += 1;
        }
        // the dropped tail of `idx` points at column 0 with zero entries
        self.hess.add_core_block(&idx, &sub);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Part, Robot};
    use proptest::prelude::*;

    /// The plain chain rule: J column by column, then J∇e and J∇²eJᵀ + diag(∇_P e · ∂²P).
    fn dense<const N: usize>(layout: &Layout, ws: &Scratch, vars: &[Local; N], e: &Jet<N>) -> (Vec<f64>, Vec<f64>) {
        let n = layout.n_dof;
        let mut jac = vec![[0.0; N]; n];
        let mut g = vec![0.0; n];
        let mut h = vec![0.0; n * n];
        for (c, var) in vars.iter().enumerate() {
            match *var {
                Local::X(k, a) | Local::Y(k, a) => {
                    let is_x = matches!(var, Local::X(..));
                    for i in 0..=k {
                        let Some(d) = layout.elements[i].dof else { continue };
                        let w = if i < k { layout.elements[i].length } else { a };
                        let t = ws.nodes.tangents[i];
                        jac[d][c] += w * if is_x { -t.y } else { t.x };
                        h[d * n + d] -= e.g[c] * w * if is_x { t.x } else { t.y };
                    }
                }
                Local::Angle(k) => {
                    if let Some(d) = layout.elements[k].dof {
                        jac[d][c] += 1.0;
                    }
                }
            }
        }
        for r in 0..n {
            g[r] = (0..N).map(|c| jac[r][c] * e.g[c]).sum();
            for s in 0..n {
                h[r * n + s] +=
                    (0..N).map(|c| (0..N).map(|d| jac[r][c] * e.h[c][d] * jac[s][d]).sum::<f64>()).sum::<f64>();
            }
        }
        (g, h)
    }

    /// paper-rmcr with a module clamped at the base (no unknown) and MRM-2 doubled, so two
    /// adjacent modules share one unknown.
    fn odd_layout() -> Layout {
        let mut robot = Robot::builtin("paper-rmcr").unwrap();
        let Part::Module(m) = robot.parts[1].clone() else { panic!("MRM-2 is part 1") };
        let mut base = m.clone();
        base.name = "Base".into();
        let mut twin = m;
        twin.name = "Twin".into();
        robot.parts.insert(2, Part::Module(twin));
        robot.parts.insert(0, Part::Module(base));
        Layout::new(&robot, 1.0).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        #[test]
        fn chain_rule_into_the_structured_hessian_matches_the_dense_one(
            seed in proptest::collection::vec(-1.0f64..1.0, 64),
            picks in proptest::collection::vec(0usize..1000, 6),
        ) {
            for layout in [odd_layout(), Layout::new(&Robot::builtin("paper-rmcr").unwrap(), 1.0).unwrap()] {
                let n = layout.n_dof;
                let ne = layout.elements.len();
                let theta: Vec<f64> = (0..n).map(|i| 1.5 + seed[i % 64]).collect();
                let mut ws = Scratch::new(&layout);
                layout.nodes(&theta, &mut ws.nodes);
                // two points (x, y) and two angles on picked elements, offsets within them
                let el = |i: usize| picks[i] % ne;
                let off = |i: usize| layout.elements[el(i)].length * (picks[i] % 7) as f64 / 6.0;
                let vars = [
                    Local::X(el(0), off(0)),
                    Local::Y(el(0), off(0)),
                    Local::X(el(1), off(1)),
                    Local::Y(el(1), off(1)),
                    Local::Angle(el(2)),
                    Local::Angle(el(3)),
                ];
                let mut e = Jet::<6>::constant(0.3);
                for c in 0..6 {
                    e.g[c] = seed[10 + c];
                    for d in 0..=c {
                        e.h[c][d] = seed[20 + 6 * c + d];
                        e.h[d][c] = e.h[c][d];
                    }
                }
                ws.grad.fill(0.0);
                ws.hess.clear();
                ws.level = crate::numerics::Level::Hessian;
                ws.start_chain(&layout);
                ws.add_local(&layout, &vars, &e);
                ws.finish_chain();
                let (g, h) = dense(&layout, &ws, &vars, &e);
                let scale = h.iter().chain(&g).fold(1e-12_f64, |m, x| m.max(x.abs()));
                let hd = ws.hess.to_dense();
                for r in 0..n {
                    prop_assert!((ws.grad[r] - g[r]).abs() <= 1e-12 * scale, "grad {r}: {} vs {}", ws.grad[r], g[r]);
                    for s in 0..n {
                        let v = hd[(r, s)];
                        prop_assert!((v - h[r * n + s]).abs() <= 1e-12 * scale, "hess ({r},{s}): {v} vs {}", h[r * n + s]);
                    }
                }
            }
        }
    }
}
