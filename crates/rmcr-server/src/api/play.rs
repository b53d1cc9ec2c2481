//! `POST /api/sessions/{id}/play`: a scenario followed in the session, its frames streamed
//! as they are computed (NDJSON: one JSON object a line).
//!
//! Lines: `start` (scenario, model, robot, steps), then `frame` per increment (the step,
//! the controls, the light equilibrium) and `event` per event, and last `end` (the full
//! state) or `error`. The session becomes the scenario's path: it can be moved on from
//! there, and exported. A client that goes away stops the playback at the end of the step
//! under way; the session keeps the steps completed.

use super::view::{ControlsView, RobotView, StateView};
use super::{ApiError, Body, Shared, bytes, requests};
use crate::config::Playable;
use crate::session::{History, LoggedEvent, Session};
use axum::extract::Path;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use std::cell::Cell;
use std::convert::Infallible;
use tokio::sync::mpsc;

/// The body of a play request.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayRequest {
    /// A scenario the page lists (`GET /api/info`).
    pub scenario: String,
}

pub(super) async fn play(
    axum::extract::State(app): Shared,
    Path(id): Path<String>,
    body: Body,
) -> Result<Response, ApiError> {
    let req: PlayRequest = requests::parse(&bytes(body, app.config.limits.body_bytes)?)?;
    let Some(playable) = app.config.scenario(&req.scenario).cloned() else {
        let mut valid: Vec<&str> = app.config.scenarios.iter().map(|p| p.name.as_str()).collect();
        valid.sort();
        let why = app.config.unplayable.iter().find(|(n, _)| *n == req.scenario).map(|(_, w)| w.clone());
        return Err(ApiError::unprocessable(
            why.unwrap_or_else(|| format!("unknown scenario '{}'; playable: {}", req.scenario, valid.join(", "))),
        ));
    };
    let handle = app.sessions.get(&id)?;
    let (tx, rx) = mpsc::channel::<String>(64);
    tokio::task::spawn_blocking(move || {
        let mut guard = match handle.lock() {
            Ok(g) => g,
            Err(_) => {
                let _ = tx.blocking_send(line("error", &ApiError::internal("this session was lost; reload the page")));
                return;
            }
        };
        run(&id, &mut guard, &playable, &tx);
    });
    let stream =
        futures_util::stream::unfold(rx, |mut rx| async move { rx.recv().await.map(|l| (Ok::<_, Infallible>(l), rx)) });
    Ok((
        [(header::CONTENT_TYPE, "application/x-ndjson"), (header::CACHE_CONTROL, "no-store")],
        axum::body::Body::from_stream(stream),
    )
        .into_response())
}

/// One NDJSON line `{"type": kind, ...value}`.
fn line<T: serde::Serialize>(kind: &str, value: &T) -> String {
    let mut v = serde_json::to_value(value).unwrap_or_else(|e| serde_json::json!({ "error": e.to_string() }));
    if let Some(map) = v.as_object_mut() {
        map.insert("type".into(), kind.into());
    }
    let mut s = v.to_string();
    s.push('\n');
    s
}

/// Follows `p` in `session` (replaced by the scenario's path), sending lines to `tx`.
fn run(id: &str, session: &mut Session, p: &Playable, tx: &mpsc::Sender<String>) {
    let open = Cell::new(true);
    let send = |s: String| {
        if open.get() && tx.blocking_send(s).is_err() {
            open.set(false);
        }
    };
    let kind = session.follower.kind();
    let start = History { moves: Vec::new(), ..p.history.clone() };
    let mut s = match Session::new(&p.robot, p.robot_ref.clone(), kind, start, session.limits()) {
        Ok(s) => s,
        Err(e) => return send(line("error", &e)),
    };
    send(line(
        "start",
        &serde_json::json!({
            "scenario": p.name,
            "model": kind.name(),
            "robot": RobotView::new(&p.robot, &p.robot_ref),
            "steps": p.step_names,
        }),
    ));
    let frame0 = StateView::new(id, &s, true);
    send(line(
        "frame",
        &serde_json::json!({ "step": "start", "controls": frame0.controls, "equilibrium": frame0.equilibrium }),
    ));
    for e in &s.events {
        send(line("event", &serde_json::json!({ "step": "start", "event": e })));
    }
    for (i, (m, name)) in p.history.moves.iter().zip(&p.step_names).enumerate() {
        let result = s.apply_streamed(m.clone(), &mut |inc| {
            send(line(
                "frame",
                &serde_json::json!({
                    "step": name,
                    "controls": ControlsView::new(inc.controls),
                    "equilibrium": inc.equilibrium,
                }),
            ));
            for e in inc.events {
                let logged = LoggedEvent { move_index: i + 1, event: e.clone() };
                send(line("event", &serde_json::json!({ "step": name, "event": logged })));
            }
        });
        if let Err(e) = result {
            let mut e = e;
            e.error = format!("step '{name}': {}", e.error);
            send(line("error", &e));
            break;
        }
        if !open.get() {
            break;
        }
    }
    *session = s;
    send(line("end", &StateView::new(id, session, true)));
}
