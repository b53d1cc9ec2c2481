//! A session's path: where it started and every move since, in the units a scenario file
//! uses, so that the path can be written out as a scenario that `rmcr simulate` replays to
//! the same end state.

use crate::follower::Controls;
use rmcr::Result;
use rmcr::robot::Robot;
use serde::Serialize;
use std::fmt::Write;

/// One move: what a scenario step does.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Move {
    /// Turn a module's psi to `to_deg`.
    Reprogram {
        /// Module name.
        module: String,
        /// Target psi, degrees.
        to_deg: f64,
    },
    /// Turn and/or scale the field.
    Field {
        /// Target direction, degrees (None: unchanged).
        #[serde(skip_serializing_if = "Option::is_none")]
        to_deg: Option<f64>,
        /// Target magnitude, mT (None: unchanged).
        #[serde(skip_serializing_if = "Option::is_none")]
        magnitude_mt: Option<f64>,
    },
}

impl Move {
    /// The controls `from` moved by this move, converted as a scenario file is read.
    pub fn apply(&self, from: &Controls) -> Result<Controls> {
        match self {
            Move::Reprogram { module, to_deg } => from.clone().psi_deg(module, *to_deg),
            Move::Field { to_deg, magnitude_mt } => {
                let mut c = from.clone();
                if let Some(a) = to_deg {
                    c.angle = a.to_radians();
                }
                if let Some(m) = magnitude_mt {
                    c.magnitude = m * rmcr::units::MT;
                }
                Ok(c)
            }
        }
    }
}

/// How the exported scenario names the robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotRef {
    /// What goes into `robot = "…"`: a built-in name, or a file path.
    pub reference: String,
    /// Whether it is a built-in robot.
    pub builtin: bool,
}

/// The start of a session's path (a scenario's `[field]`) and its moves.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Initial field magnitude, mT.
    pub field_mt: f64,
    /// Initial field direction, degrees.
    pub field_deg: f64,
    /// Largest psi / direction increment, degrees.
    pub resolution_deg: f64,
    /// Largest magnitude increment, mT.
    pub resolution_mt: f64,
    /// Moves in order.
    pub moves: Vec<Move>,
}

impl History {
    /// A path that starts at `field_mt`, `field_deg` with the scenarios' default resolutions.
    pub fn starting_at(field_mt: f64, field_deg: f64) -> History {
        History { field_mt, field_deg, resolution_deg: 1.0, resolution_mt: 0.1, moves: Vec::new() }
    }

    /// The controls at the start, for `robot`.
    pub fn start(&self, robot: &Robot) -> Controls {
        Controls::new(robot).field_mt_deg(self.field_mt, self.field_deg)
    }

    /// The controls at the end of the path in file units, as typed: field (mT), direction
    /// (°) and every module's psi (°; the robot file's where no move set it).
    pub fn user_controls(&self, robot: &Robot) -> (f64, f64, Vec<(String, f64)>) {
        let (mut mt, mut deg) = (self.field_mt, self.field_deg);
        let mut psi: Vec<(String, f64)> =
            robot.modules().map(|m| (m.name.clone(), decimal(m.psi, m.psi.to_degrees(), f64::to_radians))).collect();
        for m in &self.moves {
            match m {
                Move::Reprogram { module, to_deg } => {
                    if let Some(p) = psi.iter_mut().find(|p| p.0 == *module) {
                        p.1 = *to_deg;
                    }
                }
                Move::Field { to_deg, magnitude_mt } => {
                    deg = to_deg.unwrap_or(deg);
                    mt = magnitude_mt.unwrap_or(mt);
                }
            }
        }
        (mt, deg, psi)
    }

