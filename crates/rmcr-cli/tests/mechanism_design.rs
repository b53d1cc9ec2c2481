//! `rmcr design spring` end to end.

use std::process::Command;

fn rmcr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rmcr"))
}

#[test]
fn design_spring_default_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("rmcr-design-{}", std::process::id()));
    let svg = dir.join("region.svg");
    let out = rmcr().args(["design", "spring", "--json", "--svg"]).arg(&svg).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["feasible_count"].as_u64().unwrap() > 0);
    let o = &v["optimum"];
    assert!(o["margin_a_mm"].as_f64().unwrap() >= 0.0 && o["margin_b_mm"].as_f64().unwrap() >= 0.0);
    assert!(
        std::fs::read_to_string(&svg).unwrap().contains("softest feasible spring, in the rightmost part of the region")
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn design_spring_user_file_infeasible_and_bad_key() {
    let dir = std::env::temp_dir().join(format!("rmcr-design-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("mrm.toml");
    std::fs::write(&f, "available_length_mm = 1.0\nwire_diameters_mm = [0.05]\n").unwrap();
    let out = rmcr().args(["design", "spring", "--config"]).arg(&f).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("no feasible spring") && text.contains("FAIL (a)"), "{text}");
    std::fs::write(&f, "available_length_mm = 6.0\nrotation = 90.0\n").unwrap();
    let out = rmcr().args(["design", "spring", "--config"]).arg(&f).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mrm.toml:2") && err.contains("rotation"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
