//! `rmcr.Follower`: a robot's equilibrium followed along the controls it is given, from its
//! present state (path-dependent, like the physical robot).

use crate::api::{self, FollowerState as Saved, Setpoint};
use crate::equilibrium::Equilibrium;
use crate::errors::{self, IntoPy};
use crate::robot::{Robot, pairs};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rmcr::models::PathModel;
use rmcr::units::MT;
use std::sync::Mutex;

/// A saved state of a follower (`Follower.state`), to restore later on the same follower
/// or another of the same robot and model. It pickles (as text holding the equilibrium, the
/// controls and the model's state; the rod's warm-start caches are not kept, so a rod
/// follower restored from a pickle solves the first point of its next move again).
#[pyclass(module = "rmcr", frozen)]
pub struct FollowerState {
    saved: Saved,
    model: &'static str,
}

#[pymethods]
impl FollowerState {
    fn __repr__(&self) -> String {
        format!("FollowerState(model={:?})", self.model)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let text = api::state_to_text(&me.saved).py_err(py)?;
        let args = (me.model, text).into_pyobject(py)?;
        Ok((slf.get_type().getattr("_rebuild")?, args))
    }

    /// Rebuilds a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _rebuild(py: Python<'_>, model: &str, text: &str) -> PyResult<FollowerState> {
        let kind = api::model_kind(model).py_err(py)?;
        let saved = api::state_from_text(text).py_err(py)?;
        Ok(FollowerState { saved, model: kind.name() })
    }
}

/// A stateful follower: `f = rmcr.Follower(robot, model="rod")` starts at the straight
/// robot with no field; `f.ramp_to(field_mt=4.0, field_deg=90.0)` ramps the field up from
/// zero (a scenario's first frame); `f.set(field_deg=..., psi={...})` moves every given
/// control linearly from its present value, in increments of at most 1° (0.1 mT for the
/// magnitude), following the equilibrium from the present state, exactly as a scenario
/// step does, and returns the equilibrium reached with the events met (`.events`). On an
/// error the follower stays where it was.
#[pyclass(module = "rmcr")]
pub struct Follower {
    inner: Mutex<api::Follower>,
    model: &'static str,
}

