//! What the API returns about a session, in file units (mm, degrees, mT).

use crate::follower::{Controls, Step, StepEvent};
use crate::session::{LoggedEvent, RobotRef, Session};
use rmcr::models::Equilibrium;
use rmcr::robot::{Part, Robot};
use rmcr::units::{MM, MT};
use serde::Serialize;

/// A module as the page draws and controls it.
#[derive(Debug, Clone, Serialize)]
pub struct ModuleView {
    /// Name.
    pub name: String,
    /// Whether its psi can be set.
    pub reprogrammable: bool,
    /// Body length, mm.
    pub length_mm: f64,
    /// Body diameter, mm.
    pub diameter_mm: f64,
    /// Its psi in the robot file, degrees.
    pub file_psi_deg: f64,
    /// Magnet moment, mA·m² (A·m² × 1000).
    pub moment_ma_m2: f64,
}

/// The robot, for drawing to scale.
#[derive(Debug, Clone, Serialize)]
pub struct RobotView {
    /// Robot name.
    pub name: String,
    /// How exports name it.
    #[serde(flatten)]
    pub reference: RobotRef,
    /// Total length, mm.
    pub length_mm: f64,
    /// Largest segment outer diameter, mm (the drawn rod width).
    pub rod_diameter_mm: f64,
    /// Base position, mm.
    pub base_mm: [f64; 2],
    /// Base tangent angle, degrees CCW from +x.
    pub base_angle_deg: f64,
    /// Modules, base to tip.
    pub modules: Vec<ModuleView>,
    /// Segment names and outer diameters (mm), base to tip.
    pub segments: Vec<(String, f64)>,
}

impl RobotView {
    /// The view of `robot`.
    pub fn new(robot: &Robot, reference: &RobotRef) -> RobotView {
        RobotView {
            name: robot.name.clone(),
            reference: reference.clone(),
            length_mm: robot.length() / MM,
            rod_diameter_mm: robot.segments().map(|s| s.outer_diameter / MM).fold(0.0, f64::max),
            base_mm: [robot.base.position.x / MM, robot.base.position.y / MM],
            base_angle_deg: robot.base.angle.to_degrees(),
            modules: robot
                .parts
                .iter()
                .filter_map(|p| match p {
                    Part::Module(m) => Some(ModuleView {
                        name: m.name.clone(),
                        reprogrammable: m.reprogrammable,
                        length_mm: m.length / MM,
                        diameter_mm: m.diameter / MM,
                        file_psi_deg: m.psi.to_degrees(),
                        moment_ma_m2: m.magnet.moment * 1e3,
                    }),
                    Part::Segment(_) => None,
                })
                .collect(),
            segments: robot.segments().map(|s| (s.name.clone(), s.outer_diameter / MM)).collect(),
        }
    }
}

/// One module's psi.
#[derive(Debug, Clone, Serialize)]
pub struct PsiView {
    /// Module name.
    pub module: String,
    /// psi, degrees.
    pub psi_deg: f64,
}

/// The controls in file units.
#[derive(Debug, Clone, Serialize)]
pub struct ControlsView {
    /// Field magnitude, mT.
    pub field_mt: f64,
    /// Field direction, degrees CCW from +x (unwrapped).
    pub field_deg: f64,
    /// Every module's psi, base to tip.
    pub psi: Vec<PsiView>,
}

impl ControlsView {
    /// A session's controls as typed (the numbers of its path, not converted back from SI).
    pub fn typed(s: &Session) -> ControlsView {
        let (field_mt, field_deg, psi) = s.history.user_controls(s.follower.robot());
        ControlsView {
            field_mt,
            field_deg,
            psi: psi.into_iter().map(|(module, psi_deg)| PsiView { module, psi_deg }).collect(),
        }
    }

    /// The view of `c` (converted from SI).
    pub fn new(c: &Controls) -> ControlsView {
        ControlsView {
            field_mt: c.magnitude / MT,
            field_deg: c.angle.to_degrees(),
            psi: c
                .module_names()
                .zip(&c.psi)
                .map(|(n, p)| PsiView { module: n.to_string(), psi_deg: p.to_degrees() })
                .collect(),
        }
    }
}

/// A session's state as the page shows it.
#[derive(Debug, Clone, Serialize)]
pub struct StateView {
    /// Session id.
    pub session: String,
    /// `rod` or `pcc`.
    pub model: &'static str,
    /// The robot.
    pub robot: RobotView,
    /// Present controls.
    pub controls: ControlsView,
    /// Present equilibrium (full report; tip angle unwrapped along the path).
    pub equilibrium: Equilibrium,
    /// Moves in the session's path.
    pub moves: usize,
    /// The tip trace, oldest first (full views only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace_mm: Option<Vec<[f64; 2]>>,
    /// The event log (full views only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub events: Option<Vec<LoggedEvent>>,
}

impl StateView {
    /// The state of `s`, with its trace and log when `full`.
    pub fn new(id: &str, s: &Session, full: bool) -> StateView {
        Self::with_equilibrium(id, s, full, s.follower.equilibrium())
    }

    /// As [`StateView::new`], with the present equilibrium's report already at hand.
    pub fn with_equilibrium(id: &str, s: &Session, full: bool, equilibrium: Equilibrium) -> StateView {
        StateView {
            session: id.to_string(),
            model: s.follower.kind().name(),
            robot: RobotView::new(s.follower.robot(), &s.robot_ref),
            controls: ControlsView::typed(s),
            equilibrium,
            moves: s.history.moves.len(),
            trace_mm: full.then(|| s.trace.iter().copied().collect()),
            events: full.then(|| s.events.iter().cloned().collect()),
        }
    }
}

/// The answer to a move.
#[derive(Debug, Clone, Serialize)]
pub struct MoveView {
    /// The state reached (without trace and log: see `step`).
    pub state: StateView,
    /// What the move met.
    pub step: StepView,
}

/// A move's path.
#[derive(Debug, Clone, Serialize)]
pub struct StepView {
    /// Move number in the session's path.
    #[serde(rename = "move")]
    pub move_index: usize,
    /// Increments followed.
    pub increments: usize,
    /// Events met.
    pub events: Vec<StepEvent>,
    /// Tip at the end of each increment, mm.
    pub trace_mm: Vec<[f64; 2]>,
    /// Server time spent following, ms.
    pub solve_ms: f64,
}

impl StepView {
    /// The view of `step`, move `move_index`, that took `solve_ms`.
    pub fn new(step: Step, move_index: usize, solve_ms: f64) -> StepView {
        StepView { move_index, increments: step.increments, events: step.events, trace_mm: step.trace_mm, solve_ms }
    }
}
