//! `rmcr.Scenario`, `rmcr.simulate` and `rmcr.Simulation` (per-frame numpy arrays).

use crate::api;
use crate::equilibrium::{points, to_python};
use crate::errors::{self, IntoPy};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rmcr::scenario::{Scenario as Lib, Simulation as LibSim};
use std::path::{Path, PathBuf};

/// Where a scenario came from (so that it pickles to workers that lack the file).
#[derive(Debug, Clone, PartialEq)]
enum Origin {
    Builtin(String),
    /// File text, the name errors report it under, and the folder relative robot paths
    /// are resolved against.
    Toml {
        text: String,
        file: String,
        dir: Option<PathBuf>,
    },
}

/// A scenario: a robot, an initial field and named steps (reprogram a module's psi, turn or
/// scale the field, heat...), validated. Built from a built-in name (`paper-sequence`), a
/// file, or TOML text.
#[pyclass(module = "rmcr", frozen)]
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub(crate) inner: Lib,
    origin: Origin,
}

impl Scenario {
    fn rebuild(origin: Origin) -> rmcr::Result<Scenario> {
        let inner = match &origin {
            Origin::Builtin(name) => api::load_scenario(name)?,
            Origin::Toml { text, file, dir } => api::scenario_from_toml(text, file, dir.as_deref())?,
        };
        Ok(Scenario { inner, origin })
    }

    fn from_path(path: &Path) -> rmcr::Result<Scenario> {
        let text = rmcr::input::read_text(path)?;
        Scenario::rebuild(Origin::Toml {
            text,
            file: path.display().to_string(),
            dir: path.parent().map(Path::to_path_buf),
        })
    }

    /// A scenario argument: an `rmcr.Scenario`, a built-in name, a file path, or TOML text
    /// (a string with a newline or a `=`).
    pub(crate) fn from_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        if let Ok(s) = arg.cast::<Scenario>() {
            return Ok(s.get().clone());
        }
        if let Ok(s) = arg.extract::<String>() {
            if api::builtin_scenarios().contains(&s.as_str()) {
                return Scenario::rebuild(Origin::Builtin(s)).py_err(py);
            }
            if s.contains('\n') || s.contains('=') {
                return Scenario::rebuild(Origin::Toml { text: s, file: "<string>".into(), dir: None }).py_err(py);
            }
            if !Path::new(&s).exists() {
                // The library's error: neither a built-in name nor an existing file.
                api::load_scenario(&s).py_err(py)?;
            }
            return Scenario::from_path(Path::new(&s)).py_err(py);
        }
        if let Ok(p) = arg.extract::<PathBuf>() {
            return Scenario::from_path(&p).py_err(py);
        }
        Err(errors::argument(
            py,
            "scenario",
            "expected an rmcr.Scenario, a built-in scenario name, a scenario file path or TOML text",
        ))
    }
}

#[pymethods]
impl Scenario {
    /// A built-in scenario (`paper-sequence`: the paper's Fig. 9; see `Scenario.builtins`).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Scenario> {
        Scenario::rebuild(Origin::Builtin(name.into())).py_err(py)
    }

    /// A scenario argument as the functions take it: an `rmcr.Scenario`, a built-in
    /// name, a file path or TOML text.
    #[staticmethod]
    fn _load(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        Scenario::from_arg(py, scenario)
    }

    /// Names of the built-in scenarios.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        api::builtin_scenarios().to_vec()
    }

    /// Reads a scenario file (TOML, the format of `rmcr simulate`); relative robot paths
    /// are taken from the file's folder.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
        Scenario::from_path(&path).py_err(py)
    }

    /// Parses scenario-file text; `file` names it in errors, `dir` is the folder relative
    /// robot paths are resolved against (None: built-in robot names only).
    #[staticmethod]
    #[pyo3(signature = (text, file = "<string>", dir = None))]
    fn from_toml(py: Python<'_>, text: &str, file: &str, dir: Option<PathBuf>) -> PyResult<Scenario> {
        Scenario::rebuild(Origin::Toml { text: text.into(), file: file.into(), dir }).py_err(py)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The model the scenario asks for (`pcc`, `rod`).
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }

    /// Step names, in order.
    #[getter]
    fn step_names(&self) -> Vec<String> {
        self.inner.steps.iter().map(|s| s.name.clone()).collect()
    }

    /// The scenario's robot (with its initial psi values), as an `rmcr.Robot`.
    #[getter]
    fn robot(&self) -> crate::robot::Robot {
        crate::robot::Robot::of_scenario(self)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, robot {:?}, model {}, {} steps)",
            self.inner.name,
            self.inner.robot.name,
            self.inner.model.name(),
            self.inner.steps.len()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let args = match &slf.get().origin {
            Origin::Builtin(n) => ("builtin", n.clone(), String::new(), None::<PathBuf>).into_pyobject(py)?,
            Origin::Toml { text, file, dir } => ("toml", text.clone(), file.clone(), dir.clone()).into_pyobject(py)?,
        };
        Ok((slf.get_type().getattr("_rebuild")?, args))
    }

    /// Rebuilds a pickled scenario (see `__reduce__`).
    #[staticmethod]
    fn _rebuild(py: Python<'_>, kind: &str, a: String, b: String, dir: Option<PathBuf>) -> PyResult<Scenario> {
        let origin = if kind == "builtin" { Origin::Builtin(a) } else { Origin::Toml { text: a, file: b, dir } };
        Scenario::rebuild(origin).py_err(py)
    }
}

