//! Uniformly magnetised cylinders and rings with any polarisation direction: exact B from
//! complete elliptic integrals, exact ∇B and ∇∇B by dual numbers (docs/validation.md, cylinder on the axis).
//!
//! In the magnet's frame (local z = cylinder axis, local x = the transverse part of the
//! polarisation J = μ0 M, so J = J_z ẑ + J_x x̂), lengths are scaled by the radius a, z₀ is
//! the half-height over a, ζ± = z ± z₀, and B is the sum of two linear parts:
//!
//! * **Axial** (N. Derby and S. Olbert, Am. J. Phys. 78, 229, 2010, eqs. 3–4), with
//!   α± = 1/√(ζ±² + (1+ρ)²), k± = √((ζ±² + (1−ρ)²)/(ζ±² + (1+ρ)²)), γ = (1−ρ)/(1+ρ) and
//!   Bulirsch's C (see [`super::elliptic::cel`]):
//!   B_ρ = (J_z/π) [α₊ C(k₊, 1, 1, −1) − α₋ C(k₋, 1, 1, −1)],
//!   B_z = (J_z/π) /(1+ρ) [ζ₊ α₊ C(k₊, γ², 1, γ) − ζ₋ α₋ C(k₋, γ², 1, γ)].
//! * **Transverse** (A. Caciagli, R. J. Baars, A. P. Philipse and B. W. M. Kuipers, J. Magn.
//!   Magn. Mater. 456, 423, 2018, in the form reduced to complete integrals K, E and Π
//!   used by the open-source Magpylib library): H_ρ, H_φ, H_z ∝ cos φ, sin φ, cos φ with
//!   a± = √(ζ±² + (ρ−1)²), m± = −4ρ/a±², n = −4ρ/(ρ−1)²; see [`transverse`].
//!   B = μ0 H + J inside the magnet.
//!
//! A ring is the outer cylinder minus the inner one (same J). Within ρ < 10⁻² a (axial)
//! or ρ < 0.015 a (transverse) the closed forms are 0/0-prone and the exact on-axis
//! series are used instead (truncation ~ (ρ/a)⁸ ≈ 10⁻¹⁶ and ~ (ρ/a)⁶ ≈ 10⁻¹¹ relative). On an edge circle
//! (distance below 10⁻¹⁰ a) the field diverges logarithmically; the source reports B = 0
//! and ∇B = 0 there. On the faces and the side surface, where B or H jumps, the value is
//! that of one side (whichever the formula's branch selects), never NaN.

use super::Frame;
use super::current_loop::axis_derivatives;
use super::dual::Real;
use super::elliptic::{cel_pairs, ellip_pi};
use super::frame::{LocalField, placed_source};
use crate::units::MU0;
use crate::{Error, Result};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_1_PI, PI};

const AXIS_RHO_AXIAL: f64 = 1e-2;
/// Switch for the transverse part: there the series' truncation (~ρ⁵ in ∇B) and the
/// closed form's cancellation (~ρ⁻³ ε in ∇B) are both about 10⁻¹⁰ of |J|/a.
const AXIS_RHO_TRANSVERSE: f64 = 0.015;
const EDGE_DIST: f64 = 1e-10;

/// A uniformly magnetised solid cylinder or ring magnet. Built (and moved) only through
/// [`CylinderMagnet::new`], which validates it and aligns its frame with the polarisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderMagnet {
    pub(crate) outer_radius: f64,
    pub(crate) inner_radius: f64,
    pub(crate) height: f64,
    /// J = μ0 M in the global frame, tesla.
    pub(crate) polarization: Vector3<f64>,
    /// Centre, axis (local z) and local x along the transverse part of J.
    pub(crate) frame: Frame,
    j_axial: f64,
    j_transverse: f64,
}

