//! Second-order forward-mode automatic differentiation ("jets", hyper-dual numbers) for the
//! small local energies of the rod model (dipole pairs, contact distances, magnets in a
//! non-uniform field). A `Jet<N>` carries a value, its gradient and its Hessian with
//! respect to N local variables; every operation applies the chain rule exactly, so the
//! solver's derivatives are analytic, never finite differences.

use std::ops::{Add, Mul, Neg, Sub};

/// Value, gradient and Hessian of a scalar with respect to `N` local variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Jet<const N: usize> {
    pub v: f64,
    pub g: [f64; N],
    pub h: [[f64; N]; N],
}

impl<const N: usize> Jet<N> {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Jet { v, g: [0.0; N], h: [[0.0; N]; N] }
    }

    /// The local variable number `i` at value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut j = Self::constant(v);
        j.g[i] = 1.0;
        j
    }

    /// f(self) given f, f′ and f″ at `self.v`.
    pub fn chain(self, f: f64, f1: f64, f2: f64) -> Self {
        let mut out = Self::constant(f);
        for i in 0..N {
            out.g[i] = f1 * self.g[i];
            for k in 0..N {
                out.h[i][k] = f1 * self.h[i][k] + f2 * self.g[i] * self.g[k];
            }
        }
        out
    }

    /// Square root (argument > 0).
    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }

    /// 1/x.
    pub fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    /// sin and cos.
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    /// Scales by a constant.
    pub fn scale(mut self, a: f64) -> Self {
        self.v *= a;
        for i in 0..N {
            self.g[i] *= a;
            for k in 0..N {
                self.h[i][k] *= a;
            }
        }
        self
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
            for k in 0..N {
                self.h[i][k] += o.h[i][k];
            }
        }
        self
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut out = Self::constant(self.v * o.v);
        for i in 0..N {
            out.g[i] = self.v * o.g[i] + o.v * self.g[i];
            for k in 0..N {
                out.h[i][k] = self.v * o.h[i][k] + o.v * self.h[i][k] + self.g[i] * o.g[k] + o.g[i] * self.g[k];
            }
        }
        out
    }
}

impl<const N: usize> Add<f64> for Jet<N> {
    type Output = Self;
    fn add(mut self, a: f64) -> Self {
        self.v += a;
        self
    }
}

impl<const N: usize> Mul<f64> for Jet<N> {
    type Output = Self;
    fn mul(self, a: f64) -> Self {
        self.scale(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_composite_match_closed_form() {
        // f(x, y) = sin(x)·y / sqrt(x² + y²) at (1.3, 0.4), against central differences
        let f = |x0: f64, y0: f64| {
            let x = Jet::<2>::var(x0, 0);
            let y = Jet::<2>::var(y0, 1);
            x.sin_cos().0 * y * (x * x + y * y).sqrt().recip()
        };
        let (x0, y0, h) = (1.3, 0.4, 1e-5);
        let j = f(x0, y0);
        let fx = (f(x0 + h, y0).v - f(x0 - h, y0).v) / (2.0 * h);
        let fy = (f(x0, y0 + h).v - f(x0, y0 - h).v) / (2.0 * h);
        assert!((j.g[0] - fx).abs() < 1e-9 && (j.g[1] - fy).abs() < 1e-9);
        let fxy = (f(x0, y0 + h).g[0] - f(x0, y0 - h).g[0]) / (2.0 * h);
        let fxx = (f(x0 + h, y0).g[0] - f(x0 - h, y0).g[0]) / (2.0 * h);
        assert!((j.h[0][1] - fxy).abs() < 1e-8 && (j.h[1][0] - fxy).abs() < 1e-8);
        assert!((j.h[0][0] - fxx).abs() < 1e-8);
    }
}
