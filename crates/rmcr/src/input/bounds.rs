//! The documented physical bounds of every number rmcr reads, and the work limits of its
//! commands (docs/robot-file.md, docs/scenarios.md, docs/cli.md list them).
//!
//! A bound is wide enough for any robot, magnet or coil that can be built, and narrow
//! enough that nothing downstream overflows, loses its precision or runs for hours: an
//! angle of 1e308° has no meaning (reducing it mod 360° leaves no significant digit), a
//! length of 1e-300 mm is not a part, and a field of 1 MT is not a laboratory.

use crate::error::Readable;

/// An interval a number must lie in: `min ≤ x ≤ max` (or `min < x ≤ max`), in `unit`.
/// NaN and infinities are never inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Lower end.
    pub min: f64,
    /// Whether the lower end itself is excluded (`min < x`).
    pub min_exclusive: bool,
    /// Upper end (included).
    pub max: f64,
    /// Unit as written after a number (`mm`, `°`, `mT`, or empty).
    pub unit: &'static str,
}

impl Bound {
    /// `min ≤ x ≤ max`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Bound {
        Bound { min, min_exclusive: false, max, unit }
    }

    /// `min < x ≤ max`.
    pub const fn above(min: f64, max: f64, unit: &'static str) -> Bound {
        Bound { min, min_exclusive: true, max, unit }
    }

    /// `|x| ≤ max`.
    pub const fn symmetric(max: f64, unit: &'static str) -> Bound {
        Bound { min: -max, min_exclusive: false, max, unit }
    }

    /// The same bound with another upper end (a bound that depends on another value).
    pub const fn with_max(self, max: f64) -> Bound {
        Bound { max, ..self }
    }

    /// The same bound without its lower end (`min < x`).
    pub const fn with_min_exclusive(self) -> Bound {
        Bound { min_exclusive: true, ..self }
    }

    /// Whether `x` is finite and inside.
    pub fn contains(&self, x: f64) -> bool {
        let low = if self.min_exclusive { x > self.min } else { x >= self.min };
        x.is_finite() && low && x <= self.max
    }

    /// `x` with its unit: `3600°`, `10000 mm`.
    pub fn with_unit(&self, x: f64) -> String {
        match self.unit {
            "" => format!("{}", Readable(x)),
            "°" => format!("{}°", Readable(x)),
            u => format!("{} {u}", Readable(x)),
        }
    }

    /// The bound in words, for `what`: `|angle| ≤ 3600°`, `0 < length ≤ 10000 mm`.
    pub fn describe(&self, what: &str) -> String {
        if self.min == -self.max && !self.min_exclusive {
            return format!("|{what}| ≤ {}", self.with_unit(self.max));
        }
        let op = if self.min_exclusive { "<" } else { "≤" };
        format!("{} {op} {what} ≤ {}", Readable(self.min), self.with_unit(self.max))
    }

    /// `x` when inside, else the message `X is out of range: expected BOUND` (or `NaN is not
    /// a finite number: …`).
    pub fn check(&self, what: &str, x: f64) -> Result<f64, String> {
        if self.contains(x) {
            Ok(x)
        } else if !x.is_finite() {
            Err(format!("{} is not a finite number: expected {}", Readable(x), self.describe(what)))
        } else {
            Err(format!("{} is out of range: expected {}", Readable(x), self.describe(what)))
        }
    }
}

// ---- angles -------------------------------------------------------------------------------

/// Every angle (psi, field directions, base angle, magnetisation angles), degrees: ten
/// turns either way. Larger angles have no meaning for a quasi-static ramp and lose their
/// precision when reduced.
pub const ANGLE_DEG: Bound = Bound::symmetric(3600.0, "°");

// ---- robot files --------------------------------------------------------------------------

