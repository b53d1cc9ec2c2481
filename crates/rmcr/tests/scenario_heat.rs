//! Heat steps: the MRM mechanism coupled to the robot (psi(t), rise and return times, the
//! paper's ≈ 10 s reprogramming) and the step's input errors.

use rmcr::Result;
use rmcr::mechanism::MrmParams;
use rmcr::mechanism::mrm::{CurrentProfile, simulate_fixed_module};
use rmcr::models::{Controls, Equilibrium, Event, MagnetPose, ModelKind, ModuleState, PathModel, TipPose};
use rmcr::nalgebra::Vector3;
use rmcr::robot::Robot;
use rmcr::scenario::{Scenario, Simulation, simulate};

mod common;
use common::{input_error, parse};

const HEAD: &str = "robot = \"paper-rmcr\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n";

fn heat_step(body: &str) -> String {
    format!("{HEAD}[[steps]]\nname = \"h\"\nheat = {{ {body} }}\n")
}

/// (t, psi of MRM-1 in degrees) of the frames of `step`.
fn psi_series(sim: &Simulation, step: &str) -> Vec<(f64, f64)> {
    sim.frames
        .iter()
        .filter(|f| f.step == step)
        .map(|f| (f.t_s, f.modules.iter().find(|m| m.name == "MRM-1").unwrap().psi_deg))
        .collect()
}

#[test]
fn heat_then_cool_on_the_robot_under_pcc_and_rod() {
    let s = Scenario::builtin("mrm1-heat-cool").unwrap();
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let sim = simulate::run(&s, kind).unwrap();
        let psi = psi_series(&sim, "Step-1");
        let h = &sim.heat[0];
        assert_eq!((h.heat_s, h.cool_s), (8.0, 8.0));
        assert!(psi.windows(2).all(|w| w[1].0 >= w[0].0), "{kind:?}: time runs forward");
        // MRM-1 turns clockwise: psi falls while heating, rises while cooling.
        let heating: Vec<_> = psi.iter().filter(|p| p.0 <= 8.0 + 1e-9).collect();
        let cooling: Vec<_> = psi.iter().filter(|p| p.0 >= 8.0 - 1e-9).collect();
        assert!(heating.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9), "{kind:?}: psi monotone while heating");
        for w in cooling.windows(2) {
            assert!(w[1].1 >= w[0].1 - 1e-9, "{kind:?}: psi monotone while cooling: {w:?}");
        }
        let peak = h.psi_peak_deg;
        assert!(peak < -60.0 && peak > -225.0, "{kind:?}: peak psi {peak}");
        assert!(h.psi_end_deg.abs() <= 0.1 * peak.abs(), "{kind:?}: returns, end {}", h.psi_end_deg);
        assert!((70.0..=85.0).contains(&h.peak_temperature_c), "{kind:?}: {}", h.peak_temperature_c);
        let (rise, ret) = (h.rise_time_s.unwrap(), h.return_time_s.unwrap());
        assert!(rise > 2.0 && rise < 8.0 && ret > 1.0 && ret < 8.0, "{kind:?}: rise {rise}, return {ret}");
        let total = sim.summary.reprogramming_time_s.unwrap();
        assert!((total - (rise + ret)).abs() < 1e-12);
        assert!((8.0..=14.0).contains(&total), "{kind:?}: reprogramming time {total} s (paper ≈ 10 s)");
        assert!((sim.summary.duration_s - 16.0).abs() < 1e-6);
        assert_eq!(h.max_balance_residual_nm, 0.0, "{kind:?}: the MRM's torque balance holds");
        assert_eq!(h.reversals, 0, "{kind:?}: the housing never turns back while heating");
        assert!(sim.summary.all_converged_stable, "{kind:?}");
        let last = sim.frames.last().unwrap();
        assert!((last.t_s - 16.0).abs() < 1e-6 && last.heat.as_ref().unwrap().current_ma == 0.0);
    }
}

