//! `rmcr serve`: the interactive robot in the browser (crate `rmcr-server`).

use super::{CliError, CliResult};
use crate::figures::robot::{Scene, svg};
use rmcr::models::Equilibrium;
use rmcr::robot::Robot;
use rmcr_server::ServerConfig;
use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

/// Flags of `rmcr serve`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot of new sessions: a built-in name or a robot file (default paper-rmcr).
    #[arg(long, conflicts_with = "scenario")]
    robot: Option<String>,
    /// Scenario to offer first (built-in name or file): new sessions start at its robot
    /// and initial field, ready to play it.
    #[arg(long)]
    scenario: Option<String>,
    /// Port; 0 picks a free one (the URL printed says which).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on. Anything but loopback exposes the server to the network.
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// Open the page in the desktop's browser (xdg-open / open).
    #[arg(long)]
    open: bool,
}

/// The SVG export: the figure `rmcr solve --svg` draws.
fn draw(robot: &Robot, eq: &Equilibrium, field_mt: f64, field_deg: f64, title: &str) -> String {
    svg(&Scene { robot, eq, field_mt, field_deg, title: title.to_string() })
}

pub fn run(args: Args) -> CliResult {
    let mut config = ServerConfig::new(args.robot.as_deref(), args.scenario.as_deref())?;
    config.svg = Some(Arc::new(draw));
    let addr = SocketAddr::new(args.host, args.port);
    let open = args.open;
    rmcr_server::run_blocking(config, addr, |bound| {
        let host = if bound.ip().is_unspecified() { "127.0.0.1".to_string() } else { bound.ip().to_string() };
        let host = if bound.is_ipv6() && !bound.ip().is_unspecified() { format!("[{host}]") } else { host };
        let url = format!("http://{host}:{}/", bound.port());
        // stdout carries the URL alone (scripts read it); the rest goes to stderr
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{url}");
        let _ = out.flush();
        eprintln!("rmcr serve: listening on {bound} — open {url} (Ctrl-C stops)");
        if !bound.ip().is_loopback() {
            eprintln!("rmcr serve: warning: {} is reachable from other machines", bound.ip());
        }
        if open {
            let opener = if cfg!(target_os = "macos") { "open" } else { "xdg-open" };
            if let Err(e) = std::process::Command::new(opener).arg(&url).spawn() {
                eprintln!("rmcr serve: --open: could not run {opener}: {e}; open {url} yourself");
            }
        }
    })
    .map_err(|e| CliError::Flag(format!("--host {} --port {}", args.host, args.port), e.to_string()))
}
