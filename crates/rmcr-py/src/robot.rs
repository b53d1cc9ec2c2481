//! `rmcr.Robot`: an immutable robot description, with the recipe it was made from so that
//! it pickles (to Dask workers, process pools) and rebuilds bit for bit.

use crate::errors::{self, IntoPy};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rmcr::robot::{self as lib, Part, file};
use rmcr::units::{GRAM, MM, MPA};
use std::path::PathBuf;

/// Where a robot's description came from.
#[derive(Debug, Clone, PartialEq)]
enum Origin {
    /// A built-in robot's name.
    Builtin(String),
    /// Robot-file text, and the name it is reported under in errors.
    Toml { text: String, file: String },
    /// The robot of a scenario.
    Scenario(Box<crate::simulation::Scenario>),
}

/// A robot description (immutable: `with_psi`/`with_params` return new robots).
///
/// Lengths are in mm, angles in degrees, moments in A·m² (file units); psi is the
/// body-frame magnetisation angle of a module (0: along the robot toward the tip).
#[pyclass(module = "rmcr", frozen, eq)]
#[derive(Debug, Clone)]
pub struct Robot {
    pub(crate) inner: lib::Robot,
    origin: Origin,
    /// Design parameters set since (`MRM-1.psi_deg`, `Segment-2.length_mm`), in order.
    edits: Vec<(String, f64)>,
}

/// Two robots are equal when their descriptions are, whatever they were made from.
impl PartialEq for Robot {
    fn eq(&self, other: &Robot) -> bool {
        self.inner == other.inner
    }
}

impl Robot {
    fn rebuild(origin: Origin, edits: Vec<(String, f64)>) -> rmcr::Result<Robot> {
        let mut inner = match &origin {
            Origin::Builtin(name) => lib::Robot::builtin(name)?,
            Origin::Toml { text, file } => file::from_toml_str(text, file)?,
            Origin::Scenario(s) => s.inner.robot.clone(),
        };
        for (name, value) in &edits {
            inner.set_param(name, *value)?;
        }
        Ok(Robot { inner, origin, edits })
    }

    /// The robot of `scenario` (pickles as that scenario's recipe).
    pub(crate) fn of_scenario(scenario: &crate::simulation::Scenario) -> Robot {
        Robot {
            inner: scenario.inner.robot.clone(),
            origin: Origin::Scenario(Box::new(scenario.clone())),
            edits: vec![],
        }
    }

    /// This robot with more design parameters set (see `rmcr::Robot::set_param`).
    pub(crate) fn with_edits(&self, edits: impl IntoIterator<Item = (String, f64)>) -> rmcr::Result<Robot> {
        let mut next = self.clone();
        for (name, value) in edits {
            next.inner.set_param(&name, value)?;
            next.edits.push((name, value));
        }
        Ok(next)
    }

    /// A robot argument: an `rmcr.Robot`, or a built-in name or robot-file path.
    pub(crate) fn from_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Robot> {
        if let Ok(r) = arg.cast::<Robot>() {
            return Ok(r.get().clone());
        }
        if let Ok(s) = arg.extract::<String>() {
            return load(&s).py_err(py);
        }
        if let Ok(p) = arg.extract::<PathBuf>() {
            return from_path(&p).py_err(py);
        }
        Err(errors::argument(py, "robot", "expected an rmcr.Robot, a built-in robot name or a robot file path"))
    }
}

fn load(name_or_path: &str) -> rmcr::Result<Robot> {
    if lib::Robot::BUILTINS.contains(&name_or_path) {
        return Robot::rebuild(Origin::Builtin(name_or_path.into()), vec![]);
    }
    // The library's own check (a built-in name or an existing file) and its error.
    if !std::path::Path::new(name_or_path).exists() {
        file::load(name_or_path)?;
    }
    from_path(std::path::Path::new(name_or_path))
}

fn from_path(path: &std::path::Path) -> rmcr::Result<Robot> {
    let text = rmcr::input::read_text(path)?;
    Robot::rebuild(Origin::Toml { text, file: path.display().to_string() }, vec![])
}