/// Length of one part (segment or module), mm: 10 µm to 10 m.
pub const PART_LENGTH_MM: Bound = Bound::closed(0.01, 10_000.0, "mm");
/// The robot's total length, mm.
pub const ROBOT_LENGTH_MM: Bound = Bound::closed(0.01, 10_000.0, "mm");
/// Most parts in one robot (segments and modules together).
pub const MAX_PARTS: usize = 1000;
/// Most dead loads in one robot.
pub const MAX_LOADS: usize = 1000;
/// Diameters of segments, module bodies and magnets, mm: 1 µm to 1 m.
pub const DIAMETER_MM: Bound = Bound::closed(0.001, 1000.0, "mm");
/// Magnet height, mm.
pub const MAGNET_HEIGHT_MM: Bound = Bound::closed(0.001, 1000.0, "mm");
/// Coordinates of positions (robot base, sources, moves, offsets), mm: 100 m either way.
pub const POSITION_MM: Bound = Bound::symmetric(1e5, "mm");
/// Young's modulus, MPa: 100 Pa (soft gels) to 1 TPa (diamond is 1.2 TPa).
pub const YOUNGS_MODULUS_MPA: Bound = Bound::closed(1e-4, 1e6, "MPa");
/// Density, kg/m³ (osmium, the densest element, is 22 590).
pub const DENSITY_KG_M3: Bound = Bound::above(0.0, 25_000.0, "kg/m³");
/// Module mass, g.
pub const MASS_G: Bound = Bound::closed(0.0, 10_000.0, "g");
/// Remanence of a module's magnet, T (NdFeB 1.2–1.45; no material reaches 3 T).
pub const REMANENCE_T: Bound = Bound::above(0.0, 3.0, "T");
/// Dipole moment of a module's magnet, A·m² (the paper's ring: 0.021).
pub const MOMENT_A_M2: Bound = Bound::closed(0.0, 1000.0, "A·m²");
/// Magnetisation of a hard-magnetic segment, kA/m: at most 3 T/μ0 ≈ 2387 kA/m (NdFeB
/// powder composites reach about 100).
pub const MAGNETIZATION_KA_PER_M: Bound = Bound::closed(0.0, 2400.0, "kA/m");
/// Each component of a dead load's force, mN (1 kN).
pub const FORCE_MN: Bound = Bound::symmetric(1e6, "mN");
/// A dead load's moment, mN·mm (1 N·m).
pub const LOAD_MOMENT_MN_MM: Bound = Bound::symmetric(1e6, "mN·mm");

// ---- fields, scenarios --------------------------------------------------------------------

/// Field magnitudes, mT: up to 100 T, beyond any laboratory magnet (the models' limit).
pub const FIELD_MT: Bound = Bound::closed(0.0, 1e5, "mT");
/// Angle increment of a scenario, degrees.
pub const RESOLUTION_DEG: Bound = Bound::closed(0.001, 90.0, "°");
/// Field-magnitude increment of a scenario, mT.
pub const RESOLUTION_MT: Bound = Bound::closed(1e-4, 1e5, "mT");
/// Displacement increment of a scenario's `move` steps, mm.
pub const RESOLUTION_MM: Bound = Bound::closed(1e-4, 1e5, "mm");
/// Most steps in one scenario.
pub const MAX_STEPS: usize = 10_000;
/// Most quasi-static increments (equilibria followed) in one scenario, summed over its
/// steps and the initial ramp: at the rod model's ~0.1 ms per increment, about ten seconds.
pub const MAX_INCREMENTS: f64 = 100_000.0;
/// Most MRM time steps (5 ms each) over all heat steps of a scenario: 5000 s of heating
/// and cooling.
pub const MAX_HEAT_TIME_STEPS: f64 = 1e6;
/// Heating current of an SMA spring, mA.
pub const HEAT_CURRENT_MA: Bound = Bound::closed(0.0, 2000.0, "mA");
/// Duration of one heating (or cooling) phase, s.
pub const DURATION_S: Bound = Bound::above(0.0, 3600.0, "s");
/// Cooling time after a heating, s.
pub const COOL_S: Bound = Bound::closed(0.0, 3600.0, "s");

