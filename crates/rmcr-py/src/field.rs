//! `rmcr.Sources` (a set of field sources) and `rmcr.field` (B and ∇B at many points,
//! computed in parallel with the GIL released).

use crate::errors::{self, IntoPy};
use nalgebra::Vector3;
use numpy::{PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;
use rmcr::magnetics::{FieldSource, SourceSet};
use rmcr::units::{MM, MT};
use std::path::PathBuf;

/// Where a source set came from (for pickling), and the coil field set since.
#[derive(Debug, Clone, PartialEq)]
enum Origin {
    Builtin(String),
    Toml { text: String, file: String },
}

/// A set of magnetic field sources (coils, Helmholtz systems, ring and cylinder magnets,
/// dipoles, uniform fields) whose fields add up. Positions in mm, fields in mT.
#[pyclass(module = "rmcr", frozen)]
#[derive(Debug, Clone)]
pub struct Sources {
    pub(crate) inner: SourceSet,
    origin: Origin,
    /// Centre field the coil system was driven to, T (None: as described).
    coil_field: Option<[f64; 3]>,
}

impl Sources {
    fn rebuild(origin: Origin, coil_field: Option<[f64; 3]>) -> rmcr::Result<Sources> {
        let mut inner = match &origin {
            Origin::Builtin(name) => SourceSet::builtin(name)?,
            Origin::Toml { text, file } => SourceSet::from_toml_str(text, file)?,
        };
        if let Some(b) = coil_field {
            inner.set_coil_field(&Vector3::from(b))?;
        }
        Ok(Sources { inner, origin, coil_field })
    }

    fn load(name_or_path: &str) -> rmcr::Result<Sources> {
        if SourceSet::BUILTINS.contains(&name_or_path) {
            return Sources::rebuild(Origin::Builtin(name_or_path.into()), None);
        }
        if !std::path::Path::new(name_or_path).exists() {
            // The library's error: neither a built-in name nor an existing file.
            SourceSet::load(name_or_path)?;
        }
        Sources::from_path(std::path::Path::new(name_or_path))
    }

    fn from_path(path: &std::path::Path) -> rmcr::Result<Sources> {
        let text =
            std::fs::read_to_string(path).map_err(|source| rmcr::Error::Io { path: path.to_path_buf(), source })?;
        Sources::rebuild(Origin::Toml { text, file: path.display().to_string() }, None)
    }

    /// A sources argument: an `rmcr.Sources`, or a built-in name or sources-file path.
    pub(crate) fn from_arg(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Sources> {
        if let Ok(s) = arg.cast::<Sources>() {
            return Ok(s.get().clone());
        }
        if let Ok(s) = arg.extract::<String>() {
            return Sources::load(&s).py_err(py);
        }
        if let Ok(p) = arg.extract::<PathBuf>() {
            return Sources::from_path(&p).py_err(py);
        }
        Err(errors::argument(
            py,
            "sources",
            "expected an rmcr.Sources, a built-in source-set name or a sources file path",
        ))
    }
}

#[pymethods]
impl Sources {
    /// A built-in source set: `paper-hcs` (the paper's three-axis Helmholtz coil system,
    /// currents zero until `with_coil_field`).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Sources> {
        Sources::rebuild(Origin::Builtin(name.into()), None).py_err(py)
    }

    /// Reads a sources file (TOML, the format of `rmcr field --sources`).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Sources> {
        Sources::from_path(&path).py_err(py)
    }

    /// Parses sources-file text; `file` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, file = "<string>"))]
    fn from_toml(py: Python<'_>, text: &str, file: &str) -> PyResult<Sources> {
        Sources::rebuild(Origin::Toml { text: text.into(), file: file.into() }, None).py_err(py)
    }

    /// A copy whose three-axis coil system is driven to a centre field of `field_mt` mT,
    /// direction `field_deg` CCW from +x in the x–y plane, `elevation_deg` toward +z.
    /// Fails when the set has no (or several) coil systems or a coil's current limit is
    /// exceeded.
    #[pyo3(signature = (field_mt, field_deg = 90.0, elevation_deg = 0.0))]
    fn with_coil_field(&self, py: Python<'_>, field_mt: f64, field_deg: f64, elevation_deg: f64) -> PyResult<Sources> {
        for (key, v) in [("field_mt", field_mt), ("field_deg", field_deg), ("elevation_deg", elevation_deg)] {
            if !v.is_finite() {
                return Err(errors::argument(py, key, format!("{v} is not finite")));
            }
        }
        if field_mt < 0.0 {
            return Err(errors::argument(py, "field_mt", "expected a field ≥ 0 mT (reverse it with field_deg)"));
        }
        let (a, e) = (field_deg.to_radians(), elevation_deg.to_radians());
        let b = Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()) * field_mt * MT;
        Sources::rebuild(self.origin.clone(), Some(b.into())).py_err(py)
    }

    /// The set's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// One label per source (its `name` in the file, else `sources[N]`).
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels.clone()
    }

    /// One kind per source (`coil`, `loop`, `helmholtz`, `helmholtz-system`, `cylinder`,
    /// `dipole`, `uniform`).
    #[getter]
    fn kinds(&self) -> Vec<&'static str> {
        self.inner.sources.iter().map(|s| s.kind()).collect()
    }

    /// Coil currents of the set's coil system (x, y, z pair), A; None without one.
    #[getter]
    fn coil_currents_a(&self) -> Option<[f64; 3]> {
        self.inner.coil_system().ok().map(|c| c.currents())
    }

    fn __repr__(&self) -> String {
        format!("Sources({:?}, {} sources: {})", self.inner.name, self.inner.sources.len(), self.kinds().join(", "))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let (kind, a, b) = match &me.origin {
            Origin::Builtin(n) => ("builtin", n.clone(), String::new()),
            Origin::Toml { text, file } => ("toml", text.clone(), file.clone()),
        };
        let args = (kind, a, b, me.coil_field).into_pyobject(py)?;
        Ok((slf.get_type().getattr("_rebuild")?, args))
    }

    /// Rebuilds a pickled source set (see `__reduce__`).
    #[staticmethod]
    fn _rebuild(py: Python<'_>, kind: &str, a: String, b: String, coil_field: Option<[f64; 3]>) -> PyResult<Sources> {
        let origin = if kind == "builtin" { Origin::Builtin(a) } else { Origin::Toml { text: a, file: b } };
        Sources::rebuild(origin, coil_field).py_err(py)
    }
}

