//! `rmcr track` end to end: the example tip path with a 20 % modulus mismatch (closed loop
//! against the open-loop replay), the figure, and bad input that fails with a clear
//! message naming the file, line and column, never a panic.

use std::process::{Command, Output};

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/data/tip-path-paper-rmcr.csv");

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_clean_failure(o: &Output, says: &[&str]) {
    assert!(!o.status.success(), "should fail");
    let e = stderr(o);
    assert!(!e.contains("panicked"), "panic: {e}");
    for s in says {
        assert!(e.contains(s), "stderr should contain '{s}': {e}");
    }
}

/// The example path (61 samples, tip 90° → 130° → 60°) on paper-rmcr (rod) with the
/// controller's moduli ×0.8: the closed loop tracks it to 0.3° at every sample and ends on
/// the held target, while replaying the controller's own controls misses by more than
/// twice as much (observed RMS 0.095° against 0.75°, largest 0.20° against 1.05°).
#[test]
fn track_corrects_a_mismatch_the_open_loop_replay_keeps() {
    let dir = std::env::temp_dir().join(format!("rmcr-track-{}", std::process::id()));
    let svg = dir.join("track.svg");
    let o = rmcr(&[
        "track",
        "--tip-path",
        PATH,
        "--controller-youngs-scale",
        "0.8",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "rod");
    assert_eq!(v["free"][0], "field-deg");
    let closed = &v["closed_loop"];
    let open = &v["open_loop"];
    let samples = closed["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 61);
    let c = closed["rms_error_deg"].as_f64().unwrap();
    let oo = open["rms_error_deg"].as_f64().unwrap();
    assert!(closed["max_error_deg"].as_f64().unwrap() < 0.3, "{closed}");
    assert!(oo > 5.0 * c, "open {oo} closed {c}");
    let last = samples.last().unwrap();
    assert!(last["error_deg"].as_f64().unwrap().abs() < 0.01, "{last}");
    assert!(last["controls"]["field_deg"].is_f64() && last["tip"]["angle_deg"].is_f64());
    assert!(closed["snaps"].as_array().unwrap().is_empty());
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.contains("Tracking error") && doc.contains("open-loop replay"));
    let _ = std::fs::remove_dir_all(&dir);
    // matched: no open-loop run
    let o = rmcr(&["track", "--model", "pcc", "--tip-path", PATH, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["open_loop"].is_null() && v["closed_loop"]["max_error_deg"].as_f64().unwrap() < 0.1, "{v}");
}

#[test]
fn track_refuses_bad_input() {
    let dir = std::env::temp_dir().join(format!("rmcr-track-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,tip_angle_deg\n0,90\n0.1,x\n").unwrap();
    let b = bad.to_str().unwrap();
    assert_clean_failure(
        &rmcr(&["track", "--tip-path", b]),
        &["bad.csv:3", "column 2 (tip_angle_deg)", "not a number"],
    );
    assert_clean_failure(&rmcr(&["track", "--tip-path", PATH, "--free", "moment:MRM-1"]), &["--free"]);
    assert_clean_failure(&rmcr(&["track", "--tip-path", PATH, "--controller-youngs-scale", "0"]), &["out of range"]);
    assert_clean_failure(&rmcr(&["track", "--tip-path", "/nonexistent.csv"]), &["nonexistent.csv"]);
    let _ = std::fs::remove_dir_all(&dir);
}
