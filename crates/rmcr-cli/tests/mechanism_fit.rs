//! `rmcr fit` end to end.

use std::process::Command;

fn rmcr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rmcr"))
}

fn example() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/data/sws_stiffness_synthetic.csv")
}

#[test]
fn fit_example_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("rmcr-fit-{}", std::process::id()));
    let svg = dir.join("fit.svg");
    let out =
        rmcr().arg("fit").arg(example()).args(["--model", "inverse", "--json", "--svg"]).arg(&svg).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a = v["parameters"][0]["value"].as_f64().unwrap();
    assert!((a - 48.54).abs() < 1.5, "a = {a}");
    assert!(v["r_squared"].as_f64().unwrap() > 0.98);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn fit_bad_cell_names_row_and_column() {
    let dir = std::env::temp_dir().join(format!("rmcr-fit-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.csv");
    std::fs::write(&f, "length_mm,stiffness_mn_per_mm\n4,12\n5,oops\n").unwrap();
    let out = rmcr().arg("fit").arg(&f).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv:3") && err.contains("stiffness_mn_per_mm") && err.contains("oops"), "{err}");
    std::fs::write(&f, "length_mm,stiffness_mn_per_mm\n4,12\n-5,3\n").unwrap();
    let err = String::from_utf8_lossy(&rmcr().arg("fit").arg(&f).output().unwrap().stderr).to_string();
    assert!(err.contains("bad.csv:3") && err.contains("length_mm") && err.contains("x > 0"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
