//! What a server starts with: the robot new sessions get, the scenarios the page can play,
//! the limits, and (from the command line) the drawing of a robot as SVG.

use crate::limits::Limits;
use crate::session::{History, Move, RobotRef, decimal};
use rmcr::models::ModelKind;
use rmcr::models::rod::InteractionModel;
use rmcr::robot::Robot;
use rmcr::scenario::{Action, Scenario};
use rmcr::units::MT;
use rmcr::{Error, Result};
use std::path::Path;
use std::sync::Arc;

/// Draws an equilibrium of a robot as an SVG document: (robot, equilibrium, field mT,
/// field direction deg, title).
pub type SvgRenderer = Arc<dyn Fn(&Robot, &rmcr::models::Equilibrium, f64, f64, &str) -> String + Send + Sync>;

/// A scenario the page can play: uniform field, `reprogram` and `field` steps.
#[derive(Debug, Clone)]
pub struct Playable {
    /// Its name.
    pub name: String,
    /// Its robot.
    pub robot: Robot,
    /// How exports name the robot.
    pub robot_ref: RobotRef,
    /// Its start and steps, as a session's path.
    pub history: History,
    /// Its step names, in order.
    pub step_names: Vec<String>,
}

impl Playable {
    /// `scenario` as a path, or why the page cannot play it. `file` is the scenario's
    /// file, when it came from one (to name its robot file in exports).
    pub fn new(scenario: &Scenario, file: Option<&Path>) -> Result<Playable> {
        let refuse = |why: &str| Error::Invalid {
            message: format!(
                "scenario '{}' {why}; the page plays uniform-field scenarios of reprogram and field steps (run it with `rmcr simulate`)",
                scenario.name
            ),
        };
        if scenario.drive.is_some() {
            return Err(refuse("drives real field sources"));
        }
        if scenario.interaction != InteractionModel::Dipole {
            return Err(refuse("asks for the exact ring interaction"));
        }
        if let Some(o) = scenario.obstacles.first() {
            return Err(refuse(&format!("has obstacle '{}'", o.name())));
        }
        let deg = |rad: f64| decimal(rad, rad.to_degrees(), f64::to_radians);
        let mt = |t: f64| decimal(t, t / MT, |m| m * MT);
        let mut history = History {
            resolution_deg: deg(scenario.resolution),
            resolution_mt: mt(scenario.resolution_magnitude),
            ..History::starting_at(mt(scenario.field_magnitude), deg(scenario.field_angle))
        };
        for step in &scenario.steps {
            history.moves.push(match &step.action {
                Action::Reprogram { module, to, .. } => Move::Reprogram { module: module.clone(), to_deg: deg(*to) },
                Action::Field { to_angle, to_magnitude } => {
                    Move::Field { to_deg: to_angle.map(deg), magnitude_mt: to_magnitude.map(mt) }
                }
                Action::Heat { .. } => return Err(refuse(&format!("heats an SMA spring in step '{}'", step.name))),
                Action::Field3 { .. } => {
                    return Err(refuse(&format!("turns the field to a 3D direction in step '{}'", step.name)));
                }
                _ => return Err(refuse(&format!("drives sources in step '{}'", step.name))),
            });
        }
        Ok(Playable {
            name: scenario.name.clone(),
            robot: scenario.robot.clone(),
            robot_ref: scenario_robot_ref(scenario, file),
            history,
            step_names: scenario.steps.iter().map(|s| s.name.clone()).collect(),
        })
    }
}

/// A scenario's robot as exports name it: its built-in name, or the robot file the
/// scenario file names (as an absolute path).
fn scenario_robot_ref(scenario: &Scenario, file: Option<&Path>) -> RobotRef {
    let name = &scenario.robot.name;
    if Robot::BUILTINS.contains(&name.as_str()) && Robot::builtin(name).is_ok_and(|r| r == scenario.robot) {
        return RobotRef { reference: name.clone(), builtin: true };
    }
    let named = file.and_then(|f| {
        let text = std::fs::read_to_string(f).ok()?;
        let table: toml::Table = text.parse().ok()?;
        let robot = table.get("robot")?.as_str()?.to_string();
        let dir = f.parent().unwrap_or(Path::new("."));
        Some(std::path::absolute(dir.join(robot)).ok()?.display().to_string())
    });
    RobotRef { reference: named.unwrap_or_else(|| format!("{name}.toml")), builtin: false }
}

