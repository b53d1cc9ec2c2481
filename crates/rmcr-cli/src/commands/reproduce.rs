//! `rmcr reproduce`: runs the paper's experiments that rmcr models, on built-in defaults,
//! and writes every figure plus `summary.json` and `summary.md` (quantity | paper | rmcr |
//! note).
//!
//! Each experiment is a function `fn(&Path) -> Result<Vec<SummaryRow>, CliError>` that
//! writes its figures into the output folder and returns its rows; adding one is one line
//! in [`EXPERIMENTS`].

use super::simulate::{run_scenario, write_figures};
use super::workspace::{sweeps, write_comparison_figures, write_sweep_outputs};
use super::{Cell, CliError, CliResult, SummaryRow, print_json, write_file};
use crate::figures::size::FigureSize;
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
    /// Model of the workspace sweep (the sequences run under both).
    #[arg(long, value_parser = super::solve::model_parser(), default_value = "rod")]
    pub sweep_model: ModelKind,
    /// Grid spacing of the workspace sweep, degrees.
    #[arg(long, default_value_t = 15.0, value_parser = super::args::grid_deg, allow_negative_numbers = true)]
    pub sweep_grid_deg: f64,
    /// Print `{"rows": [...], "readings": [...]}` as JSON (docs/json.md, "reproduce").
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub figure: super::args::FigureArgs,
}

/// An experiment: writes its figures under the folder, returns its summary rows.
pub type Experiment = fn(&Path, &FigureSize) -> Result<Vec<SummaryRow>, CliError>;

/// The experiments, in the order of the summary table.
pub const EXPERIMENTS: &[(&str, Experiment)] = &[
    ("motion sequence and workspace (Figs. 9–11), rod model", sequences),
    ("motion sequence and workspace (Figs. 9–11), the paper's pcc model", sequences_pcc),
    ("motion sequence with Step-2 as printed, rod model", sequence_as_written),
    ("MRM mechanism (Figs. 3, 6–8)", super::mechanism_report::write_mechanism_figures),
    ("reprogramming by heating on the robot (Figs. 7, 9)", super::heat_report::heat_cool),
];

/// The groups of the summary table, in order: (name, what its rows compare).
pub const GROUPS: &[(&str, &str)] = &[
    (
        HEADLINE,
        "The paper's Fig. 11 ranges include the 180° base rotation (the robot turned about its base axis), so these rows join each sequence with its mirror image for both models before comparing.",
    ),
    (
        FIG_3_6_8,
        "The MRM mechanism: the preload-spring design region, the stiffness fit, the SMA spring on its test rig and one reprogramming by heating.",
    ),
    (
        FIG_9,
        "The five-step motion sequence: whether the modules stick, stay together, part and the robot straightens, as Fig. 9 shows.",
    ),
    (
        FIG_10_11,
        "The sequences as run (without the base rotation): tip-angle ranges and tip positions of the RMCR and the MCR.",
    ),
    (BEYOND, "Not in the paper: the full sweep of field direction × every psi."),
];
/// Group of the like-with-like rows.
pub const HEADLINE: &str = "Fig. 11, like with like";
/// Group of the mechanism rows.
pub const FIG_3_6_8: &str = "Figs. 3, 6–8: the MRM mechanism";
/// Group of the motion-sequence rows.
pub const FIG_9: &str = "Fig. 9: the motion sequence";
/// Group of the sequence comparison rows.
pub const FIG_10_11: &str = "Figs. 10–11: the sequences as run";
/// Group of the sweep rows.
pub const BEYOND: &str = "Beyond the paper";

/// A row of `group`.
pub fn row(
    group: &'static str,
    quantity: &str,
    paper: impl Into<Cell>,
    rmcr: impl Into<Cell>,
    note: &str,
) -> SummaryRow {
    SummaryRow { group, quantity: quantity.into(), paper: paper.into(), rmcr: rmcr.into(), note: note.into() }
}

fn count(sim: &Simulation, kind: EventKind, step_prefix: &str) -> usize {
    sim.events.iter().filter(|e| e.kind == kind && e.step.starts_with(step_prefix)).count()
}

/// Fig. 9 sequence on the RMCR, and the Figs. 10–11 comparison with the MCR, under the
/// scenarios' own model (`rod`).
pub fn sequences(out: &Path, size: &FigureSize) -> Result<Vec<SummaryRow>, CliError> {
    sequences_with(out, None, size)
}

/// The same under the paper's PCC model, into `out/pcc/`.
pub fn sequences_pcc(out: &Path, size: &FigureSize) -> Result<Vec<SummaryRow>, CliError> {
    sequences_with(&out.join("pcc"), Some(ModelKind::Pcc), size)
}

