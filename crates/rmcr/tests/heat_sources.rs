//! Heat steps with non-uniform field sources: the MRM's magnetic torque about its wire is the
//! model's own (the other magnets) plus the source's field at the magnet, m × B.

use rmcr::models::ModelKind;
use rmcr::scenario::{Scenario, simulate};

/// MRM-1 heated (130 mA for 8 s, 8 s off) in the 4 mT of the coil system `paper-hcs`
/// centred on the robot gives what the ideal uniform 4 mT gives (`mrm1-heat-cool`): the
/// coils' field is within about 1 % of the centre field over the robot, so psi's peak and
/// end and the tip agree to a fraction of a degree, and the heat record
/// is complete (observed: peak −116.93° against −116.88°, end −5.77° against −5.80°). A
/// wrong field at the magnet (none, or twice the source's) moves the peak
/// by tens of degrees (the no-field MRM turns 178°, docs/scenarios.md).
#[test]
fn a_heat_step_in_the_coils_field_matches_the_uniform_field() {
    let uniform = Scenario::builtin("mrm1-heat-cool").unwrap();
    let coils = rmcr::scenario::file::from_toml_str(
        r#"
name = "mrm1-heat-cool-hcs"
robot = "paper-rmcr"
model = "rod"
resolution_deg = 1.0
sources = "paper-hcs"
sources_offset_mm = [0.0, 39.0, 0.0]

[coils]
field_mt = 4.0
angle_deg = 90.0

[[steps]]
name = "Step-1"
heat = { module = "MRM-1", current_ma = 130.0, duration_s = 8.0, cool_s = 8.0 }
"#,
        "hcs.toml",
        None,
    )
    .unwrap();
    let a = simulate::run(&uniform, ModelKind::Rod).unwrap();
    let b = simulate::run(&coils, ModelKind::Rod).unwrap();
    let (ha, hb) = (&a.heat[0], &b.heat[0]);
    for (what, x, y, tol) in [
        ("psi peak", ha.psi_peak_deg, hb.psi_peak_deg, 0.3),
        ("psi end", ha.psi_end_deg, hb.psi_end_deg, 0.3),
        ("final tip angle", a.summary.final_tip_angle_deg, b.summary.final_tip_angle_deg, 0.5),
    ] {
        assert!((x - y).abs() < tol, "{what}: uniform {x}, coils {y}");
    }
    assert!(hb.psi_peak_deg < -100.0, "MRM-1 turns about half of −225°: {}", hb.psi_peak_deg);
    assert!(b.frames.iter().all(|f| f.converged && f.stable));
    assert!(b.frames.iter().any(|f| f.heat.is_some()) && b.frames.iter().all(|f| f.drive.is_some()));
}
