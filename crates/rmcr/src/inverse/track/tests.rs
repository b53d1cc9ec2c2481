use super::*;
use crate::models::{Controls, Model, ModelKind, ModelOptions, Resolution};
use crate::robot::Robot;

fn robot() -> Robot {
    Robot::builtin("paper-rmcr").unwrap()
}

/// The start of every run: 4 mT along +y with MRM-1 at −60° (the robot bent, so that its
/// shape depends on the moduli).
fn start_controls(robot: &Robot) -> Controls {
    Controls::new(robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -60.0).unwrap()
}

fn start(kind: ModelKind, robot: &Robot) -> IkStart {
    let m = Model::new(kind, robot, &ModelOptions::default()).unwrap();
    IkStart::straight(m, Resolution::default(), &start_controls(robot)).unwrap()
}

/// A path the plant can follow: the tip of `robot` (followed from the start) while the
/// field direction swings 90° → 50° → 120° → 90° (a cosine-shaped excursion over 40
/// samples, 0.1 s apart), with the tip position when `position`.
fn reachable_path(kind: ModelKind, robot: &Robot, position: bool) -> TipPath {
    let m = Model::new(kind, robot, &ModelOptions::default()).unwrap();
    let mut f = Follower::new(m).unwrap();
    f.ramp_to(&start_controls(robot)).unwrap();
    let mut samples = Vec::new();
    for k in 0..40 {
        let s = k as f64 / 39.0;
        let alpha = 90.0 - 40.0 * (2.0 * std::f64::consts::PI * s).sin();
        let b = if position { 4.0 + 1.5 * (std::f64::consts::PI * s).sin() } else { 4.0 };
        let c = f.controls().clone().field_mt_deg(b, alpha);
        f.set(&c).unwrap();
        let tip = f.equilibrium().tip;
        samples.push((0.1 * k as f64, Target::new(tip.angle_deg, position.then_some(tip.position_mm)).unwrap()));
    }
    TipPath::new(samples).unwrap()
}

fn free(robot: &Robot, names: &[&str]) -> Vec<Input> {
    names.iter().map(|n| Input::parse(robot, n).unwrap()).collect()
}

/// The path with its last target held for `n` more samples (0.1 s apart).
fn held(path: &TipPath, n: usize) -> TipPath {
    let last = path.samples.last().unwrap().clone();
    let mut samples: Vec<(f64, Target)> = path.samples.iter().map(|s| (s.t_s, s.target.clone())).collect();
    samples.extend((1..=n).map(|k| (last.t_s + 0.1 * k as f64, last.target.clone())));
    TipPath::new(samples).unwrap()
}

/// With the controller's model the plant's, the closed loop tracks a reachable path (the
/// field direction swinging 90° → 50° → 130° → 90°, tip steps up to 5.7° a sample) under
/// both models to within 0.1° at every sample (observed: RMS 0.040°, largest 0.058°: the
/// second-order error of one linear step per sample), with no snap.
#[test]
fn matched_model_tracks_a_reachable_path() {
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let r = robot();
        let path = reachable_path(kind, &r, false);
        let mut t = Tracker::new(&start(kind, &r), None, &free(&r, &["field-deg"]), &TrackOptions::default()).unwrap();
        let res = track(&mut t, &path).unwrap();
        assert!(res.rms_deg < 0.06 && res.max_deg < 0.1, "{kind:?}: rms {} max {}", res.rms_deg, res.max_deg);
        assert!(res.snaps.is_empty() && res.rms_mm.is_none());
        assert_eq!(res.samples.len(), 40);
        // the plant's reported tip is the tip of a fresh follower along the played controls
        let m = Model::new(kind, &r, &ModelOptions::default()).unwrap();
        let mut f = Follower::new(m).unwrap();
        f.ramp_to_setpoint(&res.samples[0].step.setpoint).unwrap();
        for s in &res.samples[1..] {
            f.follow_to(&s.step.setpoint, &mut |_| {}).unwrap();
        }
        let last = &res.samples.last().unwrap().step.tip;
        assert!((f.equilibrium().tip.angle_deg - last.angle_deg).abs() < 1e-9, "{kind:?}");
        // the tracking step is a step: the controls move
        let alphas: Vec<f64> = res.samples.iter().map(|s| s.step.values[0]).collect();
        let lo = alphas.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = alphas.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!(lo < 55.0 && hi > 125.0, "{kind:?}: field direction {lo}…{hi}");
    }
}

