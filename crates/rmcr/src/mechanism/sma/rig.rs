//! The paper's SMAS test rig (§IV-A, Figs. 6b, 6c, 7): the SMAS in series with a soft tension
//! spring between a load cell and a stage. The stage stretches the pair to the preload and
//! holds; a current heats the SMAS for `on_s` seconds, then it cools.
//!
//! Reported, as in Fig. 7: the heating time (current on → force reaches 90 % of its rise), the
//! cooling time (current off → force back within 10 % of the rise above the preload), the peak
//! temperature, and, as in Fig. 6b, the largest contraction force.

use super::phase::{detwin_capacity, spring_force};
use super::{SmaParams, SmaState, thermal_phase_step};
use crate::{Error, Result};
use serde::Serialize;

/// The test protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigProtocol {
    /// Preload applied by the stage before heating, N.
    pub preload: f64,
    /// Stiffness of the series tension spring, N/m.
    pub series_stiffness: f64,
    /// Heating current, A.
    pub current: f64,
    /// Current-on time per cycle, s.
    pub on_s: f64,
    /// Cycle length (on + off), s.
    pub cycle_s: f64,
    /// Number of heating–cooling cycles.
    pub cycles: usize,
    /// Time step, s.
    pub dt: f64,
}

impl RigProtocol {
    /// Default protocol at `current` (A) and `preload` (N): 3 mN/mm series spring, 8 s on,
    /// 20 s cycle, one cycle, 5 ms steps.
    pub fn new(current: f64, preload: f64) -> Self {
        RigProtocol { preload, series_stiffness: 3.0, current, on_s: 8.0, cycle_s: 20.0, cycles: 1, dt: 5e-3 }
    }

    fn validate(&self) -> Result<()> {
        let checks = [
            ("preload_mn", self.preload * 1e3, self.preload > 0.0, "> 0"),
            ("series stiffness (mN/mm)", self.series_stiffness, self.series_stiffness > 0.0, "> 0"),
            ("current_ma", self.current * 1e3, self.current >= 0.0 && self.current <= 2.0, "0 to 2000 mA"),
            ("on_s", self.on_s, self.on_s > 0.0 && self.on_s < self.cycle_s, "0 < on_s < cycle_s"),
            ("cycle_s", self.cycle_s, self.cycle_s > 0.0 && self.cycle_s <= 600.0, "0 to 600 s"),
            ("dt_s", self.dt, self.dt > 0.0 && self.dt <= 0.05, "0 < dt ≤ 0.05 s"),
        ];
        for (name, v, ok, expected) in checks {
            if !(v.is_finite() && ok) {
                return Err(Error::out_of_range(name, v, expected));
            }
        }
        if self.cycles == 0 || self.cycles > 100 {
            return Err(Error::out_of_range("cycles", self.cycles as f64, "1 to 100"));
        }
        Ok(())
    }
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RigSample {
    /// Time, s.
    pub time_s: f64,
    /// Current, mA.
    pub current_ma: f64,
    /// Wire temperature, °C.
    pub temperature_c: f64,
    /// Martensite fraction.
    pub martensite_fraction: f64,
    /// Force at the load cell, mN.
    pub force_mn: f64,
}

/// Per-cycle results.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleResult {
    /// Largest force in the cycle, mN.
    pub max_force_mn: f64,
    /// Current on → 90 % of the force rise, s.
    pub heating_time_s: Option<f64>,
    /// Current off → force within 10 % of the rise above the preload, s.
    pub cooling_time_s: Option<f64>,
    /// Highest temperature in the cycle, °C.
    pub peak_temperature_c: f64,
    /// Force at the end of the cycle, mN.
    pub end_force_mn: f64,
}

/// The response of one protocol.
#[derive(Debug, Clone, Serialize)]
pub struct RigResponse {
    /// Current, mA.
    pub current_ma: f64,
    /// Preload, mN.
    pub preload_mn: f64,
    /// Per-cycle results.
    pub cycles: Vec<CycleResult>,
    /// Time series, every 50 ms.
    pub samples: Vec<RigSample>,
}

impl RigResponse {
    /// The first cycle.
    pub fn first(&self) -> &CycleResult {
        &self.cycles[0]
    }
}