impl Follower {
    fn lock(&self, py: Python<'_>) -> PyResult<std::sync::MutexGuard<'_, api::Follower>> {
        self.inner.lock().map_err(|_| errors::argument(py, "follower", "a previous call panicked; make a new Follower"))
    }

    /// The present setpoint with the arguments given applied (psi checked by module name).
    fn target(
        &self,
        py: Python<'_>,
        f: &api::Follower,
        field_mt: Option<f64>,
        field_deg: Option<f64>,
        psi: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Setpoint> {
        let now = f.setpoint();
        let mt = field_mt.unwrap_or(now.magnitude / MT);
        let deg = field_deg.unwrap_or(now.angle.to_degrees());
        api::check_field(mt, deg).py_err(py)?;
        let mut to = now.clone();
        if field_mt.is_some() {
            to.magnitude = mt * MT;
        }
        if field_deg.is_some() {
            to.angle = deg.to_radians();
        }
        if let Some(psi) = psi {
            let mut named = f.controls().clone();
            named.psi.clone_from(&to.psi);
            for (name, v) in pairs(py, "psi", Some(psi), None)? {
                named = named.psi_deg(&name, v).py_err(py)?;
            }
            to.psi = named.psi;
        }
        Ok(to)
    }
}

/// A move's result: the full report reached, with the move's events and tip trace.
fn step_result(py: Python<'_>, f: &api::Follower, step: api::Step) -> PyResult<Equilibrium> {
    let inner = f.report().py_err(py)?;
    let trace = step.tips.iter().map(|t| t.position_mm).collect();
    Ok(Equilibrium { inner, step: Some((step.events, trace, step.tips.len())), sensitivities: None })
}

#[pymethods]
impl Follower {
    /// A follower of `robot` (an `rmcr.Robot`, built-in name or file path) under `model`
    /// (`"rod"` or `"pcc"`, with the options scenarios use), at the straight robot, no field.
    #[new]
    #[pyo3(signature = (robot, model = "rod"))]
    fn new(py: Python<'_>, robot: &Bound<'_, PyAny>, model: &str) -> PyResult<Follower> {
        let kind = api::model_kind(model).py_err(py)?;
        let robot = Robot::from_arg(py, robot)?.inner;
        let f = api::follower(&robot, kind).py_err(py)?;
        Ok(Follower { inner: Mutex::new(f), model: kind.name() })
    }

    /// Starts again from the straight robot and ramps the field magnitude up from zero to
    /// `field_mt` (mT) at `field_deg` (degrees; None: the present direction), psi
    /// (`{"MRM-1": -90}`, degrees) set first. A scenario's first frame.
    #[pyo3(signature = (field_mt = 4.0, field_deg = None, psi = None))]
    fn ramp_to(
        &self,
        py: Python<'_>,
        field_mt: f64,
        field_deg: Option<f64>,
        psi: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Equilibrium> {
        let mut guard = self.lock(py)?;
        let f = &mut *guard;
        let to = self.target(py, f, Some(field_mt), field_deg, psi)?;
        let step = py.detach(|| f.ramp_to_setpoint(&to)).py_err(py)?;
        step_result(py, f, step)
    }

    /// Moves the given controls (field magnitude in mT, direction in degrees, psi of
    /// reprogrammable modules in degrees; the others stay) linearly from their present
    /// values, following the equilibrium from the present state. Returns the equilibrium
    /// reached; its `events` are the snaps, attaches and detaches met on the way, with the
    /// control and its value there, and `trace_mm` the tip after every increment.
    #[pyo3(signature = (field_mt = None, field_deg = None, psi = None))]
    fn set(
        &self,
        py: Python<'_>,
        field_mt: Option<f64>,
        field_deg: Option<f64>,
        psi: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Equilibrium> {
        let mut guard = self.lock(py)?;
        let f = &mut *guard;
        let to = self.target(py, f, field_mt, field_deg, psi)?;
        let step = py.detach(|| f.follow_to(&to, &mut |_| {})).py_err(py)?;
        step_result(py, f, step)
    }

    /// The present equilibrium (full report).
    #[getter]
    fn equilibrium(&self, py: Python<'_>) -> PyResult<Equilibrium> {
        Ok(Equilibrium::new(self.lock(py)?.report().py_err(py)?))
    }

    /// The model followed (`rod`, `pcc`).
    #[getter]
    fn model(&self) -> &'static str {
        self.model
    }

    /// Present field magnitude, mT.
    #[getter]
    fn field_mt(&self, py: Python<'_>) -> PyResult<f64> {
        Ok(self.lock(py)?.setpoint().magnitude / MT)
    }

    /// Present field direction, degrees (unwrapped: 450 is a full CCW turn from 90).
    #[getter]
    fn field_deg(&self, py: Python<'_>) -> PyResult<f64> {
        Ok(self.lock(py)?.setpoint().angle.to_degrees())
    }

    /// Present body-frame psi of every module, `{name: degrees}`.
    #[getter]
    fn psi_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.lock(py)?;
        let d = PyDict::new(py);
        for (m, p) in f.model().robot().modules().zip(&f.setpoint().psi) {
            d.set_item(&m.name, p.to_degrees())?;
        }
        Ok(d)
    }

    /// A copy of the present state (equilibrium and controls); assign it back
    /// (`f.state = saved`) to return there.
    #[getter]
    fn get_state(&self, py: Python<'_>) -> PyResult<FollowerState> {
        Ok(FollowerState { saved: self.lock(py)?.state(), model: self.model })
    }

    #[setter]
    fn set_state(&self, py: Python<'_>, state: &Bound<'_, FollowerState>) -> PyResult<()> {
        let s = state.get();
        if s.model != self.model {
            return Err(errors::argument(
                py,
                "state",
                format!("a state of the {} model cannot be restored into a {} follower", s.model, self.model),
            ));
        }
        self.lock(py)?.restore(s.saved.clone()).py_err(py)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = self.lock(py)?;
        let c = f.setpoint();
        Ok(format!(
            "Follower({:?}, model={}, field {:.4} mT at {:.4}°)",
            f.model().robot().name,
            self.model,
            c.magnitude / MT,
            c.angle.to_degrees()
        ))
    }
}
