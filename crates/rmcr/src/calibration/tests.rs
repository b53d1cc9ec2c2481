use super::*;
use crate::models::Setpoint;
use crate::units::MT;

fn robot() -> Robot {
    Robot::builtin("paper-rmcr").unwrap()
}

fn inputs(robot: &Robot, names: &[&str]) -> Vec<Input> {
    names.iter().map(|n| Input::parse(robot, n).unwrap()).collect()
}

/// The controls of the shipped example, 50 rows along one path on paper-rmcr: the field
/// turned from 90° to 10° at 4 mT (17 rows), raised to 8 mT at 10° (17 rows), then MRM-1
/// turned from 0° to −120° at 6 mT (16 rows); measured: the tip pose and MRM-2's centre.
fn example_template(robot: &Robot) -> CalibrationData {
    let mut rows = Vec::new();
    let psi0: Vec<f64> = robot.modules().map(|m| m.psi).collect();
    let mut push = |mt: f64, deg: f64, psi1: f64| {
        let mut psi = psi0.clone();
        psi[1] = psi1.to_radians();
        rows.push(Row {
            line: 0,
            setpoint: Setpoint::planar(mt * MT, deg.to_radians(), psi),
            values: vec![Some(0.0); 5],
        });
    };
    for k in 0..17 {
        push(4.0, 90.0 - 5.0 * k as f64, 0.0);
    }
    for k in 1..=17 {
        push(4.0 + 4.0 * k as f64 / 17.0, 10.0, 0.0);
    }
    for k in 1..=16 {
        push(8.0 - 2.0 * k as f64 / 16.0, 10.0, -7.5 * k as f64);
    }
    let column = |c: &str, output| Measured { column: c.into(), output };
    CalibrationData {
        file: "<example>".into(),
        psi_columns: vec![(1, "MRM-1".into())],
        measured: vec![
            column("tip_angle_deg", Output::TipAngle),
            column("tip_x_mm", Output::TipX),
            column("tip_y_mm", Output::TipY),
            column("x_mm:MRM-2", Output::ModuleX(0)),
            column("y_mm:MRM-2", Output::ModuleY(0)),
        ],
        rows,
    }
}

/// The parameters of the example and their true values: the file's times (1.15, 0.9, 1.1).
fn example_truth(robot: &Robot) -> (Vec<Input>, Vec<f64>) {
    let inputs = inputs(robot, &["youngs_modulus:ecoflex-00-30", "youngs_modulus:dragon-skin-30", "moment:MRM-1"]);
    let truth = inputs.iter().zip([1.15, 0.9, 1.1]).map(|(i, f)| parameter_value(robot, i).unwrap() * f).collect();
    (inputs, truth)
}

const EXAMPLE: &str = include_str!("../../../../examples/data/calibration-paper-rmcr.csv");
const EXAMPLE_HEADER: &str = "# Synthetic calibration data for paper-rmcr (rod model): ecoflex-00-30 and dragon-skin-30
# moduli x1.15 and x0.9 and MRM-1's moment x1.1 of the robot file, noise 0.05 deg / 0.02 mm
# (seed 13). Made by: RMCR_WRITE_EXAMPLES=1 cargo test -p rmcr --lib calibration::tests::example_data
";

fn example_text() -> String {
    let robot = robot();
    let (inputs, truth) = example_truth(&robot);
    let noise = Noise { deg: 0.05, mm: 0.02, seed: 13 };
    let data =
        synthesize(ModelKind::Rod, &ModelOptions::default(), &robot, &example_template(&robot), &inputs, &truth, noise)
            .unwrap();
    format!("{EXAMPLE_HEADER}{}", data.to_csv())
}

/// The shipped example is what the generator writes (set RMCR_WRITE_EXAMPLES=1 to rewrite
/// it), and reads back.
#[test]
fn example_data() {
    let text = example_text();
    if std::env::var_os("RMCR_WRITE_EXAMPLES").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/data/calibration-paper-rmcr.csv");
        std::fs::write(path, &text).unwrap();
    } else {
        assert_eq!(EXAMPLE, text, "examples/data/calibration-paper-rmcr.csv is stale: rewrite it (see its header)");
    }
    let data = CalibrationData::from_csv(&text, "example", &robot()).unwrap();
    assert_eq!((data.rows.len(), data.measured.len()), (50, 5));
    assert_eq!(data.rows[0].line, 5);
}