fn sequences_with(out: &Path, model: Option<ModelKind>, size: &FigureSize) -> Result<Vec<SummaryRow>, CliError> {
    let (rs, rsim) = run_scenario("paper-sequence", model)?;
    let (ms, msim) = run_scenario("paper-mcr-sequence", model)?;
    write_figures(out, "rmcr-", &rs, &rsim, true, size)?;
    write_figures(out, "mcr-", &ms, &msim, true, size)?;
    write_comparison_figures(out, (&rs, &rsim), (&ms, &msim), true, size)?;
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
    let mirror = "joined with the mirror image (base turned 180° about its axis, a ↦ 180° − a)";
    let range = |lo: f64, hi: f64| Cell::Range(lo, hi, 0);
    Ok(vec![
        row(
            HEADLINE,
            &tag("RMCR tip angle range with the base rotation (deg)"),
            range(-166.0, 343.0),
            range(rb.min_deg, rb.max_deg),
            &format!(
                "{model}; paper-sequence {mirror}; the paper's −166…343 is symmetric about ≈ 90°, as such a union is"
            ),
        ),
        row(
            HEADLINE,
            &tag("MCR tip angle range with the base rotation (deg)"),
            range(0.0, 173.0),
            range(mb.min_deg, mb.max_deg),
            &format!("{model}; paper-mcr-sequence {mirror}; the paper's 0…173 is symmetric about ≈ 90° too"),
        ),
        row(
            HEADLINE,
            &tag("tip-direction range increase with the base rotation, RMCR over MCR (%)"),
            Cell::Num(193.0, 0),
            Cell::Num(c.increase_with_base_rotation_percent, 0),
            "(range_RMCR − range_MCR) / range_MCR on the joined ranges; the paper's own ranges give 194",
        ),
        row(
            FIG_10_11,
            &tag("RMCR tip angle range, sequence as run (deg)"),
            range(-166.0, 343.0),
            range(r.min_deg, r.max_deg),
            &format!("{model}; unwrapped tip angle along paper-sequence, no base rotation"),
        ),
        row(
            FIG_10_11,
            &tag("MCR tip angle range, sequence as run (deg)"),
            range(0.0, 173.0),
            range(m.min_deg, m.max_deg),
            &format!("{model}; paper-mcr-sequence (field steps only), no base rotation"),
        ),
        row(
            FIG_10_11,
            &tag("tip-direction range increase, sequence as run (%)"),
            Cell::Num(193.0, 0),
            Cell::Num(c.increase_percent, 0),
            "(range_RMCR − range_MCR) / range_MCR without the base rotation (the paper's 193 includes it)",
        ),
        row(
            FIG_10_11,
            &tag("tip bounding box width × height, RMCR / MCR (mm)"),
            "RMCR more centralised",
            Cell::pair(
                Cell::Fields(vec![
                    ("width", Cell::Num(c.rmcr_tip_spread_mm[0], 0)),
                    ("height", Cell::Num(c.rmcr_tip_spread_mm[1], 0)),
                ]),
                Cell::Fields(vec![
                    ("width", Cell::Num(c.mcr_tip_spread_mm[0], 0)),
                    ("height", Cell::Num(c.mcr_tip_spread_mm[1], 0)),
                ]),
            ),
            "of the tip positions along each sequence",
        ),
        row(FIG_9, &tag("attach events by the end of Step-2"), "yes (Fig. 9b)", Cell::Num(attach as f64, 0), &contact),
        row(
            FIG_9,
            &tag("detach events in Step-3 / in Step-4"),
            "none / yes (Fig. 9c–f)",
            Cell::pair(
                Cell::Num(count(&rsim, EventKind::Detach, "Step-3") as f64, 0),
                Cell::Num(count(&rsim, EventKind::Detach, "Step-4") as f64, 0),
            ),
            &contact,
        ),
        row(
            FIG_9,
            &tag("tip angle after Step-5 (deg)"),
            Cell::Num(90.0, 0),
            Cell::Num(final_angle, 1),
            "straight again (Fig. 9g); the sequence is reversible when no branch jump is left behind",
        ),
    ])
}

