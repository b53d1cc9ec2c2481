//! Test support (not a modelling API): a seeded, deterministic generator of random robots
//! and controls of the kind a stress run throws at the models, for property tests, stress
//! tests, convergence studies and fuzzing.
//!
//! Every case is a function of `(seed, index)` alone, so a failing case is reproduced from
//! its index without replaying the ones before it:
//!
//! ```
//! use rmcr::testkit::StressGenerator;
//!
//! let case = StressGenerator::case(7, 1234);
//! assert_eq!(case, StressGenerator::case(7, 1234));
//! assert!(case.robot.validate().is_ok());
//! ```
//!
//! The random numbers come from SplitMix64 written out here rather than from a crate, so
//! that case N stays case N whatever version of a random-number crate is in the lock file:
//! the generator's algorithm is part of the test data.

mod oracle;

pub use oracle::{Agreement, pcc_rod_agreement, rod_chord_bound_mm};

use crate::magnetics::UniformField;
use crate::models::Controls;
use crate::robot::{Base, Magnet, Material, Module, Part, Robot, Segment};
use crate::units::MM;
use nalgebra::Vector2;

/// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state advanced by a Weyl sequence and
/// scrambled; passes BigCrush, and one step of it also decorrelates nearby seeds.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Log-uniform in [a, b) (a, b > 0).
    pub fn log_uniform(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.unit()).exp()
    }

    /// Uniform integer in [lo, hi].
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// One random case: a robot, the uniform field to solve it in, and the controls (field and
/// the robot's own psi values, rad).
#[derive(Debug, Clone, PartialEq)]
pub struct RandomRobot {
    /// Index of the case in its generator.
    pub index: usize,
    /// The robot, with its random psi values set.
    pub robot: Robot,
    /// The field of the case.
    pub field: UniformField,
}

impl RandomRobot {
    /// The controls of the case: its in-plane field and every module's psi (rad).
    pub fn controls(&self) -> Controls {
        Controls::from_parts(
            nalgebra::Vector3::new(self.field.b.x, self.field.b.y, 0.0),
            self.robot.modules().map(|m| m.psi).collect(),
        )
    }

    /// Field magnitude, mT.
    pub fn field_mt(&self) -> f64 {
        self.field.b.norm() * 1e3
    }

    /// Field direction, degrees CCW from +x.
    pub fn field_deg(&self) -> f64 {
        self.field.b.y.atan2(self.field.b.x).to_degrees()
    }
}

/// The ranges of the stress run's random robots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressRanges {
    /// Number of flexible segments, inclusive.
    pub segments: (usize, usize),
    /// Number of modules, inclusive.
    pub modules: (usize, usize),
    /// Part length, mm (uniform).
    pub length_mm: (f64, f64),
    /// Young's modulus, MPa (log-uniform).
    pub youngs_modulus_mpa: (f64, f64),
    /// Segment outer diameter, mm (uniform).
    pub outer_diameter_mm: (f64, f64),
    /// Magnet moment, A·m² (log-uniform).
    pub moment_a_m2: (f64, f64),
    /// Field magnitude, mT (uniform).
    pub field_mt: (f64, f64),
    /// Half-width of the square the base lies in, mm.
    pub base_mm: f64,
}

impl Default for StressRanges {
    /// 1–6 segments, 0–4 modules, lengths 1–60 mm, E 0.01–10 MPa, outer diameters
    /// 0.5–5 mm, moments 10⁻⁴–0.1 A·m², fields 0–20 mT, base within ±50 mm.
    fn default() -> Self {
        StressRanges {
            segments: (1, 6),
            modules: (0, 4),
            length_mm: (1.0, 60.0),
            youngs_modulus_mpa: (0.01, 10.0),
            outer_diameter_mm: (0.5, 5.0),
            moment_a_m2: (1e-4, 0.1),
            field_mt: (0.0, 20.0),
            base_mm: 50.0,
        }
    }
}

/// The seeded generator of random robots (see the module docs).
#[derive(Debug, Clone)]
pub struct StressGenerator {
    seed: u64,
    next: usize,
    ranges: StressRanges,
}

impl StressGenerator {
    /// A generator of the default ranges; its first case has index 0.
    pub fn new(seed: u64) -> Self {
        StressGenerator { seed, next: 0, ranges: StressRanges::default() }
    }

    /// A generator of other ranges.
    pub fn with_ranges(mut self, ranges: StressRanges) -> Self {
        self.ranges = ranges;
        self
    }

    /// The next case.
    pub fn next_case(&mut self) -> RandomRobot {
        let c = Self::case_in(self.seed, self.next, &self.ranges);
        self.next += 1;
        c
    }