/// The controller's Young's moduli 20 % low (scale 0.8) and the path held at its end for
/// 20 samples. Closed loop (the measured plant tip fed back): the error stays small while
/// the target moves (observed RMS 0.15°, largest 0.22° over the moving part, pcc and rod)
/// and converges to the target once it is held (below 1e-3° after 20 samples). Open loop
/// (the controller's own model tip fed back, its controls replayed on the plant): the error
/// is the model's mismatch, RMS 1.6° and 1.4° still at the end, never corrected.
#[test]
fn closed_loop_corrects_a_model_mismatch_that_open_loop_replay_keeps() {
    for kind in [ModelKind::Pcc, ModelKind::Rod] {
        let r = robot();
        let controller = with_youngs_scaled(&r, 0.8).unwrap();
        let moving = reachable_path(kind, &r, false);
        let path = held(&moving, 20);
        let run = |feedback| {
            let o = TrackOptions { feedback, ..TrackOptions::default() };
            let mut t =
                Tracker::new(&start(kind, &r), Some(&start(kind, &controller)), &free(&r, &["field-deg"]), &o).unwrap();
            track(&mut t, &path).unwrap()
        };
        let closed = run(Feedback::Plant);
        let open = run(Feedback::Controller);
        let rms_moving =
            |res: &TrackResult| (res.samples[..40].iter().map(|s| s.error_deg.powi(2)).sum::<f64>() / 40.0).sqrt();
        let (c, o) = (rms_moving(&closed), rms_moving(&open));
        assert!(c < 0.25, "{kind:?}: closed loop rms {c}");
        assert!(o > 1.2 && o > 5.0 * c, "{kind:?}: open loop rms {o}, closed {c}");
        let end = |res: &TrackResult| res.samples.last().unwrap().error_deg.abs();
        assert!(end(&closed) < 1e-3, "{kind:?}: closed loop ends {}° off", end(&closed));
        assert!(end(&open) > 1.0, "{kind:?}: open loop ends {}° off", end(&open));
        // the open loop's controller believes it tracks: its model tip is on the path
        let model_end = open.samples.last().unwrap();
        let (model_err, _) = model_end.sample.target.errors(&model_end.step.model_tip);
        assert!(model_err.abs() < 1e-3, "{kind:?}: the model is {model_err}° off");
        assert!(closed.max_deg >= closed.rms_deg && open.rms_deg > closed.rms_deg);
    }
}

/// A tip position too, with the field direction and magnitude free: the field turning
/// 90° → 50° while it rises 4 → 5.5 mT is tracked to 0.4° and 0.4 mm (observed 0.31°,
/// 0.36 mm on the first samples, where one linear step meets the largest curvature).
#[test]
fn a_position_path_is_tracked_with_two_free_controls() {
    let r = robot();
    let full = reachable_path(ModelKind::Pcc, &r, true);
    let samples = full.samples[..11].iter().map(|s| (s.t_s, s.target.clone())).collect();
    let path = TipPath::new(samples).unwrap();
    let mut t =
        Tracker::new(&start(ModelKind::Pcc, &r), None, &free(&r, &["field-deg", "field-mt"]), &TrackOptions::default())
            .unwrap();
    let res = track(&mut t, &path).unwrap();
    assert!(res.max_deg < 0.4 && res.max_mm.unwrap() < 0.4, "{} {:?}", res.max_deg, res.max_mm);
    let last = res.samples.last().unwrap();
    assert!(last.error_deg.abs() < 0.01 && last.error_mm.unwrap() < 0.01, "{last:?}");
}

/// Bad paths name the file, the line and the column; bad options are refused.
#[test]
fn bad_paths_and_options_are_refused() {
    let bad = [
        ("", "no header"),
        ("t_s,tip_angle_deg\n", "no samples"),
        ("t_s,angle\n0,1\n", "unknown column"),
        ("tip_angle_deg\n1\n", "missing column 't_s'"),
        ("t_s,tip_angle_deg,tip_x_mm\n0,1,2\n", "tip_y_mm"),
        ("t_s,tip_angle_deg\n0,90\n0,91\n", "times must increase"),
        ("t_s,tip_angle_deg\n0,90\n1,NaN\n", "not finite"),
        ("t_s,tip_angle_deg\n0,90\n1,\n", "empty cell"),
        ("t_s,tip_angle_deg\n0,90\n1,abc\n", "not a number"),
        ("t_s,tip_angle_deg\n0,90,1\n", "3 cells"),
        ("t_s,t_s\n", "twice"),
    ];
    for (text, what) in bad {
        let e = TipPath::from_csv(text, "p.csv").unwrap_err().to_string();
        assert!(e.contains("p.csv") && e.contains(what), "{text:?}: {e}");
    }
    let e = TipPath::from_csv("# a path\nt_s,tip_angle_deg\n0,90\n\n1,abc\n", "p.csv").unwrap_err().to_string();
    assert!(e.contains(":5") && e.contains("column 2 (tip_angle_deg)"), "{e}");
    let ok = TipPath::from_csv("t_s,tip_x_mm,tip_angle_deg,tip_y_mm\n0,1,90,2\n0.5,1.5,91,2.5\n", "p.csv").unwrap();
    assert_eq!(ok.samples[1].target, Target::new(91.0, Some([1.5, 2.5])).unwrap());
    assert_eq!(TipPath::from_csv(&ok.to_csv(), "q.csv").unwrap().samples, ok.samples);
    let r = robot();
    assert!(with_youngs_scaled(&r, 0.0).is_err() && with_youngs_scaled(&r, f64::NAN).is_err());
    let st = start(ModelKind::Pcc, &r);
    let o = TrackOptions { damping: -1.0, ..TrackOptions::default() };
    assert!(Tracker::new(&st, None, &free(&r, &["field-deg"]), &o).is_err());
    assert!(Tracker::new(&st, None, &free(&r, &["moment:MRM-1"]), &TrackOptions::default()).is_err());
    assert!(Tracker::new(&st, None, &[], &TrackOptions::default()).is_err());
}

