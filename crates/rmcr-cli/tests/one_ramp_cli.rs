//! Through the binary: `rmcr solve`, the one point of a `rmcr workspace` sweep and a one-step
//! `rmcr simulate` scenario of the same robot and controls land on the same equilibrium,
//! under both models (the library's one ramp from straight, as the commands print it).

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn rmcr(args: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr");
    assert!(o.status.success(), "rmcr {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("rmcr {args:?}: not JSON: {e}"))
}

/// (x mm, y mm, angle deg) of a JSON tip position and angle.
fn tip(position: &Value, angle: &Value) -> [f64; 3] {
    let p = position.as_array().expect("a position");
    [p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), angle.as_f64().expect("an angle")]
}

fn robot_file(dir: &Path) -> String {
    // the paper's robot with both magnets at psi −90° from the start: a strongly bent shape
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/robots/paper-rmcr.toml"))
        .expect("the example robot");
    let bent = text.replace("moment_angle_deg = 0.0", "moment_angle_deg = -90.0");
    assert_eq!(bent.matches("moment_angle_deg = -90.0").count(), 2, "both magnets set");
    let path = dir.join("bent.toml");
    std::fs::write(&path, bent).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn solve_a_one_point_workspace_sweep_and_a_one_step_scenario_agree() {
    let dir = std::env::temp_dir().join(format!("rmcr-one-ramp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let robot = robot_file(&dir);
    for model in ["pcc", "rod"] {
        let solved = rmcr(&[
            "solve",
            "--model",
            model,
            "--robot",
            "paper-rmcr",
            "--field-mt",
            "4",
            "--field-deg",
            "90",
            "--psi",
            "MRM-1=-90",
            "--psi",
            "MRM-2=-90",
            "--json",
        ]);
        assert_eq!((&solved["converged"], &solved["stable"]), (&Value::Bool(true), &Value::Bool(true)), "{model}");
        let solve_tip = tip(&solved["tip"]["position_mm"], &solved["tip"]["angle_deg"]);
        assert!((solve_tip[2] - 90.0).abs() > 30.0, "{model}: a bent shape, tip {solve_tip:?}");

        // The sweep's grid at 90°: field directions 0°, 90°, …, and psi −90° for both magnets.
        let out = dir.join(format!("workspace-{model}"));
        let o = Command::new(env!("CARGO_BIN_EXE_rmcr"))
            .args(["workspace", "--model", model, "--grid-deg", "90", "--psi-min-deg", "-90", "--psi-max-deg", "0"])
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run rmcr workspace");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let sweep: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("workspace-sweep.json")).unwrap()).unwrap();
        let samples = sweep["rmcr"]["samples"].as_array().expect("the sweep's samples");
        let point = samples
            .iter()
            .find(|p| p["field_deg"] == 90.0 && p["psi_deg"] == serde_json::json!({"MRM-1": -90.0, "MRM-2": -90.0}))
            .expect("the sweep point at 90°, psi −90°");
        assert_eq!(tip(&point["tip_mm"], &point["tip_angle_deg"]), solve_tip, "{model}: sweep point = solve");

        // A scenario that starts at these controls and holds them for one step.
        let scenario = dir.join(format!("hold-{model}.toml"));
        std::fs::write(
            &scenario,
            format!(
                "robot = {robot:?}\nmodel = \"{model}\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n\
                 [[steps]]\nname = \"hold\"\nfield = {{ to_deg = 90.0 }}\n"
            ),
        )
        .unwrap();
        let sim = rmcr(&["simulate", scenario.to_str().unwrap(), "--model", model, "--json"]);
        let frames = sim["frames"].as_array().expect("frames");
        assert_eq!(frames.len(), 2, "{model}: the start and the one step");
        for f in frames {
            assert_eq!(
                tip(&f["tip"]["position_mm"], &f["tip"]["angle_deg"]),
                solve_tip,
                "{model}: frame {}",
                f["index"]
            );
            for (m, s) in f["modules"].as_array().unwrap().iter().zip(solved["modules"].as_array().unwrap()) {
                assert_eq!((&m["center_mm"], &m["axis_angle_deg"]), (&s["center_mm"], &s["axis_angle_deg"]), "{model}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
