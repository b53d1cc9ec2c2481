//! The hysteresis loop of a quasi-static sweep: the model's own path follower (snaps
//! included) run from the start to one end of the range, up to the other end and back, in
//! equal increments, reading the tip after each and the jumps it makes on the way.

use super::Control;
use crate::models::{Controls, EventKind, FrameDetail, Model, ModelState, PathModel};
use crate::{Error, Result};

/// A jump of the sweep (a snap): where, and the tip angle before and after.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Jump {
    /// The control's value (deg or mT).
    pub control: f64,
    /// Tip angle just before, degrees.
    pub tip_before_deg: f64,
    /// Tip angle just after, degrees.
    pub tip_after_deg: f64,
}

/// One direction of the sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepLeg {
    /// The control's values (deg or mT) and the tip angle (deg) after each increment.
    pub points: Vec<[f64; 2]>,
    /// The snaps met.
    pub jumps: Vec<Jump>,
}

/// The quasi-static sweep up and down.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// From the range's lower bound to its upper one.
    pub up: SweepLeg,
    /// Back down.
    pub down: SweepLeg,
    /// The state after every increment, with the control's value.
    #[serde(skip)]
    states: Vec<(ModelState, f64)>,
}

impl Sweep {
    /// The state after every increment, up then down, with the control's value (deg or
    /// mT): seeds of [`diagram_with`](super::diagram_with).
    pub fn states(&self) -> &[(ModelState, f64)] {
        &self.states
    }
}

/// Sweeps `control` over [from, to] (deg or mT) and back in `increments` equal increments
/// each way, from `start` at `controls`: first to the lower bound, then up, then down.
pub fn sweep(
    model: &Model,
    start: &ModelState,
    controls: &Controls,
    control: &Control,
    from: f64,
    to: f64,
    increments: usize,
) -> Result<Sweep> {
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(Error::Invalid {
            message: format!("the sweep of {} needs a range, not [{from}, {to}]", control.name()),
        });
    }
    if increments == 0 {
        return Err(Error::out_of_range("sweep increments", 0.0, "≥ 1"));
    }
    let (lo, hi) = (from.min(to), from.max(to));
    let v0 = control.value(controls);
    let line = |a: f64, b: f64| move |s: f64| control.set(controls, a + s * (b - a));
    let (mut state, _) = model.follow(start, &line(v0, lo))?;
    let mut legs = Vec::new();
    let mut states = Vec::new();
    for (a, b) in [(lo, hi), (hi, lo)] {
        let tip = |state: &ModelState, v: f64| -> Result<f64> {
            Ok(model.frame_report(state, &control.set(controls, v), FrameDetail::LEAN)?.tip.angle_deg)
        };
        let mut leg = SweepLeg { points: vec![[a, tip(&state, a)?]], jumps: Vec::new() };
        for k in 0..increments {
            let (va, vb) =
                (a + (b - a) * k as f64 / increments as f64, a + (b - a) * (k + 1) as f64 / increments as f64);
            let (next, events) = model.follow(&state, &line(va, vb))?;
            for e in events.iter().filter(|e| e.kind == EventKind::Snap) {
                leg.jumps.push(Jump {
                    control: va + e.at * (vb - va),
                    tip_before_deg: e.tip_before.angle_deg,
                    tip_after_deg: e.tip_after.angle_deg,
                });
            }
            state = next;
            leg.points.push([vb, tip(&state, vb)?]);
            states.push((state.clone(), vb));
        }
        legs.push(leg);
    }
    let down = legs.pop().unwrap_or(SweepLeg { points: Vec::new(), jumps: Vec::new() });
    let up = legs.pop().unwrap_or(SweepLeg { points: Vec::new(), jumps: Vec::new() });
    Ok(Sweep { up, down, states })
}
