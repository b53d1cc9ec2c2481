//! The library's [`rmcr::Error`] as Python exceptions (`rmcr.InputError`, `rmcr.SolveError`,
//! `OSError`), defined in `rmcr/_errors.py` so that they carry their fields as attributes,
//! pickle across processes and subclass `ValueError` / `RuntimeError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

static INPUT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SOLVE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static BASE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// Which exception a library error becomes, and its keyword fields.
enum Class {
    Input,
    Solve,
    Base,
}

/// Converts a library error (see the module docs).
pub fn to_py(py: Python<'_>, err: rmcr::Error) -> PyErr {
    match build(py, &err) {
        Ok(e) => e,
        // The exception classes could not be imported (a broken install): still an
        // exception, never a crash.
        Err(import) => import,
    }
}

/// An `rmcr.InputError` about an argument (`key`), not a file.
pub fn argument(py: Python<'_>, key: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    let run = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        kw.set_item("key", key)?;
        kw.set_item("kind", "argument")?;
        instance(py, Class::Input, &format!("{key}: {message}"), &kw)
    };
    run().unwrap_or_else(|e| e)
}

/// Shorthand for `map_err` in the bindings.
pub trait IntoPy<T> {
    /// The library result as a Python result.
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for rmcr::Result<T> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| to_py(py, e))
    }
}

fn build(py: Python<'_>, err: &rmcr::Error) -> PyResult<PyErr> {
    let message = err.to_string();
    let kw = PyDict::new(py);
    // An error in a scenario's step: the step's fields, then the cause's class and fields.
    let mut cause = err;
    if let rmcr::Error::Step { step, control, from, to, unit, source, .. } = err {
        kw.set_item("step", step)?;
        kw.set_item("control", control)?;
        kw.set_item("control_from", *from)?;
        kw.set_item("control_to", *to)?;
        kw.set_item("unit", *unit)?;
        cause = source;
    }
    let class = match cause {
        rmcr::Error::Input { file, line, key, .. } => {
            kw.set_item("kind", "input")?;
            kw.set_item("file", file)?;
            kw.set_item("line", *line)?;
            kw.set_item("key", if key.is_empty() { None } else { Some(key) })?;
            Class::Input
        }
        rmcr::Error::Io { path, source } => {
            let args = (source.raw_os_error().unwrap_or(0), source.to_string(), path.display().to_string());
            return Ok(if source.kind() == std::io::ErrorKind::NotFound {
                PyFileNotFoundError::new_err(args)
            } else {
                PyOSError::new_err(args)
            });
        }
        rmcr::Error::UnknownName { what, name, valid } => {
            kw.set_item("kind", "unknown_name")?;
            kw.set_item("key", *what)?;
            kw.set_item("name", name)?;
            kw.set_item("valid", valid.clone())?;
            Class::Input
        }
        rmcr::Error::NotReprogrammable { name, reprogrammable } => {
            kw.set_item("kind", "not_reprogrammable")?;
            kw.set_item("key", "psi")?;
            kw.set_item("name", name)?;
            kw.set_item("valid", reprogrammable.clone())?;
            Class::Input
        }
        rmcr::Error::OutOfRange { name, .. } => {
            kw.set_item("kind", "out_of_range")?;
            kw.set_item("key", name)?;
            Class::Input
        }
        rmcr::Error::Invalid { .. } => {
            kw.set_item("kind", "invalid")?;
            Class::Input
        }
        rmcr::Error::CurrentLimit { coil, .. } => {
            kw.set_item("kind", "current_limit")?;
            kw.set_item("key", coil)?;
            Class::Input
        }
        rmcr::Error::NoConvergence { solver, residual, iterations, .. } => {
            kw.set_item("solver", *solver)?;
            kw.set_item("residual", *residual)?;
            kw.set_item("iterations", *iterations)?;
            Class::Solve
        }
        _ => Class::Base,
    };
    instance(py, class, &message, &kw)
}

fn instance(py: Python<'_>, class: Class, message: &str, kw: &Bound<'_, PyDict>) -> PyResult<PyErr> {
    let (cell, name) = match class {
        Class::Input => (&INPUT_ERROR, "InputError"),
        Class::Solve => (&SOLVE_ERROR, "SolveError"),
        Class::Base => (&BASE_ERROR, "Error"),
    };
    let ty = cell.import(py, "rmcr._errors", name)?;
    Ok(PyErr::from_value(ty.call((message,), Some(kw))?))
}
