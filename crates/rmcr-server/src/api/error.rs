//! Every failure the API answers with: a status and a JSON body
//! `{"error": "...", "kind": "...", "file", "line", "key"}` (the last three for errors
//! located in a robot file).

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// A failed request.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ApiError {
    /// HTTP status.
    #[serde(skip)]
    pub status: StatusCode,
    /// What went wrong and what to do.
    pub error: String,
    /// `bad_request`, `invalid`, `robot_file`, `solver`, `not_found`, `too_large`,
    /// `conflict`, `busy`, `internal`.
    pub kind: &'static str,
    /// File named by a located input error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Its one-based line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// Its key.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
}

impl ApiError {
    fn new(status: StatusCode, kind: &'static str, error: impl Into<String>) -> ApiError {
        ApiError { status, error: error.into(), kind, file: None, line: None, key: None }
    }

    /// 400: the request itself is malformed (not JSON, unknown or missing fields).
    pub fn bad_request(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, "bad_request", msg)
    }

    /// 422: well-formed but not acceptable (unknown module, a value out of range).
    pub fn unprocessable(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid", msg)
    }

    /// 422 from a library error about the request's values (a robot file's errors keep
    /// their file, line and key).
    pub fn invalid(e: rmcr::Error) -> ApiError {
        match &e {
            rmcr::Error::Input { file, line, key, .. } => ApiError {
                file: Some(file.clone()),
                line: *line,
                key: (!key.is_empty()).then(|| key.clone()),
                ..ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "robot_file", e.to_string())
            },
            _ => ApiError::unprocessable(e.to_string()),
        }
    }

    /// 422: the model cannot represent this robot.
    pub fn model(e: rmcr::Error) -> ApiError {
        ApiError::invalid(e)
    }

    /// 422: the solver failed along the path; the session stays where it was.
    pub fn solver(e: rmcr::Error) -> ApiError {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "solver",
            format!("{e} — the robot stays at its last equilibrium"),
        )
    }

    /// 404.
    pub fn not_found(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::NOT_FOUND, "not_found", msg)
    }

    /// 409: the session cannot take this now.
    pub fn conflict(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::CONFLICT, "conflict", msg)
    }

    /// 413.
    pub fn too_large(limit: usize) -> ApiError {
        ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "too_large",
            format!("the request body is larger than the limit of {} KiB", limit / 1024),
        )
    }

    /// 503: no room for another session.
    pub fn busy(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "busy", msg)
    }

    /// 500: a bug; the server goes on.
    pub fn internal(msg: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", msg)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, axum::Json(&self)).into_response()
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.error, self.status)
    }
}
