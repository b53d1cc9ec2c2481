//! `rmcr.Equilibrium` (one equilibrium, as `rmcr solve --json` reports it) and
//! `rmcr.solve`.

use crate::api::{self, FollowEvent};
use crate::errors::{self, IntoPy};
use crate::robot::{Robot, pairs};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use rmcr::models::Equilibrium as Lib;

/// One equilibrium of a robot. Lengths in mm, angles in degrees (CCW from +x), forces in
/// mN, energies in mJ. `to_dict()` is the JSON object `rmcr solve --json` prints.
#[pyclass(module = "rmcr", frozen)]
pub struct Equilibrium {
    pub(crate) inner: Lib,
    /// For a follower's move: the events met on the way (with the control and its value)
    /// and the tip position after every increment; None for `solve`.
    pub(crate) step: Option<(Vec<FollowEvent>, Vec<[f64; 2]>, usize)>,
    /// `solve(..., sensitivities=True)`: the `sensitivities` object of `rmcr solve --json
    /// --sensitivities`.
    pub(crate) sensitivities: Option<serde_json::Value>,
}

impl Equilibrium {
    pub(crate) fn new(inner: Lib) -> Equilibrium {
        Equilibrium { inner, step: None, sensitivities: None }
    }
}

/// A serde value as Python objects (through `json.loads`, so exactly the CLI's JSON).
pub(crate) fn to_python<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("JSON conversion: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Points `[[x, y], ...]` as an (N, 2) float64 array.
pub(crate) fn points<'py>(py: Python<'py>, pts: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flatten().copied().collect();
    let a = PyArray1::from_vec(py, flat);
    // A fresh contiguous vector of 2N values always reshapes to (N, 2).
    a.reshape([pts.len(), 2]).unwrap_or_else(|_| PyArray2::zeros(py, [pts.len(), 2], false))
}

#[pymethods]
impl Equilibrium {
    /// Model name (`pcc`, `rod`).
    #[getter]
    fn model(&self) -> &str {
        &self.inner.model
    }

    /// Whether the solver met its tolerance.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// Whether the equilibrium is stable (a local energy minimum).
    #[getter]
    fn stable(&self) -> bool {
        self.inner.stable
    }

    /// Newton iterations of the last solve.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Final residual (the model's stated norm).
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }

    /// Smallest eigenvalue of the reduced Hessian, N·mm/rad² (None when not computed).
    #[getter]
    fn min_eigenvalue(&self) -> Option<f64> {
        self.inner.min_eigenvalue
    }

    /// Tip position (x, y), mm, shape (2,).
    #[getter]
    fn tip_position_mm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.tip.position_mm)
    }

    /// Tip tangent angle, degrees CCW from +x (unwrapped along a follower's path).
    #[getter]
    fn tip_angle_deg(&self) -> f64 {
        self.inner.tip.angle_deg
    }

    /// Centreline points base to tip, mm, shape (N, 2), float64.
    #[getter]
    fn centerline_mm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points(py, &self.inner.centerline_mm)
    }

    /// Modules base to tip: dicts `name`, `center_mm`, `axis_angle_deg`, `moment_angle_deg`.
    #[getter]
    fn modules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.modules)
    }

    /// Segments base to tip: dicts `name`, `curvature_per_mm`.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.segments)
    }

    /// Active contacts (rod model): dicts `a`, `b`, `gap_mm`, `normal_force_mn`.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.contacts)
    }

    /// Energy split in mJ (`elastic`, `field`, `interaction`, `gravity`, `loads`, `contact`;
    /// rod model), or None.
    #[getter]
    fn energy_mj<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.energy_mj)
    }

    /// Events met on the way (snap, attach, detach), as dicts. From `solve`: along the load
    /// ramp (`at` ∈ [0, 1]). From a follower: with `control`, `value` and `unit` of the
    /// control that was moving.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.step {
            Some((events, _, _)) => to_python(py, events),
            None => to_python(py, &self.inner.events),
        }
    }

    /// A follower's move: tip position after every increment, mm, shape (n, 2); None
    /// from `solve`.
    #[getter]
    fn trace_mm<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.step.as_ref().map(|(_, t, _)| points(py, t))
    }

    /// A follower's move: the number of increments followed; None from `solve`.
    #[getter]
    fn increments(&self) -> Option<usize> {
        self.step.as_ref().map(|(_, _, n)| *n)
    }

    /// With `solve(..., sensitivities=True)`: the derivatives of the tip, the module poses
    /// and the contact forces by every control and parameter, in file units with the units
    /// in the key names, and the conditioning (docs/json.md, "sensitivities"); else None.
    #[getter]
    fn sensitivities<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.sensitivities.as_ref().map(|v| to_python(py, v)).transpose()
    }

    /// The JSON object `rmcr solve --json` prints (with `--sensitivities` when the solve
    /// asked for them), as Python dicts and lists.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.sensitivities {
            None => to_python(py, &self.inner),
            Some(s) => {
                let mut v = serde_json::to_value(&self.inner)
                    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("JSON conversion: {e}")))?;
                if let serde_json::Value::Object(o) = &mut v {
                    o.insert("sensitivities".into(), s.clone());
                }
                to_python(py, &v)
            }
        }
    }

    fn __repr__(&self) -> String {
        let e = &self.inner;
        format!(
            "Equilibrium(model={:?}, tip=({:.3}, {:.3}) mm at {:.3}°, converged={}, stable={})",
            e.model, e.tip.position_mm[0], e.tip.position_mm[1], e.tip.angle_deg, e.converged, e.stable
        )
    }
}

