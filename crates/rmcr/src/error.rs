//! The library's one error type.

use std::path::PathBuf;

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in rmcr, with the data a user needs to fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A description file (robot, scenario, …) is malformed or out of range.
    #[error("{}{}: {message}", location(file, *line), key_part(key))]
    Input {
        /// The file (or "<built-in NAME>", "<string>").
        file: String,
        /// One-based line, when known.
        line: Option<usize>,
        /// Dotted key path, e.g. `parts[2].length_mm`.
        key: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A name (robot, module, …) that does not exist.
    #[error("unknown {what} '{name}'; valid: {}", valid.join(", "))]
    UnknownName {
        /// What kind of thing was named ("robot", "module", …).
        what: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        valid: Vec<String>,
    },
    /// A module whose magnet is fixed was asked to turn.
    #[error("module '{name}' is not reprogrammable (its magnet is fixed); reprogrammable modules: {}", if reprogrammable.is_empty() { "none".to_string() } else { reprogrammable.join(", ") })]
    NotReprogrammable {
        /// The module named.
        name: String,
        /// The modules that can turn.
        reprogrammable: Vec<String>,
    },
    /// A numeric parameter outside its valid range.
    #[error("{name} = {} is out of range: {expected}", Readable(*value))]
    OutOfRange {
        /// Parameter name, with unit.
        name: String,
        /// The value given.
        value: f64,
        /// What would be valid.
        expected: String,
    },
    /// A model that breaks an invariant (duplicate names, no parts, …).
    #[error("invalid model: {message}")]
    Invalid {
        /// What is wrong.
        message: String,
    },
    /// A coil would need more current than its limit allows.
    #[error(
        "coil '{coil}' would need {required_a:.4} A, beyond its current limit of {limit_a:.4} A; ask for a weaker field or raise max_current_a"
    )]
    CurrentLimit {
        /// Which coil (e.g. "x pair").
        coil: String,
        /// The current the request needs, in amperes (signed).
        required_a: f64,
        /// The coil's limit on |I|, in amperes.
        limit_a: f64,
    },
    /// A solver did not converge; no state is returned.
    #[error("{solver} did not converge after {iterations} iterations ({}): {detail}", residual_text(*residual))]
    NoConvergence {
        /// Which solver.
        solver: &'static str,
        /// Final residual, in the solver's stated norm.
        residual: f64,
        /// Iterations used.
        iterations: usize,
        /// What happened.
        detail: String,
    },
    /// A planar model was given a field with a component out of its plane.
    #[error(
        "the {model} model is planar (x–y plane) and takes in-plane fields only, but the field has B_z = {bz_mt} mT; set its z component to 0, or use a 3D model (the 3D rod, `rod3d`, is coming)"
    )]
    OutOfPlane {
        /// The model's name.
        model: &'static str,
        /// The out-of-plane component given, mT.
        bz_mt: f64,
    },
    /// A scenario simulation failed in one of its steps: the step, the control being ramped
    /// over the failing increment, and the underlying error.
    #[error("scenario '{scenario}', step '{step}' ({}): {source}", control_at(control, *from, *to, unit))]
    Step {
        /// Scenario name.
        scenario: String,
        /// Step name (`start` for the initial field ramp).
        step: String,
        /// The control being ramped (`psi MRM-1`, `field direction`, `field magnitude`, `time`).
        control: String,
        /// Its value at the start of the failing increment, in `unit`.
        from: f64,
        /// Its value at the end of the failing increment (the value the model was asked to
        /// reach), in `unit`.
        to: f64,
        /// `deg`, `mT`, `mm` or `s`.
        unit: &'static str,
        /// What went wrong there.
        source: Box<Error>,
    },
}

/// A number printed for people: the shortest digits that read back to it, with an exponent
/// when it is very large or very small (`1e308`, not 309 digits; `2.5e-7`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl Readable {
    /// `x` rounded to `digits` significant digits (for values computed in a message).
    pub fn sig(x: f64, digits: usize) -> Readable {
        Readable(format!("{:.*e}", digits.max(1) - 1, x).parse().unwrap_or(x))
    }

    /// `x` rounded up to `digits` significant digits (a suggested limit that surely fits).
    pub fn up(x: f64, digits: usize) -> Readable {
        if !(x > 0.0 && x.is_finite()) {
            return Readable(x);
        }
        let p = 10f64.powi(x.log10().floor() as i32 + 1 - digits.max(1) as i32);
        Readable::sig((x / p).ceil() * p, digits)
    }
}

impl std::fmt::Display for Readable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) { write!(f, "{x}") } else { write!(f, "{x:e}") }
    }
}

/// `psi MRM-1 at -119.0°, from -120.0°` (the start only when it prints differently).
fn control_at(control: &str, from: f64, to: f64, unit: &str) -> String {
    let v = |x: f64| if unit == "deg" { format!("{x:.1}°") } else { format!("{x:.1} {unit}") };
    let (a, b) = (v(from), v(to));
    if a == b { format!("{control} at {b}") } else { format!("{control} at {b}, from {a}") }
}

fn location(file: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{file}:{l}"),
        None => file.to_string(),
    }
}

fn key_part(key: &str) -> String {
    if key.is_empty() { String::new() } else { format!(": {key}") }
}

impl Error {
    /// Wraps `self` in an [`Error::Step`] naming where in a scenario it happened; an error
    /// that already names its step is returned unchanged.
    pub fn in_step(
        self,
        scenario: &str,
        step: &str,
        control: &str,
        (from, to): (f64, f64),
        unit: &'static str,
    ) -> Self {
        if let Error::Step { .. } = self {
            return self;
        }
        Error::Step {
            scenario: scenario.into(),
            step: step.into(),
            control: control.into(),
            from,
            to,
            unit,
            source: Box::new(self),
        }
    }

    /// An [`Error::OutOfRange`] helper.
    pub fn out_of_range(name: impl Into<String>, value: f64, expected: impl Into<String>) -> Self {
        Error::OutOfRange { name: name.into(), value, expected: expected.into() }
    }
}

/// "residual 1.234e-5", or what stands for a residual that has no value (a scan found no
/// root, a state became non-finite): never "NaN" in a message.
fn residual_text(residual: f64) -> String {
    if residual.is_finite() { format!("residual {residual:.3e}") } else { "no residual to report".to_string() }
}
