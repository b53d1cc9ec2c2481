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