/// A path through a snap: the tip of paper-mcr (rod, 4 mT) while the field turns clockwise
/// from 90° to −180° in 5° samples snaps where the field passes −101.5°. Tracked with the
/// field direction free, the plant meets the same snap in the same sample, at the same field
/// direction (to 10⁻³°), and it is reported; the error grows toward the fold (observed 1.8°
/// one sample before, where dθ/dα grows without bound) and is back below 0.01° after it.
#[test]
fn a_snap_on_the_plants_path_is_reported() {
    let r = Robot::builtin("paper-mcr").unwrap();
    let c0 = Controls::new(&r).field_mt_deg(4.0, 90.0);
    let m = Model::new(ModelKind::Rod, &r, &ModelOptions::default()).unwrap();
    let mut f = Follower::new(m.clone()).unwrap();
    f.ramp_to(&c0).unwrap();
    let mut samples = vec![(0.0, Target::new(f.equilibrium().tip.angle_deg, None).unwrap())];
    let mut path_snaps = Vec::new();
    for k in 1..=54 {
        let s = f.set(&f.controls().clone().field_mt_deg(4.0, 90.0 - 5.0 * k as f64)).unwrap();
        path_snaps.extend(s.events.iter().filter(|e| e.event.kind == EventKind::Snap).map(|e| (k, e.value)));
        samples.push((0.1 * k as f64, Target::new(f.equilibrium().tip.angle_deg, None).unwrap()));
    }
    assert_eq!(path_snaps.len(), 1, "{path_snaps:?}");
    let (k_snap, at) = path_snaps[0];
    let path = TipPath::new(samples).unwrap();
    let st = IkStart::straight(m, Resolution::default(), &c0).unwrap();
    let mut t = Tracker::new(&st, None, &free(&r, &["field-deg"]), &TrackOptions::default()).unwrap();
    let res = track(&mut t, &path).unwrap();
    assert_eq!(res.snaps.len(), 1, "{:?}", res.snaps);
    let (t_snap, e) = &res.snaps[0];
    assert!((t_snap - 0.1 * k_snap as f64).abs() < 1e-9 && (e.value - at).abs() < 1e-3, "{t_snap} {} vs {at}", e.value);
    assert!(res.samples[..k_snap].iter().all(|s| s.error_deg.abs() < 2.0));
    assert!(res.samples[k_snap..].iter().all(|s| s.error_deg.abs() < 0.01));
    assert!(res.samples[k_snap - 1].error_deg.abs() > 0.5, "the fold is felt before the snap");
}

/// The drift of docs/inverse.md's tracking limits: the whole position path (field
/// direction 90° → 50° → 130° → 90° while |B| rises 4 → 5.5 mT and falls back; 3 rows, 2
/// free controls, pcc). Without regularisation the least-squares step drifts along the
/// weakly seen combination, |B| runs to the 8 mT bound and the path is lost (observed
/// largest error 28.7°, 21.8 mm); a Tikhonov pull toward the start's controls with μ = 0.1
/// keeps |B| near the path's own (largest 5.3 mT against 5.5) and the error small
/// (observed 0.18°, 0.55 mm; μ = 1: 0.35°, 0.47 mm, |B| ≤ 4.5 mT — too strong a pull
/// flattens the magnitude the path needs).
#[test]
fn a_pull_toward_the_start_stops_the_drift_along_a_weak_combination() {
    let r = robot();
    let path = reachable_path(ModelKind::Pcc, &r, true);
    let run = |mu: f64| {
        let o = TrackOptions { regularisation: mu, ..TrackOptions::default() };
        let mut t = Tracker::new(&start(ModelKind::Pcc, &r), None, &free(&r, &["field-deg", "field-mt"]), &o).unwrap();
        let res = track(&mut t, &path).unwrap();
        let bmax = res.samples.iter().map(|s| s.step.values[1]).fold(0.0f64, f64::max);
        (res, bmax)
    };
    let (free_run, bmax) = run(0.0);
    assert!(free_run.max_deg > 5.0 && bmax > 7.99, "drift expected: {} deg, |B| {bmax}", free_run.max_deg);
    let (pulled, bmax) = run(0.1);
    assert!(pulled.max_deg < 0.3 && pulled.max_mm.unwrap() < 0.7, "{} deg {:?} mm", pulled.max_deg, pulled.max_mm);
    assert!(bmax < 6.0, "|B| {bmax}");
    assert!(TrackOptions { regularisation: -1.0, ..TrackOptions::default() }.ik().is_err());
}
