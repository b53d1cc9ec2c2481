use super::*;

fn run(profile: &CurrentProfile, field_mt: f64) -> Vec<(f64, MrmStep)> {
    let p = MrmParams::paper_mrm();
    let torque = uniform_field_torque(&p, field_mt * 1e-3, 90.0, 90.0, 0.0);
    let mut m = MrmActuator::new(p).unwrap();
    let dt = 5e-3;
    let n = (profile.duration() / dt).round() as usize;
    (1..=n)
        .map(|i| (i as f64 * dt, m.advance(dt, profile.current_at((i as f64 - 0.5) * dt), &torque).unwrap()))
        .collect()
}

fn profile() -> CurrentProfile {
    CurrentProfile::parse_spec("130:8,0:12").unwrap()
}

#[test]
fn torque_balance_holds_at_every_accepted_step() {
    for b in [0.0, 4.0] {
        for (t, s) in run(&profile(), b) {
            let bal = s.balance;
            let scale = bal.sma_nm.abs() + bal.sws_nm.abs() + bal.external_nm.abs();
            assert!(bal.residual().abs() <= 1e-12 * scale.max(1e-9), "t {t}: {bal:?}");
            match s.motion {
                Motion::Stuck => {
                    assert!(bal.friction_nm.abs() <= bal.static_capacity_nm * (1.0 + 1e-12), "t {t}: {bal:?}")
                }
                // It slid to where sliding friction balanced the load, then stuck for the rest
                // of the step while the SMAS went on heating or cooling.
                Motion::Slid => assert!(
                    bal.friction_nm.abs() <= bal.static_capacity_nm * (1.0 + 1e-12)
                        && bal.friction_nm.abs() >= bal.sliding_nm - 1e-9 * scale,
                    "t {t}: friction after a slide {bal:?}"
                ),
                Motion::AtStop => {
                    assert!(bal.friction_nm == 0.0);
                    assert!(if s.angle_rad <= 0.0 { bal.stop_nm >= 0.0 } else { bal.stop_nm <= 0.0 }, "t {t}: {bal:?}");
                }
            }
            assert!(s.angle_rad >= 0.0 && s.angle_rad <= MrmParams::paper_mrm().max_rotation);
        }
    }
}

