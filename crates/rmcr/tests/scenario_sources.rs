//! Scenarios driven by real field sources: paper-hcs runs the paper's sequence close to the
//! ideal uniform field, a moved permanent magnet steers the MCR, uniform source sets equal
//! the `[field]` table, and bad inputs give located errors.

use nalgebra::{Vector2, Vector3};
use rmcr::magnetics::SourceSet;
use rmcr::models::rod::{RodModel, RodOptions};
use rmcr::models::{Controls, ModelKind, PathModel};
use rmcr::scenario::{Scenario, Simulation, file, simulate};
use std::path::Path;
use std::sync::Arc;

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn run(s: &Scenario) -> Simulation {
    simulate::run(s, s.model).expect("scenario runs")
}

fn tip_distance(a: &rmcr::scenario::SimFrame, b: &rmcr::scenario::SimFrame) -> f64 {
    Vector2::from(a.tip.position_mm).metric_distance(&Vector2::from(b.tip.position_mm))
}

/// paper-hcs (its centre at the middle of the robot) against the ideal 4 mT: the coils'
/// field stays within about 1 % of the centre field over the 78 mm robot (docs/field-sources.md),
/// so every frame should land within a small fraction of the robot's ~50 mm excursions.
/// Tolerance 0.3 mm / 0.5° (0.06 mm and 0.07° when written, largest next to Step-1's snap)
/// and the same events in the same steps, their control values within 0.5°.
#[test]
fn paper_hcs_runs_the_paper_sequence_like_the_uniform_field() {
    let hcs = Scenario::builtin("paper-hcs-sequence").unwrap();
    let ideal = Scenario::builtin("paper-sequence").unwrap();
    assert_eq!(
        hcs.steps.iter().map(|s| &s.name).collect::<Vec<_>>(),
        ideal.steps.iter().map(|s| &s.name).collect::<Vec<_>>()
    );
    let (a, b) = (run(&hcs), run(&ideal));
    assert!(a.summary.all_converged_stable);
    assert_eq!(a.frames.len(), b.frames.len());
    let mut worst: f64 = 0.0;
    let mut worst_angle: f64 = 0.0;
    for (x, y) in a.frames.iter().zip(&b.frames) {
        worst = worst.max(tip_distance(x, y));
        worst_angle = worst_angle.max((x.tip.angle_deg - y.tip.angle_deg).abs());
        // Frames report the coils' centre field like the ideal run's uniform field.
        assert!((x.field_mt - y.field_mt).abs() < 1e-9 && (x.field_deg - y.field_deg).abs() < 1e-9, "{}", x.index);
    }
    assert!(worst > 1e-5, "the real coils should differ a little from the ideal field");
    assert!(worst < 0.3 && worst_angle < 0.5, "tip differs by {worst} mm, {worst_angle} deg");
    assert_eq!(a.events.len(), b.events.len());
    for (x, y) in a.events.iter().zip(&b.events) {
        assert_eq!((x.kind, &x.step), (y.kind, &y.step));
        assert!((x.value - y.value).abs() < 0.5, "{} in {}: {} vs {}", x.control, x.step, x.value, y.value);
    }
    // Frames carry the currents: 4 mT along +y needs only the y pair; Step-3a ends along +x.
    let f0 = a.frames[0].drive.as_ref().unwrap();
    let i = f0.coil_currents_a.unwrap();
    assert!(i[0].abs() < 1e-9 && i[1] > 2.0 && i[2] == 0.0, "{i:?}");
    let step3a = a.steps.iter().find(|s| s.name == "Step-3a").unwrap();
    assert_eq!((step3a.control.as_str(), step3a.unit), ("coil field direction", "deg"));
    let end = a.frames[step3a.last_frame].drive.as_ref().unwrap();
    let b = end.coil_field_mt.unwrap();
    assert!((b[0] - 4.0).abs() < 1e-9 && b[1].abs() < 1e-9, "{b:?}");
    // 90 increments of 1 degree.
    assert_eq!(step3a.last_frame - step3a.first_frame + 1, 90);
}

