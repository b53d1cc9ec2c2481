//! Design sweeps: one scenario run on many robot designs, each judged by named metrics.
//!
//! A design is the base robot with design parameters set ([`Robot::set_param`]:
//! `Segment-2.length_mm`, `ecoflex-00-30.youngs_modulus_mpa`, ...); the scenario is run on it
//! unchanged ([`run`]) and every [`Metric`] is read off the [`Simulation`]. [`sweep`]
//! evaluates a list of designs in parallel (rayon), each independently, so the results are
//! bit-identical to evaluating them one by one in any order, on any number of threads or
//! machines.

use super::{Action, Scenario, Simulation, simulate};
use crate::models::{EventKind, ModelKind};
use crate::robot::Robot;
use crate::{Error, Result};
use rayon::prelude::*;

/// A quantity read off a simulation; booleans are 1.0 or 0.0, a quantity that does not
/// exist for a design (no module pair for a gap) is NaN.
#[derive(Debug, Clone, PartialEq)]
pub enum Metric {
    /// A field of the summary, by its name (`tip_angle_range_deg`, ...; see [`SUMMARY`]).
    Summary(&'static str),
    /// Events of one kind (`snaps`, `attaches`, `detaches`), or all (`events`).
    Events(Option<EventKind>),
    /// Whether the modules are attached in every frame of the matching steps.
    AttachedIn(StepMatch),
    /// Whether they are attached at the end of the matching steps' last.
    AttachedAtEnd(StepMatch),
    /// Tip angle at the end of the matching steps' last, degrees.
    TipAngleAtEnd(StepMatch),
}

/// Which steps a per-step metric looks at.
#[derive(Debug, Clone, PartialEq)]
pub enum StepMatch {
    /// The step of this name.
    Name(String),
    /// Every step whose name starts with this (`Step-3*`).
    Prefix(String),
    /// The paper's step N: steps named `Step-N`, or `Step-N` and a letter (`Step-3a`).
    Paper(usize),
}

/// Summary metrics by name.
pub const SUMMARY: &[&str] = &[
    "tip_angle_range_deg",
    "tip_angle_min_deg",
    "tip_angle_max_deg",
    "initial_tip_angle_deg",
    "final_tip_angle_deg",
    "tip_spread_x_mm",
    "tip_spread_y_mm",
    "min_module_gap_mm",
    "all_converged_stable",
    "frames",
];

/// The metric forms, for error messages and docs.
pub const FORMS: &[&str] = &[
    "events",
    "snaps",
    "attaches",
    "detaches",
    "attached_in_step_N",
    "attached_in:STEP",
    "attached_at_end:STEP",
    "tip_angle_deg_at_end:STEP",
];

impl Metric {
    /// The metric called `name` (a [`SUMMARY`] name or one of [`FORMS`]; `STEP` is a step
    /// name, or a prefix ending in `*`).
    pub fn parse(name: &str) -> Result<Metric> {
        if let Some(s) = SUMMARY.iter().find(|s| **s == name) {
            return Ok(Metric::Summary(s));
        }
        let step = |s: &str| {
            if s.is_empty() {
                return Err(unknown(name));
            }
            Ok(match s.strip_suffix('*') {
                Some(p) => StepMatch::Prefix(p.to_string()),
                None => StepMatch::Name(s.to_string()),
            })
        };
        Ok(match name {
            "events" => Metric::Events(None),
            "snaps" => Metric::Events(Some(EventKind::Snap)),
            "attaches" => Metric::Events(Some(EventKind::Attach)),
            "detaches" => Metric::Events(Some(EventKind::Detach)),
            _ => {
                if let Some(n) = name.strip_prefix("attached_in_step_") {
                    Metric::AttachedIn(StepMatch::Paper(n.parse().map_err(|_| unknown(name))?))
                } else if let Some(s) = name.strip_prefix("attached_in:") {
                    Metric::AttachedIn(step(s)?)
                } else if let Some(s) = name.strip_prefix("attached_at_end:") {
                    Metric::AttachedAtEnd(step(s)?)
                } else if let Some(s) = name.strip_prefix("tip_angle_deg_at_end:") {
                    Metric::TipAngleAtEnd(step(s)?)
                } else {
                    return Err(unknown(name));
                }
            }
        })
    }

    /// Whether the metric is a yes/no answer (1.0 or 0.0).
    pub fn is_bool(&self) -> bool {
        matches!(self, Metric::Summary("all_converged_stable") | Metric::AttachedIn(_) | Metric::AttachedAtEnd(_))
    }

    /// Checks that a per-step metric's steps exist in `scenario`.
    pub fn check(&self, scenario: &Scenario) -> Result<()> {
        match self {
            Metric::AttachedIn(m) | Metric::AttachedAtEnd(m) | Metric::TipAngleAtEnd(m) => {
                if scenario.steps.iter().any(|s| m.matches(&s.name)) {
                    Ok(())
                } else {
                    Err(Error::UnknownName {
                        what: "step (in a metric)",
                        name: m.to_string(),
                        valid: scenario.steps.iter().map(|s| s.name.clone()).collect(),
                    })
                }
            }
            _ => Ok(()),
        }
    }

