//! `rmcr field`, `rmcr field map` and `rmcr coils currents`, including bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn stdout_json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn stderr(out: &Output) -> String {
    assert!(!out.status.success(), "expected failure, stdout: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rmcr-field-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const MU0: f64 = 1.256_637_062_12e-6;

#[test]
fn loop_file_on_axis_matches_the_closed_form() {
    let path = temp("loop.toml");
    std::fs::write(
        &path,
        "[[sources]]\nkind = \"coil\"\nradius_mm = 40.0\nturns = 100\ncurrent_a = 2.0\nposition_mm = [0.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\n",
    )
    .unwrap();
    let out = rmcr(&[
        "field",
        "--sources",
        path.to_str().unwrap(),
        "--at",
        "0,0,0",
        "--at",
        "0,0,-30",
        "--at",
        "25,10,5",
        "--json",
    ]);
    let v = stdout_json(&out);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 3);
    for (p, z_mm) in pts.iter().zip([0.0, -30.0]) {
        let (a, z) = (0.04, z_mm * 1e-3);
        let expect_mt = MU0 * 200.0 * a * a / (2.0 * (a * a + z * z) * (a * a + z * z).sqrt()) * 1e3;
        let bz = p["b_mt"][2].as_f64().unwrap();
        assert!((bz - expect_mt).abs() < 1e-12 * expect_mt, "{bz} vs {expect_mt}");
        assert_eq!(p["at_mm"][2].as_f64().unwrap(), z_mm);
    }
    // The gradient is 3×3, divergence-free and symmetric (no current at the point).
    let g: Vec<Vec<f64>> = serde_json::from_value(pts[2]["gradient_mt_per_mm"].clone()).unwrap();
    assert_eq!(g.len(), 3);
    let scale = g.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    assert!((g[0][0] + g[1][1] + g[2][2]).abs() < 1e-10 * scale);
    assert!((g[0][2] - g[2][0]).abs() < 1e-10 * scale);
}

#[test]
fn paper_hcs_field_and_coil_currents() {
    let v = stdout_json(&rmcr(&[
        "field",
        "--sources",
        "paper-hcs",
        "--field-mt",
        "4",
        "--field-deg",
        "90",
        "--at",
        "0,0,0",
        "--json",
    ]));
    let b = &v["points"][0]["b_mt"];
    assert!(b[0].as_f64().unwrap().abs() < 1e-12 && (b[1].as_f64().unwrap() - 4.0).abs() < 1e-12);

    let v = stdout_json(&rmcr(&[
        "coils",
        "currents",
        "--field-mt",
        "8",
        "--field-deg",
        "45",
        "--elevation-deg",
        "-20",
        "--json",
    ]));
    let i: Vec<f64> = serde_json::from_value(v["currents_a"].clone()).unwrap();
    assert!(i[0] > 0.0 && i[1] > 0.0 && i[2] < 0.0, "{i:?}");
    let b: Vec<f64> = serde_json::from_value(v["centre_b_mt"].clone()).unwrap();
    let (a, e) = (45f64.to_radians(), (-20f64).to_radians());
    let want = [8.0 * e.cos() * a.cos(), 8.0 * e.cos() * a.sin(), 8.0 * e.sin()];
    for k in 0..3 {
        assert!((b[k] - want[k]).abs() < 1e-9, "{b:?} vs {want:?}");
    }
    assert_eq!(v["pairs"][2]["name"], "z pair");
    assert_eq!(v["pairs"][2]["max_current_a"], 5.0);
}

#[test]
fn coil_currents_refuse_beyond_a_limit_and_name_it() {
    let e = stderr(&rmcr(&["coils", "currents", "--field-mt", "9.5", "--field-deg", "90"]));
    assert!(e.contains("y pair") && e.contains("limit of 5"), "{e}");
    let e = stderr(&rmcr(&["coils", "currents", "--field-mt", "-1", "--field-deg", "0"]));
    assert!(e.contains("'--field-mt") && e.contains("-1 is out of range"), "{e}");
    let path = temp("no-system.toml");
    std::fs::write(&path, "[[sources]]\nkind = \"uniform\"\nb_mt = [1, 0, 0]\n").unwrap();
    let e = stderr(&rmcr(&[
        "coils",
        "currents",
        "--field-mt",
        "1",
        "--field-deg",
        "0",
        "--sources",
        path.to_str().unwrap(),
    ]));
    assert!(e.contains("no helmholtz-system"), "{e}");
}

#[test]
fn field_bad_input_is_reported() {
    let e = stderr(&rmcr(&["field", "--at", "1,2"]));
    assert!(e.contains("--at 1,2") && e.contains("X,Y,Z"), "{e}");
    let e = stderr(&rmcr(&["field", "--sources", "paper-hcs"]));
    assert!(e.contains("--at"), "{e}");
    let e = stderr(&rmcr(&["field", "--sources", "no-such-set", "--at", "0,0,0"]));
    assert!(e.contains("no-such-set") && e.contains("paper-hcs"), "{e}");
    let path = temp("bad.toml");
    std::fs::write(
        &path,
        "[[sources]]\nkind = \"cylinder\"\ndiameter_mm = 3\nheight_mm = -1\npolarization_t = [0, 0, 1]\n",
    )
    .unwrap();
    let e = stderr(&rmcr(&["field", "--sources", path.to_str().unwrap(), "--at", "0,0,5"]));
    assert!(e.contains("bad.toml:4") && e.contains("height_mm"), "{e}");
    let v = stdout_json(&rmcr(&["field", "--at", "-1,-2,-3", "--json"]));
    assert_eq!(v["points"][0]["at_mm"][0], -1.0);
}

#[test]
fn field_map_writes_svg_and_png_and_summarises() {
    let (svg, png) = (temp("map.svg"), temp("map.png"));
    let v = stdout_json(&rmcr(&[
        "field",
        "map",
        "--sources",
        "paper-hcs",
        "--field-mt",
        "4",
        "--field-deg",
        "0",
        "--plane",
        "xz",
        "--resolution",
        "21",
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--json",
    ]));
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg") && svg_text.contains("(mT)"));
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[1..4], b"PNG");
    let dev = v["max_deviation_percent"].as_f64().unwrap();
    assert!(dev > 0.1 && dev < 3.0, "{dev}");
    assert!((v["centre_b_mt"][0].as_f64().unwrap() - 4.0).abs() < 1e-12);
    let e = stderr(&rmcr(&["field", "map", "--resolution", "1", "--json"]));
    assert!(e.contains("--resolution 1"), "{e}");
    let e = stderr(&rmcr(&["field", "map"]));
    assert!(e.contains("--svg"), "{e}");
}
