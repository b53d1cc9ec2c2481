//! Forward-mode dual numbers, so that every closed-form field gives its exact gradient
//! (and, nested, its exact second derivatives) without hand-derived derivative formulas
//! or finite differences.
//!
//! `Dual<f64, 3>` carries a value and its three partial derivatives; `Dual<Dual<f64, 3>, 3>`
//! carries second derivatives as well. Field formulas are written once, generic over
//! [`Real`], and evaluated with `f64` (field only), one level of duals (∇B) or two (∇∇B).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic a closed-form field formula needs. Branch decisions (series near the
/// axis, the p > 0 case of `cel`, loop termination) look only at [`Real::re`], the plain
/// value, so every level of duals follows the same branch as the plain evaluation.
pub trait Real:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (all derivatives zero).
    fn cst(x: f64) -> Self;
    /// The plain value, with every derivative dropped.
    fn re(&self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Complete elliptic integrals (K(m), E(m)) of parameter m = k² < 1.
    fn ellip_ke(self) -> (Self, Self);
    /// |x|.
    fn abs(self) -> Self {
        if self.re() < 0.0 { -self } else { self }
    }
    /// x².
    fn sq(self) -> Self {
        self * self
    }
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn ellip_ke(self) -> (Self, Self) {
        super::elliptic::ellip_ke(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// A value `v` with partial derivatives `d[0..N]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<T, const N: usize> {
    /// The value.
    pub v: T,
    /// ∂v/∂x_n.
    pub d: [T; N],
}

impl<T: Real, const N: usize> Dual<T, N> {
    /// The independent variable number `n` with value `v` (derivative 1 along `n`).
    pub fn var(v: T, n: usize) -> Self {
        let mut d = [T::cst(0.0); N];
        d[n] = T::cst(1.0);
        Dual { v, d }
    }

    #[inline(always)]
    fn chain(self, f: T, df: T) -> Self {
        Dual { v: f, d: self.d.map(|x| x * df) }
    }
}

impl<T: Real, const N: usize> Add for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a = *a + b;
        }
        Dual { v: self.v + o.v, d }
    }
}

impl<T: Real, const N: usize> Sub for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a = *a - b;
        }
        Dual { v: self.v - o.v, d }
    }
}

impl<T: Real, const N: usize> Mul for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a = *a * o.v + self.v * b;
        }
        Dual { v: self.v * o.v, d }
    }
}

impl<T: Real, const N: usize> Div for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = T::cst(1.0) / o.v;
        let q = self.v * inv;
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a = (*a - q * b) * inv;
        }
        Dual { v: q, d }
    }
}

impl<T: Real, const N: usize> Neg for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Dual { v: -self.v, d: self.d.map(|x| -x) }
    }
}

impl<T: Real, const N: usize> Add<f64> for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Dual { v: self.v + o, d: self.d }
    }
}

impl<T: Real, const N: usize> Sub<f64> for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: f64) -> Self {
        Dual { v: self.v - o, d: self.d }
    }
}

impl<T: Real, const N: usize> Mul<f64> for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Dual { v: self.v * o, d: self.d.map(|x| x * o) }
    }
}

impl<T: Real, const N: usize> Div<f64> for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        self * (1.0 / o)
    }
}

impl<T: Real, const N: usize> Real for Dual<T, N> {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Dual { v: T::cst(x), d: [T::cst(0.0); N] }
    }
    #[inline(always)]
    fn re(&self) -> f64 {
        self.v.re()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, T::cst(0.5) / s)
    }
    fn ellip_ke(self) -> (Self, Self) {
        // dK/dm = (E − (1−m)K) / (2m(1−m)), dE/dm = (E − K)/(2m) (DLMF 19.4.1); both
        // cancel badly as m → 0, so small m uses their Maclaurin series instead.
        let m = self.v;
        let (k, e) = m.ellip_ke();
        let (dk, de) = if m.re().abs() < 1e-4 {
            let h = std::f64::consts::FRAC_PI_2;
            (
                (((m * (1225.0 / 4096.0) + 75.0 / 256.0) * m + 9.0 / 32.0) * m + 0.25) * h,
                (((m * (-175.0 / 4096.0) - 15.0 / 256.0) * m - 3.0 / 32.0) * m - 0.25) * h,
            )
        } else {
            ((e - k * (-m + 1.0)) / (m * (-m + 1.0) * 2.0), (e - k) / (m * 2.0))
        };
        (self.chain(k, dk), self.chain(e, de))
    }
}

/// Seeds a 3-vector of variables for one level of differentiation.
pub fn seed3<T: Real>(p: [T; 3]) -> [Dual<T, 3>; 3] {
    [Dual::var(p[0], 0), Dual::var(p[1], 1), Dual::var(p[2], 2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_duals_give_second_derivatives() {
        // f = x² y / sqrt(z), at (1.5, -0.7, 2.0)
        let p = seed3(seed3([1.5, -0.7, 2.0]));
        let f = p[0] * p[0] * p[1] / p[2].sqrt();
        let (x, y, z) = (1.5f64, -0.7f64, 2.0f64);
        assert!((f.v.v - x * x * y / z.sqrt()).abs() < 1e-14);
        assert!((f.d[0].v - 2.0 * x * y / z.sqrt()).abs() < 1e-14);
        assert!((f.d[2].d[2] - 0.75 * x * x * y * z.powf(-2.5)).abs() < 1e-14);
        assert!((f.d[0].d[1] - 2.0 * x / z.sqrt()).abs() < 1e-14);
        assert!((f.d[1].d[0] - 2.0 * x / z.sqrt()).abs() < 1e-14);
    }
}
