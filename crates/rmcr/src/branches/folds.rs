//! Two-parameter fold curves: every fold of the start's branch along one control, followed
//! in a second control. At each step of the second control the fold is found again from a
//! point 0.1 rad (or mT) before it on its branch — moved onto the new curve by the bordered
//! corrector on the hyperplane normal to its tangent, then traced toward the fold until t_u
//! changes sign and the fold is located as in a diagram — so every point of a curve is a
//! fold located to the same 10⁻⁸. The curves bound
//! the regions of the control plane with different numbers of equilibria: crossing one is
//! where a snap can happen (docs/branches.md, "Fold curves").

use super::continuation::{End, Kind, OnCurve, Settings, Special, Tracer};
use super::{BranchOptions, Control, System};
use crate::models::{Controls, Model, ModelState};
use crate::{Error, Result};

/// A point of a fold curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FoldPoint {
    /// The first control's value (its unit).
    pub control: f64,
    /// The second control's value (its unit).
    pub control2: f64,
    /// The tip angle at the fold, degrees.
    pub tip_angle_deg: f64,
}

/// How a fold curve ends, at each end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FoldEnd {
    /// At a bound of the second control's range.
    Range,
    /// The fold was not found again within a step of the second control (it ends in a cusp,
    /// meeting the branch's other fold, or it left the first control's range).
    Lost,
}

/// One fold followed in the second control.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FoldCurve {
    /// In order of the second control.
    pub points: Vec<FoldPoint>,
    /// How its first and last points end it.
    pub ends: [FoldEnd; 2],
}

/// The fold curves in the plane of two controls.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FoldCurves {
    /// The first control (`simulate`'s name) and its unit.
    pub control: String,
    /// Its unit.
    pub unit: &'static str,
    /// The second control.
    pub control2: String,
    /// Its unit.
    pub unit2: &'static str,
    /// The ranges of the two controls.
    pub range: [f64; 2],
    /// See `range`.
    pub range2: [f64; 2],
    /// The start's values of the two controls.
    pub start: [f64; 2],
    /// One curve per fold of the start's branch.
    pub curves: Vec<FoldCurve>,
    /// Corrector iterations spent.
    pub iterations: usize,
}

/// The folds of the start's branch along `control` over [from, to], each followed in
/// `control2` over [from2, to2] in steps of `step2` (the controls' units).
#[allow(clippy::too_many_arguments)]
pub fn fold_curves(
    model: &Model,
    start: &ModelState,
    controls: &Controls,
    (control, from, to): (&Control, f64, f64),
    (control2, from2, to2): (&Control, f64, f64),
    step2: f64,
    options: &BranchOptions,
) -> Result<FoldCurves> {
    if control == control2 {
        return Err(Error::Invalid { message: format!("the second control is the first one ({})", control.name()) });
    }
    for (what, v) in [("from", from), ("to", to), ("from2", from2), ("to2", to2), ("step2", step2)] {
        if !v.is_finite() {
            return Err(Error::out_of_range(format!("fold curves' {what}"), v, "a finite value"));
        }
    }
    if from == to || from2 == to2 {
        return Err(Error::Invalid { message: "the fold curves need two ranges, each with two different ends".into() });
    }
    if !(step2 > 0.0 && step2 <= (to2 - from2).abs()) {
        return Err(Error::out_of_range(
            format!("step of {} ({})", control2.name(), control2.unit()),
            step2,
            "0 < step ≤ the second range",
        ));
    }
    let v0 = control2.value(controls);
    let (lo2, hi2) = (from2.min(to2), from2.max(to2));
    if !(lo2..=hi2).contains(&v0) {
        return Err(Error::out_of_range(
            format!("the start's {} ({})", control2.name(), control2.unit()),
            v0,
            format!("the second range [{lo2}, {hi2}]"),
        ));
    }
    let diagram = super::diagram(model, start, controls, control, from, to, options)?;
    let (lo, hi) = (control.internal(from.min(to)), control.internal(from.max(to)));
    let settings = options.settings();
    let mut out = FoldCurves {
        control: control.name(),
        unit: control.unit(),
        control2: control2.name(),
        unit2: control2.unit(),
        range: diagram.range,
        range2: [lo2, hi2],
        start: [diagram.start, v0],
        curves: Vec::new(),
        iterations: diagram.iterations,
    };
    let walk = Walk { control, control2, controls, settings, range: (lo, hi), range2: (lo2, hi2), step2 };
    match (model, start) {
        (Model::Rod(m), ModelState::Rod(s)) => {
            use crate::models::rod::branches::RodSystem;
            let mut sys = RodSystem::new(m, controls, control.clone())?;
            let x = sys.unknowns(s)?;
            let u = sys.value();
            walk.run(&mut sys, (&x, u), |c| RodSystem::new(m, c, control.clone()), &mut out)?;
        }
        (Model::Pcc(m), ModelState::Pcc(s)) => {
            use crate::models::pcc::branches::PccSystem;
            let mut sys = PccSystem::new(m, controls, control.clone())?;
            let u = sys.value();
            let x = sys.unknowns(s, u);
            walk.run(&mut sys, (&x, u), |c| PccSystem::new(m, c, control.clone()), &mut out)?;
        }
        (Model::Rod3d(_), _) => return Err(super::not_rod3d()),
        _ => {
            return Err(Error::Invalid { message: "the start state is of another model than the fold curves'".into() });
        }
    }
    Ok(out)
}

/// How far before a fold (rad, or mT) the next step's search starts: far enough that the
/// fold, moving with the second control, does not pass it within a step.
const ANCHOR: f64 = 0.1;

