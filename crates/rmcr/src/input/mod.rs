//! Input in one place: reading files, located errors (`file:line: key: message`), the TOML
//! helpers every parser shares, the documented physical [`bounds`] of every number read,
//! the built-in texts (the `examples/` files, compiled in) and "built-in name or file".
//!
//! This module depends on nothing but the error type, so the parsers of every domain
//! (robot files in [`crate::robot::file`], scenario files in [`crate::scenario::file`],
//! sources files in [`crate::magnetics::SourceSet`], mechanism files in
//! [`crate::mechanism`]) use it without depending on one another.

pub mod bounds;
pub mod builtin;
pub mod csv;
mod source_text;

pub use source_text::{SourceText, what_of};

use crate::{Error, Result};
use std::io::Read;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest input file read, bytes (16 MiB: a robot of [`bounds::MAX_PARTS`] parts is
/// about 200 kB).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// A kind of named input: its noun in messages and its built-in names.
#[derive(Debug, Clone, Copy)]
pub struct Catalog {
    /// `robot`, `scenario`, `source set`.
    pub noun: &'static str,
    /// The message noun of an unknown name (`robot (not a built-in name nor an existing file)`).
    pub unknown: &'static str,
    /// The built-in names.
    pub builtins: &'static [&'static str],
}

/// Robots: `paper-rmcr`, `paper-mcr` or a robot file.
pub const ROBOTS: Catalog = Catalog {
    noun: "robot",
    unknown: "robot (not a built-in name nor an existing file)",
    builtins: builtin::ROBOT_NAMES,
};
/// Scenarios: the built-in sequences or a scenario file.
pub const SCENARIOS: Catalog = Catalog {
    noun: "scenario",
    unknown: "scenario (not a built-in name nor an existing file)",
    builtins: builtin::SCENARIO_NAMES,
};
/// Source sets: `paper-hcs` or a sources file.
pub const SOURCE_SETS: Catalog = Catalog {
    noun: "source set",
    unknown: "source set (not a built-in name nor an existing file)",
    builtins: builtin::SOURCE_SET_NAMES,
};

/// The text of the file at `path`, refusing a directory, a device, a file over
/// [`MAX_FILE_BYTES`] and text that is not UTF-8, each with its own message.
pub fn read_text(path: &Path) -> Result<String> {
    let io = |source: std::io::Error| Error::Io { path: path.to_path_buf(), source };
    let refuse =
        |message: String| Error::Input { file: path.display().to_string(), line: None, key: String::new(), message };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(refuse("is a directory, not a file".into()));
    }
    if !meta.is_file() {
        return Err(refuse("is not a regular file (a device or a pipe?)".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(refuse(format!("is {} bytes; input files are at most {MAX_FILE_BYTES} bytes", meta.len())));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path).map_err(io)?.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(refuse(format!("grew past {MAX_FILE_BYTES} bytes while being read")));
    }
    String::from_utf8(bytes)
        .map_err(|e| refuse(format!("is not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to())))
}

/// A built-in when `name_or_path` is one of `catalog`'s names, else the file at that path
/// (an unknown name lists the built-ins; a directory says so).
pub fn builtin_or_path<T>(
    name_or_path: &str,
    catalog: &Catalog,
    builtin: impl FnOnce(&str) -> Result<T>,
    from_path: impl FnOnce(&Path) -> Result<T>,
) -> Result<T> {
    if catalog.builtins.contains(&name_or_path) {
        return builtin(name_or_path);
    }
    let path = Path::new(name_or_path);
    match std::fs::metadata(path) {
        Err(_) => Err(Error::UnknownName {
            what: catalog.unknown,
            name: name_or_path.to_string(),
            valid: catalog.builtins.iter().map(|s| s.to_string()).collect(),
        }),
        Ok(m) if m.is_dir() => Err(Error::Input {
            file: name_or_path.to_string(),
            line: None,
            key: String::new(),
            message: format!(
                "is a directory, not a {} file; give a file or a built-in name ({})",
                catalog.noun,
                catalog.builtins.join(", ")
            ),
        }),
        Ok(_) => from_path(path),
    }
}

/// Where the value of `key` in a file points: `None` for a built-in name, else the file,
/// relative to the folder `dir` of the file that names it (or the working directory).
/// The error is located at the key.
pub fn builtin_or_file_in(
    src: &SourceText,
    key: &Spanned<String>,
    key_name: &str,
    dir: Option<&Path>,
    catalog: &Catalog,
) -> Result<Option<PathBuf>> {
    let given = key.get_ref();
    if catalog.builtins.contains(&given.as_str()) {
        return Ok(None);
    }
    let path = match dir {
        Some(d) if Path::new(given).is_relative() => d.join(given),
        _ => Path::new(given).to_path_buf(),
    };
    if path.is_dir() {
        return Err(src.error(
            key.span(),
            key_name,
            format!("'{given}' is a directory ({}), not a {} file", path.display(), catalog.noun),
        ));
    }
    if !path.is_file() {
        return Err(src.error(
            key.span(),
            key_name,
            format!(
                "'{given}' is neither a built-in {} ({}) nor a file (looked for {}, {})",
                catalog.noun,
                catalog.builtins.join(", "),
                path.display(),
                match (dir, path.is_relative()) {
                    (Some(d), _) if Path::new(given).is_relative() =>
                        format!("relative to the file's folder {}", d.display()),
                    (_, true) => std::env::current_dir().map_or(
                        "relative to the working directory".to_string(),
                        |w| format!("in the working directory {}", w.display())
                    ),
                    _ => "an absolute path".to_string(),
                }
            ),
        ));
    }
    Ok(Some(path))
}

/// The file stem of `file`, or `default` (the name of a robot, scenario or set without
/// a `name` key).
pub fn stem_or(file: &str, default: &str) -> String {
    Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or(default).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directories_devices_and_missing_files_say_what_they_are() {
        let dir = std::env::temp_dir();
        let e = read_text(&dir).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let e = read_text(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let e = read_text(Path::new("/no/such/file.toml")).unwrap_err().to_string();
        assert!(e.starts_with("/no/such/file.toml: "), "{e}");
        let d = dir.to_string_lossy().to_string();
        let e = builtin_or_path(&d, &ROBOTS, |_| Ok(()), |_| Ok(())).unwrap_err().to_string();
        assert!(e.contains("is a directory, not a robot file") && e.contains("paper-rmcr"), "{e}");
        let e = builtin_or_path("paper-rmcx", &SCENARIOS, |_| Ok(()), |_| Ok(())).unwrap_err().to_string();
        assert!(e.contains("unknown scenario") && e.contains("paper-sequence"), "{e}");
    }
}
