//! # rmcr-server — the interactive robot of `rmcr serve`
//!
//! An HTTP server (axum on tokio) with one page — plain HTML, CSS and JavaScript compiled
//! into the binary — and the JSON API under `/api/` that the page uses and scripts can too
//! (docs/serve.md). Each browser tab has its own session: a robot whose equilibrium is
//! *followed* along every move of a slider from the state the previous move left, as a
//! scenario step does (the robot is path dependent: snaps, attach and detach), never
//! re-solved from straight.
//!
//! - [`follower`]: the stateful follower (controls, increments, events);
//! - [`session`]: a tab's robot, path and log, and the bounded store of sessions;
//! - [`api`]: routes, requests, views, streamed playback of scenarios;
//! - [`config`], [`limits`]: what a server starts with and what it accepts.
#![warn(missing_docs)]

pub mod api;
mod assets;
pub mod config;
pub mod follower;
pub mod limits;
pub mod session;

pub use config::{ServerConfig, SvgRenderer};
pub use limits::Limits;

use api::App;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

/// The whole application: the page's assets and the API.
pub fn router(config: ServerConfig) -> axum::Router {
    let app = Arc::new(App { sessions: session::Sessions::new(config.limits.clone()), config });
    spawn_expiry(&app);
    assets::routes().merge(api::routes(app))
}

/// Drops idle sessions once a minute (they are also dropped when the store is full).
fn spawn_expiry(app: &Arc<App>) {
    let weak = Arc::downgrade(app);
    if let Ok(rt) = tokio::runtime::Handle::try_current() {
        rt.spawn(async move {
            let mut tick = tokio::time::interval(Duration::from_secs(60));
            loop {
                tick.tick().await;
                match weak.upgrade() {
                    Some(app) => {
                        app.sessions.expire();
                    }
                    None => break,
                }
            }
        });
    }
}

/// Binds `addr` and serves until Ctrl-C, calling `on_ready` with the bound address (port 0
/// picks a free one). Builds its own tokio runtime.
pub fn run_blocking(config: ServerConfig, addr: SocketAddr, on_ready: impl FnOnce(SocketAddr)) -> std::io::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(addr).await?;
        on_ready(listener.local_addr()?);
        let shutdown = async {
            let _ = tokio::signal::ctrl_c().await;
        };
        axum::serve(listener, router(config)).with_graceful_shutdown(shutdown).await
    })
}
