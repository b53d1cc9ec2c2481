//! `rmcr schedule` end to end: the example scenario's schedule as CSV and as a scenario that
//! `rmcr simulate` follows to the original's end, and the refusals.

use std::process::{Command, Output};

const TURN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/mrm1-heat-turn.toml");

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The schedule of `mrm1-heat-turn` on paper-hcs: 445 rows at 20 Hz over 22.17 s, within
/// the 5 A limits; its scenario, simulated, ends within 0.3° and 0.3 mm of the original.
#[test]
fn schedule_writes_a_csv_and_a_scenario_that_simulates_to_the_same_end() {
    let dir = std::env::temp_dir().join(format!("rmcr-schedule-{}", std::process::id()));
    let (csv, toml) = (dir.join("s.csv"), dir.join("s.toml"));
    let v = json(&rmcr(&[
        "schedule",
        TURN,
        "--out",
        csv.to_str().unwrap(),
        "--scenario-out",
        toml.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(v["rows"], 445, "{v}");
    assert!(v["max_abs_current_a"].as_array().unwrap().iter().all(|i| i.as_f64().unwrap() <= 5.0));
    assert_eq!(v["max_sma_current_ma"][1], 130.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t_s,step,ix_a,iy_a,iz_a,"), "{}", &text[..80]);
    assert_eq!(text.lines().count(), 446);
    let end = |scenario: &str| {
        let sim = json(&rmcr(&["simulate", scenario, "--json"]));
        let f = sim["frames"].as_array().unwrap().last().unwrap().clone();
        (f["tip"]["angle_deg"].as_f64().unwrap(), f["tip"]["position_mm"][0].as_f64().unwrap(), f["in_contact"].clone())
    };
    let (a, b) = (end(TURN), end(toml.to_str().unwrap()));
    assert!((a.0 - b.0).abs() < 0.3 && (a.1 - b.1).abs() < 0.3 && a.2 == b.2, "{a:?} vs {b:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn schedule_refuses_what_it_cannot_play() {
    let out = std::env::temp_dir().join(format!("rmcr-schedule-bad-{}.csv", std::process::id()));
    let o = out.to_str().unwrap();
    let fails = |args: &[&str], says: &[&str]| {
        let r = rmcr(args);
        let e = String::from_utf8_lossy(&r.stderr).into_owned();
        assert!(!r.status.success() && !e.contains("panicked"), "{e}");
        for s in says {
            assert!(e.contains(s), "'{s}' not in: {e}");
        }
    };
    fails(&["schedule", "paper-sequence", "--out", o], &["step 'Step-1'", "-225°", "beyond the module's reach"]);
    fails(&["schedule", TURN, "--out", o, "--reprogram-current-ma", "0"], &["reprogramming current"]);
    fails(&["schedule", TURN, "--out", o, "--rate-hz", "0"], &["--rate-hz"]);
    fails(&["schedule", TURN, "--out", o, "--sma-range-ma", "0,100"], &["step 'heat'", "130 mA"]);
    fails(&["schedule", TURN, "--out", o, "--sources", "nonexistent-set"], &["nonexistent-set"]);
    assert!(!out.exists(), "nothing written on a refusal");
}

/// `rmcr plan` → `rmcr schedule` → `rmcr simulate`: a plan on paper-rmcr (tip at 220°, the
/// field within 60° of its start, so MRM-1 is reprogrammed to −45° and −90°) is scheduled
/// (its reprogram steps as 130 mA heat steps with a hold current), and the schedule's
/// scenario, simulated in the coils' field, ends within 1.5° and 1.5 mm of the plan's end.
#[test]
fn a_plan_is_scheduled_and_simulated_to_its_end() {
    let dir = std::env::temp_dir().join(format!("rmcr-schedule-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (plan, csv, toml) = (dir.join("plan.toml"), dir.join("s.csv"), dir.join("s.toml"));
    let p = json(&rmcr(&[
        "plan",
        "--target-tip-deg",
        "220",
        "--field-span-deg",
        "60",
        "--out",
        plan.to_str().unwrap(),
        "--json",
    ]));
    let v = json(&rmcr(&[
        "schedule",
        plan.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--scenario-out",
        toml.to_str().unwrap(),
        "--json",
    ]));
    let r = v["reprograms"].as_array().unwrap();
    assert_eq!(r.len(), 2, "{v}");
    for x in r {
        let (asked, got) = (x["target_deg"].as_f64().unwrap(), x["reached_deg"].as_f64().unwrap());
        assert!((asked - got).abs() < 1.5 && x["current_ma"] == 130.0 && x["hold_ma"].as_f64().unwrap() > 0.0, "{x}");
    }
    let sim = json(&rmcr(&["simulate", toml.to_str().unwrap(), "--json"]));
    let f = sim["frames"].as_array().unwrap().last().unwrap();
    let end = &p["tip"];
    let d = |k: usize| f["tip"]["position_mm"][k].as_f64().unwrap() - end["position_mm"][k].as_f64().unwrap();
    let da = f["tip"]["angle_deg"].as_f64().unwrap() - end["angle_deg"].as_f64().unwrap();
    assert!(da.abs() < 1.5 && d(0).hypot(d(1)) < 1.5, "{da}° {} mm: {f} vs {end}", d(0).hypot(d(1)));
    let _ = std::fs::remove_dir_all(&dir);
}
