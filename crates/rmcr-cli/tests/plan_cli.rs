//! `rmcr plan` end to end: the plan file it writes, followed by `rmcr simulate`, reaches the
//! target; bad input fails with a clear message and exit code 2.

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

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rmcr-plan-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper's robot with the paper's reach (psi 0 … −225° for both modules) as a robot file.
fn paper_with_range(dir: &std::path::Path) -> String {
    let text = include_str!("../../../examples/robots/paper-rmcr.toml")
        .replace("moment_angle_deg = 0.0", "moment_angle_deg = 0.0\npsi_range_deg = [-225.0, 0.0]");
    let path = dir.join("paper-range.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// Tip at 300° with MRM-1 and MRM-2 attached from straight: `rmcr simulate` of the plan
/// file ends there (within the plan's tolerance), converged, stable, the modules in contact.
#[test]
fn the_attached_300_plan_simulates_to_its_target() {
    let dir = tmp("300");
    let robot = paper_with_range(&dir);
    let out = dir.join("plan.toml");
    let o = out.display().to_string();
    let v = json(&rmcr(&[
        "plan",
        "--target-tip-deg",
        "300",
        "--attached",
        "MRM-1,MRM-2",
        "--robot",
        &robot,
        "--out",
        &o,
        "--json",
    ]));
    assert_eq!(v["reached"], true, "{v}");
    assert_eq!(v["attached"], true);
    assert!(v["total_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["out"].as_str(), Some(o.as_str()));
    let sim = json(&rmcr(&["simulate", &o, "--json"]));
    let last = sim["frames"].as_array().unwrap().last().unwrap().clone();
    let tip = last["tip"]["angle_deg"].as_f64().unwrap();
    assert!((tip - 300.0).abs() <= 0.01, "{tip}");
    assert_eq!(last["in_contact"], true);
    assert_eq!(sim["summary"]["all_converged_stable"], true);
    // the plan keeps to the robot file's range
    for m in v["moves"].as_array().unwrap() {
        if m["kind"] == "reprogram" {
            let p = m["to_deg"].as_f64().unwrap();
            assert!((-225.0..=0.0).contains(&p), "{m}");
        }
    }
    // the text report says what it did
    let text = rmcr(&["plan", "--target-tip-deg", "300", "--attached", "MRM-1,MRM-2", "--robot", &robot, "--out", &o]);
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(s.contains("reached") && s.contains("MRM-1–MRM-2") && s.contains("wrote"), "{s}");
}

/// From a scenario's end (pcc): the plan file repeats the scenario's steps, then its own.
#[test]
fn a_plan_from_a_scenario_repeats_its_steps() {
    let dir = tmp("from");
    let o = dir.join("plan.toml").display().to_string();
    let v = json(&rmcr(&[
        "plan",
        "--from",
        "paper-sequence",
        "--model",
        "pcc",
        "--target-tip-deg",
        "150",
        "--out",
        &o,
        "--json",
    ]));
    assert_eq!(v["reached"], true, "{v}");
    let sim = json(&rmcr(&["simulate", &o, "--json"]));
    let steps = sim["steps"].as_array().unwrap();
    assert_eq!(steps[0]["name"], "Step-1");
    assert_eq!(steps.len(), 7 + v["moves"].as_array().unwrap().len());
    let tip = sim["frames"].as_array().unwrap().last().unwrap()["tip"]["angle_deg"].as_f64().unwrap();
    assert!((tip - 150.0).abs() <= 0.01, "{tip}");
}

#[test]
fn bad_input_fails_with_exit_code_2() {
    let o = tmp("bad").join("p.toml").display().to_string();
    for (args, says) in [
        (vec!["--attached", "MRM-1,MRM-9"], "MRM-9"),
        (vec!["--attached", "MRM-1"], "at least two"),
        (vec!["--field-step-deg", "0"], "field lattice step"),
        (vec!["--snaps", "sometimes"], "sometimes"),
        (vec!["--heat", "130"], "--heat"),
        (vec!["--mechanism", "MRM-7"], "MRM-7"),
        (vec!["--target-tip-mm", "1"], "--target-tip-mm"),
        (vec!["--from", "paper-sequence", "--robot", "paper-rmcr"], "--robot"),
        (vec!["--attached", "MRM-1,MRM-2", "--model", "pcc"], "pcc"),
        (vec!["--field-mt-values", "2,x"], "--field-mt-values"),
        (vec!["--field-mt-values", "2,12"], "lattice field magnitude"),
        (vec!["--field-mt-per-s", "0"], "field ramp rate"),
    ] {
        let mut a = vec!["plan", "--target-tip-deg", "300", "--out", &o];
        a.extend(args.iter().copied());
        let r = rmcr(&a);
        let e = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says) && !e.contains("panicked"), "{args:?}: {e}");
    }
}

/// Every number of a line (digits, sign, point, exponent runs).
fn numbers(line: &str) -> (String, Vec<f64>) {
    let mut text = String::new();
    let mut nums = Vec::new();
    let mut cur = String::new();
    for c in line.chars().chain(std::iter::once(' ')) {
        if c.is_ascii_digit() || c == '.' || (c == '-' && cur.is_empty()) || (c == 'e' && !cur.is_empty()) {
            cur.push(c);
        } else {
            match cur.parse::<f64>() {
                Ok(x) if cur.chars().any(|c| c.is_ascii_digit()) => {
                    nums.push(x);
                    text.push('#');
                }
                _ => text.push_str(&cur),
            }
            cur.clear();
            text.push(c);
        }
    }
    (text, nums)
}

/// examples/plans/paper-rmcr-300-attached.toml is what `rmcr plan` writes for it today
/// (numbers to 1e-6: the refined leg's last digits may differ between builds).
#[test]
fn the_example_plan_is_current() {
    let dir = tmp("example");
    let out = dir.join("paper-rmcr-300-attached.toml");
    let o = out.display().to_string();
    let r = rmcr(&["plan", "--target-tip-deg", "300", "--attached", "MRM-1,MRM-2", "--out", &o]);
    assert!(r.status.success(), "{}", stderr(&r));
    let new = std::fs::read_to_string(&out).unwrap();
    let old = include_str!("../../../examples/plans/paper-rmcr-300-attached.toml");
    assert_eq!(
        new.lines().count(),
        old.lines().count(),
        "regenerate: rmcr plan --target-tip-deg 300 --attached MRM-1,MRM-2 --out examples/plans/paper-rmcr-300-attached.toml"
    );
    for (a, b) in new.lines().zip(old.lines()) {
        let ((ta, na), (tb, nb)) = (numbers(a), numbers(b));
        assert_eq!(ta, tb, "{a} vs {b}");
        for (x, y) in na.iter().zip(&nb) {
            assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{a} vs {b}");
        }
    }
}

/// `rmcr ik --mechanism MRM-1` keeps to the reach heating gives (about −117°, not −225°):
/// free psi toward Step-1's curl (tip 291°) stops at that bound.
#[test]
fn ik_keeps_to_a_derived_reach() {
    let v = json(&rmcr(&[
        "ik",
        "--free",
        "psi:MRM-1",
        "--target-tip-deg",
        "291",
        "--mechanism",
        "MRM-1",
        "--starts",
        "1",
        "--json",
    ]));
    assert_eq!(v["reached"], false, "{v}");
    let reach = &v["reach"][0];
    assert_eq!(reach["applied"], true);
    let lo = reach["range_deg"][0].as_f64().unwrap();
    assert!((lo + 117.0).abs() < 1.5, "{reach}");
    let stop = &v["closest"]["stop"];
    assert_eq!((stop["kind"].as_str(), stop["side"].as_str()), (Some("bound"), Some("lower")), "{stop}");
    assert!((stop["value"].as_f64().unwrap() - lo).abs() < 1e-9);
}
