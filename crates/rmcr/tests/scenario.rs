//! Scenarios: file format and its errors, the built-in paper sequences, the simulator's
//! bookkeeping (increments, unwrapping, event mapping), the MCR's lag and the sweep.

use rmcr::models::pcc::{PccModel, PccOptions};
use rmcr::models::{Controls, Equilibrium, Event, EventKind, MagnetPose, ModelKind, ModuleState, PathModel, TipPose};
use rmcr::nalgebra::Vector3;
use rmcr::robot::Robot;
use rmcr::scenario::sweep::{self, SweepGrid};
use rmcr::scenario::{Scenario, checks, file, simulate};
use rmcr::{Error, Result};

mod common;
use common::{input_error, parse};

const HEAD: &str = "robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n";

#[test]
fn paper_sequence_has_the_papers_steps() {
    let s = Scenario::builtin("paper-sequence").unwrap();
    let names: Vec<&str> = s.steps.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["Step-1", "Step-2", "Step-3a", "Step-3b", "Step-3c", "Step-4", "Step-5"]);
    assert!((s.field_magnitude - 4e-3).abs() < 1e-15);
    assert!((s.field_angle.to_degrees() - 90.0).abs() < 1e-12);
    let mcr = Scenario::builtin("paper-mcr-sequence").unwrap();
    assert_eq!(mcr.robot.name, "paper-mcr");
    assert_eq!(mcr.steps.len(), 3);
}

/// A scenario file without `model` runs the rod model, like the built-ins and `rmcr solve`:
/// its recorded model is rod, and a full turn of MRM-1 at 4 mT brings the modules into
/// contact (which the pcc model, having no magnet–magnet interaction, cannot show).
#[test]
fn a_scenario_without_model_runs_the_rod_model() {
    let s =
        parse(&format!("{HEAD}[[steps]]\nname = \"turn\"\nreprogram = {{ module = \"MRM-1\", to_deg = -225.0 }}\n"))
            .unwrap();
    assert_eq!(s.model, ModelKind::Rod);
    let sim = simulate::run(&s, s.model).unwrap();
    assert_eq!(sim.summary.model, "rod");
    assert!(sim.events.iter().any(|e| e.kind == EventKind::Attach), "{:?}", sim.events);
    let with_pcc = parse(&format!(
        "model = \"pcc\"\n{HEAD}[[steps]]\nname = \"turn\"\nreprogram = {{ module = \"MRM-1\", to_deg = -225.0 }}\n"
    ))
    .unwrap();
    assert_eq!(with_pcc.model, ModelKind::Pcc);
}

#[test]
fn unknown_key_is_located() {
    let (line, key, _) = input_error(&format!("{HEAD}resolutoin_deg = 1.0\n"));
    // HEAD ends in the [field] table, so the misspelt key is read as one of its keys.
    assert_eq!((line, key.as_str()), (Some(5), "field.resolutoin_deg"));
    let (line, key, _) =
        input_error(&format!("{HEAD}[[steps]]\nname = \"a\"\nreprogram = {{ module = \"MRM-1\", to = 3.0 }}\n"));
    assert_eq!(line, Some(7));
    assert_eq!(key, "steps[1].reprogram.to");
}

#[test]
fn reprogramming_a_fixed_magnet_is_an_error() {
    let text =
        "robot = \"paper-mcr\"\n[[steps]]\nname = \"Step-1\"\nreprogram = { module = \"MRM-1\", to_deg = -225.0 }\n";
    let (line, key, message) = input_error(text);
    assert_eq!(line, Some(4));
    assert_eq!(key, "steps[1].reprogram.module");
    assert!(message.contains("fixed magnet") && message.contains("none"), "{message}");
}

#[test]
fn unknown_module_lists_the_modules() {
    let (line, key, message) =
        input_error(&format!("{HEAD}[[steps]]\nname = \"a\"\nreprogram = {{ module = \"MRM-3\", to_deg = 1.0 }}\n"));
    assert_eq!((line, key.as_str()), (Some(7), "steps[1].reprogram.module"));
    assert!(message.contains("MRM-3") && message.contains("MRM-2, MRM-1"), "{message}");
}

