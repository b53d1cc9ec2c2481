//! `rmcr simulate`, `rmcr workspace` and `rmcr reproduce` end to end: outputs, errors, and
//! every figure file parsed back (SVG as XML, PNG and GIF decoded).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rmcr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr")).args(args).output().expect("run rmcr")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rmcr-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn stdout_json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

/// Parses one figure back; returns what kind it was.
fn parse_figure(path: &Path) -> &'static str {
    let bytes = std::fs::read(path).unwrap();
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let text = String::from_utf8(bytes).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(doc.root_element().tag_name().name(), "svg", "{}", path.display());
            assert!(doc.descendants().count() > 20, "{} is nearly empty", path.display());
            "svg"
        }
        Some("png") => {
            let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size()];
            let info = reader.next_frame(&mut buf).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(info.width > 100 && info.height > 100);
            // not a blank canvas
            assert!(buf.iter().any(|&b| b < 128), "{} is blank", path.display());
            "png"
        }
        Some("gif") => {
            let mut opts = gif::DecodeOptions::new();
            opts.set_color_output(gif::ColorOutput::RGBA);
            let mut d = opts.read_info(std::io::Cursor::new(bytes)).unwrap();
            let mut frames = 0;
            while let Some(f) = d.read_next_frame().unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
                // a drawn frame, not a blank one: white plus several colours
                let mut colours: Vec<&[u8]> = f.buffer.chunks_exact(4).collect();
                colours.sort_unstable();
                colours.dedup();
                assert!(colours.len() >= 4, "{}: frame {frames} has {} colours", path.display(), colours.len());
                frames += 1;
            }
            assert!(frames > 10, "{}: {frames} frames", path.display());
            "gif"
        }
        Some("json") => {
            let _: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            "json"
        }
        _ => "other",
    }
}

/// Parses every file under `dir` (recursively); returns their paths relative to `dir`.
fn parse_all(dir: &Path) -> Vec<String> {
    let mut names = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            parse_figure(&p);
            names.push(p.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/"));
        }
    }
    names.sort();
    names
}

#[test]
fn reproduce_writes_every_figure_and_the_summary_table() {
    let out = tmp("reproduce");
    let o = rmcr(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(out.to_str().unwrap()), "{stdout}");
    // stderr is not a terminal here: the sweep reports its progress in lines
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("sweep: 13848/13848 grid points in"), "{stderr}");
    let names = parse_all(&out);
    for stem in [
        "rmcr-filmstrip",
        "mcr-filmstrip",
        "rmcr-overlay",
        "workspace-overlay",
        "tip-angle",
        "tip-position",
        "workspace-sweep",
    ] {
        for ext in ["svg", "png"] {
            assert!(names.contains(&format!("{stem}.{ext}")), "{stem}.{ext} missing from {names:?}");
        }
    }
    for f in ["rmcr-sequence.gif", "mcr-sequence.gif", "summary.json", "summary.md", "workspace-sweep.json"] {
        assert!(names.contains(&f.to_string()), "{f} missing");
    }
    assert!(names.contains(&"heat-cool.svg".to_string()), "heat-cool.svg missing");
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("| quantity | paper | rmcr | note |"));
    assert!(md.contains("| RMCR tip angle range, sequence as run (deg), rod | −166 … 343 |"), "{md}");
    assert!(md.contains("| RMCR tip angle range, sequence as run (deg), pcc | −166 … 343 |"), "{md}");
    for f in ["pcc/rmcr-filmstrip.svg", "as-written/rmcr-filmstrip.svg", "design_region.svg", "sma_sweep.svg"] {
        assert!(names.contains(&f.to_string()), "{f} missing from {names:?}");
    }
    assert!(md.contains("| reprogramming time, heat + cool (s), pcc / rod | ≈ 10 |"), "{md}");
    assert!(md.contains("| 193 |"), "{md}");
    // like with like first: the ranges with the base rotation open the table
    let head = md.find("## Fig. 11, like with like").expect("headline group");
    for later in ["## Figs. 3, 6–8", "## Fig. 9", "## Figs. 10–11", "## Beyond the paper", "## Readings of the paper"]
    {
        assert!(md.find(later).is_some_and(|i| i > head), "{later} after the headline in {md}");
    }
    let first_row = &md[head..].lines().find(|l| l.starts_with("| RMCR")).unwrap().to_string();
    assert!(
        first_row.starts_with("| RMCR tip angle range with the base rotation (deg), rod | −166 … 343 |"),
        "{first_row}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rows = summary["rows"].as_array().unwrap();
    assert!(rows.len() >= 12);
    for r in rows {
        for k in ["group", "quantity", "note"] {
            assert!(r[k].is_string(), "{r}");
        }
        for k in ["paper", "rmcr"] {
            // numbers are numbers, never formatted strings with a minus sign of either kind
            if let Some(s) = r[k].as_str() {
                assert!(!s.contains('−') && !s.starts_with('-'), "{k} of {r}");
            }
        }
    }
    let headline = &rows[0];
    assert_eq!(headline["paper"], serde_json::json!({ "min": -166, "max": 343 }), "{headline}");
    assert!(headline["rmcr"]["min"].is_number() && headline["rmcr"]["max"].is_number(), "{headline}");
    // the readings of the paper: Segment-2 13 / 26 mm × Step-2 as printed / toward MRM-1
    let readings = summary["readings"].as_array().unwrap();
    assert_eq!(readings.len(), 4);
    let reading = |mm: f64, scenario: &str| {
        readings
            .iter()
            .find(|r| r["segment_2_mm"] == mm && r["scenario"] == scenario)
            .unwrap_or_else(|| panic!("{mm} {scenario}"))
    };
    let holds = |r: &serde_json::Value| {
        r["findings"].as_array().unwrap().iter().map(|f| f["holds"] == true).collect::<Vec<_>>()
    };
    let rmcr = reading(26.0, "paper-sequence");
    assert_eq!(rmcr["rmcr_default"], true);
    assert_eq!(rmcr["model"], "rod");
    assert_eq!(holds(rmcr), [true; 4], "{rmcr}");
    let printed = reading(26.0, "paper-sequence-as-written");
    assert_eq!(holds(printed), [false, false, false, true], "{printed}");
    assert!(printed["findings"][0]["detail"].as_str().unwrap().contains("detach in Step-2"), "{printed}");
    let short = reading(13.0, "paper-sequence");
    assert!(short["findings"][0]["detail"].as_str().unwrap().contains("attach in Step-2"), "{short}");
    assert!(md.contains("| 26 mm | toward MRM-1 (psi 0 → −45°) (rmcr: `paper-sequence`) | yes:"), "{md}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn simulate_json_has_frames_events_and_summary() {
    let v = stdout_json(&rmcr(&["simulate", "paper-mcr-sequence", "--json"]));
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 361);
    assert!(v["events"].is_array());
    let s = &v["summary"];
    for k in ["tip_angle_min_deg", "tip_angle_max_deg", "tip_angle_range_deg"] {
        assert!(s[k].is_f64(), "{k}");
    }
    assert!(s["tip_bbox"]["min_mm"].is_array() && s["tip_bbox"]["max_mm"].is_array());
    let f = &frames[50];
    assert_eq!(f["step"], "Step-3a");
    for k in ["field_mt", "field_deg", "tip", "modules", "pairs", "contacts", "in_contact"] {
        assert!(!f[k].is_null(), "frame lacks {k}");
    }
    assert!(f["modules"][0]["psi_deg"].is_f64());
    assert!(f["pairs"][0]["gap_mm"].is_f64());
}