/// Fig. 9 with Step-2 as the paper prints it (`paper-sequence-as-written`, MRM-2 psi
/// 0 → +45°), into `out/as-written/`.
pub fn sequence_as_written(out: &Path, size: &FigureSize) -> Result<Vec<SummaryRow>, CliError> {
    let out = out.join("as-written");
    let (s, sim) = run_scenario("paper-sequence-as-written", None)?;
    write_figures(&out, "rmcr-", &s, &sim, true, size)?;
    let findings = rmcr::scenario::checks::fig9_findings(&sim);
    let shown =
        Cell::Fields(findings.iter().map(|f| (f.finding, Cell::from(if f.holds { "yes" } else { "no" }))).collect());
    Ok(vec![
        row(
            FIG_9,
            &format!("Fig. 9 findings with Step-2 as printed (MRM-2 psi 0 → +45°), {}", sim.summary.model),
            Cell::Fields(rmcr::scenario::checks::FIG9_FINDINGS.iter().map(|f| (*f, Cell::from("yes"))).collect()),
            shown,
            "paper-sequence-as-written: MRM-2 90° → 135° as the paper's text gives it, which turns MRM-2 away from MRM-1 after the counter-clockwise curl; where each event happens: the readings table (docs/scenarios.md)",
        ),
        row(
            FIG_9,
            &format!("tip angle range with Step-2 as printed (deg), {}", sim.summary.model),
            Cell::Range(-166.0, 343.0, 0),
            Cell::Range(sim.summary.tip_angle_min_deg, sim.summary.tip_angle_max_deg, 0),
            "unwrapped tip angle along paper-sequence-as-written",
        ),
    ])
}

/// The sense of Step-2: (label, built-in scenario).
pub const STEP_2_READINGS: [(&str, &str); 2] = [
    ("as printed: MRM-2 90° → 135° (psi 0 → +45°)", "paper-sequence-as-written"),
    ("toward MRM-1 (psi 0 → −45°)", "paper-sequence"),
];
/// Table I's two values for Segment-2, mm.
pub const SEGMENT_2_READINGS_MM: [f64; 2] = [13.0, 26.0];

/// `{"min": …, "max": …}`.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// One reading of the paper's sequence: Segment-2's length × the sense of Step-2.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Reading {
    /// Segment-2's length, mm (Table I gives "13, 26mm").
    pub segment_2_mm: f64,
    /// The sense of Step-2.
    pub step_2: &'static str,
    /// The built-in scenario run (with Segment-2 set to `segment_2_mm`).
    pub scenario: &'static str,
    /// The model that ran it.
    pub model: String,
    /// Whether this is the reading `paper-sequence` takes.
    pub rmcr_default: bool,
    /// Fig. 9's four findings, each with where it happens.
    pub findings: Vec<rmcr::scenario::checks::Finding>,
    /// Every attach and detach, where it happens.
    pub contact_events: Vec<String>,
    /// Unwrapped tip angle over the sequence, degrees.
    pub tip_angle_deg: Range,
}

/// Runs the four readings of the paper's sequence (Segment-2 13 mm and 26 mm × Step-2 as
/// printed and toward MRM-1) under the rod model.
pub fn readings() -> Result<Vec<Reading>, CliError> {
    let mut out = Vec::new();
    for &mm in &SEGMENT_2_READINGS_MM {
        for &(step_2, name) in &STEP_2_READINGS {
            let mut scenario = super::simulate::load(name)?;
            scenario.robot.set_param("Segment-2.length_mm", mm)?;
            let default_mm = rmcr::robot::Robot::builtin("paper-rmcr")?.param("Segment-2.length_mm")?;
            let sim = rmcr::scenario::simulate::run(&scenario, ModelKind::Rod)?;
            let contact_events =
                sim.events.iter().filter(|e| e.kind != EventKind::Snap).map(rmcr::scenario::checks::locate).collect();
            out.push(Reading {
                segment_2_mm: mm,
                step_2,
                scenario: name,
                model: sim.summary.model.clone(),
                rmcr_default: name == "paper-sequence" && (mm - default_mm).abs() < 1e-9,
                findings: rmcr::scenario::checks::fig9_findings(&sim).to_vec(),
                contact_events,
                tip_angle_deg: Range { min: sim.summary.tip_angle_min_deg, max: sim.summary.tip_angle_max_deg },
            });
        }
    }
    Ok(out)
}

/// The readings table in Markdown.
pub fn readings_markdown(readings: &[Reading]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut md = String::from(
        "## Readings of the paper\n\nTable I gives Segment-2 as \"13, 26mm\", and the text's Step-2 (MRM-2 90° → 135°) \
         turns MRM-2 the other way than Fig. 9's story needs; each reading is run under the rod model, and each \
         cell says whether Fig. 9's finding holds and where the attach/detach happens. rmcr's `paper-sequence` \
         is the marked reading (docs/scenarios.md says why).\n\n| Segment-2 | Step-2 |",
    );
    for f in rmcr::scenario::checks::FIG9_FINDINGS {
        md.push_str(&format!(" {f} |"));
    }
    md.push_str(" tip angle (deg) | model |\n|---|---|---|---|---|---|---|---|\n");
    for r in readings {
        let mark = if r.rmcr_default { " (rmcr: `paper-sequence`)" } else { "" };
        md.push_str(&format!("| {} mm | {}{mark} |", r.segment_2_mm, cell(r.step_2)));
        for f in &r.findings {
            md.push_str(&format!(" {}: {} |", if f.holds { "yes" } else { "no" }, cell(&f.detail)));
        }
        md.push_str(&format!(
            " {} … {} | {} |\n",
            super::signed(r.tip_angle_deg.min, 0),
            super::signed(r.tip_angle_deg.max, 0),
            r.model
        ));
    }
    md
}

