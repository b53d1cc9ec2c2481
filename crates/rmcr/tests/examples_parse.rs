//! Every file of `examples/` parses with its loader. The built-ins are these files
//! compiled in (`rmcr::input::builtin`), so a built-in and its example file are one text.

use rmcr::calibration::CalibrationData;
use rmcr::input::builtin;
use rmcr::magnetics::SourceSet;
use rmcr::mechanism::mrm::CurrentProfile;
use rmcr::mechanism::{design, fit, params_file};
use rmcr::robot::{Robot, file as robot_file};
use rmcr::scenario::{Scenario, file as scenario_file};
use std::path::{Path, PathBuf};

fn examples(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    out.sort();
    assert!(!out.is_empty(), "{}", dir.display());
    out
}

fn text(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn every_example_file_parses() {
    for p in examples("robots") {
        robot_file::from_path(&p).unwrap_or_else(|e| panic!("{e}")).validate().unwrap();
    }
    for p in examples("scenarios") {
        scenario_file::from_path(&p).unwrap_or_else(|e| panic!("{e}"));
    }
    for p in examples("sources") {
        SourceSet::from_path(&p).unwrap_or_else(|e| panic!("{e}"));
    }
    for p in examples("mechanism") {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        match name.as_str() {
            "design.toml" => drop(design::config_from_path(&p).unwrap_or_else(|e| panic!("{e}"))),
            "mrm.toml" => drop(params_file::mrm_params_from_path(&p).unwrap_or_else(|e| panic!("{e}"))),
            "heat_profile.csv" => drop(CurrentProfile::from_csv(&text(&p), &name).unwrap_or_else(|e| panic!("{e}"))),
            other => panic!("examples/mechanism/{other} has no test; add it here"),
        }
    }
    for p in examples("data") {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if let Some(robot) = name.strip_prefix("calibration-").and_then(|n| n.strip_suffix(".csv")) {
            let robot = Robot::builtin(robot).unwrap_or_else(|e| panic!("{name}: {e}"));
            let d = CalibrationData::from_csv(&text(&p), &name, &robot).unwrap_or_else(|e| panic!("{e}"));
            assert!(d.rows.len() > 2);
            continue;
        }
        if name.starts_with("tip-path-") {
            let path = rmcr::inverse::track::TipPath::from_csv(&text(&p), &name).unwrap_or_else(|e| panic!("{e}"));
            assert!(path.samples.len() > 2);
            continue;
        }
        let d = fit::read_xy_csv(&text(&p), "data.csv", None, None, true).unwrap_or_else(|e| panic!("{e}"));
        assert!(d.x.len() > 2);
    }
}

#[test]
fn every_builtin_is_its_example_file() {
    for name in Robot::BUILTINS {
        let p = examples("robots").into_iter().find(|p| p.ends_with(format!("{name}.toml"))).unwrap();
        assert_eq!(builtin::robot(name), Some(text(&p).as_str()), "{name}");
        assert_eq!(Robot::builtin(name).unwrap().name, *name);
    }
    for name in Scenario::BUILTINS {
        let p = examples("scenarios").into_iter().find(|p| p.ends_with(format!("{name}.toml"))).unwrap();
        assert_eq!(Scenario::builtin_text(name), Some(text(&p).as_str()), "{name}");
        assert_eq!(Scenario::builtin(name).unwrap().name, *name);
    }
    for name in SourceSet::BUILTINS {
        let p = examples("sources").into_iter().find(|p| p.ends_with(format!("{name}.toml"))).unwrap();
        assert_eq!(builtin::source_set(name), Some(text(&p).as_str()), "{name}");
        assert_eq!(SourceSet::builtin(name).unwrap().name, *name);
    }
}
