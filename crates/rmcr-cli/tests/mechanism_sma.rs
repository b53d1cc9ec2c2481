//! `rmcr sma` end to end.

use std::process::Command;

fn rmcr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rmcr"))
}

#[test]
fn sma_response_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("rmcr-sma-{}", std::process::id()));
    let svg = dir.join("resp.svg");
    let out = rmcr()
        .args(["sma", "response", "--current-ma", "130", "--preload-mn", "49", "--json", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["cycles"][0];
    assert!(c["max_force_mn"].as_f64().unwrap() > 49.0);
    assert!(c["heating_time_s"].as_f64().unwrap() > 0.0 && c["cooling_time_s"].as_f64().unwrap() > 0.0);
    assert!(v["samples"].as_array().unwrap().len() > 100);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn sma_sweep_table_and_bad_flag() {
    let out = rmcr().args(["sma", "sweep", "--currents-ma", "120,150", "--preloads-mn", "42"]).output().unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 3);
    let out = rmcr().args(["sma", "response", "--current-ma", "-5"]).output().unwrap();
    assert!(!out.status.success());
    // the flag's name, not the library's
    assert!(String::from_utf8_lossy(&out.stderr).contains("'--current-ma"));
}
