//! Complete elliptic integrals, our own small implementations (no numerical quadrature).
//!
//! * [`ellip_ke`]: K(m) and E(m) by the arithmetic–geometric mean (DLMF 19.8.1, 19.8.6),
//!   parameter m = k²; quadratic convergence, 4–6 iterations in double precision.
//! * [`cel`]: Bulirsch's generalised complete elliptic integral
//!   C(kc, p, c, s) = ∫₀^{π/2} (c cos²φ + s sin²φ) / ((cos²φ + p sin²φ) √(cos²φ + kc² sin²φ)) dφ
//!   (R. Bulirsch, Numer. Math. 13, 1969; used for magnets by N. Derby and S. Olbert,
//!   Am. J. Phys. 78, 229, 2010). It contains K = C(kc, 1, 1, 1), E = C(kc, 1, 1, kc²) and
//!   Π(n, m) = C(kc, 1 − n, 1, 1) with kc = √(1 − m). It is generic over [`Real`], so dual
//!   numbers differentiate straight through its iteration; [`cel_pairs`] runs the pairs a
//!   cylinder's axial field needs side by side (a ring needs four pairs per point).

use super::dual::Real;
use std::f64::consts::FRAC_PI_2;

/// (K(m), E(m)) for parameter m = k² < 1 (m may be negative). For m ≥ 1, K is infinite
/// and the pair (∞, 1) is returned; callers keep away from that (it is on a wire).
#[inline]
pub fn ellip_ke(m: f64) -> (f64, f64) {
    if m >= 1.0 {
        return (f64::INFINITY, 1.0);
    }
    let mut a = 1.0;
    let mut b = (1.0 - m).sqrt();
    // E = K (1 − Σ 2^{n−1} c_n²), c_0² = m, c_{n+1} = (a_n − b_n)/2.
    let mut sum = 0.5 * m;
    let mut pow = 0.5;
    for _ in 0..32 {
        let c = 0.5 * (a - b);
        let an = 0.5 * (a + b);
        pow *= 2.0;
        sum += pow * c * c;
        // Quadratic convergence: the next c would be c²/(4a) < 10⁻¹⁶ a, so this arithmetic
        // mean already is the limit to rounding and the geometric mean can be skipped.
        if c.abs() <= 1e-8 * an {
            a = an;
            break;
        }
        b = (a * b).sqrt();
        a = an;
    }
    let k = FRAC_PI_2 / a;
    (k, k * (1.0 - sum))
}

/// Convergence test of [`cel`]: the error after stopping is about `CEL_TOL²`.
const CEL_TOL: f64 = 1e-9;

/// Bulirsch's generalised complete elliptic integral C(kc, p, c, s), see the module docs.
/// Requires kc ≠ 0 (kc = 0 is the logarithmic singularity on a wire or a magnet's edge,
/// which callers handle before calling).
pub fn cel<T: Real>(kc: T, p: T, c: T, s: T) -> T {
    let mut it = Cel::start(kc, p, c, s);
    let mut iterations = 0;
    while !it.converged() && iterations < CEL_MAX_ITERATIONS {
        it.step();
        iterations += 1;
    }
    it.value()
}

