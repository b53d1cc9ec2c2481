//! The chain rule from local energies to the element angles.
//!
//! A point of the rod is P = x_base + Σ_{i<k} l_i t(θ_i) + a t(θ_k), so ∂P/∂θ_i = w_i n(θ_i)
//! and ∂²P/∂θ_i² = −w_i t(θ_i) (no mixed terms), with t = (cos, sin), n = (−sin, cos),
//! w_i = l_i for i < k and a for i = k. A local energy e of a few points and angles adds
//! J∇e to the gradient and J∇²eJᵀ + diag(∇_P e · ∂²P) to the Hessian, J being the n × N
//! Jacobian of its local variables.
//!
//! J has a structure worth using. Call *special* the unknowns that carry a local variable's
//! own element (where the weight is a partial length, or an angle variable sits). Every
//! other unknown d lies in an interval between two special ones, and its row of J is
//! u_d·(X_q, Y_q): u_d = L_d n(θ_d) (L_d the length of d's elements), and X_q, Y_q the
//! indicators of the x and y variables of the points beyond the interval. So
//!
//! - the gradient and the diagonal term need, per point, only its special unknown and a
//!   "force beyond" that one suffix sum per evaluation spreads over the unknowns below it
//!   ([`Workspace::finish_chain`]);
//! - J∇²eJᵀ is, between regular unknowns, u_dᵀ M_qq′ u_d′ with 2 × 2 matrices M per pair of
//!   intervals: two multiply-adds per entry instead of N, on contiguous memory.
//!
//! The Hessian gets its lower triangle only; [`Workspace::finish_chain`] mirrors it.

use super::discretization::Layout;
use super::energy::Workspace;
use super::jet::Jet;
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

impl Workspace {
    /// Starts an evaluation with derivatives: u_d from the tangents, no force beyond.
    pub(crate) fn start_chain(&mut self, layout: &Layout) {
        for d in 0..self.grad.len() {
            let t = self.nodes.tangents[layout.dof_first[d]];
            let l = layout.dof_length[d];
            self.ux[d] = -l * t.y;
            self.uy[d] = l * t.x;
        }
        self.beyond.fill(Vector2::zeros());
        self.lower_only = false;
    }

    /// Ends an evaluation with derivatives: spreads the forces beyond over the unknowns
    /// below them (gradient u_d·F and diagonal −L_d t_d·F) and mirrors the lower triangle.
    pub(crate) fn finish_chain(&mut self) {
        let n = self.grad.len();
        let mut f = Vector2::zeros();
        for d in (0..n).rev() {
            if f != Vector2::zeros() {
                self.grad[d] += self.ux[d] * f.x + self.uy[d] * f.y;
                // −L (cos, sin)·F = −(u_y F_x − u_x F_y)
                self.hess[(d, d)] -= self.uy[d] * f.x - self.ux[d] * f.y;
            }
            f += self.beyond[d];
        }
        if std::mem::take(&mut self.lower_only) {
            let h = self.hess.as_mut_slice();
            for s in 0..n {
                for r in s + 1..n {
                    h[r * n + s] = h[s * n + r];
                }
            }
        }
    }