impl CylinderMagnet {
    /// A magnet of the given diameters and height (m), polarisation `polarization` (T,
    /// global frame), centred at `position` with cylinder axis `axis`.
    pub fn new(
        outer_diameter: f64,
        inner_diameter: f64,
        height: f64,
        polarization: Vector3<f64>,
        position: Vector3<f64>,
        axis: Vector3<f64>,
    ) -> Result<Self> {
        super::dipole::check_ring_dimensions(outer_diameter, inner_diameter, height)?;
        if !polarization.iter().all(|x| x.is_finite()) {
            return Err(Error::Invalid {
                message: format!("magnet polarisation must be finite, got {polarization:?}"),
            });
        }
        let frame = Frame::with_axis(position, axis, polarization)?;
        let local = frame.rotation.transpose() * polarization;
        Ok(CylinderMagnet {
            outer_radius: outer_diameter / 2.0,
            inner_radius: inner_diameter / 2.0,
            height,
            polarization,
            frame,
            j_axial: local.z,
            j_transverse: local.x,
        })
    }

    /// The same magnet (size and |J| direction as given) at another pose: centre
    /// `position` (m), cylinder axis `axis`, polarisation `polarization` (T, global frame).
    pub fn with_pose(&self, position: Vector3<f64>, axis: Vector3<f64>, polarization: Vector3<f64>) -> Result<Self> {
        Self::new(2.0 * self.outer_radius, 2.0 * self.inner_radius, self.height, polarization, position, axis)
    }

    /// Outer radius, m.
    pub fn outer_radius(&self) -> f64 {
        self.outer_radius
    }

    /// Inner radius, m (0 for a solid cylinder).
    pub fn inner_radius(&self) -> f64 {
        self.inner_radius
    }

    /// Height along the axis, m.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// Polarisation J = μ0 M in the global frame, T.
    pub fn polarization(&self) -> Vector3<f64> {
        self.polarization
    }

    /// Centre and orientation (local z = cylinder axis).
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Volume in m³.
    pub fn volume(&self) -> f64 {
        PI * (self.outer_radius.powi(2) - self.inner_radius.powi(2)) * self.height
    }

    /// Dipole moment m = J V / μ0 (A·m²): the far field of the magnet.
    pub fn moment(&self) -> Vector3<f64> {
        self.polarization * self.volume() / MU0
    }

    /// On-axis field for axial polarisation (docs/validation.md, cylinder on the axis), T, at signed distance `z`
    /// (m) from the centre along the axis:
    /// B_z = (J/2)[(z + h/2)/√((z + h/2)² + a²) − (z − h/2)/√((z − h/2)² + a²)], ring = outer − inner.
    pub fn on_axis_axial(&self, z: f64) -> f64 {
        let h = self.height / 2.0;
        let f = |a: f64| {
            if a == 0.0 {
                return 0.0;
            }
            (z + h) / ((z + h).powi(2) + a * a).sqrt() - (z - h) / ((z - h).powi(2) + a * a).sqrt()
        };
        self.j_axial / 2.0 * (f(self.outer_radius) - f(self.inner_radius))
    }

    fn on_edge(&self, p: [f64; 3]) -> bool {
        let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let dz = p[2].abs() - self.height / 2.0;
        [self.outer_radius, self.inner_radius]
            .iter()
            .any(|&a| a > 0.0 && (rho - a).powi(2) + dz * dz < (EDGE_DIST * a).powi(2))
    }

    /// B of the solid cylinder of radius `a` (the magnet's height and J) at `p`, local frame;
    /// its axial part from the elliptic integrals `cels` when [`axial`] asked for them.
    fn solid<T: Real>(&self, a: f64, p: [T; 3], axial_part: Axial<T>, cels: &[T]) -> [T; 3] {
        let mut b = [T::cst(0.0); 3];
        if self.j_axial != 0.0 {
            let ax = axial_part.field(cels);
            for i in 0..3 {
                b[i] = b[i] + ax[i] * self.j_axial;
            }
        }
        if self.j_transverse != 0.0 {
            let inv = 1.0 / a;
            let tr = transverse(p[0] * inv, p[1] * inv, p[2] * inv, self.height / (2.0 * a));
            for i in 0..3 {
                b[i] = b[i] + tr[i] * self.j_transverse;
            }
        }
        b
    }