/// The pairs C(kc, 1, 1, −1) and C(kc, p, 1, s) for N moduli at once, the pairs a solid
/// cylinder's axial field needs at its two faces. Both members of a pair share kc, and with
/// it the modulus half of Bulirsch's iteration (one square root per step for the two) and
/// its convergence test; the N lanes iterate together until the slowest has converged (once
/// a lane's means agree, further steps only double its variables, which leaves its value
/// unchanged to rounding), so in plain `f64` the compiler runs them side by side in vector
/// registers. Each member equals the [`cel`] of its arguments to rounding (it multiplies by
/// a reciprocal where [`cel`] divides). A lane with p ≤ 0 (a point on the side surface,
/// γ = 0) sends every lane through [`cel`] on its own.
pub fn cel_pairs<T: Real, const N: usize>(kc: [T; N], p: [T; N], s: [T; N]) -> ([T; N], [T; N]) {
    let one = T::cst(1.0);
    if p.iter().any(|p| p.re() <= 0.0) {
        return (kc.map(|kc| cel(kc, one, one, -one)), std::array::from_fn(|i| cel(kc[i], p[i], one, s[i])));
    }
    let mut k = kc.map(T::abs);
    let (mut em, mut kk, mut g) = (k.map(|k| k + 1.0), k, [one; N]);
    // Cel::start for (1, 1, −1): every division is by 1, so these are exactly its values.
    let (mut pa, mut ca, mut sa) = (em, [T::cst(0.0); N], k.map(|k| (k - 1.0) * 2.0));
    let (mut pb, mut cb, mut sb) = ([one; N], [one; N], [one; N]);
    for i in 0..N {
        let root = p[i].sqrt();
        let inv = one / root;
        let s0 = s[i] * inv;
        let g0 = k[i] * inv;
        (pb[i], cb[i], sb[i]) = (g0 + root, s0 * inv + 1.0, (s0 + g0) * 2.0);
    }
    let mut iterations = 0;
    while (0..N).any(|i| (g[i].re() - k[i].re()).abs() > g[i].re() * CEL_TOL) && iterations < CEL_MAX_ITERATIONS {
        for i in 0..N {
            k[i] = kk[i].sqrt() * 2.0;
            kk[i] = k[i] * em[i];
            for (pp, cc, ss) in [(&mut pa[i], &mut ca[i], &mut sa[i]), (&mut pb[i], &mut cb[i], &mut sb[i])] {
                let (f, inv) = (*cc, one / *pp);
                *cc = *cc + *ss * inv;
                let gi = kk[i] * inv;
                *ss = (*ss + f * gi) * 2.0;
                *pp = *pp + gi;
            }
            g[i] = em[i];
            em[i] = em[i] + k[i];
        }
        iterations += 1;
    }
    let value = |ss: T, cc: T, em: T, pp: T| (ss + cc * em) / (em * (em + pp)) * FRAC_PI_2;
    (
        std::array::from_fn(|i| value(sa[i], ca[i], em[i], pa[i])),
        std::array::from_fn(|i| value(sb[i], cb[i], em[i], pb[i])),
    )
}

/// Iteration cap of [`cel`] (it converges quadratically: 4–8 steps in double precision).
const CEL_MAX_ITERATIONS: usize = 64;

/// The state of Bulirsch's iteration for C(kc, p, c, s).
struct Cel<T> {
    k: T,
    em: T,
    kk: T,
    pp: T,
    cc: T,
    ss: T,
    g: T,
}

impl<T: Real> Cel<T> {
    /// The transformed arguments after the first step.
    fn start(kc: T, p: T, c: T, s: T) -> Self {
        let k = kc.abs();
        let (pp, cc, ss);
        if p.re() > 0.0 {
            pp = p.sqrt();
            cc = c;
            ss = s / pp;
        } else {
            let f0 = kc * kc;
            let q = (-f0 + 1.0) * (s - c * p);
            let g = -p + 1.0;
            let f = f0 - p;
            pp = (f / g).sqrt();
            cc = (c - s) / g;
            ss = -q / (g * g * pp) + cc * pp;
        }
        let g = k / pp;
        Cel { k, em: k + 1.0, kk: k, pp: g + pp, cc: cc + ss / pp, ss: (ss + cc * g) * 2.0, g: T::cst(1.0) }
    }

    fn converged(&self) -> bool {
        (self.g.re() - self.k.re()).abs() <= self.g.re() * CEL_TOL
    }

    fn step(&mut self) {
        self.k = self.kk.sqrt() * 2.0;
        self.kk = self.k * self.em;
        let f = self.cc;
        self.cc = self.cc + self.ss / self.pp;
        let g = self.kk / self.pp;
        self.ss = (self.ss + f * g) * 2.0;
        self.pp = g + self.pp;
        self.g = self.em;
        self.em = self.k + self.em;
    }

    fn value(&self) -> T {
        (self.ss + self.cc * self.em) / (self.em * (self.em + self.pp)) * FRAC_PI_2
    }
}

/// K(m) through [`cel`], generic (works for m < 0 as well).
pub fn ellip_k<T: Real>(m: T) -> T {
    let one = T::cst(1.0);
    cel((-m + 1.0).sqrt(), one, one, one)
}

/// E(m) through [`cel`], generic.
pub fn ellip_e<T: Real>(m: T) -> T {
    let one = T::cst(1.0);
    cel((-m + 1.0).sqrt(), one, one, -m + 1.0)
}