// ---- sources files ------------------------------------------------------------------------

/// Most sources in one sources file.
pub const MAX_SOURCES: usize = 1000;
/// Coil and loop radii, mm.
pub const COIL_RADIUS_MM: Bound = Bound::closed(0.001, 1e5, "mm");
/// Coil currents, A (each pair of a coil system, each loop).
pub const COIL_CURRENT_A: Bound = Bound::symmetric(1e5, "A");
/// A coil pair's current limit, A.
pub const MAX_CURRENT_A: Bound = Bound::above(0.0, 1e5, "A");
/// Turns of a coil.
pub const TURNS: Bound = Bound::closed(1.0, 1e7, "");
/// |J| of a permanent-magnet source, T.
pub const POLARIZATION_T: Bound = Bound::closed(0.0, 3.0, "T");
/// |m| of a point-dipole source, A·m² (a 20 cm NdFeB cube is about 9000).
pub const SOURCE_MOMENT_A_M2: Bound = Bound::closed(0.0, 1e4, "A·m²");

// ---- mechanism files and flags ------------------------------------------------------------

/// Forces of springs and stages (preloads, SMAS forces), mN: 10 N, far beyond what a
/// 0.1 mm NiTi wire (about 0.5 N) or any MRM-sized spring carries.
pub const SPRING_FORCE_MN: Bound = Bound::above(0.0, 10_000.0, "mN");
/// Spring stiffness, mN/mm.
pub const STIFFNESS_MN_PER_MM: Bound = Bound::above(0.0, 1e5, "mN/mm");
/// Small mechanism lengths (lever arms, pin radii, hook allowances, room), mm.
pub const MECHANISM_LENGTH_MM: Bound = Bound::above(0.0, 1000.0, "mm");
/// Wire diameters, mm.
pub const WIRE_DIAMETER_MM: Bound = Bound::above(0.0, 10.0, "mm");
/// Coefficients of friction.
pub const FRICTION: Bound = Bound::closed(0.0, 10.0, "");
/// Temperatures, °C.
pub const TEMPERATURE_C: Bound = Bound::closed(-100.0, 300.0, "°C");
/// Most MRM time steps of one `rmcr mrm simulate` run.
pub const MAX_MRM_TIME_STEPS: f64 = 1e6;
/// Most springs one design scan evaluates (wire diameters × outer diameters × turns).
pub const MAX_DESIGN_POINTS: f64 = 1e6;

// ---- command-line sweeps ------------------------------------------------------------------

/// Most grid points of one robot's `rmcr workspace` sweep (the default 15° grid of the paper
/// robot has 13 824).
pub const MAX_SWEEP_POINTS: f64 = 100_000.0;
/// Cell size of the reachable-area estimate, mm.
pub const CELL_MM: Bound = Bound::closed(0.001, 1000.0, "mm");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_describe_themselves_and_refuse_non_finite_values() {
        assert_eq!(ANGLE_DEG.describe("psi"), "|psi| ≤ 3600°");
        assert_eq!(PART_LENGTH_MM.describe("length"), "0.01 ≤ length ≤ 10000 mm");
        assert_eq!(DURATION_S.describe("t"), "0 < t ≤ 3600 s");
        assert!(DURATION_S.contains(3600.0) && !DURATION_S.contains(0.0));
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1e308] {
            assert!(!ANGLE_DEG.contains(x), "{x}");
        }
        let e = PART_LENGTH_MM.check("length", 1e308).unwrap_err();
        assert_eq!(e, "1e308 is out of range: expected 0.01 ≤ length ≤ 10000 mm");
        assert_eq!(PART_LENGTH_MM.check("length", 12.0), Ok(12.0));
    }

    #[test]
    fn the_field_bound_is_the_models_limit() {
        assert_eq!(FIELD_MT.max, crate::magnetics::MAX_FIELD_T * 1e3);
    }
}
