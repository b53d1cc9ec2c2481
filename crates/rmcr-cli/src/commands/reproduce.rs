//! `rmcr reproduce`: runs the paper's experiments that rmcr models, on built-in defaults,
//! and writes every figure plus `summary.json` and `summary.md` (quantity | paper | rmcr |
//! note).
//!
//! Each experiment is a function `fn(&Path) -> Result<Vec<SummaryRow>, CliError>` that
//! writes its figures into the output folder and returns its rows; adding one is one line
//! in [`EXPERIMENTS`].

use super::simulate::{run_scenario, write_figures};
use super::workspace::{sweeps, write_comparison_figures, write_sweep_outputs};
use super::{CliError, CliResult, SummaryRow, print_json, write_file};
use rmcr::models::EventKind;
use rmcr::scenario::Simulation;
use rmcr::scenario::compare::Comparison;
use rmcr::scenario::sweep::SweepGrid;
use std::path::{Path, PathBuf};

/// Flags of `rmcr reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "out/reproduce", value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summary rows as JSON.
    #[arg(long)]
    pub json: bool,
}

/// An experiment: writes its figures under the folder, returns its summary rows.
pub type Experiment = fn(&Path) -> Result<Vec<SummaryRow>, CliError>;

/// The experiments, in the order of the summary table.
pub const EXPERIMENTS: &[(&str, Experiment)] = &[
    ("motion sequence and workspace (Figs. 9–11)", sequences),
    ("workspace sweep (beyond the paper)", workspace_sweep),
    ("MRM mechanism (Figs. 3, 6–8)", super::mechanism_report::write_mechanism_figures),
    ("reprogramming by heating on the robot (Figs. 7, 9)", super::heat_report::heat_cool),
];

fn row(quantity: &str, paper: &str, rmcr: String, note: &str) -> SummaryRow {
    SummaryRow { quantity: quantity.into(), paper: paper.into(), rmcr, note: note.into() }
}

fn count(sim: &Simulation, kind: EventKind, step_prefix: &str) -> usize {
    sim.events.iter().filter(|e| e.kind == kind && e.step.starts_with(step_prefix)).count()
}

/// Fig. 9 sequence on the RMCR, and the Figs. 10–11 comparison with the MCR.
pub fn sequences(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    let (rs, rsim) = run_scenario("paper-sequence", None)?;
    let (ms, msim) = run_scenario("paper-mcr-sequence", None)?;
    write_figures(out, "rmcr-", &rs, &rsim)?;
    write_figures(out, "mcr-", &ms, &msim)?;
    write_comparison_figures(out, (&rs, &rsim), (&ms, &msim))?;
    let c = Comparison::new(&rsim, &msim, rs.robot.base.angle.to_degrees());
    let (r, m) = (&c.rmcr, &c.mcr);
    let (rb, mb) = (&c.rmcr_with_base_rotation, &c.mcr_with_base_rotation);
    let model = format!("{} model, 4 mT, 1° increments", c.model);
    let contact = if rsim.frames.iter().any(|f| !f.contacts.is_empty()) || !rsim.events.is_empty() {
        model.clone()
    } else {
        format!("{model}; this model has no magnet–magnet attraction or contact, so no attach/detach can occur")
    };
    let attach = count(&rsim, EventKind::Attach, "Step-1") + count(&rsim, EventKind::Attach, "Step-2");
    let final_angle = rsim.summary.final_tip_angle_deg;
    let mirror = "joined with the mirror image (base turned 180° about its axis, a ↦ 180° − a); the paper's −166…343 is symmetric about ≈ 90°, as such a union is";
    Ok(vec![
        row(
            "RMCR tip angle range, sequence as run (deg)",
            "−166 … 343",
            format!("{:.0} … {:.0}", r.min_deg, r.max_deg),
            &format!("{model}; unwrapped tip angle along paper-sequence"),
        ),
        row(
            "MCR tip angle range, sequence as run (deg)",
            "0 … 173",
            format!("{:.0} … {:.0}", m.min_deg, m.max_deg),
            &format!("{model}; paper-mcr-sequence (field steps only)"),
        ),
        row(
            "tip-direction range increase, RMCR over MCR (%)",
            "193",
            format!("{:.0}", c.increase_percent),
            "(range_RMCR − range_MCR) / range_MCR; the paper's own ranges give 194",
        ),
        row(
            "RMCR tip angle range with the base rotation (deg)",
            "−166 … 343",
            format!("{:.0} … {:.0}", rb.min_deg, rb.max_deg),
            mirror,
        ),
        row(
            "MCR tip angle range with the base rotation (deg)",
            "0 … 173",
            format!("{:.0} … {:.0}", mb.min_deg, mb.max_deg),
            mirror,
        ),
        row(
            "range increase with the base rotation (%)",
            "193",
            format!("{:.0}", c.increase_with_base_rotation_percent),
            "as above, on the joined ranges",
        ),
        row(
            "tip bounding box, RMCR / MCR (mm)",
            "RMCR more centralised",
            format!(
                "{:.0} × {:.0} / {:.0} × {:.0}",
                c.rmcr_tip_spread_mm[0], c.rmcr_tip_spread_mm[1], c.mcr_tip_spread_mm[0], c.mcr_tip_spread_mm[1]
            ),
            "width × height of the tip positions along each sequence",
        ),
        row("modules attach by the end of Step-2", "yes (Fig. 9b)", format!("{attach} attach event(s)"), &contact),
        row(
            "modules stay together in Step-3 / separate in Step-4",
            "yes / yes (Fig. 9c–f)",
            format!(
                "{} detach in Step-3 / {} detach in Step-4",
                count(&rsim, EventKind::Detach, "Step-3"),
                count(&rsim, EventKind::Detach, "Step-4")
            ),
            &contact,
        ),
        row(
            "tip angle after Step-5 (deg)",
            "90 (straight, Fig. 9g)",
            format!("{final_angle:.1}"),
            "the sequence is reversible when no branch jump is left behind",
        ),
    ])
}

