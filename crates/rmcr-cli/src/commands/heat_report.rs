//! `rmcr reproduce`: one reprogramming of MRM-1 by heating, on the robot (the scenario
//! `mrm1-heat-cool`, heat steps of docs/scenarios.md), under both models: psi(t), tip angle
//! and SMAS temperature against time, and the heat + cool time beside the paper's ≈ 10 s.

use super::simulate::run_scenario;
use super::{Cell, CliError, SummaryRow};
use crate::figures::chart::{self, Chart, Style};
use crate::figures::size::FigureSize;
use rmcr::models::ModelKind;
use rmcr::scenario::Simulation;
use std::path::Path;

/// Runs `mrm1-heat-cool` with pcc and rod, writes `heat-cool.svg` and returns the rows.
pub fn heat_cool(out: &Path, size: &FigureSize) -> Result<Vec<SummaryRow>, CliError> {
    let (_, pcc) = run_scenario("mrm1-heat-cool", Some(ModelKind::Pcc))?;
    let (_, rod) = run_scenario("mrm1-heat-cool", Some(ModelKind::Rod))?;
    super::write_svg_doc(&out.join("heat-cool.svg"), &heat_svg(&[("pcc", &pcc), ("rod", &rod)]), size)?;
    let time =
        |s: &Simulation| s.summary.reprogramming_time_s.map_or(Cell::from("did not return"), |t| Cell::Num(t, 1));
    let parts = |s: &Simulation| {
        let h = &s.heat[0];
        let f = |x: Option<f64>| x.map_or("—".to_string(), |t| format!("{t:.1}"));
        format!("{} + {}", f(h.rise_time_s), f(h.return_time_s))
    };
    let peak = |s: &Simulation| Cell::Num(s.heat[0].psi_peak_deg, 0);
    let note = "MRM-1 on paper-rmcr, 4 mT along +y, 130 mA for 8 s then 8 s off; rise = current on → 90 % of the turn, return = current off → within 10 %; the MRM model's defaults (docs/mechanism.md)";
    Ok(vec![
        super::reproduce::row(
            super::reproduce::FIG_3_6_8,
            "reprogramming time, heat + cool (s), pcc / rod",
            "≈ 10",
            Cell::pair(time(&pcc), time(&rod)),
            &format!("{note}; rise + return: {} / {}", parts(&pcc), parts(&rod)),
        ),
        super::reproduce::row(
            super::reproduce::FIG_3_6_8,
            "MRM-1 psi reached by heating on the robot (deg), pcc / rod",
            Cell::Num(-225.0, 0),
            Cell::pair(peak(&pcc), peak(&rod)),
            "the SMAS at 130 mA for 8 s against the SWS, friction and the magnetic torque; the paper's −225 (90° → −135°, Step-1) is a prescribed angle, not a heating result",
        ),
    ])
}

/// psi of the heated module, tip angle and SMAS temperature against time, one line per model.
fn heat_svg(runs: &[(&str, &Simulation)]) -> String {
    let colors = ["#1f77b4", "#d62728", "#2ca02c"];
    let mut psi = Chart::new("psi of the heated module", "time (s)", "psi (°)");
    let mut tip = Chart::new("Tip angle", "time (s)", "tip angle (°)");
    let mut temp = Chart::new("SMAS temperature", "time (s)", "°C");
    for ((label, sim), color) in runs.iter().zip(colors) {
        // The frames of the heat steps, with the frame before the first one (t = its start).
        let first = sim.frames.iter().position(|f| f.heat.is_some()).unwrap_or(0);
        let heated: Vec<_> =
            sim.frames[first.saturating_sub(1)..].iter().filter(|f| f.heat.is_some() || f.index + 1 == first).collect();
        let module = sim.frames.get(first).and_then(|f| f.heat.as_ref()).map(|h| h.module.clone()).unwrap_or_default();
        let psi_of =
            |f: &rmcr::scenario::SimFrame| f.modules.iter().find(|m| m.name == module).map_or(f64::NAN, |m| m.psi_deg);
        psi.add(label, heated.iter().map(|f| [f.t_s, psi_of(f)]).collect(), color, Style::Line);
        tip.add(label, heated.iter().map(|f| [f.t_s, f.tip.angle_deg]).collect(), color, Style::Line);
        let temps = heated.iter().filter_map(|f| f.heat.as_ref().map(|h| [f.t_s, h.temperature_c]));
        temp.add(label, temps.collect(), color, Style::Line);
    }
    chart::row(&[psi, tip, temp], 500.0, 380.0)
}
