//! Replays every committed fuzz input (`fuzz/seeds/TARGET/`, `fuzz/regressions/TARGET/`)
//! and every example file through the fuzz targets' harness: what once crashed a loader is
//! pinned here, in CI, without the nightly toolchain (docs/testing.md).

#[path = "../../../fuzz/harness.rs"]
mod harness;

use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut out: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
    out.sort();
    out
}

#[test]
fn every_committed_fuzz_input_replays_without_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut replayed = 0;
    for (target, run) in harness::TARGETS {
        for dir in ["seeds", "regressions"] {
            for f in files(&root.join(dir).join(target)) {
                let data = std::fs::read(&f).unwrap();
                let name = f.display().to_string();
                std::panic::catch_unwind(|| run(&data)).unwrap_or_else(|_| panic!("{target} panicked on {name}"));
                replayed += 1;
            }
        }
    }
    assert!(replayed >= harness::TARGETS.len(), "only {replayed} inputs found under {}", root.display());
}

#[test]
fn every_example_file_goes_through_its_harness() {
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let sets: [(&str, harness::Target, &str); 6] = [
        ("robots", harness::robot_file, "toml"),
        ("scenarios", harness::scenario_file, "toml"),
        ("sources", harness::sources_file, "toml"),
        ("mechanism", harness::design_file, "design.toml"),
        ("mechanism", harness::mrm_params_file, "mrm.toml"),
        ("data", harness::fit_csv, "csv"),
    ];
    for (dir, run, ends) in sets {
        let found: Vec<_> = files(&ex.join(dir)).into_iter().filter(|f| f.to_string_lossy().ends_with(ends)).collect();
        assert!(!found.is_empty(), "no {ends} in examples/{dir}");
        for f in found {
            run(&std::fs::read(&f).unwrap());
        }
    }
    harness::current_profile(&std::fs::read(ex.join("mechanism/heat_profile.csv")).unwrap());
}