    /// The axial part's terms of the solid of radius `a` at `p` (local frame).
    fn axial_at<T: Real>(&self, a: f64, p: [T; 3]) -> Axial<T> {
        let inv = 1.0 / a;
        axial(p[0] * inv, p[1] * inv, p[2] * inv, self.height / (2.0 * a))
    }
}

impl LocalField for CylinderMagnet {
    fn eval<T: Real>(&self, p: [T; 3]) -> [T; 3] {
        if self.on_edge([p[0].re(), p[1].re(), p[2].re()]) {
            return [T::cst(0.0); 3];
        }
        let zero = T::cst(0.0);
        let part = |a: f64| if self.j_axial != 0.0 && a > 0.0 { self.axial_at(a, p) } else { Axial::Series([zero; 3]) };
        let (outer, inner) = (part(self.outer_radius), part(self.inner_radius));
        // The elliptic integrals of the outer (cels 0–3) and the inner cylinder (4–7), side
        // by side when both need them: pairs of a modulus k± at each face.
        let mut cels = [zero; 8];
        let spread = |cels: &mut [T], a: &[T], b: &[T]| {
            for (i, (a, b)) in a.iter().zip(b).enumerate() {
                (cels[2 * i], cels[2 * i + 1]) = (*a, *b);
            }
        };
        match (outer.integrals(), inner.integrals()) {
            (Some(o), Some(i)) => {
                let lanes = |k: usize| [o[k][0], o[k][1], i[k][0], i[k][1]];
                let (a, b) = cel_pairs(lanes(0), lanes(1), lanes(2));
                spread(&mut cels, &a, &b);
            }
            (o, i) => {
                for (at, args) in [(0, o), (4, i)] {
                    if let Some([kc, p, s]) = args {
                        let (a, b) = cel_pairs(kc, p, s);
                        spread(&mut cels[at..at + 4], &a, &b);
                    }
                }
            }
        }
        let mut b = self.solid(self.outer_radius, p, outer, &cels[..4]);
        if self.inner_radius > 0.0 {
            let bi = self.solid(self.inner_radius, p, inner, &cels[4..]);
            for i in 0..3 {
                b[i] = b[i] - bi[i];
            }
        }
        b
    }
}

placed_source!(CylinderMagnet);

/// g(t) = t/√(1+t²) and its first six derivatives (g' = (1+t²)^{-3/2}).
fn g_series<T: Real>(t: T) -> [T; 7] {
    let f = axis_derivatives(t);
    [t / (t * t + 1.0).sqrt(), f[0], f[1], f[2], f[3], f[4], f[5]]
}

