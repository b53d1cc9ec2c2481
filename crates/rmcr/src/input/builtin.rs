//! The built-in robots, scenarios and source sets: the files of the repository's
//! `examples/` folder, compiled in. A built-in is read by the same parser as any file, so
//! `rmcr simulate paper-sequence` and `rmcr simulate examples/scenarios/paper-sequence.toml`
//! are the same run by construction.

/// Built-in robot names.
pub const ROBOT_NAMES: &[&str] = &["paper-rmcr", "paper-mcr"];

/// Built-in scenario names.
pub const SCENARIO_NAMES: &[&str] = &[
    "paper-sequence",
    "paper-mcr-sequence",
    "paper-sequence-as-written",
    "paper-sequence-heated",
    "mrm1-heat-cool",
    "paper-hcs-sequence",
];

/// Built-in source-set names.
pub const SOURCE_SET_NAMES: &[&str] = &["paper-hcs"];

/// (name, text) of every built-in robot.
const ROBOTS: [(&str, &str); 2] = [
    ("paper-rmcr", include_str!("../../../../examples/robots/paper-rmcr.toml")),
    ("paper-mcr", include_str!("../../../../examples/robots/paper-mcr.toml")),
];

/// (name, text) of every built-in scenario.
const SCENARIOS: [(&str, &str); 6] = [
    ("paper-sequence", include_str!("../../../../examples/scenarios/paper-sequence.toml")),
    ("paper-mcr-sequence", include_str!("../../../../examples/scenarios/paper-mcr-sequence.toml")),
    ("paper-sequence-as-written", include_str!("../../../../examples/scenarios/paper-sequence-as-written.toml")),
    ("paper-sequence-heated", include_str!("../../../../examples/scenarios/paper-sequence-heated.toml")),
    ("mrm1-heat-cool", include_str!("../../../../examples/scenarios/mrm1-heat-cool.toml")),
    ("paper-hcs-sequence", include_str!("../../../../examples/scenarios/paper-hcs-sequence.toml")),
];

/// (name, text) of every built-in source set.
const SOURCE_SETS: [(&str, &str); 1] = [("paper-hcs", include_str!("../../../../examples/sources/paper-hcs.toml"))];

fn find(table: &[(&str, &'static str)], name: &str) -> Option<&'static str> {
    table.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The text of the built-in robot `name` (`examples/robots/NAME.toml`).
pub fn robot(name: &str) -> Option<&'static str> {
    find(&ROBOTS, name)
}

/// The text of the built-in scenario `name` (`examples/scenarios/NAME.toml`).
pub fn scenario(name: &str) -> Option<&'static str> {
    find(&SCENARIOS, name)
}

/// The text of the built-in source set `name` (`examples/sources/NAME.toml`).
pub fn source_set(name: &str) -> Option<&'static str> {
    find(&SOURCE_SETS, name)
}

/// How a built-in is named in error messages (`<built-in paper-rmcr>`).
pub fn file_name(name: &str) -> String {
    format!("<built-in {name}>")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_has_a_text_and_every_text_a_name() {
        fn names(t: &[(&'static str, &'static str)]) -> Vec<&'static str> {
            t.iter().map(|(n, _)| *n).collect()
        }
        assert_eq!(names(&ROBOTS), ROBOT_NAMES);
        assert_eq!(names(&SCENARIOS), SCENARIO_NAMES);
        assert_eq!(names(&SOURCE_SETS), SOURCE_SET_NAMES);
        for (name, text) in ROBOTS.iter().chain(&SCENARIOS).chain(&SOURCE_SETS) {
            assert!(text.contains(&format!("name = \"{name}\"")), "{name}");
        }
    }
}
