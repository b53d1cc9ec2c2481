//! `rmcr solve`, `robots`, `check` end to end: JSON fields, figures, and bad input that must
//! fail with a clear message and a non-zero exit code, never a panic.

use std::process::{Command, Output};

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

#[test]
fn solve_json_has_every_documented_field() {
    let o = rmcr(&["solve", "--model", "pcc", "--robot", "paper-rmcr", "--psi", "MRM-1=-90", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "pcc");
    assert_eq!(v["converged"], true);
    assert_eq!(v["stable"], true);
    assert!(v["iterations"].is_u64());
    let tip = &v["tip"];
    assert_eq!(tip["position_mm"].as_array().unwrap().len(), 2);
    assert!(tip["angle_deg"].is_f64());
    let modules = v["modules"].as_array().unwrap();
    assert_eq!(modules.len(), 2);
    for m in modules {
        for k in ["name", "center_mm", "axis_angle_deg", "moment_angle_deg"] {
            assert!(!m[k].is_null(), "module field {k}");
        }
    }
    // MRM-1 is the second module from the base; its moment is 90° clockwise of its axis
    let m1 = &modules[1];
    assert_eq!(m1["name"], "MRM-1");
    let d = m1["moment_angle_deg"].as_f64().unwrap() - m1["axis_angle_deg"].as_f64().unwrap();
    assert!((d + 90.0).abs() < 1e-9);
    let segs = v["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 3);
    assert!(segs.iter().all(|s| s["name"].is_string() && s["curvature_per_mm"].is_f64()));
    let line = v["centerline_mm"].as_array().unwrap();
    assert!(line.len() > 10);
    assert_eq!(line.last().unwrap(), &tip["position_mm"]);
}

#[test]
fn solve_draws_an_svg() {
    let dir = std::env::temp_dir().join(format!("rmcr-cli-svg-{}", std::process::id()));
    let path = dir.join("robot.svg");
    let o = rmcr(&["solve", "--psi", "MRM-1=-90", "--svg", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"));
    for s in ["MRM-1", "MRM-2", "10 mm", "B = 4.00 mT"] {
        assert!(svg.contains(s), "svg should show {s}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn psi_naming_a_missing_module() {
    let o = rmcr(&["solve", "--psi", "MRM-7=-90"]);
    assert_clean_failure(&o, &["--psi MRM-7=-90", "unknown module 'MRM-7'", "MRM-2, MRM-1"]);
}

#[test]
fn psi_on_a_fixed_magnet() {
    let o = rmcr(&["solve", "--robot", "paper-mcr", "--psi", "MRM-1=-90"]);
    assert_clean_failure(&o, &["--psi MRM-1=-90", "not reprogrammable"]);
}

#[test]
fn psi_without_equals_or_number() {
    assert_clean_failure(&rmcr(&["solve", "--psi", "MRM-1"]), &["expected NAME=DEG"]);
    assert_clean_failure(&rmcr(&["solve", "--psi", "MRM-1=abc"]), &["'abc' is not a number"]);
}

#[test]
fn negative_field() {
    assert_clean_failure(&rmcr(&["solve", "--field-mt", "-4"]), &["--field-mt -4", "between 0 and"]);
    assert_clean_failure(
        &rmcr(&["solve", "--field-mt", "1e308", "--psi", "MRM-1=-90"]),
        &["--field-mt", "between 0 and"],
    );
}

#[test]
fn unknown_robot() {
    assert_clean_failure(&rmcr(&["solve", "--robot", "no-such-robot"]), &["no-such-robot", "paper-rmcr"]);
}

#[test]
fn bad_robot_file_names_file_line_and_key() {
    let dir = std::env::temp_dir().join(format!("rmcr-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[[parts]]\nkind = \"segment\"\nname = \"S\"\nlength_mm = -3.0\nouter_diameter_mm = 3.0\nmaterial = \"dragon-skin-30\"\n").unwrap();
    let p = path.to_str().unwrap();
    let o = rmcr(&["check", p]);
    assert_clean_failure(&o, &[&format!("{p}:4: parts[1].length_mm"), "0.01 ≤ length ≤ 10000 mm"]);
    let o = rmcr(&["solve", "--robot", p]);
    assert_clean_failure(&o, &[&format!("{p}:4")]);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn check_summarises_a_file() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/robots/paper-rmcr.toml");
    let o = rmcr(&["check", path]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("total length 78.00 mm"), "{out}");
    assert!(out.contains("EI = 3.7276 N·mm²"), "{out}");
    assert!(out.contains("EI = 0.3728 N·mm²"), "{out}");
    assert!(out.contains("|m| = 0.02145 A·m²"), "{out}");
}

#[test]
fn robots_lists_the_builtins() {
    let o = rmcr(&["robots", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<_> = v.as_array().unwrap().iter().map(|r| r["name"].as_str().unwrap().to_string()).collect();
    assert_eq!(names, ["paper-rmcr", "paper-mcr"]);
}

#[test]
fn solve_sensitivities_json_has_units_in_its_keys() {
    for model in ["pcc", "rod"] {
        let o = rmcr(&["solve", "--model", model, "--psi", "MRM-1=-90", "--sensitivities", "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let s = &v["sensitivities"];
        assert_eq!(s["conditioning"]["near_fold"], false);
        assert!(s["conditioning"]["min_eigenvalue_n_mm_per_rad2"].as_f64().unwrap() > 0.0);
        let inputs = s["inputs"].as_array().unwrap();
        let names: Vec<&str> = inputs.iter().map(|i| i["input"].as_str().unwrap()).collect();
        for n in ["field_magnitude", "field_direction", "psi", "youngs_modulus", "moment", "base_angle"] {
            assert!(names.contains(&n), "{model}: input {n} in {names:?}");
        }
        let dir = inputs.iter().find(|i| i["input"] == "field_direction").unwrap();
        let d = dir["tip_angle_deg_per_deg"].as_f64().unwrap();
        assert!(d > 0.0 && d < 2.0, "{model}: {d}");
        assert_eq!(dir["tip_position_mm_per_deg"].as_array().unwrap().len(), 2);
        let mag = inputs.iter().find(|i| i["input"] == "field_magnitude").unwrap();
        assert!(mag["tip_angle_deg_per_mT"].is_f64() && mag["modules"][0]["center_mm_per_mT"].is_array());
    }
    let o = rmcr(&["solve", "--field-mt", "0", "--sensitivities"]);
    assert_clean_failure(&o, &["non-zero field"]);
}

/// `rmcr solve --sources paper-hcs --sensitivities --json`: the field from the coil system
/// (currents for the centre field of --field-mt/--field-deg), the sensitivities to each
/// pair's current (`input = "coil_current"`, keys `…_per_A`) instead of the uniform field's;
/// by the chain rule they give d(tip angle)/d(centre-field direction) = Σ_k dI_k/dα ·
/// d(tip)/dI_k, which matches a central difference of two `rmcr solve --sources` at
/// 120° ± 0.05° (1e-3 relative). pcc and an out-of-limit field are refused.
#[test]
fn solve_with_coils_gives_current_sensitivities() {
    let solve = |deg: f64, sens: bool| {
        let d = format!("{deg}");
        let mut args = vec!["solve", "--sources", "paper-hcs", "--field-deg", &d, "--psi", "MRM-1=-60", "--json"];
        if sens {
            args.push("--sensitivities");
        }
        let o = rmcr(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = solve(120.0, true);
    let inputs = v["sensitivities"]["inputs"].as_array().unwrap();
    let coil: Vec<&serde_json::Value> = inputs.iter().filter(|i| i["input"] == "coil_current").collect();
    assert_eq!(coil.len(), 3);
    assert!(inputs.iter().all(|i| i["input"] != "field_direction" && i["input"] != "field_magnitude"));
    assert_eq!(coil.iter().map(|i| i["pair"].as_str().unwrap()).collect::<Vec<_>>(), ["x", "y", "z"]);
    assert_eq!(coil[0]["unit"], "A");
    let h = 0.05;
    let (p, m) = (solve(120.0 + h, false), solve(120.0 - h, false));
    let di = |k: usize| {
        (p["sources"]["currents_a"][k].as_f64().unwrap() - m["sources"]["currents_a"][k].as_f64().unwrap()) / (2.0 * h)
    };
    let predicted: f64 = (0..3).map(|k| di(k) * coil[k]["tip_angle_deg_per_A"].as_f64().unwrap()).sum();
    let fd = (p["tip"]["angle_deg"].as_f64().unwrap() - m["tip"]["angle_deg"].as_f64().unwrap()) / (2.0 * h);
    assert!((predicted - fd).abs() <= 1e-3 * fd.abs(), "chain rule {predicted} vs differences {fd} deg/deg");
    assert_clean_failure(&rmcr(&["solve", "--sources", "paper-hcs", "--model", "pcc"]), &["--model rod only"]);
    assert_clean_failure(&rmcr(&["solve", "--sources", "paper-hcs", "--field-mt", "30"]), &["y pair", "limit"]);
}
