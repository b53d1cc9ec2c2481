//! Helpers shared by the scenario test files.

use rmcr::scenario::{Scenario, file};
use rmcr::{Error, Result};

/// A scenario from TOML text, as if read from `test.toml`.
pub fn parse(text: &str) -> Result<Scenario> {
    file::from_toml_str(text, "test.toml", None)
}

/// The error's (line, key, message); panics on a non-input error or one naming another file.
pub fn input_error(text: &str) -> (Option<usize>, String, String) {
    match parse(text) {
        Err(Error::Input { line, key, message, file }) => {
            assert_eq!(file, "test.toml");
            (line, key, message)
        }
        other => panic!("expected an input error, got {other:?}"),
    }
}
