//! What every fuzz target runs on one input, shared with the replay test
//! (`crates/rmcr/tests/fuzz_replay.rs`, which includes this file): a loader, then the
//! invariants of what it returned. A loader may refuse any input with an error; it must
//! never panic, hang, or return something that breaks its own bounds.

#![allow(dead_code)]

use rmcr::input::bounds;
use rmcr::magnetics::{FieldSource, SourceSet};
use rmcr::mechanism::fit::{self, FitModel};
use rmcr::mechanism::mrm::CurrentProfile;
use rmcr::mechanism::{MrmActuator, design, params_file};
use rmcr::models::pcc::{PccModel, PccOptions};
use rmcr::models::rod::{RodModel, RodOptions};
use rmcr::robot::{Part, file as robot_file};
use rmcr::scenario::file as scenario_file;

/// An error says something; an input error names its file.
fn located(e: &rmcr::Error) {
    assert!(!e.to_string().is_empty());
    if let rmcr::Error::Input { file, .. } = e {
        assert!(!file.is_empty(), "error names no file: {e}");
    }
}

/// A robot file: a parsed robot passes [`rmcr::robot::Robot::validate`], its numbers are
/// inside their bounds, and both models can be built from it (or refuse it with an error).
pub fn robot_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match robot_file::from_toml_str(text, "fuzz.toml") {
        Err(e) => located(&e),
        Ok(robot) => {
            robot.validate().expect("a parsed robot is valid");
            assert!(robot.parts.len() <= bounds::MAX_PARTS);
            for p in &robot.parts {
                assert!(bounds::PART_LENGTH_MM.contains(p.length() * 1e3));
                if let Part::Module(m) = p {
                    assert!(m.diameter <= m.length && bounds::MOMENT_A_M2.contains(m.magnet.moment));
                    assert!(bounds::ANGLE_DEG.contains(m.psi.to_degrees()));
                }
            }
            let _ = PccModel::new(&robot, PccOptions::default());
            let _ = RodModel::new(&robot, RodOptions::default());
        }
    }
}

/// A scenario file (robots and sources by built-in name or path relative to the working
/// directory): a parsed scenario's work is within the documented limit.
pub fn scenario_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match scenario_file::from_toml_str(text, "fuzz.toml", None) {
        Err(e) => located(&e),
        Ok(s) => {
            assert!(!s.steps.is_empty() && s.steps.len() <= bounds::MAX_STEPS);
            assert!(scenario_file::work::estimate(&s).increments() <= bounds::MAX_INCREMENTS);
            assert!(s.resolution > 0.0 && s.resolution_magnitude > 0.0 && s.resolution_length > 0.0);
        }
    }
}

/// A sources file: the field of a parsed set can be sampled without a panic, and is
/// finite away from the sources.
pub fn sources_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match SourceSet::from_toml_str(text, "fuzz.toml") {
        Err(e) => located(&e),
        Ok(set) => {
            assert!(!set.sources.is_empty() && set.sources.len() <= bounds::MAX_SOURCES);
            assert_eq!(set.labels.len(), set.sources.len());
            let _ = set.sample(&nalgebra::Vector3::new(0.0123, -0.0456, 0.0789));
            let far = set.field(&nalgebra::Vector3::new(1e4, 2e4, 3e4));
            assert!(far.iter().all(|b| b.is_finite()), "field 37 km away: {far:?}");
        }
    }
}

/// A design configuration: a parsed one validates and its scan is within the limit.
pub fn design_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match design::config_from_toml_str(text, "fuzz.toml") {
        Err(e) => located(&e),
        Ok(cfg) => {
            cfg.validate().expect("a parsed design configuration is valid");
            let points = cfg.wire_diameters.len() * cfg.outer_diameter.steps * cfg.turns.steps;
            assert!(points as f64 <= bounds::MAX_DESIGN_POINTS);
            let _ = design::evaluate(&cfg, cfg.wire_diameters[0], cfg.outer_diameter.min, cfg.turns.min);
        }
    }
}

/// An MRM parameter file: parsed parameters make an actuator.
pub fn mrm_params_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match params_file::mrm_params_from_toml_str(text, "fuzz.toml") {
        Err(e) => located(&e),
        Ok(p) => {
            p.validate().expect("parsed parameters are valid");
            MrmActuator::new(p).expect("valid parameters make an actuator");
        }
    }
}

/// A fit CSV: every fit of parsed data is finite or an error.
pub fn fit_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for positive in [false, true] {
        match fit::read_xy_csv(text, "fuzz.csv", None, None, positive) {
            Err(e) => located(&e),
            Ok(d) => {
                assert_eq!(d.x.len(), d.y.len());
                let models: &[FitModel] =
                    if positive { &[FitModel::Inverse, FitModel::Power] } else { &[FitModel::Linear] };
                for m in models {
                    if let Ok(r) = fit::fit(*m, &d.x, &d.y) {
                        assert!(r.sse.is_finite() && r.r_squared.is_finite() && r.rmse.is_finite());
                        for p in &r.parameters {
                            assert!(p.value.is_finite() && p.ci95_low.is_finite() && p.ci95_high.is_finite());
                        }
                    }
                }
            }
        }
    }
}

/// A heating-profile CSV (and the same text as a `MA:S,…` spec): segments inside bounds.
pub fn current_profile(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for p in [CurrentProfile::from_csv(text, "fuzz.csv"), CurrentProfile::parse_spec(text)].into_iter().flatten() {
        for &(i, t) in &p.segments {
            assert!((0.0..=2.0).contains(&i) && bounds::DURATION_S.contains(t));
        }
        assert!(p.duration().is_finite());
    }
}

/// A fuzz target: takes the raw input, panics on a broken invariant.
pub type Target = fn(&[u8]);

/// Every target by name, for the replay test.
pub const TARGETS: &[(&str, Target)] = &[
    ("robot_file", robot_file),
    ("scenario_file", scenario_file),
    ("sources_file", sources_file),
    ("design_file", design_file),
    ("mrm_params_file", mrm_params_file),
    ("fit_csv", fit_csv),
    ("current_profile", current_profile),
];
