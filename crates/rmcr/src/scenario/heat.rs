//! Heat steps: a module's magnet turned by heating its SMA spring instead of by a prescribed
//! angle (paper §II-B, Fig. 2, coupled to the robot as in Fig. 9).
//!
//! The MRM mechanism ([`MrmActuator`]) and the robot's quasi-static shape are advanced
//! together. At each time increment:
//!
//! 1. the magnetic torque on the module's magnet about its NiTi wire is the model's own
//!    ([`PathModel::magnet_torque`]: the applied field and, in models with a magnet–magnet
//!    term, the other modules as that model computes them — point dipoles or the exact
//!    rings), plus a non-uniform source's m × B. With the shape held the magnet turns,
//!    `φ_m(θ) = φ_m,eq + s (θ − θ_eq)`, and its torque is written `T_z = (m(φ_m) × B_eff)_z`
//!    (eq. 1) with the effective field B_eff that gives the model's torque and its slope in
//!    φ_m at φ_m,eq — exactly the field at the magnet for point dipoles, the second-order
//!    local fit of the exact rings; the load on the housing is `s T_z`;
//! 2. the actuator is advanced by dt with that torque as a function of θ (`FollowingTorque`):
//!    at the present angle it is the present shape's torque; away from it (along a slide) it
//!    interpolates, linearly in θ, the torques of equilibria the model follows (quietly) to
//!    nodes `θ_eq ± j h`, h = the scenario's resolution, so that a slide ends where the
//!    housing balances the torque of the shape the robot takes there (to O(h²));
//! 3. the module's psi becomes `psi_rest + s θ` and the model follows its equilibrium to it
//!    (warm start; events recorded as for any step).
//!
//! dt is [`MRM_DT_S`], the step of `rmcr mrm simulate`. While the housing sticks psi does
//! not change; it moves only in slides, which are rate-independent (a smaller dt does not
//! make them shorter), so instead of shrinking dt the model follows every change of psi in
//! increments of at most the scenario's resolution. The MRM step locates each stick → slip
//! transition inside the increment and solves the SMAS's temperature, phase and stress
//! together (docs/mechanism.md §5), so the results converge as dt and h shrink and do not
//! move with solver noise (docs/mechanism.md §6 gives the figures).
//! Steps other than heat steps take no time, and a module left hot keeps its state through
//! them.

use super::record::Recorder;
use super::simulate::ScenarioPoint;
use super::{Action, Scenario, Step};
use crate::magnetics::planar_torque;
use crate::mechanism::mrm::Motion;
use crate::mechanism::{MrmActuator, MrmParams};
use crate::models::{PathModel, Resolution};
use crate::{Error, Result};
use nalgebra::Vector2;
use serde::Serialize;
use std::cell::RefCell;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

/// Time step of the MRM mechanism in a heat step, s (as `rmcr mrm simulate`).
pub const MRM_DT_S: f64 = 0.005;
/// Largest time between recorded frames in a heat step, s (a frame is also recorded each
/// time psi has moved by the resolution, and at the end of heating and of cooling).
pub const FRAME_DT_S: f64 = 0.1;

/// The heated MRM's state in a frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameHeat {
    /// Module name.
    pub module: String,
    /// Current at this instant, mA.
    pub current_ma: f64,
    /// SMAS temperature, °C.
    pub temperature_c: f64,
    /// SMAS martensite fraction.
    pub martensite_fraction: f64,
    /// Housing angle from rest, degrees (+ in the SMAS's pulling sense).
    pub housing_angle_deg: f64,
    /// Magnetic torque on the magnet about the wire (+ in the SMAS sense), mN·mm.
    pub magnetic_torque_mn_mm: f64,
    /// What the housing did in the last time increment.
    pub motion: Motion,
}

