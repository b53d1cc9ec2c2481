//! The fold a snap fell from: the branch through the last equilibrium before the snap,
//! traced along the one control the path changes until its first fold, located as in a
//! diagram (docs/branches.md, "Special points"). `rmcr simulate` reports it with each snap.

use super::continuation::{Kind, Settings, Tracer};
use super::{BranchOptions, Control, System};
use crate::Result;
use crate::models::{Controls, Model, ModelState};

/// Where a snap on a path of one control fell from: the fold of the branch it was on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SnapFold {
    /// The fold's place on the path, as its parameter: 0 at the path's start, 1 at its end
    /// (the control moves linearly along it, so the fold's value is its start's plus this
    /// fraction of the change).
    pub at: f64,
    /// The tip angle at the fold, degrees (unwrapped from the base angle, as an event's).
    pub tip_angle_deg: f64,
}

/// The one control that changes on the straight path `from` → `to`, with its values there
/// (internal units; a field direction's end is taken the short way from its start), or
/// `None` when none or several change (a psi and the field, the load factor, the field out
/// of the plane).
fn varying(model: &Model, from: &Controls, to: &Controls) -> Option<(Control, f64, f64)> {
    if from.load_factor != to.load_factor || from.b.z != 0.0 || to.b.z != 0.0 || from.psi.len() != to.psi.len() {
        return None;
    }
    let psi: Vec<usize> = (0..from.psi.len()).filter(|&i| from.psi[i] != to.psi[i]).collect();
    let (a, b) = (from.b.xy(), to.b.xy());
    let same_field = a == b;
    match psi.as_slice() {
        [i] if same_field => {
            let name = model_module_name(model, *i)?;
            Some((Control::Psi { module: *i, name }, from.psi[*i], to.psi[*i]))
        }
        [] if !same_field && a.norm() > 0.0 && b.norm() > 0.0 => {
            let (ua, ub) = (a.y.atan2(a.x), b.y.atan2(b.x));
            let turn = (ub - ua + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            // one of direction and magnitude, the other held (to round-off)
            let (ma, mb) = (a.norm(), b.norm());
            if (ma - mb).abs() <= 1e-12 * ma.max(mb) && turn != 0.0 {
                Some((Control::FieldDirection, ua, ua + turn))
            } else if turn.abs() <= 1e-12 {
                Some((Control::FieldMagnitude, ma / crate::units::MT, mb / crate::units::MT))
            } else {
                None
            }
        }
        _ => None,
    }
}

fn model_module_name(model: &Model, i: usize) -> Option<String> {
    use crate::models::PathModel;
    model.robot().modules().nth(i).map(|m| m.name.clone())
}

/// The first fold of the branch through `state` (an equilibrium at `from`) along the
/// straight path `from` → `to` of one control (a psi, the field direction or its
/// magnitude), within the path and as far again beyond it; `None` when the path changes
/// another or more than one control, the model is not planar, or the branch does not fold
/// there (a snap that is no fold of the branch).
pub fn snap_fold(model: &Model, state: &ModelState, from: &Controls, to: &Controls) -> Result<Option<SnapFold>> {
    let Some((control, u0, u1)) = varying(model, from, to) else { return Ok(None) };
    if u1 == u0 {
        return Ok(None);
    }
    let options = BranchOptions::default();
    let settings = options.settings();
    let range = (u0.min(2.0 * u1 - u0), u0.max(2.0 * u1 - u0));
    match (model, state) {
        (Model::Rod(m), ModelState::Rod(s)) => {
            let mut sys = crate::models::rod::branches::RodSystem::new(m, from, control)?;
            let x = sys.unknowns(s)?;
            first_fold(&mut sys, &x, u0, u1, range, settings)
        }
        (Model::Pcc(m), ModelState::Pcc(s)) => {
            let mut sys = crate::models::pcc::branches::PccSystem::new(m, from, control)?;
            let x = sys.unknowns(s, u0);
            first_fold(&mut sys, &x, u0, u1, range, settings)
        }
        _ => Ok(None),
    }
}

fn first_fold<S: System>(
    sys: &mut S,
    x: &[f64],
    u0: f64,
    u1: f64,
    range: (f64, f64),
    settings: Settings,
) -> Result<Option<SnapFold>> {
    let mut tracer = Tracer::new(sys, settings);
    tracer.stop_at_fold = true;
    let p = tracer.start(x, u0)?;
    // the start's tangent points toward increasing u: trace toward u1
    let sign = (u1 - u0).signum();
    let first = (0.05 * settings.max_step).min((u1 - u0).abs().max(settings.min_step * 16.0));
    let (_, specials, _) = tracer.trace(&p, sign, range, first)?;
    let Some(f) = specials.into_iter().find(|s| s.kind == Kind::Fold) else { return Ok(None) };
    let (angle, _) = tracer.sys.tip(&f.at.x, f.at.u);
    Ok(Some(SnapFold { at: (f.at.u - u0) / (u1 - u0), tip_angle_deg: angle.to_degrees() }))
}
