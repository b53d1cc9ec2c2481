//! Robots on which the old pcc follower reported "converged, stable" for a branch the
//! robot cannot reach from straight (found by a random stress run). `tip_deg` is the tip
//! angle of the branch connected to the straight robot, from an independent continuation of
//! eqs. 6–9 in the field magnitude; it equals the rod model's without interaction and
//! contact. `old_tip_deg` is what the old follower said. The stress run's magnet geometries, some
//! larger than their modules (which the robot file now refuses), are replaced by the moments
//! they give, Br·V/μ0 (the geometry is kept in a comment); neither model uses the geometry
//! without interaction and contact.

use rmcr::magnetics::UniformField;
use rmcr::models::pcc::{self, PccOptions};
use rmcr::robot::{Robot, file};

struct Case {
    robot: &'static str,
    field_mt: f64,
    field_deg: f64,
    psi_deg: &'static [(&'static str, f64)],
    old_tip_deg: f64,
    tip_deg: f64,
}

const CASES: &[Case] = &[
    Case {
        robot: include_str!("data/pcc_branches/robot-1156.toml"),
        field_mt: 10.850790870923941,
        field_deg: 163.53074329297277,
        psi_deg: &[("M2", -121.08475379240969)],
        old_tip_deg: 33017.589,
        tip_deg: -75.400717,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1157.toml"),
        field_mt: 8.55898735196689,
        field_deg: 280.7819578087093,
        psi_deg: &[("M2", -1.6188791839735472)],
        old_tip_deg: 160086.306,
        tip_deg: -77.570035,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1180.toml"),
        field_mt: 5.524196677990407,
        field_deg: -14.87991608886179,
        psi_deg: &[("M2", -229.44805337119774)],
        old_tip_deg: 1294.072,
        tip_deg: -145.430964,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1232.toml"),
        field_mt: 7.509071038018371,
        field_deg: 2.6411409982362386,
        psi_deg: &[("M2", -245.95066368886427), ("M4", 143.34586940817724)],
        old_tip_deg: 1648.665,
        tip_deg: 219.540107,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1310.toml"),
        field_mt: 19.76471723763636,
        field_deg: 22.222053906311032,
        psi_deg: &[],
        old_tip_deg: 11642.340,
        tip_deg: 124.076540,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1319.toml"),
        field_mt: 17.00218748455732,
        field_deg: 122.68870194400671,
        psi_deg: &[("M1", -92.5618764124678), ("M3", 17.991940554433597)],
        old_tip_deg: -513960.285,
        tip_deg: 104.696337,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-134.toml"),
        field_mt: 1.0723790503327235,
        field_deg: -65.09570775976982,
        psi_deg: &[("M2", 30.50836303246814), ("M3", 234.61495289742345)],
        old_tip_deg: -5656.478,
        tip_deg: 60.490873,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1394.toml"),
        field_mt: 11.188474111309652,
        field_deg: 287.01389935228633,
        psi_deg: &[("M1", -265.5302594941494)],
        old_tip_deg: -167.252,
        tip_deg: 192.462939,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1403.toml"),
        field_mt: 16.86507847658544,
        field_deg: -133.7728935910534,
        psi_deg: &[("M1", -231.69727139520688), ("M4", -59.55943962445269)],
        old_tip_deg: 285.753,
        tip_deg: -74.185549,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1413.toml"),
        field_mt: 6.016276326598032,
        field_deg: -41.07047441808879,
        psi_deg: &[("M1", -237.84310388996465)],
        old_tip_deg: -163.219,
        tip_deg: 196.769234,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1479.toml"),
        field_mt: 5.478977214793199,
        field_deg: -69.57416707515144,
        psi_deg: &[],
        old_tip_deg: 4465.753,
        tip_deg: 164.771895,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1482.toml"),
        field_mt: 5.518924103691496,
        field_deg: 134.0507012019885,
        psi_deg: &[("M1", -204.79206551406475)],
        old_tip_deg: 11724.289,
        tip_deg: 223.827861,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1508.toml"),
        field_mt: 13.0770608126928,
        field_deg: 47.817101767346884,
        psi_deg: &[("M2", 211.4137917087063)],
        old_tip_deg: -2682.103,
        tip_deg: 196.405529,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1531.toml"),
        field_mt: 11.446219529593566,
        field_deg: 144.9480124833142,
        psi_deg: &[],
        old_tip_deg: -45901.181,
        tip_deg: 119.552978,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1649.toml"),
        field_mt: 5.864467963726609,
        field_deg: 165.38092868003088,
        psi_deg: &[("M2", 39.32166339622944)],
        old_tip_deg: -204.467,
        tip_deg: 98.142351,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1739.toml"),
        field_mt: 4.892255853828691,
        field_deg: -57.4908520470555,
        psi_deg: &[],
        old_tip_deg: -64663.236,
        tip_deg: 122.510327,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1745.toml"),
        field_mt: 2.5821669487855603,
        field_deg: 328.8339491712968,
        psi_deg: &[],
        old_tip_deg: -1392.217,
        tip_deg: 38.393595,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1903.toml"),
        field_mt: 8.424521677420993,
        field_deg: 55.585123247909195,
        psi_deg: &[("M1", 37.56692163213262)],
        old_tip_deg: 7167262.472,
        tip_deg: 101.144742,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1935.toml"),
        field_mt: 9.178828573502,
        field_deg: 135.62531667288545,
        psi_deg: &[],
        old_tip_deg: -267671.550,
        tip_deg: 106.275406,
    },
    Case {
        robot: include_str!("data/pcc_branches/robot-1937.toml"),
        field_mt: 11.922948423629332,
        field_deg: 31.027458902408114,
        psi_deg: &[],
        old_tip_deg: -4164.951,
        tip_deg: 138.830957,
    },
];

fn robot(c: &Case) -> Robot {
    let mut robot = file::from_toml_str(c.robot, "<pcc branch case>").unwrap();
    for &(name, deg) in c.psi_deg {
        robot.set_psi(name, deg.to_radians()).unwrap();
    }
    robot
}

#[test]
fn pcc_follows_the_branch_of_the_straight_robot_where_it_used_to_jump() {
    let mut wrong = Vec::new();
    for c in CASES {
        let robot = robot(c);
        let field = UniformField::from_mt_deg(c.field_mt, c.field_deg);
        match pcc::solve_from_straight(&robot, &field, &PccOptions::default()) {
            Ok(eq) => {
                assert!(eq.converged && eq.stable, "{}: {eq:?}", robot.name);
                if (eq.tip.angle_deg - c.tip_deg).abs() > 1e-3 {
                    wrong.push(format!(
                        "{}: tip {:.6}° (expected {:.6}°, old follower {}°)",
                        robot.name, eq.tip.angle_deg, c.tip_deg, c.old_tip_deg
                    ));
                }
            }
            Err(e) => wrong.push(format!("{}: {e}", robot.name)),
        }
    }
    assert!(wrong.is_empty(), "{} of {} cases:\n{}", wrong.len(), CASES.len(), wrong.join("\n"));
}
