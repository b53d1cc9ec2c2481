//! `rmcr mrm simulate` end to end.

use std::process::Command;

fn rmcr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rmcr"))
}

#[test]
fn mrm_simulate_spec_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("rmcr-mrm-{}", std::process::id()));
    let svg = dir.join("mrm.svg");
    let out = rmcr()
        .args(["mrm", "simulate", "--current-profile", "130:8,0:12", "--field-mt", "0", "--json", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["summary"];
    assert!(s["max_angle_deg"].as_f64().unwrap() > 90.0);
    assert!(s["slips"].as_u64().unwrap() > 0);
    assert!(s["max_balance_residual_nm"].as_f64().unwrap() < 1e-12);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn mrm_simulate_profile_file_and_errors() {
    let dir = std::env::temp_dir().join(format!("rmcr-mrm-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("heat.csv");
    std::fs::write(&f, "current_ma,duration_s\n150,6\n0,10\n").unwrap();
    let out = rmcr().args(["mrm", "simulate", "--current-profile"]).arg(&f).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("largest housing angle"));
    std::fs::write(&f, "current_ma,duration_s\n150,6\nlots,10\n").unwrap();
    let out = rmcr().args(["mrm", "simulate", "--current-profile"]).arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("heat.csv:3") && err.contains("current_ma"), "{err}");
    let out = rmcr().args(["mrm", "simulate", "--current-profile", "130-5"]).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--current-profile"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn shipped_example_files_run_and_match_the_defaults() {
    let ex = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/mechanism");
    let run = |args: &[&str]| {
        let out = rmcr().args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let p = ex.join("mrm.toml");
    let prof = ex.join("heat_profile.csv");
    let (p, prof) = (p.to_str().unwrap(), prof.to_str().unwrap());
    let with_file = run(&["mrm", "simulate", "--json", "--params", p, "--current-profile", prof]);
    let default = run(&["mrm", "simulate", "--json", "--current-profile", "130:8,0:12"]);
    let summary = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap()["summary"].clone();
    assert_eq!(summary(&with_file), summary(&default));
    let d = ex.join("design.toml");
    let a = run(&["design", "spring", "--json", "--config", d.to_str().unwrap()]);
    let b = run(&["design", "spring", "--json"]);
    assert_eq!(a, b);
    let s = run(&["sma", "response", "--json", "--params", p]);
    let t = run(&["sma", "response", "--json"]);
    assert_eq!(s, t);
}

#[test]
fn params_file_changes_the_result() {
    let dir = std::env::temp_dir().join(format!("rmcr-mrm-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("weak.toml");
    std::fs::write(&f, "lever_arm_mm = 1.0\n[sma]\nturns = 6.0\n").unwrap();
    let json = |extra: &[&std::ffi::OsStr]| {
        let out = rmcr().args(["mrm", "simulate", "--json", "--field-mt", "0"]).args(extra).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["summary"]["max_angle_deg"].as_f64().unwrap()
    };
    let base = json(&[]);
    let other = json(&["--params".as_ref(), f.as_os_str()]);
    assert!((base - other).abs() > 1.0, "{base} vs {other}");
    let out = rmcr().args(["sma", "response", "--json", "--params"]).arg(&f).output().unwrap();
    let d = rmcr().args(["sma", "response", "--json"]).output().unwrap();
    assert!(out.status.success() && out.stdout != d.stdout);
    std::fs::write(&f, "lever_arm_mm = 1.0\n[sma]\nturns = 0\n").unwrap();
    let out = rmcr().args(["mrm", "simulate", "--params"]).arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("weak.toml:3") && err.contains("sma.turns"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
