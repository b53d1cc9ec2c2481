#![allow(clippy::needless_range_loop)] // the grid is indexed (current i, preload j) on purpose
use super::rig::{self, RigProtocol, SweepRow};
use super::*;
use std::sync::OnceLock;

const CURRENTS: [f64; 5] = [0.110, 0.120, 0.130, 0.140, 0.150];
const PRELOADS: [f64; 4] = [0.035, 0.042, 0.049, 0.056];

/// The Fig. 7 grid, computed once for all trend tests.
fn grid() -> &'static Vec<SweepRow> {
    static GRID: OnceLock<Vec<SweepRow>> = OnceLock::new();
    GRID.get_or_init(|| rig::sweep(&SmaParams::paper_smas(), &CURRENTS, &PRELOADS).unwrap())
}

fn at(i: usize, j: usize) -> &'static SweepRow {
    &grid()[i * PRELOADS.len() + j]
}

#[test]
fn heating_time_falls_as_current_rises() {
    for j in 0..PRELOADS.len() {
        for i in 1..CURRENTS.len() {
            let (a, b) = (at(i - 1, j).heating_time_s.unwrap(), at(i, j).heating_time_s.unwrap());
            assert!(
                b < a,
                "preload {} mN: {a} s at {} mA, {b} s at {} mA",
                PRELOADS[j] * 1e3,
                CURRENTS[i - 1] * 1e3,
                CURRENTS[i] * 1e3
            );
        }
    }
}

#[test]
fn heating_time_rises_with_preload_and_is_critical_at_110_ma() {
    for i in 2..CURRENTS.len() {
        for j in 1..PRELOADS.len() {
            let (a, b) = (at(i, j - 1).heating_time_s.unwrap(), at(i, j).heating_time_s.unwrap());
            assert!(b > a, "{} mA: {a} s then {b} s", CURRENTS[i] * 1e3);
        }
    }
    // At 110 mA the 49 and 56 mN cases heat far more slowly than 35 mN (the paper's
    // "critical heating state").
    for j in [2, 3] {
        let t = at(0, j).heating_time_s.unwrap();
        assert!(t > at(0, 0).heating_time_s.unwrap() && t > 1.5 * at(4, j).heating_time_s.unwrap(), "{t} s");
    }
}

#[test]
fn cooling_time_rises_with_current_and_falls_with_preload() {
    for j in 0..PRELOADS.len() {
        for i in 1..CURRENTS.len() {
            assert!(at(i, j).cooling_time_s.unwrap() > at(i - 1, j).cooling_time_s.unwrap(), "({i},{j})");
        }
    }
    for i in 0..CURRENTS.len() {
        for j in 1..PRELOADS.len() {
            assert!(at(i, j).cooling_time_s.unwrap() < at(i, j - 1).cooling_time_s.unwrap(), "({i},{j})");
        }
    }
}

#[test]
fn one_reprogramming_takes_about_ten_seconds_and_peaks_near_80_c() {
    let totals: Vec<f64> = grid().iter().map(|r| r.heating_time_s.unwrap() + r.cooling_time_s.unwrap()).collect();
    let mean = totals.iter().sum::<f64>() / totals.len() as f64;
    assert!((8.5..=11.5).contains(&mean), "mean heating + cooling {mean} s");
    assert!(totals.iter().all(|t| (7.0..=14.0).contains(t)), "{totals:?}");
    for j in 0..PRELOADS.len() {
        let t = at(2, j).peak_temperature_c;
        assert!((72.0..=88.0).contains(&t), "peak at 130 mA: {t} °C");
    }
    assert!(grid().iter().all(|r| (55.0..=100.0).contains(&r.peak_temperature_c)));
}

#[test]
fn max_force_grows_with_preload_at_150_ma() {
    for j in 1..PRELOADS.len() {
        let (a, b) = (at(4, j - 1).max_force_mn, at(4, j).max_force_mn);
        assert!(b > a + 1.0, "{a} mN then {b} mN");
    }
}

