//! `--model rod3d` end to end: `rmcr solve` (its 3D JSON report and the planar text),
//! `rmcr simulate`, and the errors for what rod3d does not offer.

use std::process::Command;

fn rmcr(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn json(args: &[&str]) -> serde_json::Value {
    let (ok, out, err) = rmcr(args);
    assert!(ok, "rmcr {args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("rmcr {args:?}: {e}\n{out}"))
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn solve_json_is_the_3d_report_and_equals_the_planar_rod_in_the_plane() {
    let args = ["solve", "--psi", "MRM-1=-90", "--json", "--model"];
    let r3 = json(&[&args[..], &["rod3d"]].concat());
    let rod = json(&[&args[..], &["rod"]].concat());
    assert_eq!(r3["model"], "rod3d");
    assert_eq!((r3["converged"].as_bool(), r3["stable"].as_bool()), (Some(true), Some(true)));
    for key in ["tip", "modules", "segments", "centerline_mm", "frames", "energy_mj", "min_eigenvalue"] {
        assert!(r3.get(key).is_some(), "missing {key}");
    }
    let tip = &r3["tip"];
    let p: Vec<f64> = tip["position_mm"].as_array().unwrap().iter().map(f).collect();
    assert_eq!(p.len(), 3);
    // in-plane loading: the planar rod's tip, in the plane, tangent at the planar angle
    assert!(p[2].abs() < 1e-9, "z = {}", p[2]);
    for k in 0..2 {
        let planar = f(&rod["tip"]["position_mm"][k]);
        assert!((p[k] - planar).abs() < 1e-9, "tip[{k}]: rod3d {} rod {planar}", p[k]);
    }
    let a = f(&rod["tip"]["angle_deg"]).to_radians();
    assert!((f(&tip["tangent"][0]) - a.cos()).abs() < 1e-9 && (f(&tip["tangent"][1]) - a.sin()).abs() < 1e-9);
    let q: Vec<f64> = tip["quaternion"].as_array().unwrap().iter().map(f).collect();
    assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12, "{q:?}");
    assert_eq!(r3["modules"][1]["moment_direction"].as_array().unwrap().len(), 3);
    assert_eq!(r3["segments"][0]["twist_deg_per_mm"].as_f64().map(f64::abs).map(|t| t < 1e-9), Some(true));
}

#[test]
fn solve_text_gives_the_planar_view_and_the_3d_tip() {
    let (ok, out, err) = rmcr(&["solve", "--model", "rod3d", "--psi", "MRM-1=-90"]);
    assert!(ok, "{err}");
    assert!(out.contains("(rod3d model): converged, stable"), "{out}");
    assert!(out.contains("tip in 3D: (-40.759, 50.993, 0.000) mm"), "{out}");
    let (_, rod, _) = rmcr(&["solve", "--model", "rod", "--psi", "MRM-1=-90"]);
    let tip_line = |s: &str| s.lines().find(|l| l.starts_with("tip:")).map(str::to_string);
    assert_eq!(tip_line(&out), tip_line(&rod));
}

#[test]
fn solve_rod3d_takes_the_rod_flags() {
    let base = ["solve", "--model", "rod3d", "--json"];
    let with = |extra: &[&str]| json(&[&base[..], extra].concat());
    let g = with(&["--gravity"]);
    assert!(f(&g["energy_mj"]["gravity"]) != 0.0);
    let off = with(&["--no-interaction"]);
    assert_eq!(f(&off["energy_mj"]["interaction"]), 0.0);
    assert!(f(&with(&[])["energy_mj"]["interaction"]) != 0.0);
    let fine = with(&["--elements-per-mm", "2"]);
    assert!(fine["centerline_mm"].as_array().unwrap().len() > with(&[])["centerline_mm"].as_array().unwrap().len());
    let (ok, _, err) = rmcr(&[&base[..], &["--elements-per-mm", "0"]].concat());
    assert!(!ok && err.contains("--elements-per-mm"), "{err}");
}

#[test]
fn what_rod3d_does_not_offer_is_a_clear_error() {
    let (ok, _, err) = rmcr(&["solve", "--model", "rod3d", "--sensitivities"]);
    assert!(!ok && err.contains("sensitivities are not offered for the rod3d model"), "{err}");
    let (ok, _, err) = rmcr(&["solve", "--model", "rod3d", "--interaction", "exact"]);
    assert!(!ok && err.contains("rod3d model takes point-dipole interaction only"), "{err}");
    let dir = std::env::temp_dir().join(format!("rmcr-rod3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("exact.toml");
    std::fs::write(
        &file,
        "name = \"x\"\nrobot = \"paper-rmcr\"\nmodel = \"rod3d\"\ninteraction = \"exact\"\n\n[[steps]]\nname = \"a\"\nfield = { to_deg = 0.0 }\n",
    )
    .unwrap();
    let (ok, _, err) = rmcr(&["simulate", file.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        !ok && err.contains("exact.toml:4: interaction") && err.contains("rod3d takes point dipoles only"),
        "{err}"
    );
}

#[test]
fn simulate_under_rod3d_follows_the_planar_rods_scenario_in_the_plane() {
    let args = ["simulate", "paper-mcr-sequence", "--json", "--model"];
    let r3 = json(&[&args[..], &["rod3d"]].concat());
    let rod = json(&[&args[..], &["rod"]].concat());
    let (a, b) = (r3["frames"].as_array().unwrap(), rod["frames"].as_array().unwrap());
    assert!(a.len() > 100 && a.len() == b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["converged"], true);
        for k in 0..2 {
            let (p, q) = (f(&x["tip"]["position_mm"][k]), f(&y["tip"]["position_mm"][k]));
            assert!((p - q).abs() < 1e-9, "frame {}: tip[{k}] rod3d {p} rod {q}", x["index"]);
        }
        let (p, q) = (f(&x["tip"]["angle_deg"]), f(&y["tip"]["angle_deg"]));
        assert!((p - q).abs() < 1e-9, "frame {}: angle rod3d {p} rod {q}", x["index"]);
    }
    assert_eq!(r3["events"].as_array().map(Vec::len), rod["events"].as_array().map(Vec::len));
}

/// `solve --model rod3d --svg` draws the equilibrium in three projections and an oblique view.
#[test]
fn solve_rod3d_svg_draws_four_views() {
    let path = std::env::temp_dir().join(format!("rmcr-solve-rod3d-{}.svg", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(["solve", "--model", "rod3d", "--field-mt", "4", "--svg", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(doc.descendants().filter(|n| n.has_tag_name("polyline")).count() >= 4 * 5);
    for view in ["top (x–y)", "front (x–z)", "side (y–z)", "oblique (isometric)", "rod3d, stable"] {
        assert!(svg.contains(view), "{view}");
    }
    let _ = std::fs::remove_file(&path);
}
