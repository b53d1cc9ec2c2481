//! The reach of a module: the psi range its mechanism can deliver on the robot, derived by
//! heating its SMA spring in a scenario heat step (the MRM mechanism coupled to the robot's
//! shape, docs/mechanism.md §6) from the plan's start state, and the mean heating and
//! cooling rates of that step (the planner's reprogramming costs).
//!
//! A heat step's MRM has the mechanism defaults (`MrmParams::paper_mrm`: the paper's MRM as
//! rmcr assumes it) with the module's magnet moment; the heating current and time are
//! given. An explicit `psi_range_deg` in the robot file wins over a derived range.

use super::PlanStart;
use crate::models::{Model, PathModel};
use crate::robot::Robot;
use crate::scenario::{Action, Step, simulate};
use crate::{Error, Result};

/// How the module is heated to find its reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heating {
    /// Current, mA (default 130, the paper's Fig. 7).
    pub current_ma: f64,
    /// Time the current is on, s (default 8); then as long off, to time the return.
    pub duration_s: f64,
    /// Heating turns the moment clockwise (psi decreasing; default true, the paper's MRM).
    pub turns_clockwise: bool,
}

impl Default for Heating {
    fn default() -> Self {
        Heating { current_ma: 130.0, duration_s: 8.0, turns_clockwise: true }
    }
}

/// What heating delivered.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// The module.
    pub module: String,
    /// psi at the start, deg.
    pub start_deg: f64,
    /// psi farthest from the start the heating reached, deg.
    pub peak_deg: f64,
    /// The range [lo, hi] deg: from the start to the peak.
    pub range_deg: [f64; 2],
    /// Current on → 90 % of the turn, s.
    pub rise_time_s: f64,
    /// Current off → back within 10 % of the turn, s (None: it did not return).
    pub return_time_s: Option<f64>,
    /// Mean heating rate, deg/s: 90 % of the turn over the rise time.
    pub heat_rate_deg_per_s: f64,
    /// Mean cooling rate, deg/s: 90 % of the turn over the return time (the heating rate
    /// when the module does not return).
    pub cool_rate_deg_per_s: f64,
}

/// Heats `module` from the end of `start` with `model` (of `start`'s robot) and reads what
/// it reached.
pub fn derive(model: &Model, start: &PlanStart, module: &str, heating: &Heating) -> Result<Reach> {
    let robot = model.robot();
    let names: Vec<String> = robot.modules().map(|m| m.name.clone()).collect();
    let Some(index) = names.iter().position(|n| n == module) else {
        return Err(Error::UnknownName { what: "module", name: module.into(), valid: names });
    };
    if !robot.modules().nth(index).is_some_and(|m| m.reprogrammable) {
        return Err(Error::NotReprogrammable {
            name: module.into(),
            reprogrammable: robot.modules().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect(),
        });
    }
    let bounds = [
        ("heating current (mA)", heating.current_ma, crate::input::bounds::HEAT_CURRENT_MA),
        ("heating time (s)", heating.duration_s, crate::input::bounds::DURATION_S),
    ];
    for (what, v, b) in bounds {
        b.check(what, v).map_err(|m| Error::Invalid { message: m })?;
    }
    if heating.current_ma <= 0.0 {
        return Err(Error::out_of_range("heating current (mA)", heating.current_ma, "> 0 to heat"));
    }
    let mut scenario = start.scenario().clone();
    scenario.robot = robot.clone();
    scenario.steps.push(Step {
        name: format!("reach-{module}"),
        action: Action::Heat {
            module: module.into(),
            index,
            current: heating.current_ma * 1e-3,
            duration: heating.duration_s,
            cool: heating.duration_s,
            sense: if heating.turns_clockwise { -1.0 } else { 1.0 },
        },
    });
    let sim = simulate(model, &scenario)?;
    let rec = sim.heat.last().ok_or_else(|| Error::Invalid { message: "the heat step left no record".into() })?;
    let turn = (rec.psi_peak_deg - rec.psi_start_deg).abs();
    let Some(rise) = rec.rise_time_s.filter(|_| turn > 1e-6) else {
        return Err(Error::Invalid {
            message: format!(
                "heating {module} at {} mA for {} s does not turn its magnet: it has no reach to plan with",
                heating.current_ma, heating.duration_s
            ),
        });
    };
    let heat_rate = 0.9 * turn / rise;
    let cool_rate = rec.return_time_s.map_or(heat_rate, |t| 0.9 * turn / t);
    let (a, b) = (rec.psi_start_deg, rec.psi_peak_deg);
    Ok(Reach {
        module: module.into(),
        start_deg: a,
        peak_deg: b,
        range_deg: [a.min(b), a.max(b)],
        rise_time_s: rise,
        return_time_s: rec.return_time_s,
        heat_rate_deg_per_s: heat_rate,
        cool_rate_deg_per_s: cool_rate,
    })
}

/// `robot` with each reach's range as its module's `psi_range` where the robot file gives
/// none (an explicit range wins). Returns the robot and, per reach, whether it was applied.
pub fn with_reach(robot: &Robot, reaches: &[Reach]) -> Result<(Robot, Vec<bool>)> {
    let mut out = robot.clone();
    let mut applied = Vec::new();
    for r in reaches {
        let m = out.module_mut(&r.module)?;
        if m.psi_range.is_some() {
            applied.push(false);
            continue;
        }
        m.psi_range = Some([r.range_deg[0].to_radians(), r.range_deg[1].to_radians()]);
        // the start psi lies in the range by construction; keep it exactly inside
        let [lo, hi] = m.psi_range.expect("just set");
        m.psi_range = Some([lo.min(m.psi), hi.max(m.psi)]);
        applied.push(true);
    }
    out.validate()?;
    Ok((out, applied))
}