#[test]
fn the_robot_relieves_the_magnetic_load_of_a_clamped_module() {
    // Clamped with its axis along +y in 4 mT along +y, the module turns 41°; with no field,
    // 178°. On the robot the body turns with the magnet, so it turns in between.
    let profile = CurrentProfile::parse_spec("130:8").unwrap();
    let clamped = |b: f64| {
        simulate_fixed_module(MrmParams::paper_mrm(), &profile, b, 90.0, 90.0, 0.0, 0.005)
            .unwrap()
            .summary
            .max_angle_deg
    };
    let (held, free) = (clamped(4e-3), clamped(0.0));
    let mut s = Scenario::builtin("mrm1-heat-cool").unwrap();
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    let on_robot = -sim.heat[0].psi_peak_deg;
    assert!(held < on_robot && on_robot < free, "clamped {held}°, robot {on_robot}°, no field {free}°");
    // With no field the robot stays straight and the module turns as if free.
    s.field_magnitude = 0.0;
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    assert!((-sim.heat[0].psi_peak_deg - free).abs() < 1.0, "{} vs {free}", sim.heat[0].psi_peak_deg);
    assert!(sim.frames.iter().all(|f| (f.tip.angle_deg - 90.0).abs() < 1e-6));
}

#[test]
fn the_heated_paper_sequence_runs_under_pcc_and_rod() {
    let s = Scenario::builtin("paper-sequence-heated").unwrap();
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let sim = simulate::run(&s, kind).unwrap();
        let psi = psi_series(&sim, "Step-1");
        assert!(psi.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9), "{kind:?}: psi monotone while heating");
        assert!(psi.last().unwrap().1 < -60.0, "{kind:?}: MRM-1 turned, psi {}", psi.last().unwrap().1);
        // Only heat steps take time: 8 s of heating, 10 s of cooling.
        let t_end = |step: &str| sim.frames[sim.steps.iter().find(|r| r.name == step).unwrap().last_frame].t_s;
        assert!((t_end("Step-1") - 8.0).abs() < 1e-6 && (t_end("Step-3c") - 8.0).abs() < 1e-6);
        assert!((t_end("Step-5") - 18.0).abs() < 1e-6);
        // The field steps keep MRM-1 where heating left it.
        assert_eq!(sim.heat[1].psi_start_deg, sim.heat[0].psi_end_deg);
        assert!(sim.summary.all_converged_stable, "{kind:?}");
    }
    // Without magnet–magnet interaction (pcc) the SWS turns MRM-1 back on cooling.
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    let t = sim.summary.reprogramming_time_s.unwrap();
    assert!((8.0..=14.0).contains(&t), "{t}");
    assert!(sim.heat[1].psi_end_deg.abs() < 0.1 * sim.heat[0].psi_end_deg.abs());
}