#[test]
fn force_is_unchanged_over_ten_cycles() {
    let p = SmaParams::paper_smas();
    let r = rig::run(&p, &RigProtocol { cycles: 10, ..RigProtocol::new(0.150, 0.049) }).unwrap();
    let first = r.cycles[0];
    for c in &r.cycles {
        assert!((c.max_force_mn - first.max_force_mn).abs() < 0.01 * first.max_force_mn, "{c:?} vs {first:?}");
        assert!((c.end_force_mn - 49.0).abs() < 0.5, "the preload is restored: {c:?}");
    }
}

#[test]
fn steady_state_energy_balance() {
    // Austenite, no transformation: after many time constants I²R = h A ΔT.
    let p = SmaParams::paper_smas();
    let current = 0.150;
    let mut s = SmaState { temperature_c: p.ambient_c, xi: 0.0, detwinned: 0.0 };
    let mut last = None;
    for _ in 0..20000 {
        last = Some(thermal_phase_step(&p, &mut s, 5e-3, current, 0.0));
    }
    let r = last.unwrap();
    let joule = current * current * p.resistance(0.0);
    let h = thermal::convection_h(&p, s.temperature_c);
    let loss = h * p.surface() * (s.temperature_c - p.ambient_c);
    assert!((joule - loss).abs() < 1e-6 * joule, "{joule} W vs {loss} W");
    assert!((r.convection_w - loss).abs() < 1e-12 && r.latent_w == 0.0);
    let t_ss = thermal::steady_temperature_c(&p, current, 0.0);
    assert!((s.temperature_c - t_ss).abs() < 1e-4, "{} vs {t_ss}", s.temperature_c);
}

#[test]
fn latent_heat_is_the_enthalpy_of_the_fraction_transformed() {
    // Adiabatic-ish check over one step through the transformation window: the energy booked
    // equals sensible + latent change.
    let p = SmaParams { convection_h50: 1e-9, ..SmaParams::paper_smas() };
    let mut s = SmaState { temperature_c: 40.0, xi: 1.0, detwinned: 0.0 };
    let before = s;
    let (dt, i) = (0.5, 0.2);
    let r = thermal_phase_step(&p, &mut s, dt, i, 0.0);
    let sensible = thermal::heat_capacity(&p) * (s.temperature_c - before.temperature_c);
    let latent = p.mass() * p.latent_heat * (s.xi - before.xi);
    assert!(s.xi < 1.0, "the step transforms some martensite");
    assert!((r.joule_w * dt - (sensible - latent)).abs() < 1e-9, "{} vs {}", r.joule_w * dt, sensible - latent);
}

#[test]
fn hysteresis_heating_and_cooling_curves_differ() {
    let p = SmaParams::paper_smas();
    let mid = 0.5 * (p.as_c + p.af_c);
    let heat = phase::heating_curve(&p, mid, 0.0);
    let cool = phase::cooling_curve(&p, mid, 0.0);
    assert!((heat - 0.5).abs() < 1e-12 && cool == 0.0);
    // A partial heating then cooling keeps ξ until the cooling curve catches up.
    let s = SmaState { temperature_c: mid, xi: 0.5, detwinned: 0.0 };
    assert_eq!(phase::fraction_after(&p, &s, mid - 5.0, 0.0), 0.5);
    assert!(phase::fraction_after(&p, &s, p.mf_c + 1.0, 0.0) > 0.9);
}

#[test]
fn bad_protocol_is_rejected_with_its_name() {
    let p = SmaParams::paper_smas();
    let e = rig::run(&p, &RigProtocol { current: -0.1, ..RigProtocol::new(0.1, 0.05) }).unwrap_err().to_string();
    assert!(e.contains("current_ma"), "{e}");
    let e = rig::run(&p, &RigProtocol::new(0.1, 0.0)).unwrap_err().to_string();
    assert!(e.contains("preload_mn"), "{e}");
}
