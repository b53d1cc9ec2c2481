//! Request bodies, parsed strictly (unknown fields are errors) and checked against the
//! limits before anything is solved.

use super::ApiError;
use crate::limits::Limits;
use crate::session::{Move, RobotRef};
use rmcr::models::ModelKind;
use rmcr::robot::Robot;
use rmcr::units::MM;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;

/// Parses a JSON body; an empty body is `{}`.
pub fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    let body = if body.iter().all(u8::is_ascii_whitespace) { b"{}".as_slice() } else { body };
    serde_json::from_slice(body)
        .map_err(|e| ApiError::bad_request(format!("the request body is not what this route takes: {e}")))
}

/// The model called `name`.
pub fn model_kind(name: &str) -> Result<ModelKind, ApiError> {
    ModelKind::from_name(name).map_err(ApiError::invalid)
}

/// `POST /api/sessions`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreateRequest {
    /// `rod` (default) or `pcc`.
    pub model: Option<String>,
}

/// `POST /api/sessions/{id}/model`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRequest {
    /// `rod` or `pcc`.
    pub model: String,
}

/// `POST /api/sessions/{id}/move`: one control, as one scenario step moves it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveRequest {
    /// Target field magnitude, mT.
    pub field_mt: Option<f64>,
    /// Target field direction, degrees.
    pub field_deg: Option<f64>,
    /// Target psi of one module, degrees: `{"MRM-1": -90}`.
    pub psi_deg: Option<BTreeMap<String, f64>>,
}

impl MoveRequest {
    /// The move, or why it is not one.
    pub fn into_move(self, limits: &Limits) -> Result<Move, ApiError> {
        let angle = |what: &str, v: f64| {
            if v.is_finite() && v.abs() <= limits.angle_deg {
                Ok(v)
            } else {
                Err(ApiError::unprocessable(format!(
                    "{what} = {v} is out of range: −{0} ≤ angle ≤ {0} degrees",
                    limits.angle_deg
                )))
            }
        };
        match self.psi_deg {
            Some(psi) => {
                if self.field_mt.is_some() || self.field_deg.is_some() {
                    return Err(ApiError::unprocessable(
                        "a move turns one psi or the field, not both (one move is one scenario step)",
                    ));
                }
                let mut it = psi.into_iter();
                match (it.next(), it.next()) {
                    (Some((module, v)), None) => {
                        Ok(Move::Reprogram { to_deg: angle(&format!("psi_deg.{module}"), v)?, module })
                    }
                    _ => Err(ApiError::unprocessable("psi_deg names exactly one module per move: {\"MRM-1\": -90}")),
                }
            }
            None => {
                if self.field_mt.is_none() && self.field_deg.is_none() {
                    return Err(ApiError::unprocessable("a move needs field_mt, field_deg or psi_deg"));
                }
                if let Some(m) = self.field_mt
                    && !(m.is_finite() && (0.0..=limits.field_mt).contains(&m))
                {
                    return Err(ApiError::unprocessable(format!(
                        "field_mt = {m} is out of range: 0 ≤ field ≤ {} mT",
                        limits.field_mt
                    )));
                }
                let to_deg = self.field_deg.map(|a| angle("field_deg", a)).transpose()?;
                Ok(Move::Field { to_deg, magnitude_mt: self.field_mt })
            }
        }
    }
}

/// `POST /api/sessions/{id}/robot`: a built-in robot, or a robot file's text.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotRequest {
    /// A built-in robot's name.
    pub builtin: Option<String>,
    /// The file's name (errors and exports name it).
    pub file_name: Option<String>,
    /// The file's TOML text.
    pub toml: Option<String>,
}

impl RobotRequest {
    /// The robot, or its errors (located by file, line and key).
    pub fn load(self, limits: &Limits) -> Result<(Robot, RobotRef), ApiError> {
        let (robot, robot_ref) = match (self.builtin, self.toml) {
            (Some(name), None) => {
                let robot = Robot::builtin(&name).map_err(ApiError::invalid)?;
                (robot, RobotRef { reference: name, builtin: true })
            }
            (None, Some(text)) => {
                let name = self.file_name.unwrap_or_else(|| "robot.toml".into());
                // the base name only: the browser's file, not a path on this machine
                let name =
                    name.rsplit(['/', '\\']).next().filter(|n| !n.is_empty()).unwrap_or("robot.toml").to_string();
                let robot = rmcr::robot::file::from_toml_str(&text, &name).map_err(ApiError::invalid)?;
                (robot, RobotRef { reference: name, builtin: false })
            }
            _ => return Err(ApiError::unprocessable("give either builtin = NAME or toml = TEXT (with file_name)")),
        };
        let length_mm = robot.length() / MM;
        if length_mm > limits.robot_length_mm {
            return Err(ApiError::unprocessable(format!(
                "the robot is {length_mm:.0} mm long; this server takes robots up to {} mm",
                limits.robot_length_mm
            )));
        }
        if robot.parts.len() > limits.robot_parts {
            return Err(ApiError::unprocessable(format!(
                "the robot has {} parts; this server takes up to {}",
                robot.parts.len(),
                limits.robot_parts
            )));
        }
        Ok((robot, robot_ref))
    }
}
