//! The paper's RMCR-versus-MCR comparison (§IV-D, Figs. 10–11) from two simulations.
//!
//! Besides the ranges of the sequences as run, the paper expands a workspace by turning
//! the robot's base 180° about its own axis (Fig. 11). In the plane that mirrors the robot
//! across its base axis: a tip angle a becomes 2·θ_base − a, a tip position is reflected
//! across the base line. The paper's RMCR range, −166° … 343°, is symmetric about ≈ 90°
//! (the base angle), which is what the union of a run with its mirror image looks like.

use super::Simulation;
use serde::Serialize;

/// A range of tip angles, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleRange {
    /// Smallest tip angle.
    pub min_deg: f64,
    /// Largest tip angle.
    pub max_deg: f64,
    /// max − min.
    pub range_deg: f64,
}

impl AngleRange {
    fn new(min_deg: f64, max_deg: f64) -> Self {
        AngleRange { min_deg, max_deg, range_deg: max_deg - min_deg }
    }

    /// This range joined with its mirror image about `base_deg` (a ↦ 2·base − a).
    pub fn with_mirror(self, base_deg: f64) -> Self {
        AngleRange::new(
            self.min_deg.min(2.0 * base_deg - self.max_deg),
            self.max_deg.max(2.0 * base_deg - self.min_deg),
        )
    }
}

/// (range_a − range_b) / range_b × 100, percent.
pub fn increase_percent(a: &AngleRange, b: &AngleRange) -> f64 {
    (a.range_deg - b.range_deg) / b.range_deg * 100.0
}

/// The comparison of a reprogrammable robot's run with a fixed-magnet robot's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Model used.
    pub model: String,
    /// RMCR tip-angle range along its sequence.
    pub rmcr: AngleRange,
    /// MCR tip-angle range along its sequence.
    pub mcr: AngleRange,
    /// Increase of the range, RMCR over MCR, percent (the paper's "+193 %").
    pub increase_percent: f64,
    /// The ranges joined with their mirror images (base turned 180° about its axis).
    pub rmcr_with_base_rotation: AngleRange,
    /// See `rmcr_with_base_rotation`.
    pub mcr_with_base_rotation: AngleRange,
    /// Increase of the joined ranges, percent.
    pub increase_with_base_rotation_percent: f64,
    /// Width and height of the tip positions' bounding box, RMCR, mm.
    pub rmcr_tip_spread_mm: [f64; 2],
    /// Same for the MCR.
    pub mcr_tip_spread_mm: [f64; 2],
}

impl Comparison {
    /// Compares two runs whose robots have their bases at `base_deg` (90° for the paper's).
    pub fn new(rmcr: &Simulation, mcr: &Simulation, base_deg: f64) -> Self {
        let range = |s: &Simulation| AngleRange::new(s.summary.tip_angle_min_deg, s.summary.tip_angle_max_deg);
        let (r, m) = (range(rmcr), range(mcr));
        let (rb, mb) = (r.with_mirror(base_deg), m.with_mirror(base_deg));
        Comparison {
            model: rmcr.summary.model.clone(),
            rmcr: r,
            mcr: m,
            increase_percent: increase_percent(&r, &m),
            rmcr_with_base_rotation: rb,
            mcr_with_base_rotation: mb,
            increase_with_base_rotation_percent: increase_percent(&rb, &mb),
            rmcr_tip_spread_mm: rmcr.summary.tip_spread_mm,
            mcr_tip_spread_mm: mcr.summary.tip_spread_mm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_ranges_give_its_increase_and_are_their_own_mirror() {
        let (r, m) = (AngleRange::new(-166.0, 343.0), AngleRange::new(0.0, 173.0));
        assert!((increase_percent(&r, &m) - 194.2).abs() < 0.1);
        // symmetric about ≈ 88.5°: mirroring about 88.5° changes nothing
        assert_eq!(r.with_mirror(88.5), r);
        let half = AngleRange::new(89.0, 358.0).with_mirror(90.0);
        assert_eq!((half.min_deg, half.max_deg), (-178.0, 358.0));
    }
}