/// Force balance of the SMAS in series with the rig spring, total extension `total`: returns
/// the SMAS extension, force and detwinned extension.
pub fn series_balance(p: &SmaParams, s: &SmaState, k_s: f64, total: f64) -> (f64, f64, f64) {
    let mut lo = s.detwinned.min(total) - total.abs() - 1e-3;
    let mut hi = s.detwinned.max(total) + 1e-3;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if spring_force(p, s, mid).0 - k_s * (total - mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    let x = 0.5 * (lo + hi);
    let (f, d) = spring_force(p, s, x);
    (x, f, d)
}

/// Stretches the cold SMAS to `force`: returns the extension and the detwinned extension.
pub fn preload(p: &SmaParams, s: &SmaState, force: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (s.detwinned, s.detwinned + detwin_capacity(p, 1.0) + force / p.stiffness(s.xi) + 1e-3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if spring_force(p, s, mid).0 > force {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    (x, spring_force(p, s, x).1)
}

/// Runs the protocol.
pub fn run(p: &SmaParams, proto: &RigProtocol) -> Result<RigResponse> {
    p.validate()?;
    proto.validate()?;
    let mut s = SmaState::cold(p);
    let (x0, d0) = preload(p, &s, proto.preload);
    s.detwinned = d0;
    let total = x0 + proto.preload / proto.series_stiffness;
    let steps_per_cycle = (proto.cycle_s / proto.dt).round() as usize;
    let on_steps = (proto.on_s / proto.dt).round() as usize;
    let every = ((0.05 / proto.dt).round() as usize).max(1);
    let mut force = proto.preload;
    let mut samples = vec![RigSample {
        time_s: 0.0,
        current_ma: 0.0,
        temperature_c: s.temperature_c,
        martensite_fraction: s.xi,
        force_mn: force * 1e3,
    }];
    let mut cycles = vec![];
    for c in 0..proto.cycles {
        let mut trace: Vec<(f64, f64, f64)> = Vec::with_capacity(steps_per_cycle); // (t in cycle, F, T)
        for i in 1..=steps_per_cycle {
            let current = if i <= on_steps { proto.current } else { 0.0 };
            thermal_phase_step(p, &mut s, proto.dt, current, force);
            let (_, f, d) = series_balance(p, &s, proto.series_stiffness, total);
            s.detwinned = d;
            force = f;
            if !(force.is_finite() && s.temperature_c.is_finite()) {
                return Err(Error::NoConvergence {
                    solver: "SMAS rig",
                    residual: f64::NAN,
                    iterations: i,
                    detail: "the state became non-finite".into(),
                });
            }
            let t = i as f64 * proto.dt;
            trace.push((t, force, s.temperature_c));
            if i % every == 0 {
                samples.push(RigSample {
                    time_s: c as f64 * proto.cycle_s + t,
                    current_ma: current * 1e3,
                    temperature_c: s.temperature_c,
                    martensite_fraction: s.xi,
                    force_mn: force * 1e3,
                });
            }
        }
        cycles.push(cycle_result(&trace, proto.preload, proto.on_s));
    }
    Ok(RigResponse { current_ma: proto.current * 1e3, preload_mn: proto.preload * 1e3, cycles, samples })
}

fn cycle_result(trace: &[(f64, f64, f64)], preload: f64, on_s: f64) -> CycleResult {
    let f_max = trace.iter().map(|s| s.1).fold(preload, f64::max);
    let rise = f_max - preload;
    let peak_t = trace.iter().map(|s| s.2).fold(f64::NEG_INFINITY, f64::max);
    let (heating, cooling) = if rise > 1e-6 {
        let heat = trace.iter().find(|s| s.1 >= preload + 0.9 * rise).map(|s| s.0);
        let cool = trace.iter().filter(|s| s.0 > on_s).find(|s| s.1 <= preload + 0.1 * rise).map(|s| s.0 - on_s);
        (heat, cool)
    } else {
        (None, None)
    };
    CycleResult {
        max_force_mn: f_max * 1e3,
        heating_time_s: heating,
        cooling_time_s: cooling,
        peak_temperature_c: peak_t,
        end_force_mn: trace.last().map(|s| s.1).unwrap_or(preload) * 1e3,
    }
}

/// One row of a current × preload sweep (Fig. 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepRow {
    /// Current, mA.
    pub current_ma: f64,
    /// Preload, mN.
    pub preload_mn: f64,
    /// Heating time, s.
    pub heating_time_s: Option<f64>,
    /// Cooling time, s.
    pub cooling_time_s: Option<f64>,
    /// Peak temperature, °C.
    pub peak_temperature_c: f64,
    /// Largest contraction force, mN.
    pub max_force_mn: f64,
}

/// Runs the default protocol at every current (A) × preload (N).
pub fn sweep(p: &SmaParams, currents: &[f64], preloads: &[f64]) -> Result<Vec<SweepRow>> {
    let mut rows = vec![];
    for &i in currents {
        for &f in preloads {
            let r = run(p, &RigProtocol::new(i, f))?;
            let c = r.first();
            rows.push(SweepRow {
                current_ma: i * 1e3,
                preload_mn: f * 1e3,
                heating_time_s: c.heating_time_s,
                cooling_time_s: c.cooling_time_s,
                peak_temperature_c: c.peak_temperature_c,
                max_force_mn: c.max_force_mn,
            });
        }
    }
    Ok(rows)
}
