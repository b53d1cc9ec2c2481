//! Step-size control of the path followers (planar and 3D rod): the next load-path step
//! from the largest angle change Δ the last corrector made, which is about linear in the
//! step. Growing by 2 after an easy step that already moved 0.8 of the limit would only be
//! refused and halved again, so growth stops at 0.9 of the limit.

/// The fraction of the largest angle change per step that the control aims at.
const SAFETY: f64 = 0.9;

/// The step after an accepted one of size `ds` that changed an angle by at most `moved`
/// (limit `limit`): doubled when the corrector had it easy (`easy`), never beyond
/// `SAFETY · limit / moved` times itself (and not below half), capped at `max_step`.
pub(crate) fn grown(ds: f64, moved: f64, limit: f64, easy: bool, max_step: f64) -> f64 {
    let room = SAFETY * limit / moved.max(f64::MIN_POSITIVE);
    let growth: f64 = if easy { 2.0 } else { 1.0 };
    (ds * growth.min(room.max(0.5))).min(max_step)
}

/// The step after a refused one of size `ds`: a corrector that converged but moved an angle
/// by `moved` > `limit` says by how much (aim below the limit at once, between 0.1 and 0.5
/// of `ds`); any other refusal halves it (`moved` ≤ `limit`, e.g. 0 when it did not converge).
pub(crate) fn shrunk(ds: f64, moved: f64, limit: f64) -> f64 {
    let aim = if moved > limit { SAFETY * limit / moved } else { 0.5 };
    ds * aim.clamp(0.1, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_and_shrinking_follow_the_angle_change() {
        let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(near(grown(0.1, 0.01, 0.1, true, 1.0), 0.2));
        assert!(near(grown(0.1, 0.08, 0.1, true, 1.0), 0.1125));
        assert!(near(grown(0.1, 0.08, 0.1, false, 1.0), 0.1));
        assert!(near(grown(0.1, 0.0, 0.1, true, 0.15), 0.15));
        assert!(near(grown(0.1, 0.099, 0.1, false, 1.0), 0.1 * 0.9 / 0.99));
        assert!(near(shrunk(0.1, 0.0, 0.1), 0.05));
        assert!(near(shrunk(0.1, 0.2, 0.1), 0.045));
        assert!(near(shrunk(0.1, 5.0, 0.1), 0.01));
    }
}