#[test]
fn bad_numbers_and_shapes_are_located() {
    let step = "[[steps]]\nname = \"a\"\nfield = { to_deg = 0.0 }\n";
    for (extra, want_key) in [
        ("resolution_deg = 0.0\n", "resolution_deg"),
        ("resolution_deg = -1.0\n", "resolution_deg"),
        ("resolution_mt = 0.0\n", "resolution_mt"),
        ("model = \"fem\"\n", "model"),
    ] {
        let (line, key, message) = input_error(&format!("{extra}{HEAD}{step}"));
        assert_eq!((line, key.as_str()), (Some(1), want_key), "{extra}: {message}");
    }
    let (_, key, message) = input_error(&format!("model = \"fem\"\n{HEAD}{step}"));
    assert!(key == "model" && message.contains("pcc"), "{message}");
    // negative field magnitude
    let (line, key, _) = input_error(&format!("robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = -4.0\n{step}"));
    assert_eq!((line, key.as_str()), (Some(3), "field.magnitude_mt"));
    // a step that does both, and one that does nothing
    let (_, key, _) = input_error(&format!(
        "{HEAD}[[steps]]\nname = \"a\"\nfield = {{ to_deg = 0.0 }}\nreprogram = {{ module = \"MRM-1\", to_deg = 1.0 }}\n"
    ));
    assert_eq!(key, "steps[1].field");
    let (line, key, _) = input_error(&format!("{HEAD}[[steps]]\nname = \"a\"\n"));
    assert_eq!((line, key.as_str()), (Some(6), "steps[1]"));
    let (_, key, _) = input_error(&format!("{HEAD}[[steps]]\nname = \"a\"\nfield = {{}}\n"));
    assert_eq!(key, "steps[1].field");
    // duplicate step names, no steps, no robot, unknown robot
    let (line, key, message) = input_error(&format!("{HEAD}{step}{step}"));
    assert_eq!((line, key.as_str()), (Some(9), "steps[2].name"));
    assert!(message.contains("line 6"), "{message}");
    let (line, key, _) = input_error(HEAD);
    assert_eq!((line, key.as_str()), (None, "steps"));
    let (line, key, _) = input_error(&format!("[field]\nmagnitude_mt = 4.0\n{step}"));
    assert_eq!((line, key.as_str()), (None, "robot"));
    let (line, key, message) = input_error(&format!("robot = \"no-such-robot.toml\"\n{step}"));
    assert_eq!((line, key.as_str()), (Some(1), "robot"));
    assert!(message.contains("paper-rmcr"), "{message}");
}