/// The equilibrium of `robot` in a uniform field of `field_mt` mT at `field_deg` degrees
/// (CCW from +x), reached by ramping the field up from zero on the straight robot, as
/// `rmcr solve` does. `psi` sets the body-frame psi (degrees) of reprogrammable modules
/// first, `{"MRM-1": -90}`; `model` is `"rod"` (discretised rod with interaction and
/// contact) or `"pcc"` (the paper's model). The GIL is released while solving. Raises
/// `rmcr.SolveError` when the solver does not meet its tolerance.
#[pyfunction]
#[pyo3(signature = (robot, field_mt = 4.0, field_deg = 90.0, psi = None, model = "rod", sensitivities = false))]
pub fn solve(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    field_mt: f64,
    field_deg: f64,
    psi: Option<&Bound<'_, PyAny>>,
    model: &str,
    sensitivities: bool,
) -> PyResult<Equilibrium> {
    let kind = api::model_kind(model).py_err(py)?;
    let mut robot = Robot::from_arg(py, robot)?.inner;
    if let Some(psi) = psi {
        for (name, deg) in pairs(py, "psi", Some(psi), None)? {
            api::set_psi_deg(&mut robot, &name, deg).py_err(py)?;
        }
    }
    if sensitivities {
        let (eq, s) = py.detach(|| api::solve_with_sensitivities(&robot, kind, field_mt, field_deg)).py_err(py)?;
        return Ok(Equilibrium { inner: eq, step: None, sensitivities: Some(s) });
    }
    let eq = py.detach(|| api::solve(&robot, kind, field_mt, field_deg)).py_err(py)?;
    Ok(Equilibrium::new(eq))
}

/// Seconds per solve of `repeat` solves timed inside Rust (the GIL released), for
/// measuring `solve`'s per-call overhead from Python (`examples/python/speed.py`).
#[pyfunction]
#[pyo3(signature = (robot, field_mt = 4.0, field_deg = 90.0, model = "pcc", repeat = 100))]
pub fn _rust_solve_seconds(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    field_mt: f64,
    field_deg: f64,
    model: &str,
    repeat: usize,
) -> PyResult<f64> {
    let kind = api::model_kind(model).py_err(py)?;
    let robot = Robot::from_arg(py, robot)?.inner;
    if repeat == 0 {
        return Err(errors::argument(py, "repeat", "expected at least 1"));
    }
    py.detach(|| {
        let t = std::time::Instant::now();
        for _ in 0..repeat {
            std::hint::black_box(api::solve(&robot, kind, field_mt, field_deg)?);
        }
        Ok(t.elapsed().as_secs_f64() / repeat as f64)
    })
    .py_err(py)
}