    /// Adds a local energy (its jet over `vars`) to the gradient and Hessian; returns its
    /// value. Needs [`Workspace::start_chain`] before and [`Workspace::finish_chain`] after.
    pub fn add_local<const N: usize>(&mut self, layout: &Layout, vars: &[Local; N], e: &Jet<N>) -> f64 {
        // Per variable: its special unknown (None: fixed with the clamp), its entry of J
        // there, and whether it is a point's x (0), y (1) or an angle (2).
        let mut special = [None; N];
        let mut own = [0.0; N];
        let mut kind = [2u8; N];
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
                    self.hess[(d, d)] += g * second;
                    if is_x {
                        self.beyond[d].x += g
                    } else {
                        self.beyond[d].y += g
                    }
                    special[c] = Some(d);
                    own[c] = j;
                    kind[c] = u8::from(!is_x);
                }
                Local::Angle(k) => {
                    let Some(d) = layout.elements[k].dof else { continue };
                    self.grad[d] += e.g[c];
                    special[c] = Some(d);
                    own[c] = 1.0;
                }
            }
        }
        if !self.gradient_only {
            self.add_local_hessian(&special, &own, &kind, &e.h);
        }
        e.v
    }

    /// J∇²eJᵀ into the lower triangle (see the module notes).
    fn add_local_hessian<const N: usize>(
        &mut self,
        special: &[Option<usize>; N],
        own: &[f64; N],
        kind: &[u8; N],
        h: &[[f64; N]; N],
    ) {
        let mut sp = [0usize; N];
        let mut m = 0;
        for d in special.iter().flatten() {
            if !sp[..m].contains(d) {
                sp[m] = *d;
                m += 1;
            }
        }
        if m == 0 {
            return;
        }
        sp[..m].sort_unstable();
        let idx = |c: usize| special[c].map(|d| sp[..m].iter().position(|s| *s == d).unwrap_or(0));
        // X_q, Y_q (interval q lies below special q) and the rows j_σ of the special unknowns.
        let mut xq = [[0.0; N]; N];
        let mut yq = [[0.0; N]; N];
        let mut js = [[0.0; N]; N];
        for c in 0..N {
            let Some(ic) = idx(c) else { continue };
            for q in 0..=ic {
                match kind[c] {
                    0 => xq[q][c] = 1.0,
                    1 => yq[q][c] = 1.0,
                    _ => {}
                }
            }
            for (j, row) in js.iter_mut().enumerate().take(m) {
                row[c] = match (kind[c], j.cmp(&ic)) {
                    (_, std::cmp::Ordering::Equal) => own[c],
                    (0, std::cmp::Ordering::Less) => self.ux[sp[j]],
                    (1, std::cmp::Ordering::Less) => self.uy[sp[j]],
                    _ => 0.0,
                };
            }
        }
        let mul = |v: &[f64; N]| -> [f64; N] { std::array::from_fn(|r| (0..N).map(|c| h[r][c] * v[c]).sum()) };
        let dot = |a: &[f64; N], b: &[f64; N]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
        let hx: [[f64; N]; N] = std::array::from_fn(|q| if q < m { mul(&xq[q]) } else { [0.0; N] });
        let hy: [[f64; N]; N] = std::array::from_fn(|q| if q < m { mul(&yq[q]) } else { [0.0; N] });
        let hj: [[f64; N]; N] = std::array::from_fn(|q| if q < m { mul(&js[q]) } else { [0.0; N] });
        let n = self.grad.len();
        let (ux, uy) = (&self.ux, &self.uy);
        let hs = self.hess.as_mut_slice();
        let range = |q: usize| (if q == 0 { 0 } else { sp[q - 1] + 1 })..sp[q];
        for q in 0..m {
            // regular columns e of interval q
            let mq: [[f64; 4]; N] = std::array::from_fn(|k| match q + k {
                q2 if q2 < m => {
                    [dot(&xq[q2], &hx[q]), dot(&xq[q2], &hy[q]), dot(&yq[q2], &hx[q]), dot(&yq[q2], &hy[q])]
                }
                _ => [0.0; 4],
            });
            let sq: [[f64; 2]; N] = std::array::from_fn(|k| match q + k {
                j if j < m => [dot(&js[j], &hx[q]), dot(&js[j], &hy[q])],
                _ => [0.0; 2],
            });
            for e in range(q) {
                let (ex, ey) = (ux[e], uy[e]);
                let col = &mut hs[e * n..(e + 1) * n];
                for (k, q2) in (q..m).enumerate() {
                    let [a, b, c, d] = mq[k];
                    let (bx, by) = (a * ex + b * ey, c * ex + d * ey);
                    let rows = if q2 == q { e..sp[q] } else { range(q2) };
                    for ((h, x), y) in col[rows.clone()].iter_mut().zip(&ux[rows.clone()]).zip(&uy[rows]) {
                        *h += bx * x + by * y;
                    }
                }
                for (k, j) in (q..m).enumerate() {
                    col[sp[j]] += sq[k][0] * ex + sq[k][1] * ey;
                }
            }
            // the special column σ_q
            let e = sp[q];
            let col = &mut hs[e * n..(e + 1) * n];
            for j in q..m {
                col[sp[j]] += dot(&js[j], &hj[q]);
            }
            for q2 in q + 1..m {
                let (bx, by) = (dot(&js[q], &hx[q2]), dot(&js[q], &hy[q2]));
                let rows = range(q2);
                for ((h, x), y) in col[rows.clone()].iter_mut().zip(&ux[rows.clone()]).zip(&uy[rows]) {
                    *h += bx * x + by * y;
                }
            }
        }
        self.lower_only = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Part, Robot};
    use proptest::prelude::*;

    /// The plain chain rule: J column by column, then J∇e and J∇²eJᵀ + diag(∇_P e · ∂²P).
    fn dense<const N: usize>(layout: &Layout, ws: &Workspace, vars: &[Local; N], e: &Jet<N>) -> (Vec<f64>, Vec<f64>) {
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
        fn structured_chain_rule_matches_the_dense_one(
            seed in proptest::collection::vec(-1.0f64..1.0, 64),
            picks in proptest::collection::vec(0usize..1000, 6),
        ) {
            for layout in [odd_layout(), Layout::new(&Robot::builtin("paper-rmcr").unwrap(), 1.0).unwrap()] {
                let n = layout.n_dof;
                let ne = layout.elements.len();
                let theta: Vec<f64> = (0..n).map(|i| 1.5 + seed[i % 64]).collect();
                let mut ws = Workspace::new(&layout);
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
                ws.hess.as_mut_slice().fill(0.0);
                ws.start_chain(&layout);
                ws.add_local(&layout, &vars, &e);
                ws.finish_chain();
                let (g, h) = dense(&layout, &ws, &vars, &e);
                let scale = h.iter().chain(&g).fold(1e-12_f64, |m, x| m.max(x.abs()));
                for r in 0..n {
                    prop_assert!((ws.grad[r] - g[r]).abs() <= 1e-12 * scale, "grad {r}: {} vs {}", ws.grad[r], g[r]);
                    for s in 0..n {
                        let v = ws.hess[(r, s)];
                        prop_assert!((v - h[r * n + s]).abs() <= 1e-12 * scale, "hess ({r},{s}): {v} vs {}", h[r * n + s]);
                    }
                }
            }
        }
    }
}
