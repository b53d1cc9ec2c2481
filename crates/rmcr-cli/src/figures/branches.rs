//! The branch diagram of `rmcr branches --svg`: tip angle against the control, every
//! branch stable solid and unstable dashed, folds and branch points marked, and the loop a
//! quasi-static sweep up and down runs, with arrows at its jumps (docs/branches.md).

use super::chart::{Chart, Style};
use super::style::{self, hex};
use rmcr::branches::{Diagram, FoldCurves, SpecialKind, Sweep};

/// The diagram of `d` (and `sweep`) as an SVG document `w` × `h`.
pub fn svg(d: &Diagram, sweep: Option<&Sweep>, title: &str, w: f64, h: f64) -> String {
    let x_label = format!("{} ({})", d.control, if d.unit == "deg" { "°" } else { d.unit });
    let mut c = Chart::new(title, &x_label, "tip angle (°)");
    c.x_range = Some(d.range);
    let ink = hex(style::RMCR);
    let (mut stable_label, mut unstable_label) = ("stable", "unstable (dashed)");
    for b in &d.branches {
        // runs of one stability, each joined to the next at their common point
        let mut start = 0;
        for i in 1..=b.points.len() {
            let stable = |k: usize| b.points[k].unstable == 0;
            if i == b.points.len() || stable(i) != stable(start) {
                let run: Vec<[f64; 2]> =
                    b.points[start..(i + 1).min(b.points.len())].iter().map(|p| [p.control, p.tip_angle_deg]).collect();
                let (label, style) = match stable(start) {
                    true => (std::mem::take(&mut stable_label), Style::Line),
                    false => (std::mem::take(&mut unstable_label), Style::Dashed),
                };
                c.add(label, run, &ink, style);
                start = i;
            }
        }
    }
    // the sweep over the branches, thin and shifted by 1% of the tip angles' span (up above,
    // down below), so that both it and the stable branch it runs on show
    if let Some(s) = sweep {
        let tips = d.branches.iter().flat_map(|b| &b.points).map(|p| p.tip_angle_deg);
        let (lo, hi) = tips.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
        let shift = if hi > lo { 0.01 * (hi - lo) } else { 1.0 };
        for (leg, label, color, sign) in
            [(&s.up, "sweep up (drawn 1% above)", "#2b9a2b", 1.0), (&s.down, "sweep down (1% below)", "#8e44ad", -1.0)]
        {
            let shifted: Vec<[f64; 2]> = leg.points.iter().map(|p| [p[0], p[1] + sign * shift]).collect();
            c.add(label, shifted.clone(), color, Style::Thin);
            for j in &leg.jumps {
                c.arrows.push(([j.control, j.tip_before_deg], [j.control, j.tip_after_deg], hex(style::SNAP)));
            }
            // the direction of the leg, at its middle
            if shifted.len() > 2 {
                let m = shifted.len() / 2;
                c.arrows.push((shifted[m - 1], shifted[m + 1], color.to_string()));
            }
        }
    }
    let marks = |kind: SpecialKind| -> Vec<[f64; 2]> {
        d.special.iter().filter(|s| s.kind == kind).map(|s| [s.point.control, s.point.tip_angle_deg]).collect()
    };
    let folds = marks(SpecialKind::Fold);
    if !folds.is_empty() {
        c.add("fold", folds, &hex(style::SNAP), Style::Markers);
    }
    let bps = marks(SpecialKind::BranchPoint);
    if !bps.is_empty() {
        c.add("branch point", bps, &hex(style::DETACH), Style::Markers);
    }
    c.svg(w, h)
}

/// The fold curves of `f` in the plane of its two controls, with the start marked.
pub fn folds_svg(f: &FoldCurves, title: &str, w: f64, h: f64) -> String {
    let unit = |u: &str| if u == "deg" { "°".to_string() } else { u.to_string() };
    let mut c =
        Chart::new(title, &format!("{} ({})", f.control, unit(f.unit)), &format!("{} ({})", f.control2, unit(f.unit2)));
    c.x_range = Some(f.range);
    c.y_range = Some(f.range2);
    let mut label = "fold";
    for curve in &f.curves {
        let points = curve.points.iter().map(|p| [p.control, p.control2]).collect();
        c.add(std::mem::take(&mut label), points, &hex(style::SNAP), Style::Line);
    }
    c.add("start", vec![f.start], &hex(style::RMCR), Style::Markers);
    c.svg(w, h)
}
