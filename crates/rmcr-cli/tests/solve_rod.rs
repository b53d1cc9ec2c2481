//! `rmcr solve --model rod` end to end.

use std::process::Command;

fn rmcr(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn rod_solve_after_step_1_reprogramming_converges() {
    let (ok, out, err) = rmcr(&["solve", "--model", "rod", "--psi", "MRM-1=-225", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["model"], "rod");
    assert_eq!(v["converged"], true);
    for key in ["stable", "iterations", "tip", "modules", "segments", "centerline_mm", "energy_mj", "min_eigenvalue"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["elastic", "field", "interaction", "gravity", "loads", "contact"] {
        assert!(v["energy_mj"][key].is_number(), "energy_mj.{key}");
    }
}

#[test]
fn rod_is_the_default_model_and_agrees_with_pcc_when_reduced() {
    let (ok, out, _) = rmcr(&["solve", "--psi", "MRM-1=-90", "--no-interaction", "--no-contact", "--json"]);
    assert!(ok);
    let rod: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(rod["model"], "rod");
    let (ok, out, _) = rmcr(&["solve", "--model", "pcc", "--psi", "MRM-1=-90", "--json"]);
    assert!(ok);
    let pcc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (a, b) = (rod["tip"]["angle_deg"].as_f64().unwrap(), pcc["tip"]["angle_deg"].as_f64().unwrap());
    assert!((a - b).abs() < 0.01, "rod {a} pcc {b}");
}

#[test]
fn rod_flags_are_checked() {
    let (ok, _, err) = rmcr(&["solve", "--model", "rod", "--elements-per-mm", "0"]);
    assert!(!ok && err.contains("--elements-per-mm"), "{err}");
    let (ok, _, err) = rmcr(&["solve", "--model", "pcc", "--no-contact"]);
    assert!(!ok && err.contains("rod and rod3d only"), "{err}");
    let (ok, out, err) = rmcr(&["solve", "--model", "rod", "--gravity", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["energy_mj"]["gravity"].as_f64().unwrap() != 0.0);
}

#[test]
fn interaction_flag_switches_to_the_exact_ring_interaction() {
    let energy = |model: &str| {
        let (ok, out, err) = rmcr(&["solve", "--interaction", model, "--json"]);
        assert!(ok, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["converged"], true);
        v["energy_mj"]["interaction"].as_f64().unwrap()
    };
    let (d, e) = (energy("dipole"), energy("exact"));
    // Straight robot, coaxial rings 41 mm apart: within 0.5 %, but not equal.
    assert!(d != e && ((d - e) / e).abs() < 5e-3, "{d} vs {e}");
    let (ok, _, err) = rmcr(&["solve", "--interaction", "exakt"]);
    assert!(!ok && err.contains("--interaction exakt") && err.contains("dipole"), "{err}");
    let (ok, _, err) = rmcr(&["solve", "--model", "pcc", "--interaction", "exact"]);
    assert!(!ok && err.contains("rod"), "{err}");
}
