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

/// The rig passes the force of the previous step to [`thermal_phase_step`]. That lag is
/// harmless here, unlike in the MRM (docs/mechanism.md §4, "Time step of the rig"): the soft series
/// spring (3 N/m against 45–115 N/m for the SMAS) scales the stress–phase loop gain by
/// `k_s/(k_s + k_SMAS)`, to at most 0.22 at 100 mN, so the lag is a contraction and its error
/// is O(dt). Pinned on the whole Fig. 7 grid, 5 ms (the default) against 2.5 ms:
/// - heating and cooling times are read at the first step past their threshold, so they carry
///   up to one coarse step (5 ms) of quantisation on top of the O(dt) scheme error (measured:
///   at most 5.0 ms); tolerance 7.5 ms, under the 0.01 s the CLI prints;
/// - peak temperature: first order, measured at most 0.0061 °C; tolerance 0.02 °C (the CLI
///   prints 0.1 °C);
/// - largest force: measured at most 0.0026 mN; tolerance 0.005 mN (printed: 0.01 mN).
///
/// With a stiffer series spring (30 N/m, loop gain up to 1.5) the force bound fails (0.013 mN
/// at 110 mA, 35 mN).
#[test]
fn the_fig7_grid_converges_in_the_time_step() {
    let p = SmaParams::paper_smas();
    for i in 0..CURRENTS.len() {
        for j in 0..PRELOADS.len() {
            let coarse = at(i, j);
            let proto = RigProtocol { dt: 2.5e-3, ..RigProtocol::new(CURRENTS[i], PRELOADS[j]) };
            let fine = *rig::run(&p, &proto).unwrap().first();
            let case = format!("{} mA, {} mN: {coarse:?} vs {fine:?}", CURRENTS[i] * 1e3, PRELOADS[j] * 1e3);
            let dh = (coarse.heating_time_s.unwrap() - fine.heating_time_s.unwrap()).abs();
            let dc = (coarse.cooling_time_s.unwrap() - fine.cooling_time_s.unwrap()).abs();
            assert!(dh <= 7.5e-3 && dc <= 7.5e-3, "times move by {dh} s, {dc} s; {case}");
            let dt_c = (coarse.peak_temperature_c - fine.peak_temperature_c).abs();
            assert!(dt_c <= 0.02, "peak temperature moves by {dt_c} °C; {case}");
            let df = (coarse.max_force_mn - fine.max_force_mn).abs();
            assert!(df <= 5e-3, "largest force moves by {df} mN; {case}");
        }
    }
}

/// No threshold decision amplifies round-off: a relative 1e-12 on the preload leaves the
/// event times unchanged and moves force and temperature by a relative 1e-10 or less
/// (measured on the grid: at most 5e-9 mN and 3e-9 °C). Tolerance: 1e-8 relative, far below
/// any jump (with a 30 N/m series spring the same change moves the force by up to 0.03 mN and
/// the heating time by 10 ms).
#[test]
fn a_round_off_change_of_the_preload_changes_nothing_measurable() {
    let p = SmaParams::paper_smas();
    for i in 0..CURRENTS.len() {
        for j in 0..PRELOADS.len() {
            let base = at(i, j);
            for e in [1e-12, -1e-12] {
                let r = *rig::run(&p, &RigProtocol::new(CURRENTS[i], PRELOADS[j] * (1.0 + e))).unwrap().first();
                let case =
                    format!("{} mA, {} mN × (1 {e:+e}): {base:?} vs {r:?}", CURRENTS[i] * 1e3, PRELOADS[j] * 1e3);
                assert_eq!(r.heating_time_s, base.heating_time_s, "{case}");
                assert_eq!(r.cooling_time_s, base.cooling_time_s, "{case}");
                assert!((r.max_force_mn - base.max_force_mn).abs() <= 1e-8 * base.max_force_mn, "{case}");
                let dt_c = (r.peak_temperature_c - base.peak_temperature_c).abs();
                assert!(dt_c <= 1e-8 * base.peak_temperature_c, "{case}");
            }
        }
    }
}