/// What one heat step did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeatRecord {
    /// Step name.
    pub step: String,
    /// Module heated.
    pub module: String,
    /// Heating current, mA.
    pub current_ma: f64,
    /// Time the current was on, s (0 for a cooling-only step).
    pub heat_s: f64,
    /// Time with the current off, s.
    pub cool_s: f64,
    /// Time at the start of the step, s.
    pub start_t_s: f64,
    /// psi at the start, degrees.
    pub psi_start_deg: f64,
    /// psi farthest from rest during the step, degrees.
    pub psi_peak_deg: f64,
    /// psi at the end, degrees.
    pub psi_end_deg: f64,
    /// Highest SMAS temperature, °C.
    pub peak_temperature_c: f64,
    /// Time from current on until the housing has made 90 % of its turn in the heating, s
    /// (None when it did not turn).
    pub rise_time_s: Option<f64>,
    /// Time from current off until the housing is back within 10 % of its angle at current
    /// off, s (None without cooling, or when it does not return in the step).
    pub return_time_s: Option<f64>,
    /// Slides of the housing (stick–slip events).
    pub slips: usize,
    /// Time increments in which the housing turned against the phase's sense (back while
    /// heating, on while cooling): 0 in a well-resolved run; a diagnostic of the coupling.
    pub reversals: usize,
    /// MRM time increments.
    pub time_steps: usize,
    /// Largest |torque balance residual| of the MRM over the step, N·m.
    pub max_balance_residual_nm: f64,
    /// With a target psi ([`run_step`]'s `until`): the MRM time steps either side of where
    /// psi first reached it (library-internal: the schedule's reprogram steps).
    #[serde(skip)]
    pub(crate) crossing: Option<Crossing>,
}

/// The module's state at the end of one MRM time step of a heat step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeatPoint {
    /// Time from the step's start, s.
    pub t_s: f64,
    /// psi, rad.
    pub psi: f64,
    /// SMAS temperature, °C.
    pub temperature_c: f64,
    /// SMAS martensite fraction.
    pub xi: f64,
}

/// Where a heat step run toward a target psi stopped: the time steps just before and at
/// the first one whose psi reached the target (`reached`), or, when the SMAS could not take
/// it further (cooled back to full martensite, or the step's time ran out), the last one
/// with `reached = false`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Crossing {
    /// The time step before the stop (the step's start when it stopped in its first).
    pub before: HeatPoint,
    /// The time step at the stop.
    pub after: HeatPoint,
    /// Whether psi reached the target.
    pub reached: bool,
    /// The SMA parameters of the module (for a hold current).
    pub sma: crate::mechanism::sma::SmaParams,
}

/// The MRMs driven so far, by module index: actuator state and psi at θ = 0.
#[derive(Debug, Clone, Default)]
pub(super) struct Mrms {
    map: HashMap<usize, Mrm>,
}

#[derive(Debug, Clone)]
struct Mrm {
    act: MrmActuator,
    rest_psi: f64,
}

/// The turn of the magnet, rad, by which the model's torque is sampled either side of the
/// present angle to fit B_eff.
const FIT_ANGLE: f64 = 1e-3;

/// The torque about the wire on module `index` (+ in +θ, N·m) as a function of θ, with the
/// shape of `state` (at the point `at`) held: the model's own torque on the magnet plus a
/// non-uniform source's m × B, as m(φ) × B_eff. B_eff matches the model's torque τ at φ_eq
/// exactly and its slope τ′ = (τ(φ_eq + δ) − τ(φ_eq − δ)) / (2 sin δ), δ = [`FIT_ANGLE`] —
/// exact for any torque of the form m × B (point dipoles), second order in δ for exact rings.
fn torque_about_wire<M: PathModel>(
    rec: &Recorder<M>,
    state: &M::State,
    at: &ScenarioPoint,
    index: usize,
    theta_eq: f64,
    sense: f64,
) -> Result<WireTorque> {
    let controls = rec.controls(at);
    let magnets = rec.model.magnets(state, &controls)?;
    let m = magnets.get(index).ok_or_else(|| crate::models::no_module(index, magnets.len()))?;
    let (phi_eq, moment) = (m.moment.y.atan2(m.moment.x), m.moment.norm());
    let tau = |d: f64| {
        let mut c = controls.clone();
        c.psi[index] += d;
        rec.model.magnet_torque(state, &c, index).map(|t| t.z)
    };
    let t0 = tau(0.0)?;
    let slope = (tau(FIT_ANGLE)? - tau(-FIT_ANGLE)?) / (2.0 * FIT_ANGLE.sin());
    // τ(φ) = |m| (B_y cos φ − B_x sin φ) and τ′(φ) = −|m| (B_y sin φ + B_x cos φ) at φ_eq.
    let (s, c) = phi_eq.sin_cos();
    let (u, v) = if moment > 0.0 { (t0 / moment, -slope / moment) } else { (0.0, 0.0) };
    let mut b = Vector2::new(v * c - u * s, u * c + v * s);
    if let (Some(d), Some(ds)) = (rec.nonuniform(), &at.drive) {
        let extra = d.source(ds).field(&m.position) * controls.load_factor;
        b += extra.xy();
    }
    Ok(WireTorque { phi_eq, theta_eq, b, sense, moment })
}