#[test]
fn robot_path_is_relative_to_the_scenario_file() {
    let dir = std::env::temp_dir().join(format!("rmcr-scenario-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let robot = "name = \"one-magnet\"\n[[parts]]\nkind = \"segment\"\nname = \"S\"\nlength_mm = 20.0\nouter_diameter_mm = 3.0\nmaterial = \"dragon-skin-30\"\n[[parts]]\nkind = \"module\"\nname = \"M\"\nlength_mm = 5.0\ndiameter_mm = 4.0\nreprogrammable = true\nmoment_a_m2 = 0.02\n";
    std::fs::write(dir.join("robots/one.toml"), robot).unwrap();
    let scen = "robot = \"robots/one.toml\"\n[field]\nmagnitude_mt = 2.0\n[[steps]]\nname = \"turn\"\nreprogram = { module = \"M\", to_deg = 30.0 }\n";
    std::fs::write(dir.join("s.toml"), scen).unwrap();
    let s = file::from_path(&dir.join("s.toml")).unwrap();
    assert_eq!(s.robot.name, "one-magnet");
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    assert_eq!(sim.frames.len(), 31);
    assert!(sim.frames.iter().all(|f| f.pairs.is_empty()));
    // an error inside the robot file names the robot file
    std::fs::write(dir.join("robots/one.toml"), robot.replace("length_mm = 20.0", "length_mm = -20.0")).unwrap();
    match file::from_path(&dir.join("s.toml")) {
        Err(Error::Input { file, key, .. }) => {
            assert!(file.ends_with("one.toml"), "{file}");
            assert_eq!(key, "parts[1].length_mm");
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn paper_sequence_frames_follow_the_controls() {
    let s = Scenario::builtin("paper-sequence").unwrap();
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    // 1 start frame + 225 + 45 + 90 + 180 + 90 + 225 + 45 one-degree increments
    assert_eq!(sim.frames.len(), 901);
    assert!(sim.summary.all_converged_stable);
    let end = |name: &str| &sim.frames[sim.steps.iter().find(|st| st.name == name).unwrap().last_frame];
    let psi = |f: &rmcr::scenario::SimFrame, m: &str| f.modules.iter().find(|x| x.name == m).unwrap().psi_deg;
    assert!((psi(end("Step-1"), "MRM-1") + 225.0).abs() < 1e-9);
    assert!((psi(end("Step-2"), "MRM-2") + 45.0).abs() < 1e-9);
    assert!((end("Step-3a").field_deg - 0.0).abs() < 1e-9);
    assert!((end("Step-3b").field_deg - 180.0).abs() < 1e-9);
    assert!((end("Step-3c").field_deg - 90.0).abs() < 1e-9);
    assert!(psi(end("Step-5"), "MRM-2").abs() < 1e-9 && psi(end("Step-5"), "MRM-1").abs() < 1e-9);
    for w in sim.frames.windows(2) {
        // 1° control increments move the tip smoothly: no wrap-around jumps
        assert!((w[1].tip.angle_deg - w[0].tip.angle_deg).abs() < 20.0, "frame {}", w[1].index);
        assert!((w[1].field_deg - w[0].field_deg).abs() <= 1.0 + 1e-9);
    }
    let s = &sim.summary;
    let lo = sim.frames.iter().map(|f| f.tip.angle_deg).fold(f64::INFINITY, f64::min);
    assert_eq!(s.tip_angle_min_deg, lo);
    assert!((s.tip_angle_range_deg - (s.tip_angle_max_deg - s.tip_angle_min_deg)).abs() < 1e-12);
    // Step-1 curls the robot into a C (the paper's Fig. 9a); the sequence is reversible
    let curl = (end("Step-1").tip.angle_deg - 90.0).abs();
    assert!(curl > 90.0, "{curl}");
    assert!((s.final_tip_angle_deg - 90.0).abs() < 1e-6);
    // the centre distance of the two modules: 26 mm of segment plus a module length when straight
    let gap0 = &sim.frames[0].pairs[0];
    assert!((gap0.center_distance_mm - 41.0).abs() < 1e-9 && (gap0.gap_mm - 26.0).abs() < 1e-9);
}

/// The paper's Fig. 9 findings: the checker must notice what pcc cannot show (no contact,
/// so no attach/detach) and accept what it does show (the curl, the return).
#[test]
fn paper_findings_checker_reports_what_pcc_cannot_show() {
    let model = PccModel::new(&Robot::builtin("paper-rmcr").unwrap(), PccOptions::default()).unwrap();
    let missing = checks::check_paper_sequence(&model).unwrap();
    assert_eq!(missing.len(), 2, "{missing:?}");
    assert!(missing[0].contains("attach") && missing[1].contains("Step-4"), "{missing:?}");
}

fn mcr_at(mt: f64) -> rmcr::scenario::Simulation {
    let mut s = Scenario::builtin("paper-mcr-sequence").unwrap();
    s.field_magnitude = mt * 1e-3;
    simulate::run(&s, ModelKind::Pcc).unwrap()
}

/// Under `paper-mcr-sequence` the tip follows the field with a lag that shrinks as the field
/// grows (a stiffer magnetic spring against the same elastic one).
#[test]
fn mcr_tip_follows_the_field_with_a_lag_that_shrinks_with_field() {
    let (weak, strong) = (mcr_at(4.0), mcr_at(8.0));
    let lag = |sim: &rmcr::scenario::Simulation| {
        sim.frames.iter().skip(1).map(|f| (f.field_deg - f.tip.angle_deg).abs()).fold(0.0, f64::max)
    };
    let (lw, ls) = (lag(&weak), lag(&strong));
    assert!(lw > 1.0 && lw < 45.0, "4 mT lag {lw}");
    assert!(ls < 0.8 * lw, "8 mT lag {ls} vs 4 mT lag {lw}");
    for sim in [&weak, &strong] {
        // the tip turns the way the field turns, and stays on the field's side of 90°
        let end = |n: &str| sim.frames[sim.steps.iter().find(|s| s.name == n).unwrap().last_frame].tip.angle_deg;
        assert!(end("Step-3a") < 90.0 && end("Step-3a") > 0.0);
        assert!(end("Step-3b") > 90.0 && end("Step-3b") < 180.0);
        assert!((end("Step-3c") - 90.0).abs() < 1e-6);
    }
    // the paper reports 0°…173° at 4 mT; the range widens toward 0°…180° at 8 mT
    assert!(strong.summary.tip_angle_range_deg > weak.summary.tip_angle_range_deg);
}

/// A stand-in model that points its tip along the field, reports the angle wrapped to
/// (−180°, 180°], and reports an attach event when the field passes 200°.
struct Pointer {
    robot: Robot,
}

impl Pointer {
    fn new() -> Self {
        Pointer { robot: Robot::builtin("paper-rmcr").unwrap() }
    }
}

impl PathModel for Pointer {
    type State = f64;
    fn name(&self) -> &'static str {
        "pointer"
    }
    fn robot(&self) -> &Robot {
        &self.robot
    }
    fn magnets(&self, _: &f64, _: &Controls) -> Result<Vec<MagnetPose>> {
        let at = |name: &str, y: f64| MagnetPose {
            name: name.into(),
            position: Vector3::new(0.0, y * 1e-3, 0.0),
            axis: Vector3::y(),
            moment: Vector3::zeros(),
        };
        Ok(vec![at("MRM-2", 19.5), at("MRM-1", 60.5)])
    }
    fn field_at_magnet(&self, _: &f64, c: &Controls, _: usize) -> Result<Vector3<f64>> {
        Ok(c.b)
    }
    fn straight(&self) -> f64 {
        90f64.to_radians()
    }
    fn follow(&self, _: &f64, path: &dyn Fn(f64) -> Controls) -> Result<(f64, Vec<Event>)> {
        let angle = |c: Controls| c.b.y.atan2(c.b.x).to_degrees().rem_euclid(360.0);
        let (a0, a1) = (angle(path(0.0)), angle(path(1.0)));
        let tip = |a: f64| TipPose { position_mm: [0.0, 0.0], angle_deg: a };
        let mut events = Vec::new();
        if a0 < 200.0 && a1 >= 200.0 {
            events.push(Event {
                kind: EventKind::Attach,
                at: (200.0 - a0) / (a1 - a0),
                tip_before: tip(a0),
                tip_after: tip(a1),
                module_distance_mm: Some(1.0),
                modules: Some(["MRM-2".into(), "MRM-1".into()]),
            });
        }
        Ok((a1.to_radians(), events))
    }
    fn report(&self, state: &f64, c: &Controls) -> Result<Equilibrium> {
        let wrapped = state.to_degrees() - 360.0 * ((state.to_degrees() + 180.0) / 360.0).floor();
        let module = |name: &str, y: f64| ModuleState {
            name: name.into(),
            center_mm: [0.0, y],
            axis_angle_deg: 90.0,
            moment_angle_deg: 90.0,
        };
        Ok(Equilibrium {
            model: "pointer".into(),
            converged: true,
            stable: true,
            iterations: 0,
            residual: 0.0,
            min_eigenvalue: Some(1.0),
            tip: TipPose { position_mm: [c.b.x * 1e3, c.b.y * 1e3], angle_deg: wrapped },
            modules: vec![module("MRM-2", 19.5), module("MRM-1", 60.5)],
            segments: vec![],
            centerline_mm: vec![[0.0, 0.0]],
            contacts: vec![],
            energy_mj: None,
            events: vec![],
        })
    }
}

#[test]
fn simulator_unwraps_the_tip_angle_and_maps_events_to_control_values() {
    let s = parse(&format!("resolution_deg = 7.0\n{HEAD}[[steps]]\nname = \"spin\"\nfield = {{ to_deg = 450.0 }}\n"))
        .unwrap();
    let sim = simulate::simulate(&Pointer::new(), &s).unwrap();
    // 360° in 7° increments: ⌈360/7⌉ = 52 equal increments, plus the start frame
    assert_eq!(sim.frames.len(), 53);
    let last = sim.frames.last().unwrap();
    assert!((last.tip.angle_deg - 450.0).abs() < 1e-9, "unwrapped {}", last.tip.angle_deg);
    assert!((sim.summary.tip_angle_range_deg - 360.0).abs() < 1e-9);
    assert_eq!(sim.events.len(), 1);
    let e = &sim.events[0];
    assert_eq!(
        (e.kind, e.step.as_str(), e.control.as_str(), e.unit),
        (EventKind::Attach, "spin", "field direction", "deg")
    );
    assert!((e.value - 200.0).abs() < 1e-9, "{}", e.value);
    assert!(sim.frames[e.frame].field_deg >= 200.0 && sim.frames[e.frame - 1].field_deg < 200.0);
    // the pair distance comes from the module centres and capsules (15 mm long, r = 3 mm)
    let p = &sim.frames[0].pairs[0];
    assert!((p.center_distance_mm - 41.0).abs() < 1e-12 && (p.gap_mm - 26.0).abs() < 1e-12);
}

#[test]
fn sweep_is_bit_identical_serial_and_parallel() {
    let robot = Robot::builtin("paper-rmcr").unwrap();
    let grid = SweepGrid::new(4.0, 45.0, [-180.0, 180.0], 1.0).unwrap();
    assert_eq!(grid.points(&robot).len(), 8 * 8 * 8);
    let serial = sweep::run(&robot, ModelKind::Pcc, &grid, false, &|| {}).unwrap();
    let count = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let parallel = sweep::run(&robot, ModelKind::Pcc, &grid, true, &tick).unwrap();
    assert_eq!(count.into_inner(), 512);
    assert_eq!(serial.samples.len(), parallel.samples.len());
    for (a, b) in serial.samples.iter().zip(&parallel.samples) {
        assert_eq!(a.field_deg.to_bits(), b.field_deg.to_bits());
        let bits = |p: &rmcr::scenario::sweep::SweepPoint| {
            (p.tip_mm.map(|t| [t[0].to_bits(), t[1].to_bits()]), p.tip_angle_deg.map(f64::to_bits), p.ok)
        };
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(serial.stats, parallel.stats);
    assert!(serial.stats.reached > 400, "{:?}", serial.stats);
    // the fixed-magnet robot only varies the field direction
    let mcr = Robot::builtin("paper-mcr").unwrap();
    let m = sweep::run(&mcr, ModelKind::Pcc, &grid, true, &|| {}).unwrap();
    assert_eq!(m.samples.len(), 8);
    assert!(m.stats.reachable_area_mm2 < serial.stats.reachable_area_mm2);
}

#[test]
fn sweep_grid_rejects_bad_values() {
    assert!(SweepGrid::new(4.0, 0.0, [-180.0, 180.0], 1.0).is_err());
    assert!(SweepGrid::new(-1.0, 10.0, [-180.0, 180.0], 1.0).is_err());
    assert!(SweepGrid::new(4.0, 10.0, [180.0, -180.0], 1.0).is_err());
    assert!(SweepGrid::new(4.0, 10.0, [-180.0, 180.0], 0.0).is_err());
}

/// The paper's printed Step-2 (built-in `paper-sequence-as-written`, MRM-2 psi 0 → +45°)
/// under the rod model: the curl and the return hold, and the modules attach in Step-1,
/// but turning MRM-2 counter-clockwise in Step-2 pulls it away from MRM-1 (docs/scenarios.md,
/// "Which reading rmcr takes"). This pins exactly which findings are missed, so a change
/// in the physics shows up here.
#[test]
fn rod_on_the_printed_step_2_curls_attaches_and_returns_but_separates_in_step_2() {
    let scenario = Scenario::builtin("paper-sequence-as-written").unwrap();
    let step2 = scenario.steps.iter().find(|s| s.name == "Step-2").unwrap();
    match step2.action {
        rmcr::scenario::Action::Reprogram { to, .. } => assert!((to.to_degrees() - 45.0).abs() < 1e-9),
        ref other => panic!("{other:?}"),
    }
    let sim = rmcr::scenario::simulate::run(&scenario, ModelKind::Rod).unwrap();
    assert!(sim.summary.all_converged_stable);
    let missing = checks::paper_sequence_findings(&sim);
    assert_eq!(missing.len(), 3, "{missing:#?}");
    assert!(missing[0].starts_with("not attached at the end of Step-2: detach during Step-2"), "{missing:#?}");
    assert!(missing[1].starts_with("a detach during Step-3"), "{missing:#?}");
    assert_eq!(missing[2], "no detach event during Step-4");
    // nothing penetrates along the whole path
    let gap = sim.summary.min_module_gap_mm.unwrap();
    assert!(gap > -1e-3, "{gap}");
}

/// With Step-2 turned toward MRM-1 (built-in `paper-sequence`, MRM-2 psi 0 → −45°) the rod
/// model shows every finding of Fig. 9, in order: curl in Step-1, attached at the end of
/// Step-2, no detach in Step-3, a detach in Step-4, final tip angle within 1° of the start.
#[test]
fn rod_on_paper_sequence_shows_every_finding_of_fig_9() {
    let scenario = Scenario::builtin("paper-sequence").unwrap();
    let sim = rmcr::scenario::simulate::run(&scenario, ModelKind::Rod).unwrap();
    let missing = checks::paper_sequence_findings(&sim);
    assert!(missing.is_empty(), "{missing:#?}");
    assert!(sim.summary.min_module_gap_mm.unwrap() > -1e-3);
}