#[test]
fn a_moved_permanent_magnet_steers_the_mcr() {
    let path = examples().join("scenarios/magnet-steering.toml");
    let s = file::from_path(&path).unwrap();
    let sim = run(&s);
    assert!(sim.summary.all_converged_stable);
    // Increments of at most 1 mm: the first move is 70 mm.
    let up = &sim.steps[0];
    assert_eq!((up.control.as_str(), up.unit), ("move magnet", "mm"));
    assert_eq!(up.last_frame - up.first_frame + 1, 70);
    let placed = &sim.frames[up.last_frame].drive.as_ref().unwrap().placed;
    assert_eq!(placed[0].name, "magnet");
    assert!((Vector3::from(placed[0].position_mm) - Vector3::new(80.0, 90.0, 0.0)).norm() < 1e-9);
    // The magnet bends the robot by tens of degrees, and back at its start it gives back
    // the first frame (the snap on the way back returns to the initial branch).
    assert!(sim.summary.tip_angle_range_deg > 30.0, "{}", sim.summary.tip_angle_range_deg);
    let (first, last) = (&sim.frames[0], sim.frames.last().unwrap());
    assert!(tip_distance(first, last) < 1e-4, "{:?} vs {:?}", first.tip, last.tip);

    // Frame 0 equals the library's rod model with the sources file as its background,
    // solved directly (no scenario machinery).
    let set = SourceSet::from_path(&examples().join("sources/steering-magnet.toml")).unwrap();
    let model = RodModel::new(&s.robot, RodOptions::default()).unwrap().with_background(Arc::new(set));
    let controls = Controls::from_parts(Vector3::zeros(), vec![0.0, 0.0]);
    let ramp = |_: f64| controls.clone();
    let (state, _) = model.follow(&model.straight(), &ramp).unwrap();
    let eq = model.report(&state, &controls).unwrap();
    let d = Vector2::from(eq.tip.position_mm).metric_distance(&Vector2::from(first.tip.position_mm));
    assert!(eq.converged && d < 1e-4, "direct solve tip differs by {d} mm");
}

const HEAD: &str = "name = \"t\"\nrobot = \"paper-rmcr\"\n";

mod common;
use common::{input_error, parse};