/// Synthetic data from known parameters plus noise: the fit recovers each inside its 95 %
/// interval, the intervals are tight, and the residuals are at the noise level.
#[test]
fn synthetic_parameters_are_recovered_inside_their_intervals() {
    let robot = robot();
    let data = CalibrationData::from_csv(EXAMPLE, "example", &robot).unwrap();
    let (inputs, truth) = example_truth(&robot);
    let r = calibrate(ModelKind::Rod, &ModelOptions::default(), &robot, &data, &inputs, &CalibrationOptions::default())
        .unwrap();
    assert!(r.converged && r.unidentifiable.is_empty() && r.rank == 3, "{r:?}");
    for (e, t) in r.parameters.iter().zip(&truth) {
        let t = t / e.input.file_unit().1;
        let [lo, hi] = e.ci95.unwrap();
        assert!(lo <= t && t <= hi, "{}: truth {t} outside [{lo}, {hi}]", e.input.name());
        assert!((hi - lo) < 0.05 * t, "{}: interval [{lo}, {hi}] wide", e.input.name());
    }
    // σ at the noise (0.05° and 0.02 mm mixed)
    assert!(r.sigma > 0.01 && r.sigma < 0.06, "σ {}", r.sigma);
    assert_eq!(r.rows.len(), 50);
    assert!(r.correlation[0][0].unwrap() == 1.0 || (r.correlation[0][0].unwrap() - 1.0).abs() < 1e-12);
    // without noise the truth comes back to round-off
    let exact = synthesize(
        ModelKind::Rod,
        &ModelOptions::default(),
        &robot,
        &data,
        &inputs,
        &truth,
        Noise { deg: 0.0, mm: 0.0, seed: 1 },
    )
    .unwrap();
    let r =
        calibrate(ModelKind::Rod, &ModelOptions::default(), &robot, &exact, &inputs, &CalibrationOptions::default())
            .unwrap();
    for (e, t) in r.parameters.iter().zip(&truth) {
        let t = t / e.input.file_unit().1;
        assert!((e.value.unwrap() - t).abs() < 1e-5 * t, "{}: {} vs {t}", e.input.name(), e.value.unwrap());
    }
}

/// The pcc model has no magnet–magnet interaction and no gravity: its shapes depend on the
/// moduli and the moments only through EI/(|m||B|), so scaling every modulus and every
/// moment together changes nothing. Fitting all four (and the base angle) names the four
/// unidentifiable, gives them no value, and still fits the base angle.
#[test]
fn parameters_the_data_cannot_separate_are_named() {
    let robot = robot();
    let template = example_template(&robot);
    let names =
        ["youngs_modulus:ecoflex-00-30", "youngs_modulus:dragon-skin-30", "moment:MRM-1", "moment:MRM-2", "base-deg"];
    let inputs = inputs(&robot, &names);
    let truth: Vec<f64> = inputs
        .iter()
        .zip([1.1, 1.1, 1.1, 1.1, 1.0])
        .map(|(i, f)| parameter_value(&robot, i).unwrap() * f + if *i == Input::BaseAngle { 0.02 } else { 0.0 })
        .collect();
    let noise = Noise { deg: 0.02, mm: 0.01, seed: 5 };
    let data = synthesize(ModelKind::Pcc, &ModelOptions::default(), &robot, &template, &inputs, &truth, noise).unwrap();
    let r = calibrate(ModelKind::Pcc, &ModelOptions::default(), &robot, &data, &inputs, &CalibrationOptions::default())
        .unwrap();
    assert_eq!(r.rank, 4, "{r:?}");
    assert_eq!(r.unidentifiable.len(), 1);
    let group = &r.unidentifiable[0];
    assert_eq!(group.parameters, names[..4].iter().map(|s| s.to_string()).collect::<Vec<_>>());
    // the direction: every relative change equal (1/2 each), none in the base angle
    for d in &group.direction[..4] {
        assert!((d - 0.5).abs() < 1e-3, "{:?}", group.direction);
    }
    assert!(group.direction[4].abs() < 1e-3);
    for e in &r.parameters[..4] {
        assert!(e.value.is_none() && e.ci95.is_none());
    }
    let base = &r.parameters[4];
    let [lo, hi] = base.ci95.unwrap();
    let t = truth[4].to_degrees();
    assert!(lo <= t && t <= hi, "base {t} outside [{lo}, {hi}]");
    assert!(r.correlation[0][4].is_none() && r.correlation[4][4].is_some());
}