    /// Case `index` of seed `seed` in the default ranges.
    pub fn case(seed: u64, index: usize) -> RandomRobot {
        Self::case_in(seed, index, &StressRanges::default())
    }

    /// Case `index` of seed `seed` in `ranges`: 1–6 segments and 0–4 modules shuffled into
    /// any order (modules clamped at the base, side by side, at the tip), random
    /// geometry, stiffness, magnets, psi, base pose and field. Every module is at least as
    /// long as it is wide (the rod model's capsule rule).
    pub fn case_in(seed: u64, index: usize, ranges: &StressRanges) -> RandomRobot {
        let mut rng = SplitMix64::new(seed ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
        rng.next_u64();
        let n_seg = rng.int(ranges.segments.0, ranges.segments.1);
        let n_mod = rng.int(ranges.modules.0, ranges.modules.1);
        // kinds in random order (Fisher–Yates)
        let mut kinds: Vec<bool> = (0..n_seg + n_mod).map(|i| i < n_mod).collect();
        for i in (1..kinds.len()).rev() {
            kinds.swap(i, rng.int(0, i));
        }
        let (mut si, mut mi) = (0, 0);
        let parts = kinds
            .iter()
            .map(|&is_module| {
                let length = rng.uniform(ranges.length_mm.0, ranges.length_mm.1) * MM;
                if is_module {
                    mi += 1;
                    let diameter = rng.uniform(0.5, 8.0).min(length / MM) * MM;
                    Part::Module(Module {
                        name: format!("M{mi}"),
                        length,
                        diameter,
                        mass: rng.uniform(0.0, 2.0) * 1e-3,
                        reprogrammable: rng.chance(0.7),
                        psi: rng.uniform(-270.0, 270.0).to_radians(),
                        magnet: Magnet {
                            moment: rng.log_uniform(ranges.moment_a_m2.0, ranges.moment_a_m2.1),
                            geometry: None,
                        },
                        reprogramming_axis: None,
                        psi_range: None,
                    })
                } else {
                    si += 1;
                    let outer = rng.uniform(ranges.outer_diameter_mm.0, ranges.outer_diameter_mm.1) * MM;
                    let inner = if rng.chance(0.5) { 0.0 } else { rng.uniform(0.0, 0.8) * outer };
                    let e = rng.log_uniform(ranges.youngs_modulus_mpa.0, ranges.youngs_modulus_mpa.1) * 1e6;
                    Part::Segment(Segment {
                        name: format!("S{si}"),
                        length,
                        outer_diameter: outer,
                        inner_diameter: inner,
                        material: Material {
                            name: "inline".into(),
                            youngs_modulus: e,
                            density: 1070.0,
                            poisson_ratio: None,
                        },
                        magnetization: None,
                    })
                }
            })
            .collect();
        let base = Base {
            position: Vector2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)) * ranges.base_mm * MM,
            angle: rng.uniform(-180.0, 180.0).to_radians(),
            orientation: None,
        };
        let field =
            UniformField::from_mt_deg(rng.uniform(ranges.field_mt.0, ranges.field_mt.1), rng.uniform(-180.0, 180.0));
        let robot = Robot { name: format!("rand-{index}"), base, parts, loads: Vec::new() };
        RandomRobot { index, robot, field }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_are_deterministic_valid_and_cover_the_ranges() {
        let mut g = StressGenerator::new(3);
        let cases: Vec<RandomRobot> = (0..2000).map(|_| g.next_case()).collect();
        assert_eq!(cases[1234], StressGenerator::case(3, 1234));
        assert_ne!(cases[0].robot, StressGenerator::case(4, 0).robot);
        let mut seen = [false; 6];
        for c in &cases {
            c.robot.validate().unwrap();
            let segs = c.robot.segments().count();
            let mods = c.robot.modules().count();
            assert!((1..=6).contains(&segs) && mods <= 4);
            assert!(c.field_mt() <= 20.0);
            for m in c.robot.modules() {
                assert!(m.diameter <= m.length && (1e-4..0.1).contains(&m.magnet.moment));
            }
            let kinds: Vec<bool> = c.robot.parts.iter().map(|p| matches!(p, Part::Module(_))).collect();
            seen[0] |= kinds.first() == Some(&true); // clamped base module
            seen[1] |= kinds.last() == Some(&true); // tip module
            seen[2] |= kinds.windows(2).any(|w| w[0] && w[1]); // adjacent modules
            seen[3] |= mods == 0;
            seen[4] |= c.field_mt() > 18.0;
            seen[5] |= segs == 6 && mods == 4;
        }
        assert!(seen.iter().all(|s| *s), "{seen:?}");
    }

    #[test]
    fn splitmix_matches_its_reference_values() {
        // first outputs of SplitMix64 seeded with 1234567 (the reference implementation's)
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }
}