#[test]
fn a_uniform_source_set_is_the_uniform_field_for_any_model() {
    let dir = std::env::temp_dir().join(format!("rmcr-uniform-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("u.toml"), "[[sources]]\nkind = \"uniform\"\nb_mt = [0.0, 4.0, 0.0]\n").unwrap();
    let steps = "[[steps]]\nname = \"bend\"\nreprogram = { module = \"MRM-1\", to_deg = -60.0 }\n";
    let with_set = format!("{HEAD}model = \"pcc\"\nsources = \"u.toml\"\n{steps}");
    let with_field = format!("{HEAD}model = \"pcc\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n{steps}");
    let a = file::from_toml_str(&with_set, "a.toml", Some(&dir)).unwrap();
    let b = file::from_toml_str(&with_field, "b.toml", Some(&dir)).unwrap();
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let (x, y) = (simulate::run(&a, kind).unwrap(), simulate::run(&b, kind).unwrap());
        let last = |s: &Simulation| s.frames.last().unwrap().clone();
        assert!(tip_distance(&last(&x), &last(&y)) < 1e-9, "{kind:?}");
    }
    // The same for a heat step, whose MRM feels the set's field through the torque. Stick–slip
    // friction turns round-off differences between the two field paths (ramped set vs ramped
    // field) into slightly different slides, so the ends agree to within a degree, not exactly;
    // a heat step that missed the set's field ends near −88° instead of −61°.
    let heat = "[[steps]]\nname = \"heat\"\nheat = { module = \"MRM-1\", current_ma = 130.0, duration_s = 4.0 }\n";
    let with_set = format!("{HEAD}model = \"pcc\"\nsources = \"u.toml\"\n{heat}");
    let with_field = format!("{HEAD}model = \"pcc\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n{heat}");
    let a = file::from_toml_str(&with_set, "a.toml", Some(&dir)).unwrap();
    let b = file::from_toml_str(&with_field, "b.toml", Some(&dir)).unwrap();
    let (x, y) = (simulate::run(&a, ModelKind::Pcc).unwrap(), simulate::run(&b, ModelKind::Pcc).unwrap());
    assert!(
        (x.heat[0].psi_end_deg - y.heat[0].psi_end_deg).abs() < 1.0,
        "{} vs {}",
        x.heat[0].psi_end_deg,
        y.heat[0].psi_end_deg
    );
    assert!(tip_distance(x.frames.last().unwrap(), y.frames.last().unwrap()) < 1.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_source_inputs_are_located() {
    let coil_step = "[[steps]]\nname = \"turn\"\ncoils = { to_deg = 0.0 }\n";
    // Unknown source set.
    let (line, key, msg) = input_error(&format!("{HEAD}model = \"rod\"\nsources = \"no-such-coils\"\n{coil_step}"));
    assert_eq!((line, key.as_str()), (Some(4), "sources"));
    assert!(msg.contains("paper-hcs") && msg.contains("no-such-coils"), "{msg}");
    // A coils step without sources.
    let (line, key, msg) = input_error(&format!("{HEAD}[field]\nmagnitude_mt = 4.0\n{coil_step}"));
    assert_eq!((line, key.as_str()), (Some(7), "steps[1].coils"));
    assert!(msg.contains("sources"), "{msg}");
    // A current limit exceeded, named with the pair and the limit.
    let hcs = "model = \"rod\"\nsources = \"paper-hcs\"\n[coils]\nfield_mt = 4.0\nangle_deg = 90.0\n";
    let big = "[[steps]]\nname = \"big\"\ncoils = { field_mt = 9.5 }\n";
    let (line, key, msg) = input_error(&format!("{HEAD}{hcs}{big}"));
    assert_eq!((line, key.as_str()), (Some(10), "steps[1].coils"));
    assert!(msg.contains("y pair") && msg.contains("limit") && msg.contains('5'), "{msg}");
    let (line, key, msg) =
        input_error(&format!("{HEAD}model = \"rod\"\nsources = \"paper-hcs\"\n[coils]\nfield_mt = 9.5\n{coil_step}"));
    assert_eq!((line, key.as_str()), (Some(5), "coils"));
    assert!(msg.contains("limit"), "{msg}");
    // Explicit currents beyond the limit.
    let (_, key, msg) =
        input_error(&format!("{HEAD}{hcs}[[steps]]\nname = \"i\"\ncoils = {{ current_a = [0, 0, 6] }}\n"));
    assert!(key == "steps[1].coils" && msg.contains("z pair"), "{key}: {msg}");
    // Current and field at once.
    let (_, key, _) = input_error(&format!(
        "{HEAD}{hcs}[[steps]]\nname = \"i\"\ncoils = {{ current_a = [0, 0, 1], field_mt = 2 }}\n"
    ));
    assert_eq!(key, "steps[1].coils.current_a");
    // pcc refuses non-uniform sources.
    let (line, key, msg) = input_error(&format!("{HEAD}model = \"pcc\"\nsources = \"paper-hcs\"\n{coil_step}"));
    assert_eq!((line, key.as_str()), (Some(3), "model"));
    assert!(msg.contains("uniform") && msg.contains("rod"), "{msg}");
    // ... and so does the pcc model when the command line picks it.
    let s = parse(&format!("{HEAD}{hcs}{coil_step}")).unwrap();
    let e = simulate::run(&s, ModelKind::Pcc).unwrap_err().to_string();
    assert!(e.contains("pcc") && e.contains("uniform"), "{e}");
    // Moving: unknown source, an unmovable one, a move without sources.
    let mv = |name: &str| format!("[[steps]]\nname = \"m\"\nmove = {{ source = \"{name}\", to_mm = [0, 0, 10] }}\n");
    let (_, key, msg) = input_error(&format!("{HEAD}{hcs}{}", mv("magnet")));
    assert_eq!(key, "steps[1].move.source");
    assert!(msg.contains("no source 'magnet'"), "{msg}");
    let (_, key, msg) = input_error(&format!("{HEAD}{hcs}{}", mv("coils")));
    assert!(key == "steps[1].move.source" && msg.contains("cannot be moved"), "{msg}");
    let (_, key, _) = input_error(&format!("{HEAD}[field]\nmagnitude_mt = 4.0\n{}", mv("magnet")));
    assert_eq!(key, "steps[1].move");
    // A step doing two things.
    let (_, key, msg) = input_error(&format!(
        "{HEAD}{hcs}[[steps]]\nname = \"two\"\ncoils = {{ to_deg = 0 }}\nreprogram = {{ module = \"MRM-1\", to_deg = 3 }}\n"
    ));
    assert!(key == "steps[1].coils" && msg.contains("split"), "{key}: {msg}");
    // A bad offset.
    let (_, key, _) = input_error(&format!("{HEAD}sources_offset_mm = [1, 2]\n{hcs}{coil_step}"));
    assert_eq!(key, "sources_offset_mm");
}

#[test]
fn interaction_key_picks_the_rod_interaction() {
    use rmcr::models::rod::InteractionModel;
    let step = "[[steps]]\nname = \"bend\"\nreprogram = { module = \"MRM-1\", to_deg = -10.0 }\n";
    let s =
        parse(&format!("{HEAD}model = \"rod\"\ninteraction = \"exact\"\n[field]\nmagnitude_mt = 4.0\n{step}")).unwrap();
    assert_eq!(s.interaction, InteractionModel::Exact);
    let sim = run(&s);
    assert!(sim.summary.all_converged_stable);
    assert_eq!(
        parse(&format!("{HEAD}[field]\nmagnitude_mt = 4.0\n{step}")).unwrap().interaction,
        InteractionModel::Dipole
    );
    let (line, key, msg) = input_error(&format!("{HEAD}model = \"rod\"\ninteraction = \"exakt\"\n{step}"));
    assert_eq!((line, key.as_str()), (Some(4), "interaction"));
    assert!(msg.contains("dipole") && msg.contains("exact"), "{msg}");
    let (_, key, msg) = input_error(&format!("{HEAD}model = \"pcc\"\ninteraction = \"exact\"\n{step}"));
    assert!(key == "interaction" && msg.contains("rod"), "{msg}");
}

#[test]
fn a_turn_through_a_forbidden_direction_stops_at_the_increment() {
    // x pair allowed to 5 A, y pair only to 0.5 A: 4 mT along ±x is fine, along y is not.
    let dir = std::env::temp_dir().join(format!("rmcr-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("c.toml"),
        "[[sources]]\nkind = \"helmholtz-system\"\nradius_mm = [150, 170, 190]\nturns = [300, 340, 380]\n\
         max_current_a = [5, 0.5, 5]\nposition_mm = [0, 39, 0]\n",
    )
    .unwrap();
    let text = format!(
        "{HEAD}model = \"rod\"\nsources = \"c.toml\"\n[coils]\nfield_mt = 4.0\nangle_deg = 0.0\n\
         [[steps]]\nname = \"half-turn\"\ncoils = {{ to_deg = 180.0 }}\n"
    );
    let s = file::from_toml_str(&text, "t.toml", Some(&dir)).unwrap();
    let e = simulate::run(&s, ModelKind::Rod).unwrap_err().to_string();
    assert!(e.contains("half-turn") && e.contains("increment") && e.contains("y pair"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Heat steps with real (non-uniform) sources are read (the MRM's torque takes the sources'
/// field at the magnet; the run is checked against the uniform field in
/// `tests/heat_sources.rs`).
#[test]
fn heat_steps_with_real_sources_are_read() {
    let text = r#"name = "x"
robot = "paper-rmcr"
model = "rod"
sources = "paper-hcs"
sources_offset_mm = [0.0, 39.0, 0.0]
[coils]
field_mt = 4.0
angle_deg = 90.0
[[steps]]
name = "heat"
heat = { module = "MRM-1", current_ma = 130.0, duration_s = 5.0 }
"#;
    let s = file::from_toml_str(text, "x.toml", None).unwrap();
    assert!(matches!(s.steps[0].action, rmcr::scenario::Action::Heat { .. }) && s.drive.is_some());
}
