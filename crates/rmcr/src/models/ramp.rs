//! The ramp from the straight robot, and the increments every path of controls is cut into.
//!
//! **One ramp.** An equilibrium is path dependent, so "the equilibrium at these controls"
//! means the one reached from the unloaded straight robot by raising the field and every
//! other load (dead loads, gravity, interaction, sources: the [load
//! factor](Controls::load_factor)) together from zero, at the target psi
//! ([`ramp_from_straight`], [`solve`]). The ramp is one path, the load factor from 0 to 1,
//! followed by the model's own adaptive continuation (its steps are sized by how the state
//! changes, and folds, snaps and contact changes are located on it): cutting it into fixed
//! field increments beforehand would change only the cost. `rmcr solve`, workspace sweeps, a
//! scenario's frame 0 and [`Follower::ramp_to`](super::Follower::ramp_to) all take this ramp
//! (with non-uniform field sources a scenario's frame 0 cuts it by the sources' largest field
//! at a module, see `scenario::simulate`).
//!
//! **One increment rule.** A path between two controls is linear in the field magnitude,
//! in the field's direction angle and in every psi ([`Setpoint::lerp`]); it is cut into
//! n = max(1, ⌈|Δangle|/res⌉, ⌈|Δ|B||/res_B⌉, maxᵢ ⌈|Δψᵢ|/res⌉) equal increments
//! ([`Setpoint::increments`]), each followed by the model's own continuation. Scenarios and
//! the [`Follower`](super::Follower) step this way.

use super::{Controls, Equilibrium, Event, PathModel};
use crate::units::MT;
use crate::{Error, Result};
use nalgebra::Vector3;

/// Largest increments of a path of controls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    angle: f64,
    field: f64,
}

impl Default for Resolution {
    /// 1° of field direction or psi, 0.1 mT of field magnitude (a scenario's defaults).
    fn default() -> Self {
        Resolution { angle: 1f64.to_radians(), field: 0.1 * MT }
    }
}

impl Resolution {
    /// Increments of at most `angle` rad (0 < angle ≤ π/2) in field direction and psi, and
    /// `field` T (> 0) in field magnitude.
    pub fn new(angle: f64, field: f64) -> Result<Self> {
        if !(angle > 0.0 && angle <= std::f64::consts::FRAC_PI_2) {
            return Err(Error::out_of_range("angle resolution (rad)", angle, "0 < resolution ≤ π/2"));
        }
        if !(field > 0.0 && field.is_finite()) {
            return Err(Error::out_of_range("field resolution (T)", field, "a finite increment > 0"));
        }
        Ok(Resolution { angle, field })
    }

    /// [`Resolution::new`] in degrees and millitesla.
    pub fn from_deg_mt(angle_deg: f64, field_mt: f64) -> Result<Self> {
        Self::new(angle_deg.to_radians(), field_mt * MT)
    }

    /// Largest angle increment, rad.
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// Largest field-magnitude increment, T.
    pub fn field(&self) -> f64 {
        self.field
    }
}

/// Controls in the coordinates paths are linear in: field magnitude, field direction as an
/// angle in the plane the field turns in, psi, load factor.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Setpoint {
    /// Field magnitude, T.
    pub magnitude: f64,
    /// Field direction, rad, from `plane[0]` toward `plane[1]`; unwrapped (a path from 90°
    /// to 450° is a full turn).
    pub angle: f64,
    /// Body-frame psi per module, rad.
    pub psi: Vec<f64>,
    /// Load factor ([`Controls::load_factor`]).
    pub load_factor: f64,
    /// Orthonormal vectors spanning the plane the field turns in; (x, y) for planar fields.
    #[serde(with = "plane_serde")]
    pub plane: [Vector3<f64>; 2],
}

impl Setpoint {
    /// A field of `magnitude` (T) at `angle` (rad CCW from +x) in the x–y plane, full loads.
    pub fn planar(magnitude: f64, angle: f64, psi: Vec<f64>) -> Setpoint {
        Setpoint { magnitude, angle, psi, load_factor: 1.0, plane: [Vector3::x(), Vector3::y()] }
    }

    /// The setpoint of `c`: its field's direction in the x–y plane when it has no z
    /// component, else in the plane of its direction and z.
    pub fn of(c: &Controls) -> Setpoint {
        let m = c.b.norm();
        let (angle, plane) = if c.b.z == 0.0 || m == 0.0 {
            (c.b.y.atan2(c.b.x), [Vector3::x(), Vector3::y()])
        } else {
            (0.0, [c.b / m, perpendicular(&(c.b / m))])
        };
        Setpoint { magnitude: m, angle, psi: c.psi.clone(), load_factor: c.load_factor, plane }
    }

