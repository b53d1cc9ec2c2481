//! One module per subcommand.

/// `println!` onto stdout, except that a reader which closed early (`rmcr … | head -1`)
/// ends the output quietly (exit 0) instead of panicking, as `println!` does.
macro_rules! outln {
    () => { $crate::commands::write_stdout(format_args!("\n")) };
    ($($t:tt)*) => { $crate::commands::write_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` with the closed-reader handling of [`outln!`].
macro_rules! out {
    ($($t:tt)*) => { $crate::commands::write_stdout(format_args!($($t)*)) };
}

pub mod args;
pub mod branches;
pub mod calibrate;
pub mod check;
pub mod coils;
pub mod design;
pub mod field;
pub mod fit;
pub mod heat_report;
pub mod ik;
pub mod mechanism_report;
pub mod mrm;
pub mod plan;
pub mod reproduce;
pub mod robots;
pub mod schedule;
pub mod sensitivities;
pub mod serve;
pub mod simulate;
pub mod sma;
pub mod solve;
pub mod track;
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

/// Writes to stdout; a closed reader ends the program with success (nothing more can be
/// read by anyone), any other failure with an error on stderr.
pub fn write_stdout(args: fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: stdout: {e}");
        std::process::exit(1);
    }
}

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

/// [`write_file`], then `wrote PATH` on stderr (the output file a command was asked for).
pub fn write_announced(path: &std::path::Path, contents: &str) -> CliResult {
    write_file(path, contents)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Writes an SVG drawn directly at `size` ([`crate::figures::size::resize_svg`]).
pub fn write_svg_doc(path: &std::path::Path, doc: &str, size: &crate::figures::size::FigureSize) -> CliResult {
    write_file(path, &crate::figures::size::resize_svg(doc, size))
}

/// [`write_svg_doc`], then `wrote PATH` on stderr.
pub fn write_svg_announced(path: &std::path::Path, doc: &str, size: &crate::figures::size::FigureSize) -> CliResult {
    write_announced(path, &crate::figures::size::resize_svg(doc, size))
}

/// One row of `rmcr reproduce`'s summary table: quantity | paper | rmcr | note, in a group
/// (the figure it belongs to).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SummaryRow {
    /// The group: the paper's figure(s) compared (`Fig. 9`, …).
    pub group: &'static str,
    /// What is compared, with its unit.
    pub quantity: String,
    /// The paper's value.
    pub paper: Cell,
    /// rmcr's value.
    pub rmcr: Cell,
    /// How it was obtained, caveats.
    pub note: String,
}

/// A value of the summary table. In `summary.json` a number is a number, a range
/// `{"min": …, "max": …}`, a pair (RMCR / MCR, pcc / rod) `[a, b]`, named parts an object;
/// only words are strings. In `summary.md` each is printed with a true minus sign (−).
#[derive(Debug, Clone)]
pub enum Cell {
    /// A number shown with this many decimals.
    Num(f64, usize),
    /// min … max, shown with this many decimals.
    Range(f64, f64, usize),
    /// a / b.
    Pair(Box<Cell>, Box<Cell>),
    /// Named parts, shown `name value, name value`.
    Fields(Vec<(&'static str, Cell)>),
    /// Words (a qualitative statement).
    Text(String),
}

impl Cell {
    /// `a / b`.
    pub fn pair(a: Cell, b: Cell) -> Cell {
        Cell::Pair(Box::new(a), Box::new(b))
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Cell {
        Cell::Text(s.to_string())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Cell {
        Cell::Text(s)
    }
}

/// `v` with `digits` decimals and a true minus sign (U+2212); `−0` prints as `0`.
pub fn signed(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "—".to_string();
    }
    let s = format!("{v:.digits$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().any(|c| c != '0' && c != '.') => format!("−{rest}"),
        Some(rest) => rest.to_string(),
        None => s,
    }
}

/// `v` rounded to `digits` decimals, as JSON (null when not finite).
fn rounded(v: f64, digits: usize) -> serde_json::Value {
    let scale = 10f64.powi(digits as i32);
    let r = (v * scale).round() / scale;
    if !r.is_finite() {
        return serde_json::Value::Null;
    }
    if digits == 0 && r.abs() < 9e15 {
        return serde_json::json!(r as i64);
    }
    serde_json::json!(r)
}

impl Cell {
    fn json(&self) -> serde_json::Value {
        match self {
            Cell::Num(v, d) => rounded(*v, *d),
            Cell::Range(a, b, d) => serde_json::json!({ "min": rounded(*a, *d), "max": rounded(*b, *d) }),
            Cell::Pair(a, b) => serde_json::json!([a.json(), b.json()]),
            Cell::Fields(fs) => serde_json::Value::Object(fs.iter().map(|(k, c)| (k.to_string(), c.json())).collect()),
            Cell::Text(s) => serde_json::json!(s),
        }
    }
}

impl serde::Serialize for Cell {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.json().serialize(s)
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cell::Num(v, d) => write!(f, "{}", signed(*v, *d)),
            Cell::Range(a, b, d) => write!(f, "{} … {}", signed(*a, *d), signed(*b, *d)),
            Cell::Pair(a, b) => write!(f, "{a} / {b}"),
            Cell::Fields(fs) => {
                let parts: Vec<String> = fs.iter().map(|(k, c)| format!("{} {c}", k.replace('_', " "))).collect();
                write!(f, "{}", parts.join(", "))
            }
            Cell::Text(s) => write!(f, "{s}"),
        }
    }
}
