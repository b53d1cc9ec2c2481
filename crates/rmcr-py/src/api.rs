//! The one module of the bindings that calls the library's models, scenarios and sweeps.
//!
//! Everything else in this crate converts between Python and these functions' Rust types.
//! When the library's model API changes, this file is the one to change.

use rmcr::magnetics::UniformField;

use rmcr::models::{Equilibrium, ModelKind};
use rmcr::robot::Robot;
use rmcr::scenario::design::{self, Metric};
use rmcr::scenario::{Scenario, Simulation, simulate};
use rmcr::{Error, Result};

pub use rmcr::models::{FollowEvent, Follower, FollowerState, Setpoint, Step};

/// The model called `name` (`pcc`, `rod`).
pub fn model_kind(name: &str) -> Result<ModelKind> {
    ModelKind::from_name(name)
}

/// The equilibrium reached by ramping the uniform field (`field_mt` at `field_deg`) up from
/// zero on the straight robot with its own psi values: `rmcr solve`. An equilibrium whose
/// solver did not meet its tolerance is an error here (the CLI prints it marked "NOT
/// converged"): Python gets no unconverged state presented as an answer.
pub fn solve(robot: &Robot, kind: ModelKind, field_mt: f64, field_deg: f64) -> Result<Equilibrium> {
    Ok(ramped(robot, kind, field_mt, field_deg)?.3)
}

/// [`solve`] with the sensitivities of the equilibrium, as `rmcr solve --sensitivities`
/// computes them (the one ramp's state), as the CLI's JSON object.
pub fn solve_with_sensitivities(
    robot: &Robot,
    kind: ModelKind,
    field_mt: f64,
    field_deg: f64,
) -> Result<(Equilibrium, serde_json::Value)> {
    let (model, controls, state, eq) = ramped(robot, kind, field_mt, field_deg)?;
    let s = rmcr::sensitivity::Sensitivities::all(&model, &state, &controls)?;
    let json = rmcr::sensitivity::json::to_json(&s, &eq);
    Ok((eq, json))
}

/// The model, controls, state and converged report of [`solve`] (what `rmcr solve` does:
/// the default model options, the one ramp from straight).
fn ramped(
    robot: &Robot,
    kind: ModelKind,
    field_mt: f64,
    field_deg: f64,
) -> Result<(rmcr::models::Model, rmcr::models::Controls, rmcr::models::ModelState, Equilibrium)> {
    check_field(field_mt, field_deg)?;
    let field = UniformField::from_mt_deg(field_mt, field_deg);
    let model = rmcr::models::Model::new(kind, robot, &rmcr::models::ModelOptions::default())?;
    let controls = rmcr::models::Controls::new(robot).field(field.b);
    let (state, events) = rmcr::models::ramp_from_straight(&model, &controls)?;
    let mut eq = rmcr::models::PathModel::report(&model, &state, &controls)?;
    eq.events = events;
    if !eq.converged {
        return Err(Error::NoConvergence {
            solver: kind.name(),
            residual: eq.residual,
            iterations: eq.iterations,
            detail: format!("the equilibrium at {field_mt} mT, {field_deg}° did not meet the solver's tolerance"),
        });
    }
    Ok((model, controls, state, eq))
}

/// The field arguments' bounds, as `rmcr solve` checks its flags.
pub fn check_field(field_mt: f64, field_deg: f64) -> Result<()> {
    let max_mt = rmcr::magnetics::MAX_FIELD_T * 1e3;
    // Compared in tesla, as the models check it (1e5 mT is 100.00000000000001 T).
    if !(field_mt.is_finite() && field_mt >= 0.0 && field_mt * rmcr::units::MT <= rmcr::magnetics::MAX_FIELD_T) {
        return Err(Error::out_of_range(
            "field_mt",
            field_mt,
            format!("between 0 and {max_mt} mT (reverse the field with field_deg)"),
        ));
    }
    if !field_deg.is_finite() {
        return Err(Error::out_of_range("field_deg", field_deg, "a finite angle in degrees"));
    }
    Ok(())
}

/// `robot` with module `name`'s body-frame psi set, degrees.
pub fn set_psi_deg(robot: &mut Robot, name: &str, deg: f64) -> Result<()> {
    if !deg.is_finite() {
        return Err(Error::out_of_range(format!("psi of {name} (deg)"), deg, "a finite angle"));
    }
    robot.set_psi(name, deg.to_radians())
}

/// A scenario from its built-in name or file path.
pub fn load_scenario(name_or_path: &str) -> Result<Scenario> {
    rmcr::scenario::file::load(name_or_path)
}

/// A scenario from TOML text; `file` names it in errors, `dir` resolves relative robot paths.
pub fn scenario_from_toml(text: &str, file: &str, dir: Option<&std::path::Path>) -> Result<Scenario> {
    rmcr::scenario::file::from_toml_str(text, file, dir)
}

/// Names of the built-in scenarios.
pub fn builtin_scenarios() -> &'static [&'static str] {
    Scenario::BUILTINS
}

/// Follows `scenario` with model `kind` (None: the scenario's own): `rmcr simulate`.
pub fn run_scenario(scenario: &Scenario, kind: Option<ModelKind>) -> Result<Simulation> {
    simulate::run(scenario, kind.unwrap_or(scenario.model))
}

/// A stateful follower of `robot` under model `kind`, with the options scenarios use.
pub fn follower(robot: &Robot, kind: ModelKind) -> Result<Follower> {
    let model = rmcr::models::Model::new(kind, robot, &rmcr::models::ModelOptions::default())?;
    Follower::new(model)
}

/// A follower's saved state as text (JSON), for pickling.
pub fn state_to_text(state: &FollowerState) -> Result<String> {
    serde_json::to_string(state)
        .map_err(|e| Error::Invalid { message: format!("this follower state cannot be written out: {e}") })
}

/// A follower's saved state from [`state_to_text`]'s text.
pub fn state_from_text(text: &str) -> Result<FollowerState> {
    serde_json::from_str(text).map_err(|e| Error::Invalid { message: format!("not a pickled follower state: {e}") })
}

/// The metric called `name` (see `rmcr::scenario::design`).
pub fn metric(name: &str) -> Result<Metric> {
    Metric::parse(name)
}

/// Checks a sweep's parameters against `base` and its metrics against `scenario`.
pub fn check_sweep(scenario: &Scenario, base: &Robot, params: &[String], metrics: &[Metric]) -> Result<()> {
    for p in params {
        base.param(p)?;
    }
    for m in metrics {
        m.check(scenario)?;
    }
    Ok(())
}

/// One design: `base` with `params` set to `values`, `scenario` run on it, the metrics read.
pub fn evaluate(
    scenario: &Scenario,
    base: &Robot,
    kind: ModelKind,
    params: &[String],
    values: &[f64],
    metrics: &[Metric],
) -> Result<Vec<f64>> {
    design::evaluate(scenario, base, kind, params, values, metrics)
}