#[test]
fn simulate_heat_step_reports_time_and_reprogramming() {
    let v = stdout_json(&rmcr(&["simulate", "mrm1-heat-cool", "--json"]));
    let frames = v["frames"].as_array().unwrap();
    let last = frames.last().unwrap();
    assert!((last["t_s"].as_f64().unwrap() - 16.0).abs() < 1e-6);
    assert!(last["heat"]["temperature_c"].is_f64() && last["heat"]["motion"].is_string());
    assert!(frames[0]["heat"].is_null() && frames[0]["t_s"] == 0.0);
    let h = &v["heat"][0];
    assert_eq!(h["module"], "MRM-1");
    assert!(h["rise_time_s"].is_f64() && h["return_time_s"].is_f64());
    let t = v["summary"]["reprogramming_time_s"].as_f64().unwrap();
    assert!((8.0..=14.0).contains(&t), "{t}");
    let o = rmcr(&["simulate", "mrm1-heat-cool"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("heat Step-1 MRM-1: 130 mA") && text.contains("reprogramming time (heat + cool)"), "{text}");

    // A bad heat step names file, line and key.
    let dir = tmp("heat-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        "robot = \"paper-rmcr\"\n[[steps]]\nname = \"h\"\nheat = { module = \"MRM-1\", current_ma = -5.0, duration_s = 1.0 }\n",
    )
    .unwrap();
    let o = rmcr(&["simulate", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:4") && err.contains("steps[1].heat.current_ma"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_out_writes_figures_that_parse() {
    let out = tmp("simulate");
    let o = rmcr(&["simulate", "paper-mcr-sequence", "--model", "pcc", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    let names = parse_all(&out);
    assert!(names.contains(&"filmstrip.svg".to_string()) && names.contains(&"sequence.gif".to_string()), "{names:?}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn simulate_bad_scenario_names_file_line_and_key() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        "robot = \"paper-mcr\"\n[[steps]]\nname = \"s\"\nreprogram = { module = \"MRM-2\", to_deg = 45.0 }\n",
    )
    .unwrap();
    let o = rmcr(&["simulate", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("{}:4", path.display())) && err.contains("steps[1].reprogram.module"), "{err}");
    let o = rmcr(&["simulate", "no-such-scenario"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("paper-sequence") && err.contains("paper-mcr-sequence"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A field beyond the models' limit is refused when the file is read, at the step's key (a
/// failure inside a run names the scenario, step, control and value: `scenario_errors.rs`).
#[test]
fn simulate_failure_names_the_step_the_control_and_the_value() {
    let dir = tmp("fails");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("strong.toml");
    std::fs::write(
        &path,
        "name = \"too-strong\"\nrobot = \"paper-rmcr\"\nresolution_mt = 60000.0\n[field]\nmagnitude_mt = 4.0\n\
         [[steps]]\nname = \"bend\"\nreprogram = { module = \"MRM-1\", to_deg = -10.0 }\n\
         [[steps]]\nname = \"overdrive\"\nfield = { magnitude_mt = 200000.0 }\n",
    )
    .unwrap();
    for model in ["rod", "pcc"] {
        let o = rmcr(&["simulate", path.to_str().unwrap(), "--model", model, "--json"]);
        assert!(!o.status.success());
        assert!(o.stdout.is_empty(), "{model}: no JSON for a failed run");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("strong.toml:11: steps[2].field.magnitude_mt: 200000 is out of range"), "{model}: {err}");
        assert!(err.contains("0 ≤ magnitude ≤ 100000 mT"), "{model}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn workspace_compares_the_sequences_and_sweeps_identically_serial_and_parallel() {
    let v = stdout_json(&rmcr(&["workspace", "--no-sweep", "--json"]));
    let c = &v["comparison"];
    let (r, m) = (c["rmcr"]["range_deg"].as_f64().unwrap(), c["mcr"]["range_deg"].as_f64().unwrap());
    let inc = c["increase_percent"].as_f64().unwrap();
    assert!((inc - (r - m) / m * 100.0).abs() < 1e-9);
    // the base rotation mirrors about the base angle (90°): the joined range can only grow
    let rb = &c["rmcr_with_base_rotation"];
    assert!(rb["range_deg"].as_f64().unwrap() >= r);
    let (lo, hi) = (c["rmcr"]["min_deg"].as_f64().unwrap(), c["rmcr"]["max_deg"].as_f64().unwrap());
    assert!((rb["min_deg"].as_f64().unwrap() - lo.min(180.0 - hi)).abs() < 1e-9);
    assert!(v["sweep"].is_null());
    let args = ["workspace", "--grid-deg", "60", "--json"];
    let par = rmcr(&args);
    let ser = rmcr(&[&args[..], &["--serial"]].concat());
    assert_eq!(stdout_json(&par), stdout_json(&ser));
    assert!(stdout_json(&par)["sweep"]["rmcr"]["reached"].as_u64().unwrap() > 100);
    let bad = rmcr(&["workspace", "--grid-deg", "0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--grid-deg"));
}

#[test]
fn coil_driven_scenario_frames_carry_the_currents() {
    let o = rmcr(&["simulate", "paper-hcs-sequence", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = stdout_json(&o);
    assert_eq!(v["summary"]["all_converged_stable"], true);
    let f0 = &v["frames"][0]["drive"];
    assert_eq!(f0["sources"], "paper-hcs");
    let iy = f0["coil_currents_a"][1].as_f64().unwrap();
    assert!(iy > 2.0 && iy < 2.5, "{iy}");
    assert!((f0["coil_field_mt"][1].as_f64().unwrap() - 4.0).abs() < 1e-9);
    // pcc cannot take the coils' non-uniform field.
    let o = rmcr(&["simulate", "paper-hcs-sequence", "--model", "pcc"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("pcc") && err.contains("uniform"), "{err}");
}

/// The vessel example runs from the repository's examples (rod3d, obstacles, a turn out of
/// the plane) and draws its 3D views: the four-view SVG with the vessel, the GIF of every
/// frame, and the JSON frames with their 3D block; a planar `--model` is refused naming the
/// obstacle.
#[test]
fn the_vessel_example_runs_and_draws_its_3d_views() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/vessel-reach.toml");
    let dir = tmp("vessel");
    let o = rmcr(&["simulate", example, "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("vessel-reach on paper-rmcr (rod3d model): 101 frames"), "{text}");
    let names = parse_all(&dir);
    for f in ["views3d.svg", "views3d.gif", "simulation.json", "filmstrip.svg"] {
        assert!(names.iter().any(|n| n == f), "{f} in {names:?}");
    }
    let svg = std::fs::read_to_string(dir.join("views3d.svg")).unwrap();
    for view in ["top (x–y)", "front (x–z)", "side (y–z)", "oblique (isometric)", "frame 100 of 100"] {
        assert!(svg.contains(view), "{view}");
    }
    let sim: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("simulation.json")).unwrap()).unwrap();
    let last = sim["frames"].as_array().unwrap().last().unwrap();
    assert!(last["space"]["tip"]["position_mm"][2].as_f64().unwrap() > 5.0, "{last}");
    assert!(last["space"]["obstacles"][0]["normal_force_mn"].as_f64().unwrap() > 0.1, "{last}");
    let _ = std::fs::remove_dir_all(&dir);
    let o = rmcr(&["simulate", example, "--model", "rod"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("obstacle 'vessel'") && err.contains("rod model"), "{err}");
}