/// How a server starts.
#[derive(Clone)]
pub struct ServerConfig {
    /// The robot new sessions get.
    pub robot: Robot,
    /// How exports name it.
    pub robot_ref: RobotRef,
    /// The field new sessions start in: (mT, degrees).
    pub start_field: (f64, f64),
    /// The model new sessions get.
    pub model: ModelKind,
    /// Scenarios the page can play, the one preselected first.
    pub scenarios: Vec<Playable>,
    /// Built-in scenarios the page cannot play, with the reason.
    pub unplayable: Vec<(String, String)>,
    /// Bounds.
    pub limits: Limits,
    /// Draws SVG exports (None: no SVG export).
    pub svg: Option<SvgRenderer>,
}

impl ServerConfig {
    /// A server for `robot` (a built-in name or a robot file; default `paper-rmcr`) at
    /// 4 mT along +y, or for `scenario` (a built-in name or a scenario file: its robot and
    /// initial field, preselected to play).
    pub fn new(robot: Option<&str>, scenario: Option<&str>) -> Result<ServerConfig> {
        let mut scenarios = Vec::new();
        let mut unplayable = Vec::new();
        let mut first = None;
        if let Some(s) = scenario {
            let file = (!Scenario::BUILTINS.contains(&s)).then(|| Path::new(s));
            let sc = rmcr::scenario::file::load(s)?;
            first = Some(Playable::new(&sc, file)?);
        }
        for name in Scenario::BUILTINS {
            if first.as_ref().is_some_and(|p| p.name == *name) {
                continue;
            }
            match Playable::new(&Scenario::builtin(name)?, None) {
                Ok(p) => scenarios.push(p),
                Err(e) => unplayable.push((name.to_string(), e.to_string())),
            }
        }
        let (robot, robot_ref, start_field) = match &first {
            Some(p) => (p.robot.clone(), p.robot_ref.clone(), (p.history.field_mt, p.history.field_deg)),
            None => {
                let name = robot.unwrap_or("paper-rmcr");
                let r = rmcr::robot::file::load(name)?;
                let builtin = Robot::BUILTINS.contains(&name);
                let reference = if builtin {
                    name.to_string()
                } else {
                    std::path::absolute(name).map(|p| p.display().to_string()).unwrap_or_else(|_| name.to_string())
                };
                (r, RobotRef { reference, builtin }, (4.0, 90.0))
            }
        };
        if let Some(p) = first {
            scenarios.insert(0, p);
        }
        Ok(ServerConfig {
            robot,
            robot_ref,
            start_field,
            model: ModelKind::Rod,
            scenarios,
            unplayable,
            limits: Limits::default(),
            svg: None,
        })
    }

    /// The playable scenario `name`.
    pub fn scenario(&self, name: &str) -> Option<&Playable> {
        self.scenarios.iter().find(|p| p.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in scenarios' numbers survive the trip to degrees and back, so a played
    /// scenario is followed with the very numbers `rmcr simulate` uses.
    #[test]
    fn builtin_playables_round_trip_their_numbers() {
        let config = ServerConfig::new(None, None).unwrap();
        assert!(config.scenarios.iter().any(|p| p.name == "paper-sequence"));
        assert!(config.unplayable.iter().any(|(n, why)| n == "mrm1-heat-cool" && why.contains("heats")));
        for p in &config.scenarios {
            let sc = Scenario::builtin(&p.name).unwrap();
            assert_eq!(p.history.field_deg.to_radians(), sc.field_angle, "{}", p.name);
            assert_eq!(p.history.field_mt * MT, sc.field_magnitude, "{}", p.name);
            assert_eq!(p.history.resolution_deg.to_radians(), sc.resolution, "{}", p.name);
            assert_eq!(p.history.resolution_mt * MT, sc.resolution_magnitude, "{}", p.name);
            assert_eq!((p.history.resolution_mt, p.history.field_mt), (0.1, 4.0), "the numbers as written");
            for (m, s) in p.history.moves.iter().zip(&sc.steps) {
                match (m, &s.action) {
                    (Move::Reprogram { to_deg, .. }, Action::Reprogram { to, .. }) => {
                        assert_eq!(to_deg.to_radians(), *to)
                    }
                    (Move::Field { to_deg, magnitude_mt }, Action::Field { to_angle, to_magnitude }) => {
                        assert_eq!(to_deg.map(f64::to_radians), *to_angle);
                        assert_eq!(magnitude_mt.map(|m| m * MT), *to_magnitude);
                    }
                    other => panic!("{other:?}"),
                }
            }
        }
    }
}