/// Π(n, m) = ∫₀^{π/2} dφ / ((1 − n sin²φ) √(1 − m sin²φ)) through [`cel`], generic.
pub fn ellip_pi<T: Real>(n: T, m: T) -> T {
    let one = T::cst(1.0);
    cel((-m + 1.0).sqrt(), -n + 1.0, one, one)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnetics::dual::Dual;

    /// Midpoint-rule quadrature of C(kc, p, c, s) (tests only).
    fn cel_quadrature(kc: f64, p: f64, c: f64, s: f64) -> f64 {
        let n = 200_000;
        let h = FRAC_PI_2 / n as f64;
        (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                let (co, si) = (t.cos().powi(2), t.sin().powi(2));
                (c * co + s * si) / ((co + p * si) * (co + kc * kc * si).sqrt())
            })
            .sum::<f64>()
            * h
    }

    #[test]
    fn agm_matches_tabulated_values() {
        // DLMF / Abramowitz & Stegun Table 17.1: K(0.5) = 1.854074677301372, E(0.5) = 1.350643881047675.
        let (k, e) = ellip_ke(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14);
        let (k0, e0) = ellip_ke(0.0);
        assert!((k0 - FRAC_PI_2).abs() < 1e-15 && (e0 - FRAC_PI_2).abs() < 1e-15);
        // K(0.99) = 3.695637362989875, E(0.99) = 1.015993545025224.
        let (k, e) = ellip_ke(0.99);
        assert!((k - 3.695_637_362_989_875).abs() < 1e-12, "{k}");
        assert!((e - 1.015_993_545_025_224).abs() < 1e-12, "{e}");
    }

    #[test]
    fn cel_contains_k_e_and_agrees_with_agm() {
        for m in [-3.0, -0.5, 0.0, 0.1, 0.5, 0.9, 0.999] {
            let (k, e) = ellip_ke(m);
            assert!((ellip_k(m) - k).abs() < 1e-13 * k, "K({m})");
            assert!((ellip_e(m) - e).abs() < 1e-13 * k, "E({m})");
        }
    }

    #[test]
    fn cel_matches_quadrature_both_branches_of_p() {
        for &(kc, p, c, s) in
            &[(0.3, 1.0, 1.0, -1.0), (0.7, 0.2, 1.0, 0.45), (0.5, 0.05, 1.0, 1.0), (1.8, 3.0, 0.5, 2.0)]
        {
            let q = cel_quadrature(kc, p, c, s);
            let v = cel(kc, p, c, s);
            assert!((v - q).abs() < 1e-9 * q.abs().max(1.0), "cel({kc},{p},{c},{s}) = {v}, quadrature {q}");
        }
    }

    #[test]
    fn dual_derivatives_of_k_and_e_match_finite_differences() {
        for m in [-0.5, 1e-6, 0.3, 0.95] {
            let (k, e) = Dual::<f64, 1>::var(m, 0).ellip_ke();
            let h = 1e-6;
            let (kp, ep) = ellip_ke(m + h);
            let (km, em) = ellip_ke(m - h);
            assert!((k.d[0] - (kp - km) / (2.0 * h)).abs() < 1e-7, "dK at {m}");
            assert!((e.d[0] - (ep - em) / (2.0 * h)).abs() < 1e-7, "dE at {m}");
            let kc = ellip_k(Dual::<f64, 1>::var(m, 0));
            assert!((kc.d[0] - k.d[0]).abs() < 1e-8, "dK via cel at {m}");
        }
    }

    /// Each member of `cel_pairs` is a `cel` to rounding, with every p > 0 (the lanes side by
    /// side) and with a lane of p = 0 (a point on the side surface: each lane on its own),
    /// over moduli from near the logarithmic singularity to far beyond 1, each lane iterating
    /// as long as the slowest; and dual numbers carry the same values.
    #[test]
    fn pairs_are_cels() {
        let kcs = [1e-6, 0.01, 0.3, 0.7, 0.999, 1.0, 1.8, 40.0];
        for (p, s) in [(0.25, 0.5), (1.0, 1.0), (3e-5, -0.005), (0.0, 0.0)] {
            let mut ps = [0.6; 8];
            ps[5] = p;
            let ss = [s, s, s, s, s, ps[5].sqrt(), s, s];
            let (a, b) = cel_pairs(kcs, ps, ss);
            for i in 0..8 {
                let (one_a, one_b) = (cel(kcs[i], 1.0, 1.0, -1.0), cel(kcs[i], ps[i], 1.0, ss[i]));
                assert!((a[i] - one_a).abs() <= 1e-14 * one_a.abs().max(1.0), "kc {}: {} vs {one_a}", kcs[i], a[i]);
                assert!((b[i] - one_b).abs() <= 1e-14 * one_b.abs().max(1.0), "kc {} p {}", kcs[i], ps[i]);
            }
            let (da, db) = cel_pairs(kcs.map(|k| Dual::<f64, 1>::var(k, 0)), ps.map(Dual::cst), ss.map(Dual::cst));
            for i in 0..8 {
                assert!(
                    (da[i].v - a[i]).abs() <= 1e-14 * a[i].abs().max(1.0)
                        && (db[i].v - b[i]).abs() <= 1e-14 * b[i].abs().max(1.0)
                );
            }
        }
    }
}
