//! `rmcr branches` end to end: the JSON of docs/json.md parsed, the figure written, and bad
//! input refused with exit code 2 and a message naming the flag.

use std::process::{Command, Output};

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn branches_json_has_the_branches_the_folds_and_the_sweep_and_the_figure_is_drawn() {
    let dir = std::env::temp_dir().join(format!("rmcr-branches-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("branches.svg");
    let o = rmcr(&[
        "branches",
        "--control",
        "psi MRM-1",
        "--from",
        "-250",
        "--to",
        "0",
        "--sweep-increments",
        "50",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["robot"].as_str(), v["model"].as_str()), (Some("paper-rmcr"), Some("rod")));
    assert_eq!((v["control"].as_str(), v["unit"].as_str()), (Some("psi MRM-1"), Some("deg")));
    assert_eq!(v["range"], serde_json::json!([-250.0, 0.0]));
    let branches = v["branches"].as_array().unwrap();
    assert!(!branches.is_empty());
    let first = &branches[0]["points"][0];
    for k in ["control", "tip_angle_deg", "unstable"] {
        assert!(first[k].is_number(), "point field {k}: {first}");
    }
    assert_eq!(first["tip_mm"].as_array().unwrap().len(), 2);
    assert_eq!(branches[0]["ends"].as_array().unwrap().len(), 2);
    // the Step-1 snap: a fold from stable to one negative eigenvalue near −217.6°
    let fold = v["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "fold" && s["unstable_before"] == 0)
        .expect("a fold");
    assert!((fold["control"].as_f64().unwrap() + 217.56).abs() < 0.05, "{fold}");
    assert!(fold["tip_angle_deg"].is_number() && fold["branch"].is_u64() && fold["unstable_after"] == 1);
    // the sweep down from 0 jumps there
    let down = &v["sweep"]["down"];
    assert_eq!(down["points"].as_array().unwrap().len(), 51);
    let jump = &down["jumps"][0];
    assert!((jump["control"].as_f64().unwrap() + 217.56).abs() < 0.05, "{jump}");
    assert!(jump["tip_before_deg"].is_number() && jump["tip_after_deg"].is_number());
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert!(doc.descendants().any(|n| n.has_tag_name("polyline") && n.attribute("stroke-dasharray").is_some()));
    assert!(doc.descendants().any(|n| n.has_tag_name("text") && n.text() == Some("fold")));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_branches_input_exits_2_naming_the_flag() {
    for (args, says) in [
        (vec!["--control", "psi MRM-9", "--from", "-10", "--to", "10"], "--control psi MRM-9"),
        (vec!["--control", "tilt", "--from", "-10", "--to", "10"], "field-deg"),
        (vec!["--control", "psi MRM-1", "--from", "5", "--to", "5"], "range is empty"),
        (vec!["--control", "psi MRM-1", "--from", "NaN", "--to", "5"], "--from NaN"),
        (vec!["--control", "psi MRM-1", "--from", "10", "--to", "50"], "outside --from 10 --to 50"),
        (vec!["--control", "field-mt", "--from", "-1", "--to", "5"], "≥ 0"),
        (vec!["--control", "psi MRM-1", "--from", "-10", "--to", "10", "--max-step", "0"], "--max-step 0"),
    ] {
        let mut all = vec!["branches", "--sweep-increments", "0"];
        all.extend(args.iter());
        let o = rmcr(&all);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(!e.contains("panicked") && e.contains(says), "{args:?}: stderr should contain '{says}': {e}");
    }
}

#[test]
fn fold_curves_json_and_figure() {
    let dir = std::env::temp_dir().join(format!("rmcr-folds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("folds.svg");
    let o = rmcr(&[
        "branches",
        "--folds",
        "--control",
        "psi MRM-1",
        "--from",
        "-250",
        "--to",
        "0",
        "--control2",
        "field-deg",
        "--from2",
        "86",
        "--to2",
        "94",
        "--step2",
        "2",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["control2"].as_str(), v["unit2"].as_str()), (Some("field-deg"), Some("deg")));
    assert_eq!(v["range2"], serde_json::json!([86.0, 94.0]));
    // the Step-1 fold, followed over the whole second range
    let curve = v["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| {
            c["points"].as_array().unwrap().iter().any(|p| (p["control"].as_f64().unwrap() + 217.56).abs() < 0.05)
        })
        .expect("the Step-1 fold's curve");
    assert_eq!(curve["points"].as_array().unwrap().len(), 5);
    assert_eq!(curve["ends"], serde_json::json!(["range", "range"]));
    let p = &curve["points"][0];
    assert!(p["control2"].is_number() && p["tip_angle_deg"].is_number());
    roxmltree::Document::parse(&std::fs::read_to_string(&svg).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let o = rmcr(&[
        "branches",
        "--folds",
        "--control",
        "psi MRM-1",
        "--from",
        "-250",
        "--to",
        "0",
        "--control2",
        "psi MRM-1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--control2 psi MRM-1"), "{}", stderr(&o));
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `--start SCENARIO`: the branch through the state the scenario ends in (the modules
/// attached after the paper's Step-3c), whose fold is where `simulate`'s Step-4 detaches;
/// the flags override the end's controls; the scenario gives the robot.
#[test]
fn a_branch_started_from_a_scenario_is_its_end_and_folds_where_simulate_detaches() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/paper-sequence-attached.toml");
    let args = ["branches", "--start", file, "--control", "psi MRM-1", "--from", "-225", "--to", "0", "--json"];
    let v = json(&rmcr(&[&args[..], &["--sweep-increments", "0"]].concat()));
    assert_eq!((v["start_from"].as_str(), v["start"].as_f64()), (Some(file), Some(-225.0)));
    assert_eq!((v["field_mt"].as_f64(), v["field_deg"].as_f64()), (Some(4.0), Some(90.0)));
    let sim = json(&rmcr(&["simulate", file, "--json"]));
    let last = &sim["frames"].as_array().unwrap().last().unwrap()["tip"];
    let p = &v["start_point"];
    assert!((p["tip_angle_deg"].as_f64().unwrap() - last["angle_deg"].as_f64().unwrap()).abs() < 1e-6, "{p} {last}");
    for k in 0..2 {
        let (a, b) = (p["tip_mm"][k].as_f64().unwrap(), last["position_mm"][k].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6, "{p} {last}");
    }
    let paper = json(&rmcr(&["simulate", "paper-sequence", "--json"]));
    let detach = paper["events"].as_array().unwrap().iter().find(|e| e["kind"] == "detach").unwrap();
    assert_eq!(detach["step"], "Step-4");
    let fold = v["special"].as_array().unwrap().iter().find(|s| s["kind"] == "fold" && s["unstable_before"] == 0);
    let fold = fold.expect("the attached branch's fold")["control"].as_f64().unwrap();
    assert!((fold - detach["value"].as_f64().unwrap()).abs() < 5e-4, "fold {fold}, {detach}");
    // --psi overrides the end's psi: the start is followed on to −200°
    let o = rmcr(&[&args[..], &["--sweep-increments", "0", "--psi", "MRM-1=-200"]].concat());
    let v = json(&o);
    assert_eq!(v["start"].as_f64(), Some(-200.0));
    assert!(v["start_point"]["unstable"] == 0 && v["start_point"]["tip_angle_deg"].as_f64().unwrap() > 260.0, "{v}");
    // bad starts name the flag
    for (extra, says) in [
        (vec!["--start", "no-such-scenario"], "--start no-such-scenario"),
        (vec!["--start", "paper-sequence", "--robot", "paper-rmcr"], "--robot paper-rmcr"),
        (vec!["--start", "paper-sequence-heated"], "reprogram and field steps only"),
        (vec!["--model", "rod3d"], "--model rod3d"),
    ] {
        let mut all =
            vec!["branches", "--control", "psi MRM-1", "--from", "-225", "--to", "0", "--sweep-increments", "0"];
        all.extend(extra.iter());
        let o = rmcr(&all);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert!(!e.contains("panicked") && e.contains(says), "{extra:?}: stderr should contain '{says}': {e}");
    }
}

/// `simulate` names the fold a snap fell from: a summary line and the event's `fold`.
#[test]
fn simulate_names_the_fold_of_each_snap() {
    let o = rmcr(&["simulate", "paper-sequence"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("    from the fold at psi MRM-1 = -217.5636"), "{text}");
    let v = json(&rmcr(&["simulate", "paper-sequence", "--json"]));
    for e in v["events"].as_array().unwrap() {
        if e["kind"] == "snap" {
            let f = &e["fold"];
            assert!((f["value"].as_f64().unwrap() - e["value"].as_f64().unwrap()).abs() < 5e-4, "{e}");
            assert!(f["tip_angle_deg"].is_number(), "{e}");
        } else {
            assert!(e.get("fold").is_none(), "{e}");
        }
    }
}