/// A simulated scenario: one frame per quasi-static increment. Per-frame quantities are
/// numpy arrays of length F (frames); `to_dict()` is the JSON `rmcr simulate --json`
/// prints.
#[pyclass(module = "rmcr", frozen)]
pub struct Simulation {
    inner: LibSim,
}

#[pymethods]
impl Simulation {
    /// Number of frames F.
    #[getter]
    fn frames(&self) -> usize {
        self.inner.frames.len()
    }

    /// Step name of every frame (`start` for frame 0), length F.
    #[getter]
    fn step(&self) -> Vec<String> {
        self.inner.frames.iter().map(|f| f.step.clone()).collect()
    }

    /// Time, s, shape (F,) (advanced by heat steps only).
    #[getter]
    fn t_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.t_s))
    }

    /// Field magnitude, mT, shape (F,).
    #[getter]
    fn field_mt<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.field_mt))
    }

    /// Field direction, degrees CCW from +x (as ramped, unwrapped), shape (F,).
    #[getter]
    fn field_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.field_deg))
    }

    /// Tip angle, degrees (unwrapped along the path), shape (F,).
    #[getter]
    fn tip_angle_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.tip.angle_deg))
    }

    /// Tip position, mm, shape (F, 2).
    #[getter]
    fn tip_position_mm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let tips: Vec<[f64; 2]> = self.inner.frames.iter().map(|f| f.tip.position_mm).collect();
        points(py, &tips)
    }

    /// Module names, base to tip (the columns of `psi_deg`).
    #[getter]
    fn module_names(&self) -> Vec<String> {
        self.inner.frames.first().map(|f| f.modules.iter().map(|m| m.name.clone()).collect()).unwrap_or_default()
    }

    /// Body-frame psi of every module, degrees, shape (F, modules).
    #[getter]
    fn psi_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cols = self.inner.frames.first().map_or(0, |f| f.modules.len());
        let flat: Vec<f64> = self.inner.frames.iter().flat_map(|f| f.modules.iter().map(|m| m.psi_deg)).collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.frames.len(), cols])
    }

    /// Whether any two modules touch, per frame, shape (F,) bool.
    #[getter]
    fn in_contact<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.in_contact))
    }

    /// Whether each frame's solve converged and was stable, shape (F,) bool.
    #[getter]
    fn converged_stable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.inner.frames.iter().map(|f| f.converged && f.stable))
    }

    /// The centreline of frame `frame` (negative: from the end), mm, shape (N, 2).
    fn centerline_mm<'py>(&self, py: Python<'py>, frame: isize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.frames.len() as isize;
        let k = if frame < 0 { frame + n } else { frame };
        if !(0..n).contains(&k) {
            return Err(errors::argument(py, "frame", format!("{frame} is not a frame of this simulation (0..{n})")));
        }
        Ok(points(py, &self.inner.frames[k as usize].centerline_mm))
    }

    /// Every frame's centreline (mm), a list of F arrays of shape (N, 2).
    fn centerlines_mm<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner.frames.iter().map(|f| points(py, &f.centerline_mm)).collect()
    }

    /// The last frame of every step (after frame 0), as frame indices.
    #[getter]
    fn step_ends<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(
            py,
            std::iter::once(0).chain(self.inner.steps.iter().map(|s| s.last_frame)).map(|k| k as i64),
        )
    }

    /// Events (snap, attach, detach), as dicts: `kind`, `step`, `control`, `value`, `unit`,
    /// `frame`, `tip_before`, `tip_after`, for attach/detach `modules` and
    /// `module_distance_mm`, and for a snap along one control the `fold` it fell from
    /// (`value` of the control, `tip_angle_deg`; docs/json.md).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.events)
    }

    /// Steps and their frame ranges, as dicts.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.steps)
    }

    /// The summary (tip angle range, spreads, smallest module gap...), as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.summary)
    }

    /// The JSON object `rmcr simulate --json` prints, as Python dicts and lists.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner.summary;
        format!(
            "Simulation({:?} on {:?}, {} model, {} frames, {} events)",
            s.scenario, s.robot, s.model, s.frames, s.events
        )
    }
}

/// Follows `scenario` (an `rmcr.Scenario`, a built-in name, a file path or TOML text)
/// quasi-statically, as `rmcr simulate` does; `model` overrides the scenario's own
/// (`"pcc"`, `"rod"`). The GIL is released while simulating.
#[pyfunction]
#[pyo3(signature = (scenario, model = None))]
pub fn simulate(py: Python<'_>, scenario: &Bound<'_, PyAny>, model: Option<&str>) -> PyResult<Simulation> {
    let scenario = Scenario::from_arg(py, scenario)?;
    let kind = model.map(api::model_kind).transpose().py_err(py)?;
    let inner = py.detach(|| api::run_scenario(&scenario.inner, kind)).py_err(py)?;
    Ok(Simulation { inner })
}