    /// The controls: B = |B| (e₁ cos a + e₂ sin a).
    pub fn controls(&self) -> Controls {
        let (s, c) = self.angle.sin_cos();
        let b = (self.plane[0] * c + self.plane[1] * s) * self.magnitude;
        let mut controls = Controls::from_parts(b, self.psi.clone());
        controls.load_factor = self.load_factor;
        controls
    }

    /// The setpoint a fraction `s` of the way to `to` (in this setpoint's plane): exactly
    /// `self` at 0 and `to` at 1, so a path's end is the next path's start bit for bit.
    pub fn lerp(&self, to: &Setpoint, s: f64) -> Setpoint {
        // A control that does not change stays exactly where it is.
        let mix = |a: f64, b: f64| if a == b { a } else { a * (1.0 - s) + b * s };
        Setpoint {
            magnitude: mix(self.magnitude, to.magnitude),
            angle: mix(self.angle, to.angle),
            psi: self.psi.iter().zip(&to.psi).map(|(a, b)| mix(*a, *b)).collect(),
            load_factor: mix(self.load_factor, to.load_factor),
            plane: self.plane,
        }
    }

    /// Number of equal increments from `self` to `to` so that none exceeds `res`: at least 1.
    pub fn increments(&self, to: &Setpoint, res: &Resolution) -> usize {
        let steps = |d: f64, r: f64| (d.abs() / r).ceil();
        let mut n = steps(to.angle - self.angle, res.angle).max(steps(to.magnitude - self.magnitude, res.field));
        for (a, b) in self.psi.iter().zip(&to.psi) {
            n = n.max(steps(b - a, res.angle));
        }
        if n.is_finite() { (n as usize).max(1) } else { 1 }
    }

    /// The pair (start, end) of the shortest move from `self` to the controls `to`: the field
    /// turns by at most 180° (counter-clockwise at exactly 180°) in the plane through both
    /// directions, keeping `self`'s unwrapped angle when that plane is `self`'s; a field that
    /// vanishes at either end keeps the other end's direction.
    pub fn toward(&self, to: &Controls) -> (Setpoint, Setpoint) {
        let m1 = to.b.norm();
        let mut end = Setpoint { magnitude: m1, psi: to.psi.clone(), load_factor: to.load_factor, ..self.clone() };
        if m1 == 0.0 {
            return (self.clone(), end);
        }
        let d1 = to.b / m1;
        let [e1, e2] = self.plane;
        let normal = e1.cross(&e2);
        if self.magnitude == 0.0 {
            let mut start = Setpoint::of(to);
            start.magnitude = 0.0;
            start.psi.clone_from(&self.psi);
            start.load_factor = self.load_factor;
            end.angle = start.angle;
            end.plane = start.plane;
            return (start, end);
        }
        if d1.dot(&normal).abs() <= 1e-12 {
            let a = d1.dot(&e2).atan2(d1.dot(&e1));
            end.angle = self.angle + wrap(a - self.angle);
            return (self.clone(), end);
        }
        // Out of the present plane: turn in the plane of the two directions.
        let (s, c) = self.angle.sin_cos();
        let d0 = e1 * c + e2 * s;
        let e2 = (d1 - d0 * d0.dot(&d1)).normalize();
        let start = Setpoint { angle: 0.0, plane: [d0, e2], ..self.clone() };
        end.plane = start.plane;
        end.angle = d1.dot(&e2).atan2(d1.dot(&d0));
        (start, end)
    }
}

/// A setpoint's plane as two arrays of three numbers.
mod plane_serde {
    use nalgebra::Vector3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(plane: &[Vector3<f64>; 2], s: S) -> Result<S::Ok, S::Error> {
        let a = |v: &Vector3<f64>| [v.x, v.y, v.z];
        [a(&plane[0]), a(&plane[1])].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[Vector3<f64>; 2], D::Error> {
        let [a, b] = <[[f64; 3]; 2]>::deserialize(d)?;
        Ok([Vector3::from(a), Vector3::from(b)])
    }
}

/// A unit vector normal to the unit vector `d`.
fn perpendicular(d: &Vector3<f64>) -> Vector3<f64> {
    let pick = if d.z.abs() < 0.9 { Vector3::z() } else { Vector3::x() };
    (pick - d * d.dot(&pick)).normalize()
}

/// `a` wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI { w - std::f64::consts::TAU } else { w }
}