/// The full sweep at 15° (field direction × both psi), RMCR vs MCR.
pub fn workspace_sweep(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    let rs = super::simulate::load("paper-sequence")?;
    let ms = super::simulate::load("paper-mcr-sequence")?;
    let grid = SweepGrid::new(rs.field_magnitude * 1e3, 15.0, [-180.0, 180.0], 1.0)?;
    let (a, b) = sweeps(&rs, &ms, (rs.model, ms.model), &grid, true)?;
    write_sweep_outputs(out, &a, &b)?;
    let note = format!(
        "{} model, {} mT; field direction 0–360° × every psi −180…180°, 15° grid; each point ramped up from the straight robot",
        a.model, grid.field_mt
    );
    Ok(vec![
        row(
            "reachable tip area, RMCR / MCR (mm², 1 mm cells)",
            "—",
            format!("{:.0} / {:.0}", a.stats.reachable_area_mm2, b.stats.reachable_area_mm2),
            &note,
        ),
        row(
            "tip angle range over the sweep, RMCR / MCR (deg)",
            "—",
            format!(
                "{:.0} … {:.0} / {:.0} … {:.0}",
                a.stats.tip_angle_min_deg,
                a.stats.tip_angle_max_deg,
                b.stats.tip_angle_min_deg,
                b.stats.tip_angle_max_deg
            ),
            &note,
        ),
        row(
            "tip directions reached, RMCR / MCR (% of a turn, 15° bins)",
            "—",
            format!("{:.0} / {:.0}", 100.0 * a.stats.direction_coverage, 100.0 * b.stats.direction_coverage),
            &note,
        ),
    ])
}

/// The summary table in Markdown.
pub fn markdown(rows: &[SummaryRow]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut md = String::from(
        "# rmcr reproduce — the paper's numbers beside rmcr's\n\n| quantity | paper | rmcr | note |\n|---|---|---|---|\n",
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            cell(&r.quantity),
            cell(&r.paper),
            cell(&r.rmcr),
            cell(&r.note)
        ));
    }
    md
}

pub fn run(args: Args) -> CliResult {
    let out = &args.out;
    let mut rows = Vec::new();
    for (name, experiment) in EXPERIMENTS {
        eprintln!("running {name} …");
        rows.extend(experiment(out)?);
    }
    let json = serde_json::to_string_pretty(&rows).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    write_file(&out.join("summary.json"), &json)?;
    let md = markdown(&rows);
    write_file(&out.join("summary.md"), &md)?;
    if args.json {
        return print_json(&rows);
    }
    print!("{md}");
    println!("\nwrote figures, summary.json and summary.md to {}", out.display());
    Ok(())
}