/// The torque about the wire with one shape held ([`torque_about_wire`]).
#[derive(Debug, Clone, Copy)]
struct WireTorque {
    phi_eq: f64,
    theta_eq: f64,
    b: Vector2<f64>,
    sense: f64,
    moment: f64,
}

impl WireTorque {
    /// `s · (m × B)_z` with the magnet at `φ_m = φ_m,eq + s (θ − θ_eq)`, N·m.
    fn at(&self, theta: f64) -> f64 {
        let phi = self.phi_eq + self.sense * (theta - self.theta_eq);
        self.sense * planar_torque(self.moment, Vector2::new(phi.cos(), phi.sin()), &self.b)
    }
}

/// Followed equilibria along one direction of θ and their torques.
type Nodes<M> = Vec<(<M as PathModel>::State, WireTorque)>;

/// The torque about the wire with the robot following the magnet: `T(θ)` interpolates
/// linearly in θ between the torques of equilibria followed (quietly) at nodes
/// `θ₀ ± j h`, h = the scenario's resolution, built lazily in the direction asked for. At θ₀
/// it is the torque of the present shape exactly; along a slide, the shape is the robot's
/// equilibrium at the housing's angle to O(h²). A failed follow is kept and reported by
/// the caller from `error`; the torque is then NaN.
struct FollowingTorque<'a, 'r, M: PathModel> {
    rec: &'a Recorder<'r, M>,
    index: usize,
    cur: &'a ScenarioPoint,
    /// The present equilibrium and its torque (node 0).
    state: &'a M::State,
    t0: WireTorque,
    theta0: f64,
    h: f64,
    /// Nodes 1, 2, … in −θ (index 0) and +θ (index 1): (state, torque).
    nodes: [RefCell<Nodes<M>>; 2],
    /// The first failed follow and its psi range, degrees.
    error: RefCell<Option<(Error, f64, f64)>>,
}

impl<'a, 'r, M: PathModel> FollowingTorque<'a, 'r, M> {
    fn new(
        rec: &'a Recorder<'r, M>,
        index: usize,
        cur: &'a ScenarioPoint,
        state: &'a M::State,
        t0: WireTorque,
        theta0: f64,
        h: f64,
    ) -> Self {
        let nodes = [RefCell::new(vec![]), RefCell::new(vec![])];
        FollowingTorque { rec, index, cur, state, t0, theta0, h, nodes, error: RefCell::new(None) }
    }

    /// The controls with the module's housing at θ.
    fn at_theta(&self, theta: f64) -> ScenarioPoint {
        let mut st = self.cur.clone();
        st.set.psi[self.index] += self.t0.sense * (theta - self.theta0);
        st
    }

    fn torque(&self, theta: f64) -> f64 {
        if self.error.borrow().is_some() || !theta.is_finite() {
            return f64::NAN;
        }
        let d = theta - self.theta0;
        let dir = usize::from(d > 0.0);
        let sign = if d > 0.0 { 1.0 } else { -1.0 };
        let x = d.abs() / self.h;
        let j = x.floor() as usize;
        let mut nodes = self.nodes[dir].borrow_mut();
        let w = x - j as f64;
        // Nodes j and, unless θ is on node j, j + 1 (node 0 is the present shape).
        while nodes.len() < j + usize::from(w > 0.0) {
            let k = nodes.len() + 1;
            let (ta, tb) = (self.theta0 + sign * self.h * (k - 1) as f64, self.theta0 + sign * self.h * k as f64);
            let (a, b) = (self.at_theta(ta), self.at_theta(tb));
            let last = nodes.last().map_or(self.state, |n| &n.0);
            let node = follow_quiet(self.rec, last, &a, &b, self.h)
                .and_then(|st| Ok((torque_about_wire(self.rec, &st, &b, self.index, tb, self.t0.sense)?, st)));
            match node {
                Ok((t, st)) => nodes.push((st, t)),
                Err(e) => {
                    let (v0, v1) = (a.psi()[self.index].to_degrees(), b.psi()[self.index].to_degrees());
                    *self.error.borrow_mut() = Some((e, v0, v1));
                    return f64::NAN;
                }
            }
        }
        let node = |i: usize| if i == 0 { &self.t0 } else { &nodes[i - 1].1 };
        if w == 0.0 {
            return node(j).at(theta);
        }
        (1.0 - w) * node(j).at(theta) + w * node(j + 1).at(theta)
    }
}

