//! The native half of `rmcr.sweep`: checking a design sweep, and evaluating a chunk of its
//! designs with the GIL released. The grid, the executor and the results' shapes are the
//! Python half's (`rmcr/_sweep.py`).

use crate::api;
use crate::errors::IntoPy;
use crate::robot::Robot;
use crate::simulation::Scenario;
use pyo3::prelude::*;
use rayon::prelude::*;

/// One design's answer: its metric values, or the message of the error that stopped it.
type Answer = (Option<Vec<f64>>, Option<String>);

/// Checks the parameters against `robot` and the metrics against `scenario`; returns
/// whether each metric is a yes/no answer.
#[pyfunction]
pub fn _sweep_check(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    model: &str,
    params: Vec<String>,
    metrics: Vec<String>,
) -> PyResult<Vec<bool>> {
    let scenario = Scenario::from_arg(py, scenario)?;
    let robot = Robot::from_arg(py, robot)?;
    api::model_kind(model).py_err(py)?;
    let metrics = metrics.iter().map(|m| api::metric(m)).collect::<rmcr::Result<Vec<_>>>().py_err(py)?;
    api::check_sweep(&scenario.inner, &robot.inner, &params, &metrics).py_err(py)?;
    Ok(metrics.iter().map(|m| m.is_bool()).collect())
}

/// Metric values of every design in `designs` (rows of parameter values, file units), or
/// the message of the error that stopped that design (`(values, None)` or `(None, message)`). Designs are independent: the answer
/// does not depend on `threads` (1: one by one on this thread; None: every core).
#[pyfunction]
#[pyo3(signature = (scenario, robot, model, params, designs, metrics, threads = Some(1)))]
#[allow(clippy::too_many_arguments)]
pub fn _sweep_evaluate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    robot: &Bound<'_, PyAny>,
    model: &str,
    params: Vec<String>,
    designs: Vec<Vec<f64>>,
    metrics: Vec<String>,
    threads: Option<usize>,
) -> PyResult<Vec<Answer>> {
    let scenario = Scenario::from_arg(py, scenario)?;
    let robot = Robot::from_arg(py, robot)?;
    let kind = api::model_kind(model).py_err(py)?;
    let metrics = metrics.iter().map(|m| api::metric(m)).collect::<rmcr::Result<Vec<_>>>().py_err(py)?;
    if let Some((k, d)) = designs.iter().enumerate().find(|(_, d)| d.len() != params.len()) {
        return Err(crate::errors::argument(
            py,
            "designs",
            format!("design {k} has {} values for {} parameters", d.len(), params.len()),
        ));
    }
    let one = |d: &Vec<f64>| match api::evaluate(&scenario.inner, &robot.inner, kind, &params, d, &metrics) {
        Ok(v) => (Some(v), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let run = || -> Vec<Answer> {
        match threads {
            Some(1) => designs.iter().map(one).collect(),
            _ => designs.par_iter().map(one).collect(),
        }
    };
    Ok(py.detach(|| match threads {
        Some(t) if t > 1 => match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
            Ok(pool) => pool.install(run),
            Err(_) => run(),
        },
        _ => run(),
    }))
}
