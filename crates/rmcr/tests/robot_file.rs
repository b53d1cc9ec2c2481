//! Robot files: every kind of bad input gives an error naming the file, the line and the
//! key — never a panic. (The built-ins are the example files: `examples_parse.rs`.)

use rmcr::Error;
use rmcr::robot::{Robot, file};

#[test]
fn paper_robot_dimensions() {
    let r = Robot::builtin("paper-rmcr").unwrap();
    assert!((r.length() - 0.078).abs() < 1e-12);
    let m: Vec<_> = r.modules().collect();
    assert_eq!(m.len(), 2);
    assert!((m[0].magnet.moment - 0.02145).abs() < 2e-5);
    let mcr = Robot::builtin("paper-mcr").unwrap();
    assert!(mcr.modules().all(|m| !m.reprogrammable && m.psi == 0.0));
}

const GOOD: &str = r#"name = "t"
[[parts]]
kind = "segment"
name = "S"
length_mm = 10.0
outer_diameter_mm = 3.0
inner_diameter_mm = 1.5
material = "dragon-skin-30"

[[parts]]
kind = "module"
name = "M"
length_mm = 15.0
diameter_mm = 6.0
moment_a_m2 = 0.02
"#;

/// Parses `text`, expects an input error, and checks line and key.
fn expect_error(text: &str, line: usize, key: &str, says: &str) {
    match file::from_toml_str(text, "bad.toml") {
        Err(Error::Input { file, line: l, key: k, message }) => {
            assert_eq!(file, "bad.toml");
            assert_eq!(l, Some(line), "line of: {message}");
            assert!(k.contains(key), "key '{k}' should name '{key}' ({message})");
            assert!(message.contains(says), "message '{message}' should say '{says}'");
            // the rendered message names all three
            let shown = Error::Input { file, line: l, key: k, message }.to_string();
            assert!(shown.starts_with(&format!("bad.toml:{line}:")), "{shown}");
        }
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn the_good_file_parses() {
    let r = file::from_toml_str(GOOD, "good.toml").unwrap();
    assert_eq!(r.parts.len(), 2);
}

#[test]
fn unknown_key() {
    expect_error(
        &GOOD.replace("length_mm = 10.0", "length_mm = 10.0\nlenght_mm = 3.0"),
        6,
        "lenght_mm",
        "unknown field",
    );
}

#[test]
fn wrong_type() {
    expect_error(&GOOD.replace("length_mm = 10.0", "length_mm = \"ten\""), 5, "length_mm", "expected a number");
}

#[test]
fn negative_length() {
    expect_error(&GOOD.replace("length_mm = 10.0", "length_mm = -10.0"), 5, "parts[1].length_mm", "0.01 ≤ length");
}

#[test]
fn zero_length() {
    expect_error(&GOOD.replace("length_mm = 15.0", "length_mm = 0.0"), 13, "parts[2].length_mm", "0.01 ≤ length");
}

#[test]
fn inner_diameter_not_below_outer() {
    expect_error(
        &GOOD.replace("inner_diameter_mm = 1.5", "inner_diameter_mm = 3.0"),
        7,
        "inner_diameter_mm",
        "< outer",
    );
}

#[test]
fn youngs_modulus_not_positive() {
    let text = GOOD.replace("material = \"dragon-skin-30\"", "youngs_modulus_mpa = 0.0");
    expect_error(&text, 8, "youngs_modulus_mpa", "0.0001 ≤ youngs modulus ≤ 1000000 MPa");
    let text = GOOD.replace("name = \"t\"", "name = \"t\"\n[[materials]]\nname = \"soft\"\nyoungs_modulus_mpa = -1.0");
    expect_error(&text, 4, "materials[1].youngs_modulus_mpa", "0.0001 ≤ youngs modulus");
}

#[test]
fn unknown_material_lists_valid_ones() {
    expect_error(
        &GOOD.replace("dragon-skin-30", "dragon-skin-31"),
        8,
        "material",
        "dragon-skin-10, dragon-skin-20, dragon-skin-30, ecoflex-00-10, ecoflex-00-20, ecoflex-00-30, ecoflex-00-50, sylgard-184",
    );
}

/// Every built-in silicone can be named in a file, and the segment gets its modulus.
#[test]
fn every_builtin_material_reads_from_a_file() {
    for (name, e_mpa) in [
        ("dragon-skin-10", 0.26),
        ("dragon-skin-20", 0.58),
        ("ecoflex-00-10", 0.095),
        ("ecoflex-00-20", 0.095),
        ("ecoflex-00-50", 0.14),
        ("sylgard-184", 2.0),
    ] {
        let robot = file::from_toml_str(&GOOD.replace("dragon-skin-30", name), "t.toml").unwrap();
        let seg = robot.segments().next().unwrap();
        assert_eq!(seg.material.name, name);
        assert!((seg.material.youngs_modulus - e_mpa * 1e6).abs() < 1e-6, "{name}");
    }
}

#[test]
fn duplicate_names() {
    expect_error(&GOOD.replace("name = \"M\"", "name = \"S\""), 12, "parts[2].name", "already used on line 4");
}

#[test]
fn module_without_magnet() {
    expect_error(&GOOD.replace("moment_a_m2 = 0.02\n", ""), 12, "parts[2].magnet", "needs a magnet");
}

#[test]
fn empty_robot() {
    match file::from_toml_str("name = \"nothing\"\n", "empty.toml") {
        Err(e @ Error::Input { .. }) => assert!(e.to_string().contains("no parts"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn key_of_the_other_part_kind() {
    expect_error(
        &GOOD.replace("moment_a_m2 = 0.02", "moment_a_m2 = 0.02\nmaterial = \"x\""),
        16,
        "parts[2].material",
        "not a key of a module",
    );
}

#[test]
fn load_beyond_the_robot() {
    let text = format!("{GOOD}\n[[loads]]\narc_length_mm = 30.0\nforce_mn = [0.0, -1.0]\n");
    expect_error(&text, 18, "loads[1].arc_length_mm", "robot's length 25 mm");
}

#[test]
fn malformed_toml() {
    expect_error(&GOOD.replace("length_mm = 10.0", "length_mm = "), 5, "", "");
}

#[test]
fn bad_magnet_geometry() {
    let text = GOOD.replace(
        "moment_a_m2 = 0.02",
        "magnet = { outer_diameter_mm = 3.0, inner_diameter_mm = 3.5, height_mm = 3.3, remanence_t = 1.3 }",
    );
    expect_error(&text, 15, "parts[2].magnet.inner_diameter_mm", "< outer");
}

#[test]
fn psi_for_a_missing_or_fixed_module() {
    let r = Robot::builtin("paper-mcr").unwrap();
    let e = r.clone().with_psi_deg("MRM-1", 10.0).unwrap_err();
    assert!(matches!(e, Error::NotReprogrammable { .. }), "{e}");
    let e = r.with_psi_deg("MRM-3", 10.0).unwrap_err();
    assert!(e.to_string().contains("valid: MRM-2, MRM-1"), "{e}");
}

#[test]
fn magnet_strength_beyond_any_real_magnet() {
    expect_error(&GOOD.replace("moment_a_m2 = 0.02", "moment_a_m2 = 1e300"), 15, "parts[2].moment_a_m2", "≤ 1000");
    let text = GOOD.replace(
        "moment_a_m2 = 0.02",
        "magnet = { outer_diameter_mm = 3.0, inner_diameter_mm = 1.0, height_mm = 3.3, remanence_t = 13.0 }",
    );
    expect_error(&text, 15, "parts[2].magnet.remanence_t", "≤ 3 T");
}

/// GOOD with M reprogrammable and a psi range (lines 16–17), then `extra` (line 18 on).
fn ranged(range: &str, extra: &str) -> String {
    format!("{GOOD}reprogrammable = true\npsi_range_deg = {range}\n{extra}")
}

#[test]
fn psi_range_parses_and_bounds_the_controls() {
    let r = file::from_toml_str(&ranged("[-120.0, 10.0]", "moment_angle_deg = -30.0\n"), "good.toml").unwrap();
    let m = r.modules().next().unwrap();
    let [lo, hi] = m.psi_range.unwrap();
    assert!((lo.to_degrees() + 120.0).abs() < 1e-12 && (hi.to_degrees() - 10.0).abs() < 1e-12);
    let c = rmcr::models::Controls::new(&r);
    assert!(c.clone().psi_deg("M", -100.0).is_ok());
    let e = c.clone().psi_deg("M", -130.0).unwrap_err().to_string();
    assert!(e.contains("psi_range_deg") && e.contains("-120"), "{e}");
    assert_eq!(c.psi_range("M").unwrap(), Some([lo, hi]));
    // no range: any psi within ten turns
    let free =
        file::from_toml_str(&GOOD.replace("moment_a_m2 = 0.02", "moment_a_m2 = 0.02\nreprogrammable = true"), "f.toml")
            .unwrap();
    assert!(rmcr::models::Controls::new(&free).psi_deg("M", -1000.0).is_ok());
}

#[test]
fn bad_psi_ranges_are_located() {
    expect_error(&ranged("[10.0, -120.0]", ""), 17, "psi_range_deg", "lo < hi");
    expect_error(&ranged("[10.0]", ""), 17, "psi_range_deg", "");
    expect_error(&ranged("[-4000.0, 0.0]", ""), 17, "psi_range_deg", "");
    expect_error(&ranged("[-120.0, 10.0]", "moment_angle_deg = -150.0\n"), 18, "moment_angle_deg", "outside");
    expect_error(&format!("{GOOD}psi_range_deg = [-120.0, 10.0]\n"), 16, "psi_range_deg", "reprogrammable");
    expect_error(
        &GOOD.replace("material = \"dragon-skin-30\"", "material = \"dragon-skin-30\"\npsi_range_deg = [0.0, 1.0]"),
        9,
        "psi_range_deg",
        "not a key of a segment",
    );
}