/// B / J_z of a unit-radius solid cylinder of half-height `z0`, axial polarisation: near
/// the axis the series value, else the closed form's terms, waiting for its four elliptic
/// integrals ([`Axial::integrals`], then [`Axial::field`]).
fn axial<T: Real>(x: T, y: T, z: T, z0: f64) -> Axial<T> {
    let rho2 = x * x + y * y;
    if rho2.re() < AXIS_RHO_AXIAL * AXIS_RHO_AXIAL {
        // B0(z) = (g(z+z0) − g(z−z0))/2 and the axis series of a curl- and divergence-free field.
        let gp = g_series(z + z0);
        let gm = g_series(z - z0);
        let d: [T; 7] = [0, 1, 2, 3, 4, 5, 6].map(|n| (gp[n] - gm[n]) * 0.5);
        let bz = d[0] - rho2 * (d[2] / 4.0 - rho2 * (d[4] / 64.0 - rho2 * d[6] / 2304.0));
        let brr = d[1] * -0.5 + rho2 * (d[3] / 16.0 - rho2 * d[5] / 384.0);
        return Axial::Series([x * brr, y * brr, bz]);
    }
    let rho = rho2.sqrt();
    let one = T::cst(1.0);
    let (zp, zm) = (z + z0, z - z0);
    let (dpr, dmr) = (rho + 1.0, -rho + 1.0);
    // Reciprocals once: the closed form divides by each of them more than once.
    let inv1 = one / (zp * zp + dpr * dpr).sqrt();
    let inv0 = one / (zm * zm + dpr * dpr).sqrt();
    let inv_dpr = one / dpr;
    let k1 = (zp * zp + dmr * dmr).sqrt() * inv1;
    let k0 = (zm * zm + dmr * dmr).sqrt() * inv0;
    Axial::Closed(AxialTerms { x, y, inv_rho: one / rho, zp, zm, inv_dpr, inv1, inv0, k1, k0, gam: dmr * inv_dpr })
}

/// The axial part of one solid cylinder at one point ([`axial`]).
#[derive(Clone, Copy)]
enum Axial<T> {
    /// Near the axis: the value itself.
    Series([T; 3]),
    /// The closed form's terms.
    Closed(AxialTerms<T>),
}

#[derive(Clone, Copy)]
struct AxialTerms<T> {
    x: T,
    y: T,
    /// 1/ρ, 1/(1+ρ), 1/√(ζ₊² + (1+ρ)²) = α₊ and α₋.
    inv_rho: T,
    zp: T,
    zm: T,
    inv_dpr: T,
    inv1: T,
    inv0: T,
    k1: T,
    k0: T,
    gam: T,
}

impl<T: Real> Axial<T> {
    /// The moduli k₊, k₋, the p = γ² and the s = γ of the four integrals C(k₊, 1, 1, −1),
    /// C(k₊, γ², 1, γ), C(k₋, 1, 1, −1), C(k₋, γ², 1, γ) the closed form needs, as
    /// [`cel_pairs`] takes them (the values come back in that order).
    fn integrals(&self) -> Option<[[T; 2]; 3]> {
        let Axial::Closed(t) = self else { return None };
        let g2 = t.gam * t.gam;
        Some([[t.k1, t.k0], [g2, g2], [t.gam, t.gam]])
    }

    /// B / J_z from the integrals of [`Axial::integrals`] (unused for the series).
    fn field(&self, cels: &[T]) -> [T; 3] {
        match self {
            Axial::Series(b) => *b,
            Axial::Closed(t) => {
                let br = (cels[0] * t.inv1 - cels[2] * t.inv0) * FRAC_1_PI;
                let bz = (t.zp * cels[1] * t.inv1 - t.zm * cels[3] * t.inv0) * t.inv_dpr * FRAC_1_PI;
                let brr = br * t.inv_rho;
                [t.x * brr, t.y * brr, bz]
            }
        }
    }
}

/// B / J_x of a unit-radius solid cylinder of half-height `z0`, polarised along local x:
/// μ0 H / J plus 1 inside the magnet.
pub(crate) fn transverse<T: Real>(x: T, y: T, z: T, z0: f64) -> [T; 3] {
    transverse_switch(x, y, z, z0, AXIS_RHO_TRANSVERSE)
}