#[test]
fn heat_step_errors_are_located() {
    let (line, key, msg) = input_error(&heat_step("module = \"MRM-9\", current_ma = 130.0, duration_s = 5.0"));
    assert_eq!((line, key.as_str()), (Some(7), "steps[1].heat.module"));
    assert!(msg.contains("no module 'MRM-9'") && msg.contains("MRM-1"), "{msg}");

    let (line, key, msg) = input_error(&heat_step("module = \"MRM-1\", current_ma = -1.0, duration_s = 5.0"));
    assert_eq!((line, key.as_str()), (Some(7), "steps[1].heat.current_ma"));
    assert!(msg.contains("-1") && msg.contains("0 ≤ current ≤ 2000 mA"), "{msg}");

    for d in ["0.0", "-2.0"] {
        let (_, key, msg) =
            input_error(&heat_step(&format!("module = \"MRM-1\", current_ma = 130.0, duration_s = {d}")));
        assert_eq!(key, "steps[1].heat.duration_s");
        assert!(msg.contains("0 < duration ≤ 3600 s"), "{msg}");
    }
    let (_, key, _) =
        input_error(&heat_step("module = \"MRM-1\", current_ma = 130.0, duration_s = 5.0, cool_s = -1.0"));
    assert_eq!(key, "steps[1].heat.cool_s");

    // Unknown and missing keys.
    let (line, _, msg) = input_error(&heat_step("module = \"MRM-1\", current_ma = 130.0, duration_s = 5.0, volts = 3"));
    assert_eq!(line, Some(7));
    assert!(msg.contains("volts"), "{msg}");
    let (_, _, msg) = input_error(&heat_step("module = \"MRM-1\", duration_s = 5.0"));
    assert!(msg.contains("current_ma"), "{msg}");

    // A fixed magnet cannot be heated.
    let text = "robot = \"paper-mcr\"\n[[steps]]\nname = \"h\"\nheat = { module = \"MRM-1\", current_ma = 130.0, duration_s = 5.0 }\n";
    assert!(Robot::builtin("paper-mcr").is_ok());
    let (line, key, msg) = input_error(text);
    assert_eq!((line, key.as_str()), (Some(4), "steps[1].heat.module"));
    assert!(msg.contains("fixed magnet"), "{msg}");

    // One action per step.
    let text = format!(
        "{HEAD}[[steps]]\nname = \"h\"\nheat = {{ module = \"MRM-1\", current_ma = 130.0, duration_s = 5.0 }}\nreprogram = {{ module = \"MRM-1\", to_deg = 10.0 }}\n"
    );
    let (line, key, msg) = input_error(&text);
    assert_eq!((line, key.as_str()), (Some(8), "steps[1].heat"));
    assert!(msg.contains("split it"), "{msg}");

    // A module turns one way.
    let text = format!(
        "{HEAD}[[steps]]\nname = \"a\"\nheat = {{ module = \"MRM-2\", current_ma = 130.0, duration_s = 5.0, turns_clockwise = false }}\n[[steps]]\nname = \"b\"\nheat = {{ module = \"MRM-2\", current_ma = 0.0, duration_s = 5.0, turns_clockwise = true }}\n"
    );
    let (line, key, msg) = input_error(&text);
    assert_eq!((line, key.as_str()), (Some(10), "steps[2].heat.turns_clockwise"));
    assert!(msg.contains("line 7") && msg.contains("counter-clockwise"), "{msg}");
}

#[test]
fn a_counter_clockwise_module_turns_psi_up() {
    let text = format!(
        "{HEAD}[[steps]]\nname = \"a\"\nheat = {{ module = \"MRM-2\", current_ma = 130.0, duration_s = 4.0, turns_clockwise = false }}\n"
    );
    let s = parse(&text).unwrap();
    let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
    let h = &sim.heat[0];
    assert_eq!(h.module, "MRM-2");
    assert!(h.psi_end_deg > 1.0, "{}", h.psi_end_deg);
    assert_eq!(h.return_time_s, None);
}

/// A stand-in robot that never bends (every module's axis along +y, moment at 90° + psi)
/// and records the largest psi change it is asked to follow in one call.
struct Clamped {
    robot: Robot,
    largest_step: std::cell::Cell<f64>,
}

/// The modules' centres (mm along +y) of [`Clamped`].
const CLAMPED_Y_MM: [f64; 2] = [19.5, 60.5];

