//! `rmcr ik` and `rmcr calibrate` end to end: round trips through `rmcr solve`, unreachable
//! targets, and bad input that fails with a clear message, never a panic.

use std::process::{Command, Output};

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn assert_clean_failure(o: &Output, says: &[&str]) {
    assert!(!o.status.success(), "should fail");
    let e = stderr(o);
    assert!(!e.contains("panicked"), "panic: {e}");
    for s in says {
        assert!(e.contains(s), "stderr should contain '{s}': {e}");
    }
}

/// The tip of `rmcr solve` at a field direction is the target; `rmcr ik` finds a direction
/// whose `rmcr solve` meets it (the direct path from straight is solve's ramp).
#[test]
fn ik_round_trips_through_solve() {
    for model in ["pcc", "rod"] {
        let truth = json(&rmcr(&["solve", "--model", model, "--field-deg", "40", "--json"]));
        let target = truth["tip"]["angle_deg"].as_f64().unwrap();
        let t = format!("{target}");
        let ik = json(&rmcr(&["ik", "--model", model, "--target-tip-deg", &t, "--json"]));
        assert_eq!(ik["reached"], true, "{ik}");
        assert!(ik["closest"].is_null());
        let s = &ik["solutions"][0];
        assert_eq!(s["path"]["kind"], "direct", "{s}");
        let deg = format!("{}", s["controls"]["field_deg"].as_f64().unwrap());
        let check = json(&rmcr(&["solve", "--model", model, "--field-deg", &deg, "--json"]));
        let got = check["tip"]["angle_deg"].as_f64().unwrap();
        assert!((got - target).abs() <= 0.0101, "{model}: {got} vs {target}");
        for k in ["tip", "error_deg", "events", "iterations", "start"] {
            assert!(!s[k].is_null(), "solution key {k}: {s}");
        }
    }
}

#[test]
fn ik_reports_an_unreachable_target_with_its_bound() {
    let o =
        rmcr(&["ik", "--model", "pcc", "--target-tip-deg", "-80", "--free", "field-mt", "--field-deg", "0", "--json"]);
    let v = json(&o);
    assert_eq!(v["reached"], false);
    let stop = &v["closest"]["stop"];
    assert_eq!(
        (stop["kind"].as_str(), stop["control"].as_str(), stop["side"].as_str()),
        (Some("bound"), Some("field-mt"), Some("upper"))
    );
    let text = rmcr(&["ik", "--model", "pcc", "--target-tip-deg", "-80", "--free", "field-mt", "--field-deg", "0"]);
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(out.contains("unreachable") && out.contains("upper bound of field-mt"), "{out}");
}

#[test]
fn ik_refuses_bad_input() {
    assert_clean_failure(
        &rmcr(&["ik", "--target-tip-deg", "100", "--target-tip-mm", "1"]),
        &["--target-tip-mm", "two numbers"],
    );
    assert_clean_failure(
        &rmcr(&["ik", "--target-tip-deg", "100", "--free", "youngs_modulus:ecoflex-00-30"]),
        &["--free", "unknown free control"],
    );
    assert_clean_failure(&rmcr(&["ik", "--target-tip-deg", "100", "--free", "psi:MRM-9"]), &["--free", "MRM-9"]);
    assert_clean_failure(
        &rmcr(&["ik", "--target-tip-deg", "100", "--free", "field-mt", "--field-range-mt", "9,1"]),
        &["field range"],
    );
    assert_clean_failure(
        &rmcr(&["ik", "--target-tip-deg", "100", "--from", "paper-sequence-heated"]),
        &["reprogram and field steps only"],
    );
    assert_clean_failure(
        &rmcr(&["ik", "--target-tip-deg", "100", "--from", "paper-sequence", "--psi", "MRM-1=-10"]),
        &["--psi applies to --from straight only"],
    );
    assert_clean_failure(&rmcr(&["ik", "--target-tip-deg", "nan"]), &["--target-tip-deg"]);
}
