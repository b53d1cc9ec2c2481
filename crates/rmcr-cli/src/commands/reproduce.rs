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
use rmcr::models::{EventKind, ModelKind};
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
    ("motion sequence and workspace (Figs. 9–11), rod model", sequences),
    ("motion sequence and workspace (Figs. 9–11), the paper's pcc model", sequences_pcc),
    ("motion sequence with Step-2 turned clockwise, rod model", sequence_mirrored),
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

/// Fig. 9 sequence on the RMCR, and the Figs. 10–11 comparison with the MCR, under the
/// scenarios' own model (`rod`).
pub fn sequences(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    sequences_with(out, None)
}

/// The same under the paper's PCC model, into `out/pcc/`.
pub fn sequences_pcc(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    sequences_with(&out.join("pcc"), Some(ModelKind::Pcc))
}

fn sequences_with(out: &Path, model: Option<ModelKind>) -> Result<Vec<SummaryRow>, CliError> {
    let (rs, rsim) = run_scenario("paper-sequence", model)?;
    let (ms, msim) = run_scenario("paper-mcr-sequence", model)?;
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
    let tag = |q: &str| format!("{q}, {}", c.model);
    let mirror = "joined with the mirror image (base turned 180° about its axis, a ↦ 180° − a); the paper's −166…343 is symmetric about ≈ 90°, as such a union is";
    Ok(vec![
        row(
            &tag("RMCR tip angle range, sequence as run (deg)"),
            "−166 … 343",
            format!("{:.0} … {:.0}", r.min_deg, r.max_deg),
            &format!("{model}; unwrapped tip angle along paper-sequence"),
        ),
        row(
            &tag("MCR tip angle range, sequence as run (deg)"),
            "0 … 173",
            format!("{:.0} … {:.0}", m.min_deg, m.max_deg),
            &format!("{model}; paper-mcr-sequence (field steps only)"),
        ),
        row(
            &tag("tip-direction range increase, RMCR over MCR (%)"),
            "193",
            format!("{:.0}", c.increase_percent),
            "(range_RMCR − range_MCR) / range_MCR; the paper's own ranges give 194",
        ),
        row(
            &tag("RMCR tip angle range with the base rotation (deg)"),
            "−166 … 343",
            format!("{:.0} … {:.0}", rb.min_deg, rb.max_deg),
            mirror,
        ),
        row(
            &tag("MCR tip angle range with the base rotation (deg)"),
            "0 … 173",
            format!("{:.0} … {:.0}", mb.min_deg, mb.max_deg),
            mirror,
        ),
        row(
            &tag("range increase with the base rotation (%)"),
            "193",
            format!("{:.0}", c.increase_with_base_rotation_percent),
            "as above, on the joined ranges",
        ),
        row(
            &tag("tip bounding box, RMCR / MCR (mm)"),
            "RMCR more centralised",
            format!(
                "{:.0} × {:.0} / {:.0} × {:.0}",
                c.rmcr_tip_spread_mm[0], c.rmcr_tip_spread_mm[1], c.mcr_tip_spread_mm[0], c.mcr_tip_spread_mm[1]
            ),
            "width × height of the tip positions along each sequence",
        ),
        row(
            &tag("modules attach by the end of Step-2"),
            "yes (Fig. 9b)",
            format!("{attach} attach event(s)"),
            &contact,
        ),
        row(
            &tag("modules stay together in Step-3 / separate in Step-4"),
            "yes / yes (Fig. 9c–f)",
            format!(
                "{} detach in Step-3 / {} detach in Step-4",
                count(&rsim, EventKind::Detach, "Step-3"),
                count(&rsim, EventKind::Detach, "Step-4")
            ),
            &contact,
        ),
        row(
            &tag("tip angle after Step-5 (deg)"),
            "90 (straight, Fig. 9g)",
            format!("{final_angle:.1}"),
            "the sequence is reversible when no branch jump is left behind",
        ),
    ])
}

/// Fig. 9 with Step-2 turned the other way (`paper-sequence-mrm2-cw`), into `out/mrm2-cw/`:
/// the sense of Step-2 under which the rod model shows the paper's narrative.
pub fn sequence_mirrored(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    let out = out.join("mrm2-cw");
    let (s, sim) = run_scenario("paper-sequence-mrm2-cw", None)?;
    write_figures(&out, "rmcr-", &s, &sim)?;
    let missing = rmcr::scenario::checks::paper_sequence_findings(&sim);
    let shown =
        if missing.is_empty() { "all five shown".to_string() } else { format!("missing: {}", missing.join("; ")) };
    Ok(vec![
        row(
            "Fig. 9 findings with Step-2 turned clockwise (MRM-2 psi 0 → −45°), rod",
            "curl; stick in Step-2; together in Step-3; part in Step-4; straight again",
            shown,
            "paper-sequence-mrm2-cw: the mirror sense of Step-2, which brings MRM-2 toward MRM-1 after the counter-clockwise curl (docs/scenarios.md)",
        ),
        row(
            "tip angle range with Step-2 turned clockwise (deg), rod",
            "−166 … 343",
            format!("{:.0} … {:.0}", sim.summary.tip_angle_min_deg, sim.summary.tip_angle_max_deg),
            "unwrapped tip angle along paper-sequence-mrm2-cw",
        ),
    ])
}

/// The full sweep at 15° (field direction × both psi), RMCR vs MCR.
pub fn workspace_sweep(out: &Path) -> Result<Vec<SummaryRow>, CliError> {
    let rs = super::simulate::load("paper-sequence")?;
    let ms = super::simulate::load("paper-mcr-sequence")?;
    let grid = SweepGrid::new(rs.field_magnitude * 1e3, 15.0, [-180.0, 180.0], 1.0)?;
    // pcc: the sweep ramps 2 × 13 824 points from straight, seconds under pcc, minutes under rod
    let (a, b) = sweeps(&rs, &ms, (ModelKind::Pcc, ModelKind::Pcc), &grid, true)?;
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
    super::args::out_dir("--out", out)?;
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
