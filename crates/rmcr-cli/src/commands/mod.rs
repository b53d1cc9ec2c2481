//! One module per subcommand.

pub mod args;
pub mod check;
pub mod coils;
pub mod design;
pub mod field;
pub mod fit;
pub mod heat_report;
pub mod mechanism_report;
pub mod mrm;
pub mod reproduce;
pub mod robots;
pub mod sensitivities;
pub mod serve;
pub mod simulate;
pub mod sma;
pub mod solve;
pub mod workspace;

use std::fmt;

/// A command-line failure: a library error, or a bad flag, with context for the user.
#[derive(Debug)]
pub enum CliError {
    /// From the library (its message already names file, line and key).
    Lib(rmcr::Error),
    /// A flag with a bad value: (flag with its value, what is wrong).
    Flag(String, String),
    /// Anything else worth saying (an output file that could not be written, …).
    Other(String),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Lib(e) => write!(f, "{e}"),
            CliError::Flag(flag, msg) => write!(f, "{flag}: {msg}"),
            CliError::Other(msg) => write!(f, "{msg}"),
        }
    }
}

impl From<rmcr::Error> for CliError {
    fn from(e: rmcr::Error) -> Self {
        CliError::Lib(e)
    }
}

/// Result of a subcommand.
pub type CliResult = Result<(), CliError>;

/// Prints `value` as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> CliResult {
    let s = serde_json::to_string_pretty(value).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    use std::io::Write;
    match writeln!(std::io::stdout().lock(), "{s}") {
        // a reader that stopped early (`rmcr ... --json | head`) is not an error
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Other(format!("stdout: {e}"))),
        _ => Ok(()),
    }
}

/// Writes a text file, naming it in the error.
pub fn write_file(path: &std::path::Path, contents: &str) -> CliResult {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
    }
    std::fs::write(path, contents).map_err(|e| CliError::Other(format!("{}: {e}", path.display())))
}

/// One row of `rmcr reproduce`'s summary table: quantity | paper | rmcr | note.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SummaryRow {
    /// What is compared, with its unit.
    pub quantity: String,
    /// The paper's value, as the paper states it.
    pub paper: String,
    /// rmcr's value.
    pub rmcr: String,
    /// How it was obtained, caveats.
    pub note: String,
}