    /// The metric's value for `sim`.
    pub fn value(&self, sim: &Simulation) -> f64 {
        let s = &sim.summary;
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        let last =
            |m: &StepMatch| sim.steps.iter().rev().find(|st| m.matches(&st.name)).map(|st| &sim.frames[st.last_frame]);
        // The rod model reports contacts; the pcc model has none, and there "attached" means
        // that two module capsules touch or overlap (surface gap ≤ 0).
        let attached = |f: &super::simulate::SimFrame| f.in_contact || f.pairs.iter().any(|p| p.gap_mm <= 0.0);
        match self {
            Metric::Summary(name) => match *name {
                "tip_angle_range_deg" => s.tip_angle_range_deg,
                "tip_angle_min_deg" => s.tip_angle_min_deg,
                "tip_angle_max_deg" => s.tip_angle_max_deg,
                "initial_tip_angle_deg" => s.initial_tip_angle_deg,
                "final_tip_angle_deg" => s.final_tip_angle_deg,
                "tip_spread_x_mm" => s.tip_spread_mm[0],
                "tip_spread_y_mm" => s.tip_spread_mm[1],
                "min_module_gap_mm" => s.min_module_gap_mm.unwrap_or(f64::NAN),
                "all_converged_stable" => b(s.all_converged_stable),
                _ => s.frames as f64,
            },
            Metric::Events(kind) => sim.events.iter().filter(|e| kind.is_none_or(|k| e.kind == k)).count() as f64,
            Metric::AttachedIn(m) => b(sim
                .steps
                .iter()
                .filter(|st| m.matches(&st.name))
                .all(|st| sim.frames[st.first_frame..=st.last_frame].iter().all(attached))),
            Metric::AttachedAtEnd(m) => last(m).map_or(f64::NAN, |f| b(attached(f))),
            Metric::TipAngleAtEnd(m) => last(m).map_or(f64::NAN, |f| f.tip.angle_deg),
        }
    }
}

impl StepMatch {
    /// Whether step `name` is one of these.
    pub fn matches(&self, name: &str) -> bool {
        match self {
            StepMatch::Name(n) => name == n,
            StepMatch::Prefix(p) => name.starts_with(p.as_str()),
            StepMatch::Paper(n) => name.strip_prefix(&format!("Step-{n}")).is_some_and(|rest| {
                rest.is_empty() || (rest.len() == 1 && rest.chars().all(|c| c.is_ascii_alphabetic()))
            }),
        }
    }
}

impl std::fmt::Display for StepMatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepMatch::Name(n) => write!(f, "{n}"),
            StepMatch::Prefix(p) => write!(f, "{p}*"),
            StepMatch::Paper(n) => write!(f, "Step-{n} (or Step-{n}a, Step-{n}b, ...)"),
        }
    }
}

fn unknown(name: &str) -> Error {
    let mut valid: Vec<String> = SUMMARY.iter().map(|s| s.to_string()).collect();
    valid.extend(FORMS.iter().map(|s| s.to_string()));
    Error::UnknownName { what: "metric", name: name.to_string(), valid }
}

/// `scenario` run on `robot` instead of its own robot, with model `kind`. The robot must
/// have the modules the steps name, at the same places (base to tip).
pub fn run(scenario: &Scenario, robot: &Robot, kind: ModelKind) -> Result<Simulation> {
    let modules: Vec<&str> = robot.modules().map(|m| m.name.as_str()).collect();
    for step in &scenario.steps {
        if let Action::Reprogram { module, index, .. } | Action::Heat { module, index, .. } = &step.action
            && modules.get(*index) != Some(&module.as_str())
        {
            return Err(Error::Invalid {
                message: format!(
                    "step '{}' of scenario '{}' turns module '{module}' (module {} from the base), but robot '{}' has modules {}",
                    step.name,
                    scenario.name,
                    index + 1,
                    robot.name,
                    modules.join(", ")
                ),
            });
        }
    }
    let s = Scenario { robot: robot.clone(), ..scenario.clone() };
    simulate::run(&s, kind)
}

