//! The JSON API under `/api/` (docs/serve.md): sessions, moves, model and robot choice,
//! scenario playback (streamed), exports.
//!
//! Every request is validated before anything is solved; solves run on the blocking pool,
//! one request at a time per session.

mod error;
mod play;
mod requests;
pub mod view;

pub use error::ApiError;

use crate::config::ServerConfig;
use crate::session::{Session, Sessions};
use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use requests::{CreateRequest, ModelRequest, MoveRequest, RobotRequest};
use rmcr::models::ModelKind;
use std::sync::Arc;
use std::time::Instant;
use view::{MoveView, StateView, StepView};

/// What every handler shares.
pub struct App {
    /// Live sessions.
    pub sessions: Sessions,
    /// How the server was started.
    pub config: ServerConfig,
}

type Shared = State<Arc<App>>;
type Body = Result<Bytes, BytesRejection>;

/// The API routes, under `/api`.
pub fn routes(app: Arc<App>) -> Router {
    let limit = app.config.limits.body_bytes;
    Router::new()
        .route("/api/info", get(info))
        .route("/api/sessions", post(create))
        .route("/api/sessions/{id}", get(state).delete(close))
        .route("/api/sessions/{id}/close", post(close))
        .route("/api/sessions/{id}/move", post(move_to))
        .route("/api/sessions/{id}/reset", post(reset))
        .route("/api/sessions/{id}/model", post(model))
        .route("/api/sessions/{id}/robot", post(robot))
        .route("/api/sessions/{id}/play", post(play::play))
        .route("/api/sessions/{id}/export/state.json", get(export_json))
        .route("/api/sessions/{id}/export/robot.svg", get(export_svg))
        .route("/api/sessions/{id}/export/scenario.toml", get(export_toml))
        .fallback(|| async { ApiError::not_found("no such API route; see docs/serve.md") })
        .layer(DefaultBodyLimit::max(limit))
        .with_state(app)
}

/// The request body, or the 4xx that says why it could not be read.
fn bytes(body: Body, limit: usize) -> Result<Bytes, ApiError> {
    body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::too_large(limit)
        } else {
            ApiError::bad_request(e.body_text())
        }
    })
}

/// Runs `f` on the blocking pool (solves take up to seconds).
async fn blocking<T: Send + 'static>(f: impl FnOnce() -> Result<T, ApiError> + Send + 'static) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f).await.map_err(|e| ApiError::internal(format!("the request's task failed: {e}")))?
}

/// Runs `f` with session `id` locked, on the blocking pool.
async fn with_session<T: Send + 'static>(
    app: &Arc<App>,
    id: String,
    f: impl FnOnce(&str, &mut Session) -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let handle = app.sessions.get(&id)?;
    let app = app.clone();
    blocking(move || {
        let mut guard = match handle.lock() {
            Ok(g) => g,
            Err(_) => {
                app.sessions.remove(&id);
                return Err(ApiError::internal("this session was lost in an internal error; reload the page"));
            }
        };
        f(&id, &mut guard)
    })
    .await
}

fn json<T: serde::Serialize>(status: StatusCode, value: &T) -> Response {
    (status, [(header::CACHE_CONTROL, "no-store")], axum::Json(value)).into_response()
}

async fn info(State(app): Shared) -> Response {
    let c = &app.config;
    let limits = &c.limits;
    json(
        StatusCode::OK,
        &serde_json::json!({
            "version": env!("CARGO_PKG_VERSION"),
            "models": ModelKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(),
            "default_model": c.model.name(),
            "robots": rmcr::robot::Robot::BUILTINS,
            "default_robot": c.robot_ref.reference,
            "scenarios": c.scenarios.iter().map(|p| serde_json::json!({"name": p.name, "steps": p.step_names})).collect::<Vec<_>>(),
            "unplayable_scenarios": c.unplayable.iter().map(|(n, why)| serde_json::json!({"name": n, "reason": why})).collect::<Vec<_>>(),
            "svg_export": c.svg.is_some(),
            "limits": {
                "sessions": limits.sessions,
                "idle_s": limits.idle.as_secs(),
                "evict_after_s": limits.evict_after.as_secs(),
                "body_bytes": limits.body_bytes,
                "field_mt": limits.field_mt,
                "angle_deg": limits.angle_deg,
                "history": limits.history,
                "robot_length_mm": limits.robot_length_mm,
                "robot_parts": limits.robot_parts,
            },
        }),
    )
}

async fn create(State(app): Shared, body: Body) -> Result<Response, ApiError> {
    let req: CreateRequest = requests::parse(&bytes(body, app.config.limits.body_bytes)?)?;
    let kind = match req.model {
        Some(m) => requests::model_kind(&m)?,
        None => app.config.model,
    };
    app.sessions.reserve()?;
    let a = app.clone();
    let session = blocking(move || {
        let c = &a.config;
        let history = crate::session::History::starting_at(c.start_field.0, c.start_field.1);
        Session::new(&c.robot, c.robot_ref.clone(), kind, history, &c.limits)
    })
    .await?;
    let mut view = StateView::new("", &session, true);
    view.session = app.sessions.insert(session)?;
    Ok(json(StatusCode::CREATED, &view))
}

