//! The paper's qualitative findings for its motion sequence (§IV-C, Fig. 9), as checks any
//! model's simulation of `paper-sequence` can be held to.
//!
//! A model with magnet–magnet attraction and contact (`rod`) should meet all of them; the
//! `pcc` model has neither, so the attach/detach findings cannot hold for it.

use super::{Scenario, Simulation, simulate};
use crate::Result;
use crate::models::{EventKind, PathModel};

/// Smallest tip rotation during Step-1 that counts as curling into a C, degrees.
pub const CURL_DEG: f64 = 90.0;
/// Largest difference between the final and the initial tip angle, degrees.
pub const RETURN_TOLERANCE_DEG: f64 = 1.0;

/// The findings of Fig. 9 that `sim` (a run of `paper-sequence`) does not show, in the
/// paper's order; empty when all hold:
///
/// 1. the robot curls during Step-1 (the tip turns by at least [`CURL_DEG`]);
/// 2. the modules are attached at the end of Step-2 (the last attach/detach event of
///    Steps 1–2 is an attach);
/// 3. they stay attached through Step-3 (no detach event in Step-3a/b/c);
/// 4. they separate during Step-4 (a detach event there, after the attach);
/// 5. the robot returns: final tip angle within [`RETURN_TOLERANCE_DEG`] of the initial.
pub fn paper_sequence_findings(sim: &Simulation) -> Vec<String> {
    let mut missing = Vec::new();
    let initial = sim.frames[0].tip.angle_deg;
    let curl =
        sim.frames.iter().filter(|f| f.step == "Step-1").map(|f| (f.tip.angle_deg - initial).abs()).fold(0.0, f64::max);
    if curl < CURL_DEG {
        missing.push(format!("no curl during Step-1: the tip turned by at most {curl:.1}° (< {CURL_DEG}°)"));
    }
    let position = |kind: EventKind, prefixes: &[&str]| {
        sim.events.iter().position(|e| e.kind == kind && prefixes.iter().any(|p| e.step.starts_with(p)))
    };
    let attach = position(EventKind::Attach, &["Step-1", "Step-2"]);
    // attached at the end of Step-2: the last attach/detach up to then is an attach
    let last_contact_change = sim
        .events
        .iter()
        .rfind(|e| e.kind != EventKind::Snap && (e.step.starts_with("Step-1") || e.step.starts_with("Step-2")));
    match last_contact_change {
        None => missing.push("no attach event by the end of Step-2".to_string()),
        Some(e) if e.kind == EventKind::Detach => missing.push(format!(
            "not attached at the end of Step-2: detach during {} at {} = {:.1} {}",
            e.step, e.control, e.value, e.unit
        )),
        Some(_) => {}
    }
    if let Some(i) = position(EventKind::Detach, &["Step-3"]) {
        let e = &sim.events[i];
        missing.push(format!("a detach during {} at {} = {:.1} {}", e.step, e.control, e.value, e.unit));
    }
    match position(EventKind::Detach, &["Step-4"]) {
        None => missing.push("no detach event during Step-4".to_string()),
        Some(d) if attach.is_some_and(|a| d < a) => {
            missing.push("the Step-4 detach comes before the attach".to_string())
        }
        Some(_) => {}
    }
    let last = sim.frames[sim.frames.len() - 1].tip.angle_deg;
    if (last - initial).abs() > RETURN_TOLERANCE_DEG {
        missing.push(format!(
            "final tip angle {last:.2}° is not within {RETURN_TOLERANCE_DEG}° of the initial {initial:.2}°"
        ));
    }
    missing
}

/// Runs the built-in `paper-sequence` with `model` and returns the findings it misses.
pub fn check_paper_sequence<M: PathModel>(model: &M) -> Result<Vec<String>> {
    let scenario = Scenario::builtin("paper-sequence")?;
    Ok(paper_sequence_findings(&simulate(model, &scenario)?))
}

/// One of Fig. 9's four contact findings, as a run shows it or not.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Finding {
    /// The finding (`stick in Step-2`, …).
    pub finding: &'static str,
    /// Whether the run shows it.
    pub holds: bool,
    /// Where it happens, or what happens instead.
    pub detail: String,
}

/// The names of [`fig9_findings`], in order.
pub const FIG9_FINDINGS: [&str; 4] =
    ["stick in Step-2", "together through Step-3", "apart in Step-4", "straight at the end"];

/// Where an event happens: `attach in Step-2 at psi MRM-2 = −12.0°`.
pub fn locate(e: &super::SimEvent) -> String {
    let kind = match e.kind {
        EventKind::Snap => "snap",
        EventKind::Attach => "attach",
        EventKind::Detach => "detach",
    };
    let value = format!("{:.1}", e.value);
    let value = value.strip_prefix('-').map_or(value.clone(), |v| format!("−{v}"));
    let unit = if e.unit == "deg" { "°".to_string() } else { format!(" {}", e.unit) };
    format!("{kind} in {} at {} = {value}{unit}", e.step, e.control)
}

/// Fig. 9's four findings after the curl (§IV-C): the modules stick in Step-2 (attached at
/// the end of Step-2), stay together through Step-3 (no detach there), come apart in
/// Step-4 (a detach there while attached) and the robot is straight at the end (final tip
/// angle within [`RETURN_TOLERANCE_DEG`] of the initial), each with where it happens.
pub fn fig9_findings(sim: &Simulation) -> [Finding; 4] {
    let contact = |prefix: &str| {
        sim.events.iter().filter(move |e| e.kind != EventKind::Snap && e.step.starts_with(prefix)).collect::<Vec<_>>()
    };
    let join = |es: &[&super::SimEvent]| es.iter().map(|e| locate(e)).collect::<Vec<_>>().join("; ");
    let early: Vec<_> = contact("Step-1").into_iter().chain(contact("Step-2")).collect();
    let stuck = early.last().is_some_and(|e| e.kind == EventKind::Attach);
    let stick = Finding {
        finding: FIG9_FINDINGS[0],
        holds: stuck,
        detail: if early.is_empty() { "no attach by the end of Step-2".into() } else { join(&early) },
    };
    let three = contact("Step-3");
    let detach3: Vec<_> = three.iter().copied().filter(|e| e.kind == EventKind::Detach).collect();
    let together = Finding {
        finding: FIG9_FINDINGS[1],
        holds: stuck && detach3.is_empty(),
        detail: match (stuck, three.is_empty()) {
            (_, false) => join(&three),
            (true, true) => "attached throughout, no event".into(),
            (false, true) => "apart throughout, no event".into(),
        },
    };
    let four = contact("Step-4");
    let attached_before_4 = {
        let before: Vec<_> = early.iter().chain(three.iter()).collect();
        before.last().is_some_and(|e| e.kind == EventKind::Attach)
    };
    let apart = Finding {
        finding: FIG9_FINDINGS[2],
        holds: attached_before_4 && four.first().is_some_and(|e| e.kind == EventKind::Detach),
        detail: if four.is_empty() {
            if attached_before_4 {
                "still attached, no detach".into()
            } else {
                "nothing to separate: already apart".into()
            }
        } else {
            join(&four)
        },
    };
    let (initial, last) = (sim.frames[0].tip.angle_deg, sim.frames[sim.frames.len() - 1].tip.angle_deg);
    let straight = Finding {
        finding: FIG9_FINDINGS[3],
        holds: (last - initial).abs() <= RETURN_TOLERANCE_DEG,
        detail: format!("final tip angle {last:.1}° (initial {initial:.1}°)"),
    };
    [stick, together, apart, straight]
}