/// The full sweep (field direction × both psi, `grid_deg` apart), RMCR vs MCR, under `kind`.
pub fn workspace_sweep(
    out: &Path,
    kind: ModelKind,
    grid_deg: f64,
    size: &FigureSize,
) -> Result<Vec<SummaryRow>, CliError> {
    let rs = super::simulate::load("paper-sequence")?;
    let ms = super::simulate::load("paper-mcr-sequence")?;
    let grid = SweepGrid::new(rs.field_magnitude * 1e3, grid_deg, [-180.0, 180.0], 1.0)
        .map_err(|e| CliError::Flag(format!("--sweep-grid-deg {grid_deg}"), e.to_string()))?;
    let (a, b) = sweeps(&rs, &ms, (kind, kind), &grid, true)?;
    write_sweep_outputs(out, &a, &b, size)?;
    let note = format!(
        "{} model, {} mT; field direction 0–360° × every psi −180…180°, {}° grid; each point ramped up from the straight robot",
        a.model, grid.field_mt, grid.step_deg
    );
    let q = |what: &str| format!("{what}, {}", a.model);
    Ok(vec![
        row(
            BEYOND,
            &q("reachable tip area, RMCR / MCR (mm², 1 mm cells)"),
            "—",
            Cell::pair(Cell::Num(a.stats.reachable_area_mm2, 0), Cell::Num(b.stats.reachable_area_mm2, 0)),
            &note,
        ),
        row(
            BEYOND,
            &q("tip angle range over the sweep, RMCR / MCR (deg)"),
            "—",
            Cell::pair(
                Cell::Range(a.stats.tip_angle_min_deg, a.stats.tip_angle_max_deg, 0),
                Cell::Range(b.stats.tip_angle_min_deg, b.stats.tip_angle_max_deg, 0),
            ),
            &note,
        ),
        row(
            BEYOND,
            &q(&format!("tip directions reached, RMCR / MCR (% of a turn, {}° bins)", grid.step_deg)),
            "—",
            Cell::pair(
                Cell::Num(100.0 * a.stats.direction_coverage, 0),
                Cell::Num(100.0 * b.stats.direction_coverage, 0),
            ),
            &note,
        ),
    ])
}

/// The summary table in Markdown: the groups in [`GROUPS`] order, each with its sentence.
pub fn markdown(rows: &[SummaryRow]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut md = String::from("# rmcr reproduce — the paper's numbers beside rmcr's\n");
    for (group, sentence) in GROUPS {
        let of: Vec<_> = rows.iter().filter(|r| r.group == *group).collect();
        if of.is_empty() {
            continue;
        }
        md.push_str(&format!("\n## {group}\n\n{sentence}\n\n| quantity | paper | rmcr | note |\n|---|---|---|---|\n"));
        for r in of {
            md.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                cell(&r.quantity),
                cell(&r.paper.to_string()),
                cell(&r.rmcr.to_string()),
                cell(&r.note)
            ));
        }
    }
    md
}

pub fn run(args: Args) -> CliResult {
    let out = &args.out;
    super::args::out_dir("--out", out)?;
    let size = args.figure.size();
    let mut rows = Vec::new();
    for (name, experiment) in EXPERIMENTS {
        eprintln!("running {name} …");
        rows.extend(experiment(out, &size)?);
    }
    eprintln!(
        "running workspace sweep (beyond the paper), {} model, {}° grid …",
        args.sweep_model.name(),
        args.sweep_grid_deg
    );
    rows.extend(workspace_sweep(out, args.sweep_model, args.sweep_grid_deg, &size)?);
    eprintln!(
        "running the readings of the paper (Segment-2 13 / 26 mm × Step-2 as printed / toward MRM-1), rod model …"
    );
    let readings = readings()?;
    let summary = serde_json::json!({ "rows": rows, "readings": readings });
    let json = serde_json::to_string_pretty(&summary).map_err(|e| CliError::Other(format!("JSON output: {e}")))?;
    write_file(&out.join("summary.json"), &json)?;
    let md = format!("{}\n{}", markdown(&rows), readings_markdown(&readings));
    write_file(&out.join("summary.md"), &md)?;
    if args.json {
        return print_json(&summary);
    }
    out!("{md}");
    outln!("\nwrote figures, summary.json and summary.md to {}", out.display());
    Ok(())
}
