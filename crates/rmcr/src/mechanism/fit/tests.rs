use super::*;
use approx::assert_relative_eq;

fn lengths() -> Vec<f64> {
    (0..17).map(|i| 4.0 + 0.5 * i as f64).collect()
}

#[test]
fn inverse_fit_recovers_known_a_within_its_ci() {
    let x = lengths();
    let y = synthetic_inverse(48.54, &x, 0.2, 7);
    let r = fit(FitModel::Inverse, &x, &y).unwrap();
    let a = &r.parameters[0];
    assert!(a.ci95_low < 48.54 && 48.54 < a.ci95_high, "{a:?}");
    assert!((a.value - 48.54).abs() < 1.0, "{a:?}");
    assert!(r.r_squared > 0.95 && r.rmse > 0.1 && r.rmse < 0.35, "{r:?}");
}

#[test]
fn inverse_ci_covers_the_truth_about_95_percent_of_the_time() {
    let x = lengths();
    let hits = (0..400)
        .filter(|seed| {
            let y = synthetic_inverse(48.54, &x, 0.2, *seed);
            let a = &fit(FitModel::Inverse, &x, &y).unwrap().parameters[0];
            a.ci95_low < 48.54 && 48.54 < a.ci95_high
        })
        .count();
    assert!((360..=395).contains(&hits), "coverage {hits}/400");
}

#[test]
fn exact_data_fit_exactly() {
    let x = lengths();
    let y: Vec<f64> = x.iter().map(|x| 2.0 - 0.5 * x).collect();
    let r = fit(FitModel::Linear, &x, &y).unwrap();
    assert_relative_eq!(r.parameters[0].value, 2.0, epsilon = 1e-12);
    assert_relative_eq!(r.parameters[1].value, -0.5, epsilon = 1e-12);
    assert_relative_eq!(r.r_squared, 1.0, epsilon = 1e-12);
    let y: Vec<f64> = x.iter().map(|x| 3.0 * x.powf(-1.3)).collect();
    let r = fit(FitModel::Power, &x, &y).unwrap();
    assert_relative_eq!(r.parameters[0].value, 3.0, max_relative = 1e-8);
    assert_relative_eq!(r.parameters[1].value, -1.3, max_relative = 1e-8);
}

#[test]
fn power_fit_on_noisy_inverse_data_finds_exponent_near_minus_one() {
    let x = lengths();
    let y = synthetic_inverse(48.54, &x, 0.2, 11);
    let r = fit(FitModel::Power, &x, &y).unwrap();
    let b = &r.parameters[1];
    assert!(b.ci95_low < -1.0 && -1.0 < b.ci95_high, "{b:?}");
    // Least squares in y: the power fit is at least as good as the nested inverse model.
    assert!(r.sse <= fit(FitModel::Inverse, &x, &y).unwrap().sse + 1e-12);
}

#[test]
fn student_t_quantiles_match_tables() {
    for (nu, t) in
        [(1, 12.7062), (2, 4.3027), (3, 3.1824), (5, 2.5706), (10, 2.2281), (30, 2.0423), (40, 2.0211), (120, 1.9799)]
    {
        assert!((student_t_975(nu) - t).abs() < 1e-3, "nu {nu}: {}", student_t_975(nu));
    }
}

#[test]
fn csv_reads_named_and_default_columns() {
    let text = "# synthetic\nlength_mm, stiffness_mn_per_mm\n4, 12.1\n5,9.7\n\n6,8.1\n";
    let d = read_xy_csv(text, "k.csv", None, None, true).unwrap();
    assert_eq!((d.x_name.as_str(), d.y_name.as_str()), ("length_mm", "stiffness_mn_per_mm"));
    assert_eq!(d.x, vec![4.0, 5.0, 6.0]);
    let d = read_xy_csv(text, "k.csv", Some("stiffness_mn_per_mm"), Some("length_mm"), false).unwrap();
    assert_eq!(d.y, vec![4.0, 5.0, 6.0]);
}

#[test]
fn csv_errors_name_row_and_column() {
    let text = "x,y\n1,2\n2,abc\n";
    let e = read_xy_csv(text, "k.csv", None, None, true).unwrap_err().to_string();
    assert!(e.contains("k.csv:3") && e.contains(": y") && e.contains("'abc' is not a number"), "{e}");
    let e = read_xy_csv("x,y\n1,2\n0,3\n", "k.csv", None, None, true).unwrap_err().to_string();
    assert!(e.contains("k.csv:3") && e.contains(": x") && e.contains("x > 0"), "{e}");
    assert!(read_xy_csv("x,y\n1,2\n0,3\n", "k.csv", None, None, false).is_ok());
    let e = read_xy_csv("x,y\n1,2\n", "k.csv", Some("length_mm"), None, true).unwrap_err().to_string();
    assert!(e.contains("k.csv:1") && e.contains("no column 'length_mm'"), "{e}");
    let e = read_xy_csv("x\n1\n", "k.csv", None, None, true).unwrap_err().to_string();
    assert!(e.contains("missing column"), "{e}");
    let e = read_xy_csv("x,y\n1,2\n3\n", "k.csv", None, None, true).unwrap_err().to_string();
    assert!(e.contains("k.csv:3") && e.contains("missing cell"), "{e}");
}

#[test]
fn too_few_points_or_bad_values_are_errors() {
    assert!(fit(FitModel::Linear, &[1.0, 2.0], &[1.0, 2.0]).is_err());
    assert!(fit(FitModel::Inverse, &[1.0, -2.0, 3.0], &[1.0, 2.0, 3.0]).is_err());
    assert!(fit(FitModel::Inverse, &[1.0, 2.0, 3.0], &[1.0, f64::NAN, 3.0]).is_err());
}