/// `{name: value}` from a mapping argument and keyword arguments (keywords last).
pub(crate) fn pairs(
    py: Python<'_>,
    what: &str,
    mapping: Option<&Bound<'_, PyAny>>,
    kw: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<(String, f64)>> {
    let mut out = Vec::new();
    let mut take = |items: Bound<'_, PyAny>| -> PyResult<()> {
        for item in items.try_iter()? {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            let k: String = k.extract().map_err(|_| errors::argument(py, what, "names must be strings"))?;
            let v: f64 = v.extract().map_err(|_| {
                errors::argument(py, &format!("{what}[{k:?}]"), format!("expected a number, got {}", type_name(&v)))
            })?;
            out.push((k, v));
        }
        Ok(())
    };
    if let Some(m) = mapping {
        let items = m
            .call_method0("items")
            .map_err(|_| errors::argument(py, what, "expected a mapping {name: value}, e.g. {\"MRM-1\": -90}"))?;
        take(items)?;
    }
    if let Some(kw) = kw {
        take(kw.call_method0("items")?)?;
    }
    Ok(out)
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

#[pymethods]
impl Robot {
    /// A built-in robot: `paper-rmcr` (the paper's Table I) or `paper-mcr` (fixed magnets).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Robot> {
        lib::Robot::builtin(name).py_err(py)?;
        Robot::rebuild(Origin::Builtin(name.into()), vec![]).py_err(py)
    }

    /// A robot argument as the functions take it: an `rmcr.Robot`, a built-in name or a
    /// robot-file path.
    #[staticmethod]
    fn _load(py: Python<'_>, robot: &Bound<'_, PyAny>) -> PyResult<Robot> {
        Robot::from_arg(py, robot)
    }

    /// Names of the built-in robots.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        lib::Robot::BUILTINS.to_vec()
    }

    /// Reads a robot file (TOML, the format of `rmcr check`); errors name the file, line and key.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Robot> {
        from_path(&path).py_err(py)
    }

    /// Parses robot-file text; `file` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, file = "<string>"))]
    fn from_toml(py: Python<'_>, text: &str, file: &str) -> PyResult<Robot> {
        Robot::rebuild(Origin::Toml { text: text.into(), file: file.into() }, vec![]).py_err(py)
    }

    /// A copy with the body-frame psi of reprogrammable modules set, degrees:
    /// `robot.with_psi({"MRM-1": -90})` or `robot.with_psi(**{"MRM-1": -90})`.
    #[pyo3(signature = (psi_deg = None, /, **kwargs))]
    fn with_psi(
        &self,
        py: Python<'_>,
        psi_deg: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Robot> {
        let psi = pairs(py, "psi", psi_deg, kwargs)?;
        let reprogrammable = self.reprogrammable();
        for (name, _) in &psi {
            // The library's own error for a name that is not a module or is fixed.
            if !reprogrammable.contains(name) {
                self.inner.clone().set_psi(name, 0.0).py_err(py)?;
            }
        }
        self.with_edits(psi.into_iter().map(|(n, v)| (format!("{n}.psi_deg"), v))).py_err(py)
    }

    /// A copy with design parameters set, file units: `{"Segment-2.length_mm": 30,
    /// "ecoflex-00-30.youngs_modulus_mpa": 0.08}` (`PART.KEY` or `MATERIAL.KEY`; see
    /// `param_names`).
    #[pyo3(signature = (params = None, /, **kwargs))]
    fn with_params(
        &self,
        py: Python<'_>,
        params: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Robot> {
        self.with_edits(pairs(py, "params", params, kwargs)?).py_err(py)
    }

    /// The value of one design parameter, file units (`robot.param("Segment-2.length_mm")`).
    fn param(&self, py: Python<'_>, name: &str) -> PyResult<f64> {
        self.inner.param(name).py_err(py)
    }

    /// Every design parameter's name, base to tip, then materials.
    #[getter]
    fn param_names(&self) -> Vec<String> {
        self.inner.param_names()
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Total length, mm.
    #[getter]
    fn length_mm(&self) -> f64 {
        self.inner.length() / MM
    }

    /// Part names, base to tip.
    #[getter]
    fn part_names(&self) -> Vec<String> {
        self.inner.parts.iter().map(|p| p.name().to_string()).collect()
    }

    /// Module names, base to tip.
    #[getter]
    fn module_names(&self) -> Vec<String> {
        self.inner.modules().map(|m| m.name.clone()).collect()
    }

    /// Segment names, base to tip.
    #[getter]
    fn segment_names(&self) -> Vec<String> {
        self.inner.segments().map(|s| s.name.clone()).collect()
    }

    /// Names of the modules whose magnet can turn (MRMs), base to tip.
    #[getter]
    fn reprogrammable(&self) -> Vec<String> {
        self.inner.modules().filter(|m| m.reprogrammable).map(|m| m.name.clone()).collect()
    }

    /// `{part: length in mm}`, base to tip.
    #[getter]
    fn lengths_mm<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.inner.parts {
            d.set_item(p.name(), p.length() / MM)?;
        }
        Ok(d)
    }

    /// `{module: magnetic moment |m| in A·m²}`, base to tip.
    #[getter]
    fn moments_a_m2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for m in self.inner.modules() {
            d.set_item(&m.name, m.magnet.moment)?;
        }
        Ok(d)
    }

    /// `{module: body-frame psi in degrees}`, base to tip.
    #[getter]
    fn psi_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for m in self.inner.modules() {
            d.set_item(&m.name, m.psi.to_degrees())?;
        }
        Ok(d)
    }

    /// Base position (x, y), mm.
    #[getter]
    fn base_position_mm(&self) -> (f64, f64) {
        (self.inner.base.position.x / MM, self.inner.base.position.y / MM)
    }

    /// Base tangent angle, degrees CCW from +x (90: the straight robot points along +y).
    #[getter]
    fn base_angle_deg(&self) -> f64 {
        self.inner.base.angle.to_degrees()
    }

    /// Every part as a dict in file units (`kind`, `name`, `length_mm`, ...), base to tip.
    #[getter]
    fn parts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for p in &self.inner.parts {
            let d = PyDict::new(py);
            d.set_item("name", p.name())?;
            d.set_item("length_mm", p.length() / MM)?;
            match p {
                Part::Segment(s) => {
                    d.set_item("kind", "segment")?;
                    d.set_item("outer_diameter_mm", s.outer_diameter / MM)?;
                    d.set_item("inner_diameter_mm", s.inner_diameter / MM)?;
                    d.set_item("material", &s.material.name)?;
                    d.set_item("youngs_modulus_mpa", s.material.youngs_modulus / MPA)?;
                    d.set_item("density_kg_m3", s.material.density)?;
                    d.set_item("bending_stiffness_n_mm2", s.bending_stiffness() / (MM * MM))?;
                }
                Part::Module(m) => {
                    d.set_item("kind", "module")?;
                    d.set_item("diameter_mm", m.diameter / MM)?;
                    d.set_item("mass_g", m.mass / GRAM)?;
                    d.set_item("reprogrammable", m.reprogrammable)?;
                    d.set_item("psi_deg", m.psi.to_degrees())?;
                    d.set_item("moment_a_m2", m.magnet.moment)?;
                }
            }
            list.append(d)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        let psi: Vec<String> = self.inner.modules().map(|m| format!("{}={:.6}°", m.name, m.psi.to_degrees())).collect();
        format!(
            "Robot({:?}, {} parts, {:.3} mm, psi: {})",
            self.inner.name,
            self.inner.parts.len(),
            self.inner.length() / MM,
            psi.join(", ")
        )
    }

    /// Pickles as its recipe (built-in name or file text, then the parameters set).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let (kind, a, b) = match &me.origin {
            Origin::Builtin(n) => ("builtin", n.clone(), String::new()),
            Origin::Toml { text, file } => ("toml", text.clone(), file.clone()),
            Origin::Scenario(s) => {
                let args = ((**s).clone(), me.edits.clone()).into_pyobject(py)?;
                return Ok((slf.get_type().getattr("_of_scenario")?, args));
            }
        };
        let rebuild = slf.get_type().getattr("_rebuild")?;
        let args = PyTuple::new(
            py,
            [
                kind.into_pyobject(py)?.into_any(),
                a.into_pyobject(py)?.into_any(),
                b.into_pyobject(py)?.into_any(),
                me.edits.clone().into_pyobject(py)?,
            ],
        )?;
        Ok((rebuild, args))
    }

    /// Rebuilds a pickled robot of a scenario (see `__reduce__`).
    #[staticmethod]
    fn _of_scenario(
        py: Python<'_>,
        scenario: &Bound<'_, crate::simulation::Scenario>,
        edits: Vec<(String, f64)>,
    ) -> PyResult<Robot> {
        Robot::rebuild(Origin::Scenario(Box::new(scenario.get().clone())), edits).py_err(py)
    }

    /// Rebuilds a pickled robot (see `__reduce__`).
    #[staticmethod]
    fn _rebuild(py: Python<'_>, kind: &str, a: String, b: String, edits: Vec<(String, f64)>) -> PyResult<Robot> {
        let origin = match kind {
            "builtin" => Origin::Builtin(a),
            _ => Origin::Toml { text: a, file: b },
        };
        Robot::rebuild(origin, edits).py_err(py)
    }
}