/// The load fraction at `s` ∈ [0, 1] of increment `k` (from 0) of `n`: (k + s)/n, which is
/// exactly 1 at the ramp's end and the same number at the end of one increment and the
/// start of the next.
pub fn ramp_fraction(k: usize, n: usize, s: f64) -> f64 {
    (k as f64 + s) / n as f64
}

/// The equilibrium at `controls` reached from the straight robot (see the module docs), with
/// the events met on the ramp (their `at` is the load fraction).
pub fn ramp_from_straight<M: PathModel + ?Sized>(model: &M, controls: &Controls) -> Result<(M::State, Vec<Event>)> {
    controls.check(controls.psi.len())?;
    model.follow(&model.straight(), &|s| controls.scaled(s))
}

/// The report of the equilibrium at `controls` reached from the straight robot
/// ([`ramp_from_straight`]), with the ramp's events: what `rmcr solve` prints.
pub fn solve<M: PathModel + ?Sized>(model: &M, controls: &Controls) -> Result<Equilibrium> {
    let (state, events) = ramp_from_straight(model, controls)?;
    let mut eq = model.report(&state, controls)?;
    eq.events = events;
    Ok(eq)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increments_take_the_largest_change() {
        let res = Resolution::default();
        let a = Setpoint::planar(4e-3, 0.5, vec![0.0, 0.0]);
        let mut b = a.clone();
        b.psi[1] = (-225f64).to_radians();
        assert_eq!(a.increments(&b, &res), 225);
        b.magnitude = 8e-3;
        assert_eq!(a.increments(&b, &res), 225);
        b.magnitude = 40e-3;
        assert_eq!(a.increments(&b, &res), 360);
        assert_eq!(a.increments(&a, &res), 1);
        assert!(Resolution::new(0.0, 1e-4).is_err() && Resolution::new(0.1, -1.0).is_err());
    }

    #[test]
    fn lerp_ends_exactly_and_controls_match_the_planar_field() {
        let a = Setpoint::planar(4e-3, 90f64.to_radians(), vec![0.0, 0.3]);
        let b = Setpoint::planar(2e-3, -30f64.to_radians(), vec![0.1, -1.0]);
        assert_eq!(a.lerp(&b, 0.0), a);
        assert_eq!(a.lerp(&b, 1.0), b);
        let c = b.controls();
        assert_eq!(c.b, super::super::controls::planar_field(2e-3, -30f64.to_radians()));
        assert_eq!(c.b.z, 0.0);
    }

    #[test]
    fn toward_takes_the_short_way_and_keeps_the_unwrapped_angle() {
        let psi = vec![0.0];
        let from = Setpoint::planar(4e-3, 350f64.to_radians(), psi.clone());
        let to = Controls::from_parts(super::super::controls::planar_field(4e-3, 10f64.to_radians()), psi.clone());
        let (s, e) = from.toward(&to);
        assert_eq!(s, from);
        assert!((e.angle.to_degrees() - 370.0).abs() < 1e-9, "{}", e.angle.to_degrees());
        assert!((e.controls().b - to.b).norm() < 1e-15 * 4e-3);
        // out of plane: a great-circle turn of 90° from +y to +z
        let from = Setpoint::planar(4e-3, 90f64.to_radians(), psi.clone());
        let up = Controls::from_parts(Vector3::new(0.0, 0.0, 4e-3), psi.clone());
        let (s, e) = from.toward(&up);
        assert!((s.controls().b - from.controls().b).norm() < 1e-15 * 4e-3);
        assert!((e.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((e.controls().b - up.b).norm() < 1e-15 * 4e-3);
        let mid = s.lerp(&e, 0.5).controls().b;
        assert!((mid.norm() - 4e-3).abs() < 1e-15 * 4e-3 && (mid.y - mid.z).abs() < 1e-15 * 4e-3);
        // from zero field: no turn, the new direction at once
        let zero = Setpoint::planar(0.0, 0.0, psi.clone());
        let (s, e) = zero.toward(&up);
        assert_eq!(s.angle, e.angle);
        assert_eq!(s.magnitude, 0.0);
        assert!((e.controls().b - up.b).norm() < 1e-15 * 4e-3);
    }

    #[test]
    fn ramp_fractions_join_and_end_at_one() {
        for n in [1, 3, 40, 997] {
            for k in 0..n - 1 {
                assert_eq!(ramp_fraction(k, n, 1.0), ramp_fraction(k + 1, n, 0.0));
            }
            assert_eq!(ramp_fraction(n - 1, n, 1.0), 1.0);
        }
    }
}
