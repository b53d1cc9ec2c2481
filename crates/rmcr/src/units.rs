//! Physical constants and unit conversions between file units and SI.

/// Vacuum permeability μ0 in T·m/A (CODATA 2018: 1.25663706212e-6).
pub const MU0: f64 = 1.256_637_062_12e-6;

/// Standard gravity in m/s².
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// Millimetres to metres.
pub const MM: f64 = 1e-3;
/// Millitesla to tesla.
pub const MT: f64 = 1e-3;
/// Millinewtons to newtons.
pub const MN: f64 = 1e-3;
/// Megapascal to pascal.
pub const MPA: f64 = 1e6;
/// Grams to kilograms.
pub const GRAM: f64 = 1e-3;
/// N·mm (= mN·m) to N·m.
pub const N_MM: f64 = 1e-3;

/// Degrees to radians.
pub fn deg(angle_deg: f64) -> f64 {
    angle_deg.to_radians()
}