/// The point of a trace at least [`ANCHOR`] before its fold `s` in the first control (or
/// the trace's first point), where the next step starts.
fn anchor(points: &[OnCurve], s: &Special) -> OnCurve {
    let i = points.iter().rposition(|p| p.u == s.at.u && p.x == s.at.x).unwrap_or(points.len());
    points[..i]
        .iter()
        .rev()
        .find(|p| (p.u - s.at.u).abs() >= ANCHOR)
        .or(points.first())
        .cloned()
        .unwrap_or_else(|| s.before.clone())
}

struct Walk<'a> {
    control: &'a Control,
    control2: &'a Control,
    controls: &'a Controls,
    settings: Settings,
    range: (f64, f64),
    range2: (f64, f64),
    step2: f64,
}

impl Walk<'_> {
    fn run<S: System>(
        &self,
        sys: &mut S,
        (x, u): (&[f64], f64),
        mut at: impl FnMut(&Controls) -> Result<S>,
        out: &mut FoldCurves,
    ) -> Result<()> {
        // the folds of the start's branch, both ways
        let mut tracer = Tracer::new(sys, self.settings);
        let p = tracer.start(x, u)?;
        let first = 0.05 * self.settings.max_step;
        let mut folds: Vec<(Special, OnCurve)> = Vec::new();
        for sign in [1.0, -1.0] {
            let (points, sp, e) = tracer.trace(&p, sign, self.range, first)?;
            for s in sp.into_iter().filter(|s| s.kind == Kind::Fold) {
                let a = anchor(&points, &s);
                folds.push((s, a));
            }
            if e == End::Closed {
                break;
            }
        }
        let mut work = tracer.work;
        let v0 = self.control2.value(self.controls);
        for (fold, start_anchor) in folds {
            if fold.unstable_before > 0 && fold.unstable_after > 0 {
                continue; // between two unstable parts: no snap starts here
            }
            let mut halves = Vec::new();
            let mut ends = [FoldEnd::Range; 2];
            for (k, dir) in [-1.0, 1.0].into_iter().enumerate() {
                let mut before = start_anchor.clone();
                let mut v = v0;
                let mut half = Vec::new();
                loop {
                    let next = v + dir * self.step2;
                    if next < self.range2.0 - 1e-12 || next > self.range2.1 + 1e-12 {
                        break;
                    }
                    let next = next.clamp(self.range2.0, self.range2.1);
                    let mut sys = at(&self.control2.set(self.controls, next))?;
                    let found = self.refind(&mut at, &mut sys, &before, (v, next), &mut work)?;
                    let Some((f, b)) = found else {
                        ends[k] = FoldEnd::Lost;
                        break;
                    };
                    half.push(self.point(&mut sys, &f, next));
                    before = b;
                    v = next;
                }
                halves.push(half);
            }
            let mut points: Vec<FoldPoint> = halves[0].drain(..).rev().collect();
            points.push(self.point(tracer.sys, &fold.at, v0));
            points.append(&mut halves[1]);
            out.curves.push(FoldCurve { points, ends });
        }
        out.iterations += work;
        Ok(())
    }

    /// `before`, a point of the curve at the second control's value `v`, moved onto the
    /// curve at `next` ([`Tracer::onto`]); where that corrector fails (a stiff contact, the
    /// curve turning within the step) in halves of the step, down to 2⁻⁶ of it.
    fn moved<S: System>(
        &self,
        at: &mut impl FnMut(&Controls) -> Result<S>,
        before: &OnCurve,
        (v, next): (f64, f64),
        depth: usize,
        work: &mut usize,
    ) -> Result<Option<OnCurve>> {
        let mut sys = at(&self.control2.set(self.controls, next))?;
        let mut tracer = Tracer::new(&mut sys, self.settings);
        tracer.work = *work;
        let q = tracer.onto(before);
        *work = tracer.work;
        if q.is_some() || depth == 0 {
            return Ok(q);
        }
        let mid = 0.5 * (v + next);
        match self.moved(at, before, (v, mid), depth - 1, work)? {
            Some(m) => self.moved(at, &m, (mid, next), depth - 1, work),
            None => Ok(None),
        }
    }

    /// The fold again, from the point `before` it of the previous step (at `v`): that point
    /// moved onto the curve at `next` ([`moved`](Self::moved)), traced on toward the fold
    /// and stopped at its first fold; the fold and the next step's point before it, or
    /// `None`.
    fn refind<S: System>(
        &self,
        at: &mut impl FnMut(&Controls) -> Result<S>,
        sys: &mut S,
        before: &OnCurve,
        (v, next): (f64, f64),
        work: &mut usize,
    ) -> Result<Option<(OnCurve, OnCurve)>> {
        let Some(p) = self.moved(at, before, (v, next), 6, work)? else { return Ok(None) };
        let mut tracer = Tracer::new(sys, self.settings);
        tracer.stop_at_fold = true;
        tracer.work = *work;
        let window = ((before.u - 0.5).max(self.range.0), (before.u + 0.5).min(self.range.1));
        let (points, sp, _) = tracer.trace(&p, 1.0, window, 0.05 * self.settings.max_step)?;
        *work = tracer.work;
        Ok(sp.into_iter().find(|s| s.kind == Kind::Fold).map(|s| {
            let a = anchor(&points, &s);
            (s.at, a)
        }))
    }

    fn point<S: System>(&self, sys: &mut S, p: &OnCurve, v: f64) -> FoldPoint {
        let (angle, _) = sys.tip(&p.x, p.u);
        FoldPoint { control: self.control.external(p.u), control2: v, tip_angle_deg: angle.to_degrees() }
    }
}