/// Points per parallel work item: large enough that scheduling costs nothing next to the
/// fields, small enough to balance two to dozens of cores.
const CHUNK: usize = 2048;

/// B and ∇B of `sources` at `points`.
///
/// `points` is an (N, 3) array (or one point of shape (3,)) in mm. Returns `(B_mT,
/// grad_mT_per_mm)`: B in mT, shape (N, 3), and the gradient `grad[n, i, j] = ∂B_i/∂x_j`
/// in mT/mm (numerically equal to T/m), shape (N, 3, 3); with `gradient=False` the second
/// is None and only B is computed (faster). Computed in parallel on `threads` threads (None:
/// every core) with the GIL released.
#[pyfunction]
#[pyo3(signature = (sources, points, *, gradient = true, threads = None))]
pub fn field<'py>(
    py: Python<'py>,
    sources: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    gradient: bool,
    threads: Option<usize>,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let set = Sources::from_arg(py, sources)?.inner;
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("ascontiguousarray", (points, np.getattr("float64")?))
        .map_err(|e| errors::argument(py, "points", format!("expected an (N, 3) array of numbers in mm ({e})")))?;
    let arr = arr.cast_into::<numpy::PyArrayDyn<f64>>()?;
    let shape = arr.shape().to_vec();
    let single = shape == [3];
    if !(single || (shape.len() == 2 && shape[1] == 3)) {
        return Err(errors::argument(py, "points", format!("expected an (N, 3) array in mm, got shape {shape:?}")));
    }
    let n = if single { 1 } else { shape[0] };
    let ro = arr.readonly();
    let xs = ro.as_slice().map_err(|e| errors::argument(py, "points", e.to_string()))?;
    if let Some(k) = xs.iter().position(|x| !x.is_finite()) {
        return Err(errors::argument(py, "points", format!("row {} has a non-finite coordinate", k / 3)));
    }
    if threads == Some(0) {
        return Err(errors::argument(py, "threads", "expected at least 1 thread (None: every core)"));
    }
    let b_out = PyArray2::<f64>::zeros(py, [n, 3], false);
    let g_out = gradient.then(|| PyArray3::<f64>::zeros(py, [n, 3, 3], false));
    {
        let mut b_rw = b_out.readwrite();
        let b = b_rw.as_slice_mut().map_err(|e| errors::argument(py, "points", e.to_string()))?;
        let mut g_rw = g_out.as_ref().map(|g| g.readwrite());
        let g = match g_rw.as_mut() {
            Some(g) => Some(g.as_slice_mut().map_err(|e| errors::argument(py, "points", e.to_string()))?),
            None => None,
        };
        py.detach(|| compute(&set, xs, b, g, threads)).map_err(|e| errors::argument(py, "threads", e))?;
    }
    let (b, g) = (b_out.into_any(), g_out.map(|g| g.into_any()));
    if single {
        let b = b.call_method1("reshape", (3,))?;
        let g = g.map(|g| g.call_method1("reshape", ((3, 3),))).transpose()?;
        return Ok((b, g));
    }
    Ok((b, g))
}

/// The kernel: chunks of points, each independent (so any thread count gives the same bits).
fn compute(
    set: &SourceSet,
    xs: &[f64],
    b: &mut [f64],
    g: Option<&mut [f64]>,
    threads: Option<usize>,
) -> Result<(), String> {
    let one = |p: &[f64], b: &mut [f64], g: Option<&mut [f64]>| {
        let at = Vector3::new(p[0], p[1], p[2]) * MM;
        match g {
            Some(g) => {
                let s = set.sample(&at);
                for i in 0..3 {
                    b[i] = s.b[i] / MT;
                    for j in 0..3 {
                        // T/m is mT/mm.
                        g[3 * i + j] = s.gradient[(i, j)];
                    }
                }
            }
            None => {
                let f = set.field(&at);
                for i in 0..3 {
                    b[i] = f[i] / MT;
                }
            }
        }
    };
    let run = || match g {
        Some(g) => xs.par_chunks(3 * CHUNK).zip(b.par_chunks_mut(3 * CHUNK)).zip(g.par_chunks_mut(9 * CHUNK)).for_each(
            |((p, b), g)| {
                for ((p, b), g) in p.chunks(3).zip(b.chunks_mut(3)).zip(g.chunks_mut(9)) {
                    one(p, b, Some(g));
                }
            },
        ),
        None => xs.par_chunks(3 * CHUNK).zip(b.par_chunks_mut(3 * CHUNK)).for_each(|(p, b)| {
            for (p, b) in p.chunks(3).zip(b.chunks_mut(3)) {
                one(p, b, None);
            }
        }),
    };
    match threads {
        None => {
            run();
            Ok(())
        }
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().map_err(|e| e.to_string())?;
            pool.install(run);
            Ok(())
        }
    }
}