#[test]
fn bad_data_name_line_and_column() {
    let robot = robot();
    let read = |t: &str| CalibrationData::from_csv(t, "d.csv", &robot).map(|_| ()).unwrap_err().to_string();
    let e = read("field_deg,tip_angle_deg\n90,90\n");
    assert!(e.contains("d.csv:1") && e.contains("missing column 'field_mt'"), "{e}");
    let e = read("field_mt,field_deg,psi_deg:MRM-9,tip_angle_deg\n");
    assert!(e.contains("column 3 (psi_deg:MRM-9)") && e.contains("unknown module"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n4,90,90\n4,NaN,91\n");
    assert!(e.contains("d.csv:3: column 2 (field_deg)") && e.contains("'NaN' is not finite"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n4,90,90\n4,abc,91\n");
    assert!(e.contains("d.csv:3: column 2 (field_deg)") && e.contains("'abc' is not a number"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n4,90,inf\n");
    assert!(e.contains("d.csv:2: column 3 (tip_angle_deg)") && e.contains("not finite"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n4,,90\n");
    assert!(e.contains("column 2 (field_deg)") && e.contains("empty cell"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n4,90\n");
    assert!(e.contains("d.csv:2") && e.contains("2 cells"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n-1,90,90\n");
    assert!(e.contains("column 1 (field_mt)") && e.contains("outside"), "{e}");
    let e = read("field_mt,field_deg,speed\n4,90,1\n");
    assert!(e.contains("column 3 (speed)") && e.contains("unknown column"), "{e}");
    let e = read("field_mt,field_deg\n4,90\n");
    assert!(e.contains("no measurement column"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg\n");
    assert!(e.contains("no data rows"), "{e}");
    let e = read("field_mt,field_deg,tip_angle_deg,tip_x_mm\n4,90,,\n");
    assert!(e.contains("measures nothing"), "{e}");
    // a fit of a control, twice the same, too few values
    let data = CalibrationData::from_csv("field_mt,field_deg,tip_angle_deg\n4,90,90\n4,80,85\n", "d", &robot).unwrap();
    let fit = |names: &[&str]| {
        calibrate(
            ModelKind::Pcc,
            &ModelOptions::default(),
            &robot,
            &data,
            &inputs(&robot, names),
            &CalibrationOptions::default(),
        )
        .unwrap_err()
        .to_string()
    };
    assert!(fit(&["field-deg"]).contains("a control, not a parameter"));
    assert!(fit(&["moment:MRM-1", "moment:MRM-1"]).contains("fitted twice"));
    assert!(fit(&["moment:MRM-1", "moment:MRM-2"]).contains("2 measured values for 2 parameters"));
}

/// A row the robot cannot be followed to names its line and row: a row whose path passes a
/// failure of the model (the rod with its Newton iteration limited cannot cross the snap
/// where MRM-1, turned to −225° at 4 mT, attaches to MRM-2 near −218°; the rows before it
/// are followed), and a row beyond the work limit (a field of 20 T, 200 000 increments of
/// 0.1 mT; before this check the row was followed, 10⁶ increments long). An angle beyond
/// ±3600° is refused at its cell (before, a field direction of 10⁹° was accepted and its
/// path of 10⁹ increments started).
#[test]
fn a_row_the_robot_cannot_reach_is_named() {
    use crate::models::rod::RodOptions;
    let robot = robot();
    let text =
        "field_mt,field_deg,psi_deg:MRM-1,tip_angle_deg\n4,90,0,90\n4,90,-60,120\n4,90,-120,200\n4,90,-225,280\n";
    let data = CalibrationData::from_csv(text, "d.csv", &robot).unwrap();
    let fit = inputs(&robot, &["moment:MRM-1"]);
    // 40 Newton iterations per increment cross every row but the snap's (the defaults allow
    // 20 000 and cross it)
    let brittle = ModelOptions::default().with_rod(RodOptions::default().with_work_budget(40).unwrap());
    let e = refused(calibrate(ModelKind::Rod, &brittle, &robot, &data, &fit, &CalibrationOptions::default()));
    assert!(e.starts_with("d.csv:5: row 4: the robot cannot follow the path to this row"), "{e}");
    assert!(e.contains("psi MRM-1 at -218.0°"), "{e}");
    let ok = calibrate(ModelKind::Rod, &ModelOptions::default(), &robot, &data, &fit, &CalibrationOptions::default());
    assert!(ok.is_ok(), "{:?}", ok.err());
    let far =
        CalibrationData::from_csv("field_mt,field_deg,tip_angle_deg\n4,90,90\n20000,90,90\n", "d.csv", &robot).unwrap();
    let e = refused(calibrate(
        ModelKind::Pcc,
        &ModelOptions::default(),
        &robot,
        &far,
        &fit,
        &CalibrationOptions::default(),
    ));
    assert!(e.starts_with("d.csv:3: row 2: the robot cannot be followed to this row within the work limit"), "{e}");
    let e = refused(CalibrationData::from_csv("field_mt,field_deg,tip_angle_deg\n4,5000,90\n", "d.csv", &robot));
    assert!(e.starts_with("d.csv:2: column 2 (field_deg)") && e.contains("3600"), "{e}");
}

/// The message of an error that must happen (without printing a large Ok value).
fn refused<T>(r: crate::Result<T>) -> String {
    match r {
        Ok(_) => panic!("should be refused"),
        Err(e) => e.to_string(),
    }
}
