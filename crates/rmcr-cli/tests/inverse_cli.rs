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

fn example() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/data/calibration-paper-rmcr.csv").to_string()
}

/// The shipped example: the three parameters it was made with come back inside their
/// intervals (ecoflex ×1.15, dragon-skin ×0.9, MRM-1's moment ×1.1 of the file), with a
/// residual figure.
#[test]
fn calibrate_recovers_the_example() {
    let svg = std::env::temp_dir().join(format!("rmcr-calibrate-{}.svg", std::process::id()));
    let fit = "youngs_modulus:ecoflex-00-30,youngs_modulus:dragon-skin-30,moment:MRM-1";
    let v = json(&rmcr(&["calibrate", "--data", &example(), "--fit", fit, "--json", "--svg", svg.to_str().unwrap()]));
    assert_eq!((v["rank"].as_u64(), v["rows"].as_array().unwrap().len()), (Some(3), 50));
    for (p, factor) in v["parameters"].as_array().unwrap().iter().zip([1.15, 0.9, 1.1]) {
        let truth = p["initial"].as_f64().unwrap() * factor;
        let (lo, hi) = (p["ci95_low"].as_f64().unwrap(), p["ci95_high"].as_f64().unwrap());
        assert!(lo <= truth && truth <= hi, "{p}");
        assert_eq!(p["identifiable"], true);
    }
    assert!(v["correlation"][0][0].as_f64().unwrap() > 0.999);
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.contains("<svg") && doc.contains("residuals"));
    let _ = std::fs::remove_file(&svg);
}

#[test]
fn calibrate_names_unidentifiable_parameters_and_refuses_bad_input() {
    let fit = "youngs_modulus:ecoflex-00-30,youngs_modulus:dragon-skin-30,moment:MRM-1,moment:MRM-2";
    let v = json(&rmcr(&["calibrate", "--model", "pcc", "--data", &example(), "--fit", fit, "--json"]));
    let group = &v["unidentifiable"][0]["parameters"];
    assert_eq!(group.as_array().unwrap().len(), 4, "{v}");
    assert!(v["parameters"].as_array().unwrap().iter().all(|p| p["value"].is_null() && p["identifiable"] == false));
    assert_clean_failure(
        &rmcr(&["calibrate", "--data", &example(), "--fit", "field-deg"]),
        &["--fit", "unknown parameter"],
    );
    assert_clean_failure(
        &rmcr(&["calibrate", "--data", "/nonexistent.csv", "--fit", "moment:MRM-1"]),
        &["/nonexistent.csv"],
    );
    let bad = std::env::temp_dir().join(format!("rmcr-bad-{}.csv", std::process::id()));
    std::fs::write(&bad, "field_mt,field_deg,tip_angle_deg\n4,90,90\n4,80,x\n").unwrap();
    assert_clean_failure(
        &rmcr(&["calibrate", "--data", bad.to_str().unwrap(), "--fit", "moment:MRM-1"]),
        &[":3: column 3 (tip_angle_deg)", "'x' is not a number"],
    );
    let _ = std::fs::remove_file(&bad);
}