/// Follows from `state` at `from` to `to` in increments of at most `res` in psi, without
/// recording events (the nodes of the torque along a slide).
fn follow_quiet<M: PathModel>(
    rec: &Recorder<M>,
    state: &M::State,
    from: &ScenarioPoint,
    to: &ScenarioPoint,
    res: f64,
) -> Result<M::State> {
    let n = from.set.increments(&to.set, &Resolution::new(res, f64::MAX)?);
    let mut st = state.clone();
    for k in 1..=n {
        let (a, b) = (from.lerp(to, (k - 1) as f64 / n as f64), from.lerp(to, k as f64 / n as f64));
        st = rec.follow_quiet(&st, &a, &b)?;
    }
    Ok(st)
}

/// Runs one heat step from `state` (the equilibrium at `cur`); `cur` ends at the step's
/// final controls. With `until` (a target psi, rad) the step stops after the first MRM time
/// step whose psi reaches the target (or, cooling, once the SMAS is fully martensitic
/// again) and says where in [`HeatRecord::crossing`].
pub(super) fn run_step<M: PathModel>(
    rec: &mut Recorder<M>,
    state: M::State,
    cur: &mut ScenarioPoint,
    mrms: &mut Mrms,
    scenario: &Scenario,
    step: &Step,
    until: Option<f64>,
) -> Result<(M::State, HeatRecord)> {
    let Action::Heat { module, index, current, duration, cool, sense } = &step.action else {
        return Err(Error::out_of_range("heat step", 0.0, "a heat action"));
    };
    let (index, sense) = (*index, *sense);
    let robot = &scenario.robot;
    let moment = robot.modules().nth(index).map(|m| m.magnet.moment).unwrap_or(0.0);
    let mrm = match mrms.map.entry(index) {
        Entry::Occupied(e) => e.into_mut(),
        Entry::Vacant(v) => {
            let params = MrmParams { moment, sense, ..MrmParams::paper_mrm() };
            v.insert(Mrm { act: MrmActuator::new(params)?, rest_psi: cur.set.psi[index] })
        }
    };
    let (res, control) =
        (Resolution::new(scenario.resolution, scenario.resolution_magnitude)?, format!("psi {module}"));
    let mut state = state;
    let (t0, psi_start, theta_start) = (rec.t, cur.set.psi[index], mrm.act.angle());
    let (mut t_frame, mut psi_frame) = (rec.t, psi_start);
    let mut samples = vec![(0.0, theta_start)];
    let mut peak_temp = mrm.act.sma_state().temperature_c;
    let mut t_now = torque_about_wire(rec, &state, cur, index, theta_start, sense)?;
    let (mut slips, mut steps, mut max_res, mut reversals) = (0, 0, 0.0f64, 0);
    let mut peak = (theta_start.abs(), psi_start);
    let phases = [(*current, *duration), (0.0, *cool)];
    let point = |mrm: &Mrm, t: f64, psi: f64| {
        let st = mrm.act.sma_state();
        HeatPoint { t_s: t, psi, temperature_c: st.temperature_c, xi: st.xi }
    };
    let mut last = point(mrm, 0.0, psi_start);
    let mut crossing = None;
    'phases: for &(amps, length) in phases.iter().filter(|p| p.1 > 0.0) {
        let t_end = rec.t + length;
        while t_end - rec.t > 1e-9 {
            let theta_eq = mrm.act.angle();
            if t_now.theta_eq != theta_eq {
                t_now = torque_about_wire(rec, &state, cur, index, theta_eq, sense)?;
            }
            let dt = MRM_DT_S.min(t_end - rec.t);
            let s = {
                let torque = FollowingTorque::new(rec, index, cur, &state, t_now, theta_eq, res.angle());
                let s = mrm.act.advance(dt, amps, |th| torque.torque(th));
                if let Some((e, v0, v1)) = torque.error.into_inner() {
                    return Err(e.in_step(rec.scenario, &step.name, &control, (v0, v1), "deg"));
                }
                s?
            };
            rec.t += dt;
            steps += 1;
            slips += usize::from(s.motion == Motion::Slid);
            max_res = max_res.max(s.balance.residual().abs());
            peak_temp = peak_temp.max(mrm.act.sma_state().temperature_c);
            let turn = mrm.act.angle() - theta_eq;
            reversals += usize::from(if amps > 0.0 { turn < -1e-12 } else { turn > 1e-12 });
            samples.push((rec.t - t0, mrm.act.angle()));

            let psi_new = mrm.rest_psi + mrm.act.psi_change();
            if mrm.act.angle().abs() > peak.0 {
                peak = (mrm.act.angle().abs(), psi_new);
            }
            if psi_new != cur.set.psi[index] {
                let from = cur.clone();
                let mut to = cur.clone();
                to.set.psi[index] = psi_new;
                let n = from.set.increments(&to.set, &res);
                let mut a = from.clone();
                for k in 1..=n {
                    let b = from.lerp(&to, k as f64 / n as f64);
                    let (v0, v1) = (a.set.psi[index].to_degrees(), b.set.psi[index].to_degrees());
                    state = rec.follow_only(&state, &a, &b, &step.name, &control, "deg", &|s| v0 + (v1 - v0) * s)?;
                    a = b;
                }
                *cur = to;
            }
            let phase_end = t_end - rec.t <= 1e-9;
            if phase_end
                || rec.t - t_frame >= FRAME_DT_S - 1e-9
                || (cur.set.psi[index] - psi_frame).abs() >= res.angle()
            {
                let v = cur.set.psi[index].to_degrees();
                rec.record(&state, cur, &step.name)
                    .map_err(|e| e.in_step(rec.scenario, &step.name, &control, (v, v), "deg"))?;
                let st = mrm.act.sma_state();
                if let Some(f) = rec.last_frame_mut() {
                    f.heat = Some(FrameHeat {
                        module: module.clone(),
                        current_ma: amps * 1e3,
                        temperature_c: st.temperature_c,
                        martensite_fraction: st.xi,
                        housing_angle_deg: mrm.act.angle().to_degrees(),
                        magnetic_torque_mn_mm: s.balance.external_nm * 1e6,
                        motion: s.motion,
                    });
                }
                (t_frame, psi_frame) = (rec.t, cur.set.psi[index]);
            }
            if let Some(target) = until {
                let now = point(mrm, rec.t - t0, cur.set.psi[index]);
                let reached = (now.psi - target) * (target - psi_start).signum() >= 0.0;
                let back = amps == 0.0 && now.xi >= 1.0 - 1e-9;
                let sma = mrm.act.params().sma.clone();
                if reached || back {
                    crossing = Some(Crossing { before: last, after: now, reached, sma });
                    if !phase_end {
                        let v = cur.set.psi[index].to_degrees();
                        rec.record(&state, cur, &step.name)
                            .map_err(|e| e.in_step(rec.scenario, &step.name, &control, (v, v), "deg"))?;
                    }
                    break 'phases;
                }
                last = now;
            }
        }
    }
    if until.is_some() && crossing.is_none() {
        let sma = mrm.act.params().sma.clone();
        crossing = Some(Crossing { before: last, after: last, reached: false, sma });
    }

    let heat_s = if *current > 0.0 { *duration } else { 0.0 };
    let cool_s = if *current > 0.0 { *cool } else { *duration + *cool };
    Ok((
        state,
        HeatRecord {
            step: step.name.clone(),
            module: module.clone(),
            current_ma: current * 1e3,
            heat_s,
            cool_s,
            start_t_s: t0,
            psi_start_deg: psi_start.to_degrees(),
            psi_peak_deg: peak.1.to_degrees(),
            psi_end_deg: cur.set.psi[index].to_degrees(),
            peak_temperature_c: peak_temp,
            rise_time_s: rise_time(&samples, heat_s),
            return_time_s: return_time(&samples, heat_s, cool_s),
            slips,
            reversals,
            time_steps: steps,
            max_balance_residual_nm: max_res,
            crossing,
        },
    ))
}