impl PathModel for Clamped {
    type State = ();
    fn name(&self) -> &'static str {
        "clamped"
    }
    fn robot(&self) -> &Robot {
        &self.robot
    }
    fn straight(&self) {}
    fn follow(&self, _: &(), path: &dyn Fn(f64) -> Controls) -> Result<((), Vec<Event>)> {
        let (a, b) = (path(0.0), path(1.0));
        let d = a.psi.iter().zip(&b.psi).map(|(x, y)| (y - x).abs()).fold(0.0, f64::max);
        self.largest_step.set(self.largest_step.get().max(d));
        Ok(((), vec![]))
    }
    fn report(&self, _: &(), c: &Controls) -> Result<Equilibrium> {
        let module = |name: &str, y: f64, psi: f64| ModuleState {
            name: name.into(),
            center_mm: [0.0, y],
            axis_angle_deg: 90.0,
            moment_angle_deg: 90.0 + psi.to_degrees(),
        };
        Ok(Equilibrium {
            model: "clamped".into(),
            converged: true,
            stable: true,
            iterations: 0,
            residual: 0.0,
            min_eigenvalue: Some(1.0),
            tip: TipPose { position_mm: [0.0, 78.0], angle_deg: 90.0 },
            modules: vec![module("MRM-2", CLAMPED_Y_MM[0], c.psi[0]), module("MRM-1", CLAMPED_Y_MM[1], c.psi[1])],
            segments: vec![],
            centerline_mm: vec![[0.0, 0.0], [0.0, 78.0]],
            contacts: vec![],
            energy_mj: None,
            events: vec![],
        })
    }
    fn magnets(&self, _: &(), c: &Controls) -> Result<Vec<MagnetPose>> {
        Ok(self
            .robot
            .modules()
            .zip(CLAMPED_Y_MM)
            .zip(&c.psi)
            .map(|((m, y), psi)| {
                let phi = std::f64::consts::FRAC_PI_2 + psi;
                MagnetPose {
                    name: m.name.clone(),
                    position: Vector3::new(0.0, y * 1e-3, 0.0),
                    axis: Vector3::y(),
                    moment: Vector3::new(phi.cos(), phi.sin(), 0.0) * m.magnet.moment,
                }
            })
            .collect())
    }
    /// The applied field only (no interaction).
    fn field_at_magnet(&self, _: &(), c: &Controls, _: usize) -> Result<Vector3<f64>> {
        Ok(c.b)
    }
}

/// On a robot that cannot bend, the coupled heat step is the clamped module of
/// `rmcr mrm simulate`, step for step; and no followed psi increment exceeds the resolution.
#[test]
fn on_a_rigid_robot_the_heat_step_is_the_clamped_module() {
    let s = Scenario::builtin("mrm1-heat-cool").unwrap();
    let model = Clamped { robot: s.robot.clone(), largest_step: std::cell::Cell::new(0.0) };
    let sim = simulate::simulate(&model, &s).unwrap();
    let moment = s.robot.modules().find(|m| m.name == "MRM-1").unwrap().magnet.moment;
    let params = MrmParams { moment, ..MrmParams::paper_mrm() };
    let profile = CurrentProfile::parse_spec("130:8,0:8").unwrap();
    let run = simulate_fixed_module(params, &profile, 4e-3, 90.0, 90.0, 0.0, 0.005).unwrap();
    let h = &sim.heat[0];
    assert!((-h.psi_peak_deg - run.summary.max_angle_deg).abs() < 1e-9, "{} vs {:?}", h.psi_peak_deg, run.summary);
    assert!((-h.psi_end_deg - run.summary.final_angle_deg).abs() < 1e-9);
    assert_eq!(h.time_steps, run.summary.steps);
    assert_eq!(h.slips, run.summary.slips);
    let res = s.resolution;
    assert!(model.largest_step.get() <= res * (1.0 + 1e-12), "{} > {res}", model.largest_step.get());
    // frames at most 0.1 s apart in time, and the heating/cooling ends are frames
    let ts: Vec<f64> = sim.frames.iter().map(|f| f.t_s).collect();
    assert!(ts.windows(2).all(|w| w[1] - w[0] <= 0.1 + 1e-9));
    assert!(ts.iter().any(|t| (t - 8.0).abs() < 1e-9) && (ts.last().unwrap() - 16.0).abs() < 1e-9);
}

/// A module driven by heating cannot then be given a psi by angle (the MRM state would no
/// longer match its magnet); before its first heat step it can.
#[test]
fn a_heated_module_cannot_be_reprogrammed_by_angle() {
    let text = format!(
        "{HEAD}[[steps]]\nname = \"a\"\nreprogram = {{ module = \"MRM-1\", to_deg = -10.0 }}\n[[steps]]\nname = \"b\"\nheat = {{ module = \"MRM-1\", current_ma = 130.0, duration_s = 5.0 }}\n[[steps]]\nname = \"c\"\nreprogram = {{ module = \"MRM-1\", to_deg = -10.0 }}\n"
    );
    let (line, key, msg) = input_error(&text);
    assert_eq!((line, key.as_str()), (Some(13), "steps[3].reprogram.module"));
    assert!(msg.contains("driven by heating since line 10"), "{msg}");
    // The first two steps alone are fine, and the heating starts from psi = −10°.
    let ok = text.rsplit_once("[[steps]]\nname = \"c\"").unwrap().0.to_string();
    let sim = simulate::run(&parse(&ok).unwrap(), ModelKind::Pcc).unwrap();
    assert_eq!(sim.heat[0].psi_start_deg, -10.0);
    assert!(sim.heat[0].psi_end_deg < -20.0);
}

