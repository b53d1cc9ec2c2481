//! A plan written as a scenario file (TOML) that `rmcr simulate` reads back to the same
//! numbers: every angle and field as the shortest decimal that converts back to the value
//! the plan followed.

use crate::scenario::{Action, Scenario};
use crate::units::MT;
use std::fmt::Write;

/// The shortest decimal near `approx` (file units) that converts back to `si` exactly;
/// `approx` itself when none does.
fn decimal(si: f64, approx: f64, to_si: impl Fn(f64) -> f64) -> f64 {
    (0..17)
        .filter_map(|digits| format!("{approx:.digits$e}").parse::<f64>().ok())
        .find(|x| to_si(*x) == si)
        .unwrap_or(approx)
}

fn deg(rad: f64) -> f64 {
    decimal(rad, rad.to_degrees(), f64::to_radians)
}

fn mt(t: f64) -> f64 {
    decimal(t, t / MT, |x| x * MT)
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    let mut q = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(q, "\\u{:04X}", c as u32);
            }
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

/// The scenario file of `scenario` (reprogram and field steps; what a plan makes):
/// `robot` is how the file names its robot (a built-in name, or a path as the file's reader
/// resolves it), `model` the model's name, `comment` lines put at the top.
pub fn scenario_toml(scenario: &Scenario, robot: &str, model: &str, comment: &[String]) -> String {
    let mut s = String::new();
    for line in comment {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(s, "name = {}", quote(&scenario.name));
    let _ = writeln!(s, "robot = {}", quote(robot));
    let _ = writeln!(s, "model = {}", quote(model));
    let _ = writeln!(s, "resolution_deg = {:?}", deg(scenario.resolution));
    let _ = writeln!(s, "resolution_mt = {:?}", mt(scenario.resolution_magnitude));
    let _ = writeln!(
        s,
        "\n[field]\nmagnitude_mt = {:?}\nangle_deg = {:?}",
        mt(scenario.field_magnitude),
        deg(scenario.field_angle)
    );
    for step in &scenario.steps {
        let _ = writeln!(s, "\n[[steps]]\nname = {}", quote(&step.name));
        match &step.action {
            Action::Reprogram { module, to, .. } => {
                let _ = writeln!(s, "reprogram = {{ module = {}, to_deg = {:?} }}", quote(module), deg(*to));
            }
            Action::Field { to_angle, to_magnitude } => {
                let parts: Vec<String> = [
                    to_angle.map(|a| format!("to_deg = {:?}", deg(a))),
                    to_magnitude.map(|b| format!("magnitude_mt = {:?}", mt(b))),
                ]
                .into_iter()
                .flatten()
                .collect();
                let _ = writeln!(s, "field = {{ {} }}", parts.join(", "));
            }
            other => {
                let _ = writeln!(s, "# (a step this writer does not write: {other:?})");
            }
        }
    }
    if scenario.steps.is_empty() {
        // a scenario needs a step: one that holds the field where it is
        let _ = writeln!(
            s,
            "\n[[steps]]\nname = \"hold\"\nfield = {{ magnitude_mt = {:?} }}",
            mt(scenario.field_magnitude)
        );
    }
    s
}