/// [`transverse`] with the axis-series switch at ρ/a = `axis_rho`.
fn transverse_switch<T: Real>(x: T, y: T, z: T, z0: f64, axis_rho: f64) -> [T; 3] {
    let r2 = x * x + y * y;
    let (zp, zm) = (z + z0, z - z0);
    let inside = if r2.re() < 1.0 && z.re().abs() < z0 { 1.0 } else { 0.0 };
    if r2.re() < axis_rho * axis_rho {
        let (zp2, zm2) = (zp * zp, zm * zm);
        let (spp, smm) = (zp2 + 1.0, zm2 + 1.0);
        let (sp, sm) = (spp.sqrt(), smm.sqrt());
        let (f1, f2) = (zp / sp, zm / sm);
        let t1 = f1 - f2;
        let t2 = (f1 / (spp * spp) - f2 / (smm * smm)) / 8.0;
        let (spp4, smm4) = (spp * spp * spp * spp, smm * smm * smm * smm);
        let t3 = ((-zp2 * 4.0 + 3.0) * f1 / spp4 - (-zm2 * 4.0 + 3.0) * f2 / smm4) / 64.0;
        let hx = -(t1 + (x * x * 9.0 + y * y * 3.0) * t2 + r2 * (x * x * 25.0 + y * y * 5.0) * t3) / 4.0;
        let hy = -(x * y) * (t2 * 6.0 + r2 * t3 * 20.0) / 4.0;
        let c1 = one_over(spp * sp) - one_over(smm * sm);
        let c3 = (-zp2 * 4.0 + 1.0) / (spp * spp * spp * sp) - (-zm2 * 4.0 + 1.0) / (smm * smm * smm * sm);
        let c5 =
            (zp2 * (zp2 * 8.0 - 12.0) + 1.0) / (spp4 * spp * sp) - (zm2 * (zm2 * 8.0 - 12.0) + 1.0) / (smm4 * smm * sm);
        let hz = -x * (c1 + r2 * c3 * (3.0 / 8.0) + r2 * r2 * c5 * (15.0 / 64.0)) / 4.0;
        return [hx + inside, hy, hz];
    }
    let r = r2.sqrt();
    let (rp, rm) = (r + 1.0, r - 1.0);
    let ap = (zp * zp + rm * rm).sqrt();
    let am = (zm * zm + rm * rm).sqrt();
    let (kp, ep) = (r * -4.0 / (ap * ap)).ellip_ke();
    let (km, em) = (r * -4.0 / (am * am)).ellip_ke();
    // Π terms; exactly on the side surface (ρ = 1) their 1/(ρ−1) weight meets Π → 0 and the
    // product is the one-sided limit 0 (H_ρ jumps there: surface charge M cos φ).
    let (pi_r, pi_phi) = if rm.re() == 0.0 {
        (T::cst(0.0), T::cst(0.0))
    } else {
        let n = r * -4.0 / (rm * rm);
        let pip = ellip_pi(n, r * -4.0 / (ap * ap));
        let pim = ellip_pi(n, r * -4.0 / (am * am));
        let d = zm / am * pim - zp / ap * pip;
        (d * rp * (r2 + 1.0) / rm, d * rp * rp)
    };
    let a_r = -(-zm * am * em + zp * ap * ep + zm / am * (zm * zm + 2.0) * km - zp / ap * (zp * zp + 2.0) * kp + pi_r)
        / (4.0 * PI);
    let a_phi = (zm * am * em - zp * ap * ep - zm / am * (zm * zm + r2 * 2.0 + 2.0) * km
        + zp / ap * (zp * zp + r2 * 2.0 + 2.0) * kp
        + pi_phi)
        / (4.0 * PI);
    let c_z = -(am * em - ap * ep - (zm * zm + r2 + 1.0) / am * km + (zp * zp + r2 + 1.0) / ap * kp) / (2.0 * PI);
    // H_ρ = cos φ a_r/ρ², H_φ = sin φ a_φ/ρ², H_z = cos φ c_z/ρ, with cos φ = x/ρ, sin φ = y/ρ.
    let r4 = r2 * r2;
    let hx = (x * x * a_r - y * y * a_phi) / r4;
    let hy = x * y * (a_r + a_phi) / r4;
    let hz = x * c_z / r2;
    [hx + inside, hy, hz]
}

fn one_over<T: Real>(x: T) -> T {
    T::cst(1.0) / x
}