/// Every design's metric values (or the error that stopped its simulation), in the order
/// given. `designs[k][j]` is the value of `params[j]` (file units) for design k. Designs are
/// evaluated in parallel and independently: the result does not depend on the thread count.
/// The parameters and metrics are checked first; a design's parameter values that break the
/// robot, or a simulation that fails, make that design's entry an error, not the sweep's.
pub fn sweep(
    scenario: &Scenario,
    base: &Robot,
    kind: ModelKind,
    params: &[String],
    designs: &[Vec<f64>],
    metrics: &[Metric],
) -> Result<Vec<Result<Vec<f64>>>> {
    for p in params {
        base.param(p)?;
    }
    for m in metrics {
        m.check(scenario)?;
    }
    if let Some((k, d)) = designs.iter().enumerate().find(|(_, d)| d.len() != params.len()) {
        return Err(Error::Invalid {
            message: format!("design {k} has {} values for {} parameters", d.len(), params.len()),
        });
    }
    Ok(designs.par_iter().map(|d| evaluate(scenario, base, kind, params, d, metrics)).collect())
}

/// One design of a [`sweep`].
pub fn evaluate(
    scenario: &Scenario,
    base: &Robot,
    kind: ModelKind,
    params: &[String],
    values: &[f64],
    metrics: &[Metric],
) -> Result<Vec<f64>> {
    let mut robot = base.clone();
    for (p, v) in params.iter().zip(values) {
        robot.set_param(p, *v)?;
    }
    let sim = run(scenario, &robot, kind)?;
    Ok(metrics.iter().map(|m| m.value(&sim)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_parse_and_bad_ones_list_the_valid_forms() {
        assert_eq!(Metric::parse("tip_angle_range_deg").unwrap(), Metric::Summary("tip_angle_range_deg"));
        assert_eq!(Metric::parse("attached_in_step_3").unwrap(), Metric::AttachedIn(StepMatch::Paper(3)));
        assert_eq!(
            Metric::parse("attached_in:Step-3*").unwrap(),
            Metric::AttachedIn(StepMatch::Prefix("Step-3".into()))
        );
        assert!(Metric::parse("attached_in_step_3").unwrap().is_bool());
        assert!(!Metric::parse("snaps").unwrap().is_bool());
        let e = Metric::parse("tip_range").unwrap_err().to_string();
        assert!(e.contains("tip_range") && e.contains("attached_in_step_N"), "{e}");
        assert!(Metric::parse("attached_in:").is_err());
        assert!(Metric::parse("attached_in_step_x").is_err());
    }

    #[test]
    fn paper_steps_match_their_lettered_parts_only() {
        let m = StepMatch::Paper(3);
        assert!(m.matches("Step-3") && m.matches("Step-3a") && m.matches("Step-3c"));
        assert!(!m.matches("Step-30") && !m.matches("Step-4") && !m.matches("Step-3ab"));
        let s = Scenario::builtin("paper-sequence").unwrap();
        assert!(Metric::parse("attached_in_step_3").unwrap().check(&s).is_ok());
        let e = Metric::parse("attached_in:Step-9").unwrap().check(&s).unwrap_err().to_string();
        assert!(e.contains("Step-9") && e.contains("Step-3a"), "{e}");
    }

    #[test]
    fn a_sweep_equals_its_designs_one_by_one_and_bad_designs_stay_in_their_row() {
        let s = Scenario::builtin("paper-sequence").unwrap();
        let base = s.robot.clone();
        let params = vec!["Segment-2.length_mm".to_string()];
        let metrics: Vec<Metric> =
            ["tip_angle_range_deg", "attached_in_step_3", "events"].iter().map(|m| Metric::parse(m).unwrap()).collect();
        let designs = vec![vec![26.0], vec![-1.0], vec![22.0]];
        let out = sweep(&s, &base, ModelKind::Pcc, &params, &designs, &metrics).unwrap();
        assert!(out[1].as_ref().unwrap_err().to_string().contains("Segment-2"));
        for k in [0, 2] {
            let one = evaluate(&s, &base, ModelKind::Pcc, &params, &designs[k], &metrics).unwrap();
            assert_eq!(out[k].as_ref().unwrap(), &one);
        }
        // The unchanged design is the scenario itself.
        let sim = simulate::run(&s, ModelKind::Pcc).unwrap();
        assert_eq!(out[0].as_ref().unwrap()[0], sim.summary.tip_angle_range_deg);
        // A longer middle segment changes the answer (the test can fail).
        assert_ne!(out[0].as_ref().unwrap()[0], out[2].as_ref().unwrap()[0]);
        assert!(sweep(&s, &base, ModelKind::Pcc, &["Segment-9.length_mm".into()], &[vec![1.0]], &metrics).is_err());
        assert!(sweep(&s, &base, ModelKind::Pcc, &params, &[vec![]], &metrics).is_err());
    }

    #[test]
    fn a_robot_without_the_steps_modules_is_refused() {
        let s = Scenario::builtin("paper-sequence").unwrap();
        let mut other = s.robot.clone();
        for p in &mut other.parts {
            if let crate::robot::Part::Module(m) = p {
                m.name = format!("{}-x", m.name);
            }
        }
        let e = run(&s, &other, ModelKind::Pcc).unwrap_err().to_string();
        assert!(e.contains("MRM-1") && e.contains("MRM-1-x"), "{e}");
    }
}