/// Time (from the step's start) at which θ first reaches 90 % of its largest change over the
/// heating `[0, heat_s]`; `samples` are (time from the step's start, θ).
fn rise_time(samples: &[(f64, f64)], heat_s: f64) -> Option<f64> {
    let theta0 = samples.first()?.1;
    let heating = samples.iter().filter(|(t, _)| *t <= heat_s + 1e-9);
    let turn = heating.clone().map(|(_, th)| th - theta0).fold(0.0f64, |a, d| if d.abs() > a.abs() { d } else { a });
    if heat_s <= 0.0 || turn.abs() < 1e-6 {
        return None;
    }
    heating.clone().find(|(_, th)| (th - theta0) / turn >= 0.9).map(|(t, _)| *t)
}

/// Time from current off (`heat_s`) until θ is within 10 % of its value at current off,
/// measured from rest (θ = 0), within the cooling `[heat_s, heat_s + cool_s]`.
fn return_time(samples: &[(f64, f64)], heat_s: f64, cool_s: f64) -> Option<f64> {
    if cool_s <= 0.0 {
        return None;
    }
    let off = samples.iter().rev().find(|(t, _)| *t <= heat_s + 1e-9)?.1;
    if off.abs() < 1e-6 {
        return None;
    }
    samples
        .iter()
        .filter(|(t, _)| *t > heat_s + 1e-9)
        .find(|(_, th)| th.abs() <= 0.1 * off.abs())
        .map(|(t, _)| t - heat_s)
}