/// A hard case for the staggered coupling: 150 mA for 12 s at 2 mT turns MRM-1 to its end
/// stop and curls the robot strongly; under both models the housing still turns one way while
/// heating and the other while cooling, and returns.
#[test]
fn a_full_turn_is_followed_without_back_and_forth() {
    let mut s = Scenario::builtin("mrm1-heat-cool").unwrap();
    s.field_magnitude = 2e-3;
    if let rmcr::scenario::Action::Heat { current, duration, cool, .. } = &mut s.steps[0].action {
        (*current, *duration, *cool) = (0.150, 12.0, 10.0);
    }
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let sim = simulate::run(&s, kind).unwrap();
        let h = &sim.heat[0];
        assert_eq!(h.reversals, 0, "{kind:?}");
        assert!(h.psi_peak_deg < -200.0, "{kind:?}: {}", h.psi_peak_deg);
        assert!(h.return_time_s.is_some(), "{kind:?}: {h:?}");
        assert!(h.peak_temperature_c < 100.0, "{kind:?}: {}", h.peak_temperature_c);
    }
}

/// The heat record of `s` under pcc: (psi peak, psi end, rise time, return time, slips).
fn heat_record(s: &Scenario) -> (f64, f64, f64, f64, usize) {
    let h = &simulate::run(s, ModelKind::Pcc).unwrap().heat[0];
    (h.psi_peak_deg, h.psi_end_deg, h.rise_time_s.unwrap(), h.return_time_s.unwrap(), h.slips)
}

/// Round-off does not move the coupled result: a field changed by a relative 1e-12 gives the
/// same heat record. Before the MRM step solved the SMAS's stress with each slide and located
/// the slip instants, it moved psi_peak_deg from −120.5° to −126.2° and rise_time_s from
/// 6.75 s to 6.28 s. Refining the resolution (the spacing of the shapes the robot follows along
/// a slide) from 1° to 0.5° moves it by O(h²): hundredths of a degree.
#[test]
fn the_heat_record_does_not_move_with_round_off_and_converges_with_the_resolution() {
    let s = Scenario::builtin("mrm1-heat-cool").unwrap();
    let base = heat_record(&s);
    let mut perturbed = s.clone();
    perturbed.field_magnitude *= 1.0 + 1e-12;
    let p = heat_record(&perturbed);
    assert!((base.0 - p.0).abs() < 1e-6 && (base.1 - p.1).abs() < 1e-6, "{base:?}\n{p:?}");
    assert!((base.2 - p.2).abs() < 1e-9 && (base.3 - p.3).abs() < 1e-9 && base.4 == p.4, "{base:?}\n{p:?}");
    let mut fine = s.clone();
    fine.resolution *= 0.5;
    let f = heat_record(&fine);
    assert!((base.0 - f.0).abs() < 0.05 && (base.1 - f.1).abs() < 0.05, "{base:?}\n{f:?}");
    assert!((base.2 - f.2).abs() < 0.011 && (base.3 - f.3).abs() < 0.011, "{base:?}\n{f:?}");
}

