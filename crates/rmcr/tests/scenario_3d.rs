//! Scenarios in 3D (docs/scenarios.md, "Obstacles and 3D field steps"): obstacles and field
//! steps to 3D directions read with located errors, taken by the rod3d model only, and the
//! frames' 3D block in the JSON (docs/json.md, "rmcr simulate").

use rmcr::models::ModelKind;
use rmcr::models::rod3d::vessel::{reach_into_vessel, vessel_model};
use rmcr::scenario::output::{JsonOptions, SimulationJson, write_json};
use rmcr::scenario::{Scenario, file, simulate};
use serde_json::Value;
use std::path::PathBuf;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn parse(text: &str) -> rmcr::Result<Scenario> {
    file::from_toml_str(text, "s.toml", None)
}

fn err(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

const HEAD: &str =
    "robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = 4.0\n[[steps]]\nname = \"a\"\nfield = { to_deg = 0.0 }\n";

/// The vessel example with the turn cut into `n` increments.
fn vessel(n: usize) -> Scenario {
    let mut s = file::from_path(&examples().join("scenarios/vessel-reach.toml")).unwrap();
    s.resolution = 90f64.to_radians() / n as f64;
    s
}

#[test]
fn obstacles_are_read_and_bad_ones_are_named_with_their_key() {
    let ok = format!(
        "{HEAD}[[obstacles]]\nname = \"floor\"\nplane = {{ point_mm = [0, 0, -5], normal = [0, 0, 2] }}\n\
         [[obstacles]]\nname = \"ball\"\nsphere = {{ center_mm = [20, 30, 0], radius_mm = 3 }}\n\
         [[obstacles]]\nname = \"tube\"\nvessel = {{ radius_mm = 6, centerline_mm = [[0, -5, 0], [0, 90, 0]] }}\n"
    );
    let s = parse(&ok).unwrap();
    // obstacles and no model key: the rod3d model
    assert_eq!(s.model, ModelKind::Rod3d);
    let names: Vec<&str> = s.obstacles.iter().map(|o| o.name()).collect();
    assert_eq!(names, ["floor", "ball", "tube"]);
    match &s.obstacles[0] {
        rmcr::models::rod3d::Obstacle::Plane { point, normal, .. } => {
            assert_eq!((point.z, normal.z), (-5e-3, 1.0));
        }
        other => panic!("{other:?}"),
    }
    let cases = [
        ("sphere = { center_mm = [0, 30, 9], radius_mm = 0 }", "obstacles[1] ('o').sphere.radius_mm", "radius"),
        (
            "sphere = { center_mm = [0, 30], radius_mm = 1 }",
            "obstacles[1] ('o').sphere.center_mm",
            "expected 3 numbers",
        ),
        (
            "plane = { point_mm = [0, 0, 0], normal = [0, 0, 0] }",
            "obstacles[1] ('o').plane.normal",
            "the normal is zero",
        ),
        (
            "vessel = { radius_mm = 6, centerline_mm = [[0, 0, 0]] }",
            "obstacles[1] ('o').vessel.centerline_mm",
            "at least two points",
        ),
        (
            "vessel = { radius_mm = 6, centerline_mm = [[0, 0, 0], [0, 0, 0]] }",
            "obstacles[1] ('o').vessel.centerline_mm[2]",
            "repeats point 1",
        ),
        (
            "vessel = { radius_mm = -6, centerline_mm = [[0, 0, 0], [0, 9, 0]] }",
            "obstacles[1] ('o').vessel.radius_mm",
            "radius",
        ),
        (
            "sphere = { center_mm = [0, 30, 9], radius_mm = 1 }\nplane = { point_mm = [0, 0, 0], normal = [0, 0, 1] }",
            "obstacles[1] ('o').sphere",
            "one shape",
        ),
        ("", "obstacles[1] ('o')", "needs one shape"),
        ("cube = 1", "obstacles[1]", "unknown field `cube`"),
    ];
    for (body, key, what) in cases {
        let e = err(&format!("{HEAD}[[obstacles]]\nname = \"o\"\n{body}\n"));
        assert!(e.contains(key) && e.contains(what) && e.contains("s.toml:"), "{body}: {e}");
    }
    let twice = format!(
        "{HEAD}[[obstacles]]\nname = \"o\"\nsphere = {{ center_mm = [0, 30, 9], radius_mm = 1 }}\n\
         [[obstacles]]\nname = \"o\"\nsphere = {{ center_mm = [0, 50, 9], radius_mm = 1 }}\n"
    );
    let e = err(&twice);
    assert!(e.contains("obstacle name 'o' is already used on line"), "{e}");
}

#[test]
fn field_steps_to_3d_directions_are_read_and_checked() {
    let step = |body: &str| format!("robot = \"paper-rmcr\"\n[[steps]]\nname = \"up\"\nfield = {{ {body} }}\n");
    let s = parse(&step("to_direction = [0, 0, 2], magnitude_mt = 3")).unwrap();
    assert_eq!(s.model, ModelKind::Rod3d, "a turn out of the plane and no model key: rod3d");
    match &s.steps[0].action {
        rmcr::scenario::Action::Field3 { to_direction, to_magnitude } => {
            assert_eq!(
                ([to_direction.x, to_direction.y, to_direction.z], *to_magnitude),
                ([0.0, 0.0, 1.0], Some(3e-3))
            );
        }
        other => panic!("{other:?}"),
    }
    // in the plane: every model, the file's default (rod)
    assert_eq!(parse(&step("to_direction = [1, 0, 0]")).unwrap().model, ModelKind::Rod);
    for (body, key, what) in [
        ("to_direction = [0, 0, 0]", "steps[1].field.to_direction", "the direction is zero"),
        ("to_direction = [0, 1]", "steps[1].field.to_direction", "expected 3 numbers"),
        ("to_direction = [0, 0, 1], to_deg = 3", "steps[1].field.to_deg", "not both"),
    ] {
        let e = err(&step(body));
        assert!(e.contains(key) && e.contains(what), "{body}: {e}");
    }
    // a planar model named in the file is refused at its key, naming what needs rod3d
    let e = err(&format!("model = \"pcc\"\n{}", step("to_direction = [0, 0, 1]")));
    assert!(e.contains("model") && e.contains("pcc model is planar") && e.contains("step 'up'"), "{e}");
    let e = err(&format!(
        "model = \"rod\"\n{HEAD}[[obstacles]]\nname = \"ball\"\nsphere = {{ center_mm = [0, 30, 9], radius_mm = 1 }}\n"
    ));
    assert!(e.contains("rod model is planar") && e.contains("obstacle 'ball'") && e.contains("rod3d"), "{e}");
}

/// `--model rod` or `pcc` on a scenario with obstacles or a turn out of the plane is an
/// error naming the obstacle or step and the model, before anything runs.
#[test]
fn planar_models_refuse_3d_scenarios_when_run() {
    let s = vessel(2);
    for kind in [ModelKind::Rod, ModelKind::Pcc] {
        let e = simulate::run(&s, kind).unwrap_err().to_string();
        assert!(e.contains("obstacle 'vessel'") && e.contains(&format!("the {} model", kind.name())), "{e}");
    }
    let mut no_obstacles = s.clone();
    no_obstacles.obstacles.clear();
    let e = simulate::run(&no_obstacles, ModelKind::Rod).unwrap_err().to_string();
    assert!(e.contains("step 'turn-up' turns the field out of the x–y plane") && e.contains("rod model"), "{e}");
}

/// A field step to an in-plane direction is the planar `to_deg` step (the short way), under
/// every model.
#[test]
fn an_in_plane_direction_step_is_the_planar_turn() {
    let text = |field: &str| {
        format!(
            "robot = \"paper-rmcr\"\nresolution_deg = 5\n[field]\nmagnitude_mt = 4.0\n[[steps]]\nname = \"r\"\n\
             reprogram = {{ module = \"MRM-1\", to_deg = -60 }}\n[[steps]]\nname = \"f\"\nfield = {{ {field} }}\n"
        )
    };
    let planar = parse(&text("to_deg = 0")).unwrap();
    let direction = parse(&text("to_direction = [1, 0, 0]")).unwrap();
    for kind in [ModelKind::Pcc, ModelKind::Rod, ModelKind::Rod3d] {
        let a = simulate::run(&planar, kind).unwrap();
        let b = simulate::run(&direction, kind).unwrap();
        assert_eq!(a.frames.len(), b.frames.len());
        for (f, g) in a.frames.iter().zip(&b.frames) {
            for k in 0..2 {
                assert!((f.tip.position_mm[k] - g.tip.position_mm[k]).abs() < 1e-9, "{kind:?} {f:?} {g:?}");
            }
            assert!((f.field_deg - g.field_deg).abs() < 1e-9);
        }
    }
}

/// The vessel scenario's frames are the library driver's reach (the same obstacle, the same
/// field turn): the scenario plumbing adds nothing; the wall is never entered and its
/// contact force is reported per obstacle in every frame.
#[test]
fn the_vessel_scenario_follows_the_library_reach() {
    let n = 10;
    let sim = simulate::run(&vessel(n), ModelKind::Rod3d).unwrap();
    let reach = reach_into_vessel(&vessel_model().unwrap(), n + 1).unwrap();
    assert_eq!(sim.frames.len(), reach.len());
    for (f, eq) in sim.frames.iter().zip(&reach) {
        let space = f.space.as_ref().expect("rod3d frames carry their 3D block");
        for k in 0..3 {
            assert!((space.tip.position_mm[k] - eq.tip.position_mm[k]).abs() < 1e-4, "{:?} {:?}", space.tip, eq.tip);
        }
        assert_eq!(space.obstacles.len(), 1);
        let o = &space.obstacles[0];
        assert!(o.obstacle == "vessel" && o.gap_mm > 0.0 && o.normal_force_mn >= 0.0, "{o:?}");
        assert!(f.converged && f.stable);
    }
    let last = sim.frames.last().unwrap().space.as_ref().unwrap();
    assert!(last.obstacles[0].normal_force_mn > 0.1 && last.tip.position_mm[2] > 5.0, "{last:?}");
    assert!((last.field_mt[2] - 4.0).abs() < 1e-12 && last.field_mt[1].abs() < 1e-12, "{:?}", last.field_mt);
}

/// The JSON of a rod3d run, parsed back: the planar frame fields are the projections of the
/// 3D block; the 3D centreline and frames come with `centerlines`; the streamed JSON is the
/// in-memory one byte for byte; planar models write no 3D block.
#[test]
fn rod3d_frames_in_json_carry_positions_and_orientations_in_3d() {
    let s = vessel(4);
    let model = simulate::model(&s, ModelKind::Rod3d).unwrap();
    let sim = simulate::run(&s, ModelKind::Rod3d).unwrap();
    for centerlines in [false, true] {
        let mut bytes = Vec::new();
        write_json(&model, &s, JsonOptions { centerlines, pretty: false }, &mut bytes).unwrap();
        let whole = serde_json::to_vec(&SimulationJson { sim: &sim, centerlines }).unwrap();
        assert!(bytes == whole, "streamed = in memory (centerlines {centerlines})");
        let v: Value = serde_json::from_slice(&bytes).unwrap();
        let frames = v["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 5);
        for f in frames {
            let sp = &f["space"];
            let tip3: Vec<f64> =
                sp["tip"]["position_mm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert_eq!(tip3.len(), 3);
            for k in 0..2 {
                assert_eq!(f["tip"]["position_mm"][k].as_f64().unwrap(), tip3[k], "planar tip = projection");
            }
            let q: Vec<f64> = sp["tip"]["quaternion"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12, "{q:?}");
            let modules = sp["modules"].as_array().unwrap();
            assert_eq!(modules.len(), 2);
            for (m, pm) in modules.iter().zip(f["modules"].as_array().unwrap()) {
                assert_eq!(m["name"], pm["name"]);
                assert_eq!(m["center_mm"][0], pm["center_mm"][0]);
                assert_eq!(m["center_mm"][1], pm["center_mm"][1]);
                assert!(m["axis"].as_array().unwrap().len() == 3 && m["quaternion"].as_array().unwrap().len() == 4);
            }
            let field = sp["field_mt"].as_array().unwrap();
            let b: f64 = field.iter().map(|x| x.as_f64().unwrap().powi(2)).sum::<f64>().sqrt();
            assert!((b - 4.0).abs() < 1e-12, "{field:?}");
            assert_eq!(sp["obstacles"][0]["obstacle"], "vessel");
            assert!(sp["obstacles"][0]["gap_mm"].as_f64().unwrap() > 0.0);
            match centerlines {
                false => assert!(sp.get("centerline_mm").is_none() && sp.get("frames").is_none()),
                true => {
                    let c3 = sp["centerline_mm"].as_array().unwrap();
                    let c2 = f["centerline_mm"].as_array().unwrap();
                    assert_eq!(c3.len(), c2.len());
                    assert_eq!(c3.last().unwrap()[2].as_f64().unwrap(), tip3[2]);
                    for (p, r) in c3.iter().zip(c2) {
                        assert_eq!((&p[0], &p[1]), (&r[0], &r[1]));
                    }
                    assert_eq!(sp["frames"].as_array().unwrap().len(), c3.len() - 1, "one frame per element");
                }
            }
        }
        let z = frames.last().unwrap()["space"]["tip"]["position_mm"][2].as_f64().unwrap();
        assert!(z > 5.0, "the tip has left the plane: z = {z}");
    }
    // planar models: no 3D block
    let planar = Scenario::builtin("paper-sequence").unwrap();
    let mut few = planar.clone();
    few.steps.truncate(1);
    few.resolution = 45f64.to_radians();
    let sim = simulate::run(&few, ModelKind::Rod).unwrap();
    let v = serde_json::to_value(&sim).unwrap();
    assert!(v["frames"].as_array().unwrap().iter().all(|f| f.get("space").is_none()));
}

/// A frame's report of a state its path has just ended at takes convergence and stability
/// from the solve and leaves the eigenvalues out; everything else is the full report's, and
/// the 3D block is the 3D report's. At other controls it analyses afresh.
#[test]
fn the_lean_frame_report_is_the_full_report_without_eigenvalues() {
    use rmcr::models::{Controls, FrameDetail, Model, ModelOptions, PathModel, ramp_from_straight};
    let robot = rmcr::robot::Robot::builtin("paper-rmcr").unwrap();
    let model = Model::new(ModelKind::Rod3d, &robot, &ModelOptions::default()).unwrap();
    let c = Controls::new(&robot).field_mt_deg(4.0, 60.0).psi_deg("MRM-1", -120.0).unwrap();
    let (state, _) = ramp_from_straight(&model, &c).unwrap();
    let full = model.report(&state, &c).unwrap();
    let full3 = model.report3(&state, &c).unwrap();
    let (lean, space) = model.frame_reports(&state, &c, FrameDetail::FULL, None).unwrap();
    let space = space.expect("a 3D block");
    assert!(full.min_eigenvalue.is_some_and(|l| l > 0.0) && lean.min_eigenvalue.is_none());
    assert_eq!((lean.converged, lean.stable), (full.converged, full.stable));
    assert_eq!((lean.tip, &lean.centerline_mm, &lean.modules), (full.tip, &full.centerline_mm, &full.modules));
    assert_eq!(lean.residual, full.residual);
    assert_eq!((space.tip, &space.centerline_mm, &space.modules), (full3.tip, &full3.centerline_mm, &full3.modules));
    // at other controls: the full analysis
    let other = c.clone().field_mt_deg(4.0, 61.0);
    let (again, _) = model.frame_reports(&state, &other, FrameDetail::LEAN, None).unwrap();
    assert!(again.min_eigenvalue.is_some() && again.centerline_mm.is_empty());
    // the magnets read off the frames are the 3D report's modules
    for (m, s) in model.magnets(&state, &c).unwrap().iter().zip(&full3.modules) {
        for k in 0..3 {
            assert!((m.position[k] * 1e3 - s.center_mm[k]).abs() < 1e-12 && (m.axis[k] - s.axis[k]).abs() < 1e-15);
            assert!((m.moment.normalize()[k] - s.moment_direction[k]).abs() < 1e-12);
        }
    }
}
