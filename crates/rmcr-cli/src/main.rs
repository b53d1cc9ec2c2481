//! `rmcr` — the command-line front end of the rmcr library.
//!
//! Each subcommand lives in its own file under `commands/`; figures are drawn by
//! `figures/`. Results go to stdout (JSON with `--json`), progress and logs to stderr.

mod commands;
mod figures;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Design, simulate and operate reprogrammable magnetic continuum robots.
#[derive(Parser)]
#[command(name = "rmcr", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One equilibrium, reached by ramping the field up from the straight robot.
    Solve(commands::solve::Args),
    /// Inverse kinematics: controls that put the tip at a target, along a checked path.
    Ik(commands::ik::Args),
    /// Planning: the fastest scenario on a lattice of controls to a target tip (modules attached).
    Plan(commands::plan::Args),
    /// Fit moduli, magnet moments and the base angle to measurements along one path.
    Calibrate(commands::calibrate::Args),
    /// Track a tip path in time: resolved-rate control, closed loop on the simulated robot.
    Track(commands::track::Args),
    /// The actuation schedule of a scenario: coil and SMA currents over time, checked.
    Schedule(commands::schedule::Args),
    /// List the built-in robots.
    Robots(commands::robots::Args),
    /// Validate a robot file and summarise it.
    Check(commands::check::Args),
    /// Design MRM parts: `design spring` scans the steel-wire preload spring.
    Design(commands::design::Args),
    /// The SMA spring on the paper's test rig: `sma response`, `sma sweep` (Figs. 6–7).
    Sma(commands::sma::Args),
    /// One MRM driven by a heating profile: `mrm simulate` (magnet angle over time).
    Mrm(commands::mrm::Args),
    /// Least-squares fit of spring stiffness data (y = a/x, linear, power).
    Fit(commands::fit::Args),
    /// Follow a scenario (built-in name or file) and report frames, events and figures.
    Simulate(commands::simulate::Args),
    /// Compare RMCR and MCR workspaces: the paper's sequences and a full sweep.
    Workspace(commands::workspace::Args),
    /// Run the paper's experiments and write every figure and the summary table.
    Reproduce(commands::reproduce::Args),
    /// Field and gradient of coils and magnets at points; `field map` plots a plane.
    Field(commands::field::Args),
    /// Currents of a three-axis coil system.
    Coils(commands::coils::Args),
    /// The interactive robot in the browser: sliders, followed equilibria, scenarios.
    Serve(commands::serve::Args),
    /// Every equilibrium along one control: branches, folds, branch points, hysteresis.
    Branches(commands::branches::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(a) => commands::solve::run(a),
        Command::Ik(a) => commands::ik::run(a),
        Command::Plan(a) => commands::plan::run(a),
        Command::Calibrate(a) => commands::calibrate::run(a),
        Command::Track(a) => commands::track::run(a),
        Command::Schedule(a) => commands::schedule::run(a),
        Command::Robots(a) => commands::robots::run(a),
        Command::Check(a) => commands::check::run(a),
        Command::Design(a) => commands::design::run(a),
        Command::Sma(a) => commands::sma::run(a),
        Command::Mrm(a) => commands::mrm::run(a),
        Command::Fit(a) => commands::fit::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Workspace(a) => commands::workspace::run(a),
        Command::Reproduce(a) => commands::reproduce::run(a),
        Command::Field(a) => commands::field::run(a),
        Command::Coils(a) => commands::coils::run(a),
        Command::Serve(a) => commands::serve::run(a),
        Command::Branches(a) => commands::branches::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            // a refused flag or argument exits 2, as clap's own refusals do
            if matches!(e, commands::CliError::Flag(..)) { ExitCode::from(2) } else { ExitCode::FAILURE }
        }
    }
}