/// With `interaction = "exact"` the heat coupling takes the rod's own exact ring–ring torque
/// (it used point dipoles whatever the model). The paper's robot with Segment-2 shortened to
/// 2 mm (the magnets 17 mm apart, where rings and dipoles differ by 0.4 % in this torque) has
/// MRM-2 heated at 4 mT, 30°: in every frame where its housing sticks, the recorded magnetic
/// torque is the exact rings' torque computed directly from the frame's poses (to 1e-4; the
/// point dipoles' is 4e-3 off), and MRM-2's psi follows a different course than under dipoles
/// (0.7° apart after 0.3 s). The exact rings make this test take seconds (dipoles: 0.3 s).
#[test]
fn the_heat_coupling_uses_the_models_exact_interaction() {
    use rmcr::magnetics::{CylinderMagnet, Quadrature, dipole::dipole_field, magnet_wrench, torque};
    use rmcr::mechanism::mrm::Motion;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots/paper-rmcr.toml");
    let text = std::fs::read_to_string(dir).unwrap().replace("length_mm = 26.0", "length_mm = 2.0");
    let robot = rmcr::robot::file::from_toml_str(&text, "close.toml").unwrap();
    let run = |interaction: &str| {
        let text = format!(
            "robot = \"paper-rmcr\"\nmodel = \"rod\"\ninteraction = \"{interaction}\"\nresolution_deg = 2.0\n\
             resolution_mt = 0.5\n[field]\nmagnitude_mt = 4.0\nangle_deg = 30.0\n\
             [[steps]]\nname = \"heat\"\nheat = {{ module = \"MRM-2\", current_ma = 250.0, duration_s = 0.5 }}\n"
        );
        let mut s = parse(&text).unwrap();
        s.robot = robot.clone();
        simulate::run(&s, ModelKind::Rod).unwrap()
    };
    let (exact, dipole) = (run("exact"), run("dipole"));
    let magnets: Vec<_> = robot.modules().map(|m| m.magnet).collect();
    let b = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0) * 4e-3;
    let (mut checked, mut apart) = (0, 0.0f64);
    for f in exact.frames.iter().filter(|f| f.heat.as_ref().is_some_and(|h| h.motion == Motion::Stuck)) {
        let pose = |i: usize| {
            let m = &f.modules[i];
            let phi = m.moment_angle_deg.to_radians();
            (Vector3::new(m.center_mm[0], m.center_mm[1], 0.0) * 1e-3, Vector3::new(phi.cos(), phi.sin(), 0.0))
        };
        let ((c2, d2), (c1, d1)) = (pose(0), pose(1));
        let ring = |c: Vector3<f64>, d: Vector3<f64>, i: usize| {
            let g = magnets[i].geometry.unwrap();
            CylinderMagnet::new(g.outer_diameter, g.inner_diameter, g.height, d * g.remanence, c, d).unwrap()
        };
        let m2 = d2 * magnets[0].moment;
        let exact_tau =
            torque(&m2, &b).z + magnet_wrench(&ring(c1, d1, 1), &ring(c2, d2, 0), Quadrature::default()).torque.z;
        let dipole_tau = torque(&m2, &(b + dipole_field(&(d1 * magnets[1].moment), &(c2 - c1)))).z;
        // MRM-2 turns clockwise: + in the SMAS sense is −z.
        let recorded = -f.heat.as_ref().unwrap().magnetic_torque_mn_mm * 1e-6;
        assert!((recorded - exact_tau).abs() < 1e-4 * exact_tau.abs(), "t {}: {recorded} vs exact {exact_tau}", f.t_s);
        apart = apart.max((exact_tau - dipole_tau).abs() / exact_tau.abs());
        checked += 1;
    }
    assert!(checked >= 2, "{checked} stuck frames");
    assert!(apart > 1e-3, "exact and dipole torques differ: {apart}");
    let (pe, pd) = (psi_of(&exact, "MRM-2"), psi_of(&dipole, "MRM-2"));
    assert!(pe.iter().chain(&pd).any(|p| p.abs() > 1.0), "MRM-2 turned: {pe:?}");
    let gap = pe.iter().zip(&pd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap > 0.1, "the two interactions give different psi courses: {gap}°");
}

/// psi (degrees) of `module` in every frame of the step `heat`.
fn psi_of(sim: &Simulation, module: &str) -> Vec<f64> {
    sim.frames
        .iter()
        .filter(|f| f.step == "heat")
        .map(|f| f.modules.iter().find(|m| m.name == module).unwrap().psi_deg)
        .collect()
}