/// Rise time of the first heat step that turned a module plus the return time of the first
/// cooling of that module from then on (the same step or a later one), s.
pub(super) fn reprogramming_time(records: &[HeatRecord]) -> Option<f64> {
    let (i, first) = records.iter().enumerate().find(|(_, r)| r.rise_time_s.is_some())?;
    let back = records[i..].iter().filter(|r| r.module == first.module).find_map(|r| r.return_time_s)?;
    Some(first.rise_time_s? + back)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::rod::InteractionModel;
    use crate::models::{Controls, Model, ModelKind, ModelOptions, Setpoint, ramp_from_straight};
    use crate::robot::Robot;

    /// The wire torque is the model's own torque on the magnet as it turns with the shape
    /// held: to round-off for point dipoles (pcc, rod), and to second order in the turn for
    /// the exact rings (whose torque is not exactly sinusoidal in the magnet's angle).
    #[test]
    fn the_wire_torque_is_the_models_torque_on_the_turning_magnet() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        let cases = [
            (ModelKind::Pcc, InteractionModel::Dipole),
            (ModelKind::Rod, InteractionModel::Dipole),
            (ModelKind::Rod, InteractionModel::Exact),
        ];
        for (kind, interaction) in cases {
            let model = Model::new(kind, &robot, &ModelOptions::default().with_interaction_model(interaction)).unwrap();
            let mut sink = |_| Ok(());
            let rec = Recorder::new(&model, &robot, None, "test", crate::models::FrameDetail::LEAN, &mut sink);
            let at = ScenarioPoint { set: Setpoint::planar(4e-3, 1.2, vec![0.0, (-200f64).to_radians()]), drive: None };
            let (state, _) = ramp_from_straight(&model, &rec.controls(&at)).unwrap();
            for (index, sense) in [(0, -1.0), (1, 1.0)] {
                let t = torque_about_wire(&rec, &state, &at, index, 0.3, sense).unwrap();
                for (theta, tol) in [(0.3, 1e-9), (0.31, 1e-4), (0.28, 1e-4)] {
                    let mut c: Controls = rec.controls(&at);
                    c.psi[index] += sense * (theta - 0.3);
                    let direct = sense * model.magnet_torque(&state, &c, index).unwrap().z;
                    let tol = if interaction == InteractionModel::Exact { tol } else { 1e-9 };
                    assert!(
                        (t.at(theta) - direct).abs() <= tol * direct.abs(),
                        "{kind:?}/{interaction:?} module {index} at θ {theta}: {} vs {direct}",
                        t.at(theta)
                    );
                }
            }
        }
    }

    #[test]
    fn rise_and_return_times_from_samples() {
        // θ ramps 0 → 1 over 0..1 s of heating, holds, then falls linearly to 0 by t = 3 s.
        let s: Vec<(f64, f64)> = (0..=30)
            .map(|k| {
                let t = k as f64 * 0.1;
                (
                    t,
                    if t <= 1.0 {
                        t
                    } else if t <= 2.0 {
                        1.0
                    } else {
                        3.0 - t
                    },
                )
            })
            .collect();
        assert!((rise_time(&s, 2.0).unwrap() - 0.9).abs() < 1e-9);
        assert!((return_time(&s, 2.0, 1.0).unwrap() - 0.9).abs() < 1e-9);
        assert_eq!(return_time(&s, 2.0, 0.0), None);
        assert_eq!(rise_time(&s, 0.0), None);
    }
}