    /// The scenario file of this path: the same start, the same steps.
    pub fn scenario_toml(&self, name: &str, robot: &RobotRef, model: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Written by `rmcr serve`: the session's path, as steps; `rmcr simulate` replays it.");
        if !robot.builtin {
            let _ = writeln!(
                s,
                "# The robot file was loaded in the browser: save it as {:?} beside this file.",
                robot.reference
            );
        }
        let _ = writeln!(s, "name = {}", quote(name));
        let _ = writeln!(s, "robot = {}", quote(&robot.reference));
        let _ = writeln!(s, "model = {}", quote(model));
        let _ = writeln!(s, "resolution_deg = {:?}", self.resolution_deg);
        let _ = writeln!(s, "resolution_mt = {:?}", self.resolution_mt);
        let _ = writeln!(s, "\n[field]\nmagnitude_mt = {:?}\nangle_deg = {:?}", self.field_mt, self.field_deg);
        for (i, m) in self.moves.iter().enumerate() {
            let _ = writeln!(s, "\n[[steps]]\nname = \"move-{}\"", i + 1);
            match m {
                Move::Reprogram { module, to_deg } => {
                    let _ = writeln!(s, "reprogram = {{ module = {}, to_deg = {to_deg:?} }}", quote(module));
                }
                Move::Field { to_deg, magnitude_mt } => {
                    let parts: Vec<String> = [
                        to_deg.map(|a| format!("to_deg = {a:?}")),
                        magnitude_mt.map(|m| format!("magnitude_mt = {m:?}")),
                    ]
                    .into_iter()
                    .flatten()
                    .collect();
                    let _ = writeln!(s, "field = {{ {} }}", parts.join(", "));
                }
            }
        }
        if self.moves.is_empty() {
            // a scenario needs a step: a field step to where it already is (no motion)
            let _ = writeln!(s, "\n[[steps]]\nname = \"hold\"\nfield = {{ magnitude_mt = {:?} }}", self.field_mt);
        }
        s
    }
}

/// The shortest decimal near `approx` (a file-unit value) that converts back to `si`
/// exactly, as a scenario file's number did; `approx` itself when none does.
pub fn decimal(si: f64, approx: f64, to_si: impl Fn(f64) -> f64) -> f64 {
    (0..17)
        .filter_map(|digits| format!("{approx:.digits$e}").parse::<f64>().ok())
        .find(|x| to_si(*x) == si)
        .unwrap_or(approx)
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exported_toml_parses_back_with_the_same_numbers() {
        let mut h = History::starting_at(4.0, 90.0);
        h.moves.push(Move::Reprogram { module: "MRM-1".into(), to_deg: -0.1 - 0.2 });
        h.moves.push(Move::Field { to_deg: Some(12.345678901234567), magnitude_mt: None });
        h.moves.push(Move::Field { to_deg: None, magnitude_mt: Some(5.0) });
        let robot = RobotRef { reference: "paper-rmcr".into(), builtin: true };
        let text = h.scenario_toml("t \"q\"", &robot, "rod");
        let sc = rmcr::scenario::file::from_toml_str(&text, "<export>", None).unwrap();
        assert_eq!(sc.name, "t \"q\"");
        assert_eq!(sc.steps.len(), 3);
        match &sc.steps[0].action {
            rmcr::scenario::Action::Reprogram { to, .. } => assert_eq!(*to, (-0.1f64 - 0.2).to_radians()),
            other => panic!("{other:?}"),
        }
        match &sc.steps[1].action {
            rmcr::scenario::Action::Field { to_angle, to_magnitude } => {
                assert_eq!(*to_angle, Some(12.345678901234567f64.to_radians()));
                assert_eq!(*to_magnitude, None);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(sc.field_magnitude, 4.0 * rmcr::units::MT);
    }

    #[test]
    fn an_empty_history_is_still_a_scenario() {
        let robot = RobotRef { reference: "paper-rmcr".into(), builtin: true };
        let text = History::starting_at(0.0, 90.0).scenario_toml("empty", &robot, "pcc");
        assert!(rmcr::scenario::file::from_toml_str(&text, "<export>", None).is_ok(), "{text}");
    }
}
