//! What a script reads from rmcr: the keys that are always there, the CSV files, the psi
//! named by module, and the notes on stderr that keep a user from misreading a result.

use std::path::PathBuf;
use std::process::{Command, Output};

fn rmcr(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("run rmcr");
    assert!(o.status.success(), "rmcr {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    o
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rmcr-contract-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn solve_json_always_carries_contacts_and_events() {
    for model in ["pcc", "rod"] {
        let v = json(&rmcr(&["solve", "--model", model, "--psi", "MRM-1=-90", "--json"]));
        assert!(v["contacts"].is_array() && v["events"].is_array(), "{model}: {v}");
        assert_eq!(v["model"], model);
    }
}

#[test]
fn solve_says_when_a_path_ends_on_another_branch() {
    let text = String::from_utf8(rmcr(&["solve", "--psi", "MRM-1=-225"]).stdout).unwrap();
    assert!(text.contains("ramps the field up from the straight robot") && text.contains("rmcr simulate"), "{text}");
    // the path's tip is the sequence's end of Step-1 (291°), not the one ramp's −25.6°
    assert!(text.contains("angle 290.9") || text.contains("angle 291.0"), "{text}");
    let plain = String::from_utf8(rmcr(&["solve", "--psi", "MRM-1=-30"]).stdout).unwrap();
    assert!(!plain.contains("another branch"), "{plain}");
}

#[test]
fn simulate_centerlines_and_csv() {
    let v = json(&rmcr(&["simulate", "paper-mcr-sequence", "--json", "--centerlines"]));
    let frames = v["frames"].as_array().unwrap();
    for f in frames {
        let line = f["centerline_mm"].as_array().unwrap();
        assert!(line.len() > 10 && line[0].as_array().unwrap().len() == 2, "{}", f["index"]);
    }
    assert!(v["heat"].as_array().unwrap().is_empty() && v["events"].is_array());
    let plain = json(&rmcr(&["simulate", "paper-mcr-sequence", "--json"]));
    assert!(plain["frames"][0].get("centerline_mm").is_none());

    let dir = tmp("csv");
    rmcr(&["simulate", "paper-sequence", "--csv", dir.to_str().unwrap()]);
    let frames = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
    let mut lines = frames.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frame,step,t_s,field_mt,field_deg,psi_MRM-2_deg,psi_MRM-1_deg,tip_x_mm,tip_y_mm,tip_angle_deg,in_contact,converged,stable"
    );
    assert_eq!(lines.count(), 901);
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    assert!(events.lines().any(|l| l.starts_with("attach,Step-1,psi MRM-1,")), "{events}");
    assert!(events.lines().any(|l| l.starts_with("detach,Step-4,psi MRM-1,")), "{events}");
    let lines = std::fs::read_to_string(dir.join("centerlines.csv")).unwrap();
    assert!(lines.starts_with("frame,point,x_mm,y_mm\n0,0,0.0,0.0\n"), "{}", &lines[..60]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_samples_name_each_psi_by_its_module() {
    let dir = tmp("sweep");
    rmcr(&["workspace", "--model", "pcc", "--grid-deg", "90", "--out", dir.to_str().unwrap()]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("workspace-sweep.json")).unwrap()).unwrap();
    assert_eq!(v["rmcr"]["modules"], serde_json::json!(["MRM-2", "MRM-1"]));
    let s = &v["rmcr"]["samples"][1];
    assert!(s["psi_deg"]["MRM-1"].is_number() && s["psi_deg"]["MRM-2"].is_number(), "{s}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn zero_coil_currents_are_said_on_stderr() {
    let o = rmcr(&["field", "--sources", "paper-hcs", "--at", "0,0,0", "--json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("carries no current") && err.contains("--field-mt"), "{err}");
    let o = rmcr(&["field", "--sources", "paper-hcs", "--field-mt", "4", "--at", "0,0,0", "--json"]);
    assert!(o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    let b = json(&o)["points"][0]["b_mt"][1].as_f64().unwrap();
    assert!((b - 4.0).abs() < 1e-6, "{b}");
}

#[test]
fn the_old_name_of_paper_sequence_still_runs_with_a_note() {
    let o = rmcr(&["simulate", "paper-sequence-mrm2-cw", "--json"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("deprecated"));
    assert_eq!(json(&o)["summary"]["scenario"], "paper-sequence");
}

#[test]
fn a_scenario_file_without_model_runs_rod() {
    let dir = tmp("nomodel");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("turn.toml");
    std::fs::write(
        &f,
        "robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n[[steps]]\nname = \"turn\"\nreprogram = { module = \"MRM-1\", to_deg = -225.0 }\n",
    )
    .unwrap();
    let v = json(&rmcr(&["simulate", f.to_str().unwrap(), "--json"]));
    assert_eq!(v["summary"]["model"], "rod");
    assert!(v["events"].as_array().unwrap().iter().any(|e| e["kind"] == "attach"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn refused_arguments_exit_2_and_failures_exit_1() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_rmcr"))
            .args(args)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .output()
            .unwrap()
            .status
            .code()
    };
    assert_eq!(run(&["solve", "--psi", "MRM-9=3"]), Some(2));
    assert_eq!(run(&["solve", "--field-mt", "x"]), Some(2));
    assert_eq!(run(&["simulate", "no-such-scenario"]), Some(2));
    assert_eq!(run(&["check", "Cargo.toml"]), Some(1));
}

#[test]
fn sma_sweep_takes_its_lists_comma_or_space_separated() {
    let a = json(&rmcr(&["sma", "sweep", "--currents-ma", "120,130", "--preloads-mn", "49", "--json"]));
    let b = json(&rmcr(&["sma", "sweep", "--currents-ma", "120", "130", "--preloads-mn", "49", "--json"]));
    assert_eq!(a, b);
}

#[test]
fn field_reads_points_from_csv_writes_csv_and_maps_carry_their_values() {
    let dir = tmp("field");
    std::fs::create_dir_all(&dir).unwrap();
    let pts = dir.join("p.csv");
    std::fs::write(&pts, "x,y,z\n0,0,0\n# a comment\n10,0,0\n").unwrap();
    let out = dir.join("b.csv");
    let v = json(&rmcr(&[
        "field",
        "--field-mt",
        "4",
        "--at",
        "0,0,5",
        "--points",
        pts.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(v["points"].as_array().unwrap().len(), 3);
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("x_mm,y_mm,z_mm,bx_mt,by_mt,bz_mt,dbx_dx,"), "{csv}");
    assert_eq!(csv.lines().count(), 4);
    let by: f64 = csv.lines().nth(2).unwrap().split(',').nth(4).unwrap().parse().unwrap();
    assert!((by - 4.0).abs() < 1e-9, "{csv}");
    std::fs::write(&pts, "0,0\n").unwrap();
    let o =
        Command::new(env!("CARGO_BIN_EXE_rmcr")).args(["field", "--points", pts.to_str().unwrap()]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("p.csv:1: expected three numbers"), "{o:?}");
    let m = json(&rmcr(&["field", "map", "--field-mt", "4", "--resolution", "5", "--json"]));
    let grid = m["b_mt_grid"].as_array().unwrap();
    assert_eq!((grid.len(), grid[0].as_array().unwrap().len(), m["u_mm"].as_array().unwrap().len()), (5, 5, 5));
    assert!((grid[2][2].as_f64().unwrap() - 4.0).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn workspace_compares_your_robot_with_its_own_magnets_fixed() {
    let dir = tmp("own");
    std::fs::create_dir_all(&dir).unwrap();
    let robot = "name = \"mine\"\n[[parts]]\nkind = \"segment\"\nname = \"S\"\nlength_mm = 20.0\nouter_diameter_mm = 3.0\nmaterial = \"dragon-skin-30\"\n[[parts]]\nkind = \"module\"\nname = \"M\"\nlength_mm = 8.0\ndiameter_mm = 5.0\nreprogrammable = true\nmoment_a_m2 = 0.02\n";
    std::fs::write(dir.join("mine.toml"), robot).unwrap();
    let scen = "robot = \"mine.toml\"\n[field]\nmagnitude_mt = 4.0\n[[steps]]\nname = \"turn\"\nreprogram = { module = \"M\", to_deg = -120.0 }\n[[steps]]\nname = \"field\"\nfield = { to_deg = 0.0 }\n";
    std::fs::write(dir.join("s.toml"), scen).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(["workspace", "--rmcr", "s.toml", "--grid-deg", "45", "--field-mt", "8"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("(mine over s (magnets fixed))") && !text.contains("paper:"), "{text}");
    let v = json(&rmcr(&[
        "workspace",
        "--rmcr",
        dir.join("s.toml").to_str().unwrap(),
        "--grid-deg",
        "45",
        "--field-mt",
        "8",
        "--json",
    ]));
    assert_eq!(v["sweep"]["grid"]["field_mt"], 8.0);
    // the fixed robot has one grid point per field direction: 360 / 45
    assert_eq!(v["sweep"]["mcr"]["points"], 8);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_error_in_a_part_names_the_part() {
    let dir = tmp("partname");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("r.toml");
    std::fs::write(&f, "name = \"r\"\n[[parts]]\nkind = \"segment\"\nname = \"Segment-2\"\nlength_mm = -3\nouter_diameter_mm = 3\nmaterial = \"dragon-skin-30\"\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr")).args(["check", f.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("r.toml:5: parts[1].length_mm: -3") && err.contains("(part 'Segment-2')"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_magnet_field_map_shows_the_magnet_and_the_field_direction() {
    let dir = tmp("magmap");
    let svg = dir.join("m.svg");
    rmcr(&[
        "field",
        "map",
        "--sources",
        "examples/sources/steering-magnet.toml",
        "--half-width-mm",
        "100",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("log10 |B / mT|") && !text.contains("B_centre"), "magnets get no deviation panel");
    let coils = dir.join("c.svg");
    rmcr(&["field", "map", "--field-mt", "4", "--svg", coils.to_str().unwrap()]);
    assert!(std::fs::read_to_string(&coils).unwrap().contains("B_centre"));
    std::fs::remove_dir_all(&dir).ok();
}

/// `simulate --json` streams its frames; what it prints is, byte for byte, the
/// `simulation.json` that `--out` writes from the run in memory (with and without
/// centrelines, for both models), and a run that fails before its output leaves the first
/// buffer prints no partial JSON.
#[test]
fn streamed_simulate_json_is_the_simulation_json_of_out() {
    for model in ["pcc", "rod"] {
        for centerlines in [false, true] {
            let dir = tmp(&format!("stream-{model}-{centerlines}"));
            let dir_s = dir.to_str().unwrap();
            let mut args = vec!["simulate", "paper-sequence", "--model", model];
            if centerlines {
                args.push("--centerlines");
            }
            let streamed = rmcr(&[args.as_slice(), &["--json"]].concat()).stdout;
            rmcr(&[args.as_slice(), &["--out", dir_s]].concat());
            let file = std::fs::read(dir.join("simulation.json")).unwrap();
            assert!(streamed.strip_suffix(b"\n") == Some(file.as_slice()), "{model}, centerlines {centerlines}");
            let v: serde_json::Value = serde_json::from_slice(&file).unwrap();
            let frames = v["frames"].as_array().unwrap();
            assert_eq!(frames.len(), 901);
            assert_eq!(frames[0]["centerline_mm"].is_array(), centerlines, "{model}");
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(["simulate", "paper-hcs-sequence", "--model", "pcc", "--json"])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stderr).contains("uniform fields only"));
}