async fn state(State(app): Shared, Path(id): Path<String>) -> Result<Response, ApiError> {
    let view = with_session(&app, id, |id, s| Ok(StateView::new(id, s, true))).await?;
    Ok(json(StatusCode::OK, &view))
}

async fn close(State(app): Shared, Path(id): Path<String>) -> Response {
    let existed = app.sessions.remove(&id);
    json(StatusCode::OK, &serde_json::json!({ "closed": existed }))
}

async fn move_to(State(app): Shared, Path(id): Path<String>, body: Body) -> Result<Response, ApiError> {
    let req: MoveRequest = requests::parse(&bytes(body, app.config.limits.body_bytes)?)?;
    let m = req.into_move(&app.config.limits)?;
    let view = with_session(&app, id, move |id, s| {
        let t0 = Instant::now();
        if m.apply(s.controls()).map_err(ApiError::invalid)? == *s.controls() {
            // nothing moves: no step, nothing added to the path
            let step = crate::follower::Step {
                equilibrium: s.follower.equilibrium(),
                events: Vec::new(),
                trace_mm: Vec::new(),
                increments: 0,
            };
            return Ok(MoveView {
                state: StateView::new(id, s, false),
                step: StepView::new(step, s.history.moves.len(), 0.0),
            });
        }
        let step = s.apply(m)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        let state = StateView::with_equilibrium(id, s, false, step.equilibrium.clone());
        Ok(MoveView { state, step: StepView::new(step, s.history.moves.len(), ms) })
    })
    .await?;
    Ok(json(StatusCode::OK, &view))
}

async fn reset(State(app): Shared, Path(id): Path<String>) -> Result<Response, ApiError> {
    let view = with_session(&app, id, |id, s| {
        s.reset()?;
        Ok(StateView::new(id, s, true))
    })
    .await?;
    Ok(json(StatusCode::OK, &view))
}

async fn model(State(app): Shared, Path(id): Path<String>, body: Body) -> Result<Response, ApiError> {
    let req: ModelRequest = requests::parse(&bytes(body, app.config.limits.body_bytes)?)?;
    let kind = requests::model_kind(&req.model)?;
    let view = with_session(&app, id, move |id, s| {
        if s.follower.kind() != kind {
            *s = s.with_model(kind)?;
        }
        Ok(StateView::new(id, s, true))
    })
    .await?;
    Ok(json(StatusCode::OK, &view))
}

async fn robot(State(app): Shared, Path(id): Path<String>, body: Body) -> Result<Response, ApiError> {
    let req: RobotRequest = requests::parse(&bytes(body, app.config.limits.body_bytes)?)?;
    let (robot, robot_ref) = req.load(&app.config.limits)?;
    let view = with_session(&app, id, move |id, s| {
        let (mt, deg, _) = s.history.user_controls(s.follower.robot());
        let history = crate::session::History::starting_at(mt, deg);
        *s = Session::new(&robot, robot_ref, s.follower.kind(), history, &s.limits().clone())?;
        Ok(StateView::new(id, s, true))
    })
    .await?;
    Ok(json(StatusCode::OK, &view))
}

async fn export_json(State(app): Shared, Path(id): Path<String>) -> Result<Response, ApiError> {
    let value = with_session(&app, id, |id, s| {
        let mut v = serde_json::to_value(StateView::new(id, s, true)).map_err(|e| ApiError::internal(e.to_string()))?;
        v["path"] = serde_json::json!({
            "field_mt": s.history.field_mt,
            "field_deg": s.history.field_deg,
            "resolution_deg": s.history.resolution_deg,
            "resolution_mt": s.history.resolution_mt,
            "moves": s.history.moves,
        });
        Ok(v)
    })
    .await?;
    Ok(attachment("application/json", "rmcr-state.json", serde_json::to_string_pretty(&value).unwrap_or_default()))
}

async fn export_svg(State(app): Shared, Path(id): Path<String>) -> Result<Response, ApiError> {
    let Some(render) = app.config.svg.clone() else {
        return Err(ApiError::not_found("this server draws no SVG (start it with `rmcr serve`)"));
    };
    let svg = with_session(&app, id, move |_, s| {
        let c = s.controls();
        let eq = s.follower.equilibrium();
        let (mt, deg) = (c.magnitude / rmcr::units::MT, c.angle.to_degrees());
        let title = format!("{} · {} model · rmcr serve", s.follower.robot().name, s.follower.kind().name());
        Ok(render(s.follower.robot(), &eq, mt, deg, &title))
    })
    .await?;
    Ok(attachment("image/svg+xml", "rmcr-robot.svg", svg))
}

async fn export_toml(State(app): Shared, Path(id): Path<String>) -> Result<Response, ApiError> {
    let text = with_session(&app, id, |_, s| {
        Ok(s.history.scenario_toml("rmcr-serve-session", &s.robot_ref, s.follower.kind().name()))
    })
    .await?;
    Ok(attachment("application/toml", "rmcr-session.toml", text))
}

fn attachment(content_type: &'static str, file: &str, body: String) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type.to_string()),
            (header::CONTENT_DISPOSITION, format!("attachment; filename=\"{file}\"")),
            (header::CACHE_CONTROL, "no-store".to_string()),
        ],
        body,
    )
        .into_response()
}