#[test]
fn heating_turns_the_magnet_holds_it_and_cooling_returns_it() {
    let r = run(&profile(), 0.0);
    let max = r.iter().map(|s| s.1.angle_rad).fold(0.0, f64::max);
    assert!(max.to_degrees() > 90.0, "max {}°", max.to_degrees());
    // Held while heated: in the last second of heating the angle does not go back.
    let held: Vec<f64> = r.iter().filter(|s| (7.0..8.0).contains(&s.0)).map(|s| s.1.angle_rad).collect();
    assert!(held.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    // Returns on cooling (friction may keep it a few degrees short of rest).
    let end = r.last().unwrap().1.angle_rad;
    assert!(end < 0.1 * max, "end {}° of max {}°", end.to_degrees(), max.to_degrees());
}

#[test]
fn motion_is_stick_slip_and_the_field_limits_the_angle() {
    let free = run(&profile(), 0.0);
    let loaded = run(&profile(), 4.0);
    assert!(free.iter().any(|s| s.1.motion == Motion::Slid) && free.iter().any(|s| s.1.motion == Motion::Stuck));
    let max = |r: &[(f64, MrmStep)]| r.iter().map(|s| s.1.angle_rad).fold(0.0, f64::max);
    assert!(max(&loaded) < 0.5 * max(&free), "{} vs {}", max(&loaded), max(&free));
    // With equal friction coefficients (no stick–slip overshoot) the balance holds as well.
    let p = MrmParams { mu_sliding: 0.3, ..MrmParams::paper_mrm() };
    let mut m = MrmActuator::new(p).unwrap();
    for _ in 0..1200 {
        let s = m.advance(5e-3, 0.13, |_| 0.0).unwrap();
        assert!(s.balance.residual().abs() < 1e-15);
    }
    assert!(m.angle() > 0.0);
}

#[test]
fn no_current_no_motion_and_bad_inputs() {
    let mut m = MrmActuator::new(MrmParams::paper_mrm()).unwrap();
    for _ in 0..100 {
        m.advance(0.01, 0.0, |_| 0.0).unwrap();
    }
    assert_eq!(m.angle(), 0.0);
    assert!(m.advance(0.0, 0.1, |_| 0.0).is_err());
    assert!(m.advance(0.01, f64::NAN, |_| 0.0).unwrap_err().to_string().contains("current"));
    assert!(MrmActuator::new(MrmParams { mu_static: 0.1, ..MrmParams::paper_mrm() }).is_err());
    // A torque that is not a number is an error, at once.
    let e = m.advance(0.01, 0.1, |_| f64::NAN).unwrap_err().to_string();
    assert!(e.contains("external torque"), "{e}");
    let e = m.advance(0.01, 0.1, |th| if th > 0.0 { f64::NAN } else { 1.0 }).unwrap_err().to_string();
    assert!(e.contains("external torque"), "{e}");
}

#[test]
fn paper_sws_is_the_design_optimum() {
    use crate::mechanism::design::{DesignConfig, scan};
    let o = scan(&DesignConfig::paper_6mm()).unwrap().optimum.unwrap();
    let p = MrmParams::paper_mrm();
    assert!((o.stiffness_mn_per_mm - p.sws_stiffness).abs() < 1e-3, "{}", o.stiffness_mn_per_mm);
    assert!((DesignConfig::paper_6mm().preload - p.preload).abs() < 1e-15);
}

#[test]
fn current_profiles_parse_and_name_errors() {
    let p = CurrentProfile::parse_spec("130:5, 0:10").unwrap();
    assert_eq!(p.segments, vec![(0.13, 5.0), (0.0, 10.0)]);
    assert_eq!(p.current_at(4.9), 0.13);
    assert_eq!(p.current_at(5.1), 0.0);
    assert_eq!(p.duration(), 15.0);
    assert!(CurrentProfile::parse_spec("130-5").unwrap_err().to_string().contains("segment 1"));
    assert!(CurrentProfile::parse_spec("130:5,x:1").unwrap_err().to_string().contains("segment 2"));
    let f = CurrentProfile::from_csv("# heat then cool\ncurrent_ma,duration_s\n130,5\n0,10\n", "p.csv").unwrap();
    assert_eq!(f, p);
    let e = CurrentProfile::from_csv("current_ma,duration_s\n130,5\n0,-1\n", "p.csv").unwrap_err().to_string();
    assert!(e.contains("p.csv:3") && e.contains("duration_s"), "{e}");
    let e = CurrentProfile::from_csv("current,duration_s\n130,5\n", "p.csv").unwrap_err().to_string();
    assert!(e.contains("p.csv:1") && e.contains("current_ma"), "{e}");
}

/// Summary of the clamped module at `field_mt` (axis and field along +y), 130 mA for 8 s then
/// 8 s off, with time step `dt`.
fn clamped(field_mt: f64, dt: f64) -> MrmSummary {
    let profile = CurrentProfile::parse_spec("130:8,0:8").unwrap();
    simulate_fixed_module(MrmParams::paper_mrm(), &profile, field_mt * 1e-3, 90.0, 90.0, 0.0, dt).unwrap().summary
}

/// Round-off does not move the result: a field changed by a relative 1e-12 gives the same
/// angles, times and slides. (Before the SMAS's stress was solved with the slide and the
/// slip instants were located, it moved the largest angle from 42.2° to 44.3°.)
#[test]
fn the_clamped_module_does_not_move_with_round_off() {
    let (a, b) = (clamped(4.0, 5e-3), clamped(4.0 * (1.0 + 1e-12), 5e-3));
    assert!((a.max_angle_deg - b.max_angle_deg).abs() < 1e-6, "{a:?}\n{b:?}");
    assert!((a.final_angle_deg - b.final_angle_deg).abs() < 1e-6, "{a:?}\n{b:?}");
    assert_eq!((a.time_to_90pct_s, a.return_time_s, a.slips), (b.time_to_90pct_s, b.return_time_s, b.slips));
}

/// Halving the time step changes the result by O(dt): the angle reached not at all (to
/// 1e-4°), the times by less than two steps. (Before: 42.2° at 5 ms, 48.5° at 2.5 ms.)
#[test]
fn the_clamped_module_converges_as_the_time_step_shrinks() {
    let (a, b) = (clamped(4.0, 5e-3), clamped(4.0, 2.5e-3));
    assert!((a.max_angle_deg - b.max_angle_deg).abs() < 1e-4, "{a:?}\n{b:?}");
    assert!((a.final_angle_deg - b.final_angle_deg).abs() < 0.01, "{a:?}\n{b:?}");
    let close = |x: Option<f64>, y: Option<f64>| (x.unwrap() - y.unwrap()).abs() < 0.01;
    assert!(close(a.time_to_90pct_s, b.time_to_90pct_s) && close(a.return_time_s, b.return_time_s), "{a:?}\n{b:?}");
    assert_eq!(a.slips, b.slips);
}
