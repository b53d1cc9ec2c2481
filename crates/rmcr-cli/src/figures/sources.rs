//! The field sources drawn beside the robot, where the figure knows them (a scenario with
//! `sources`): each cylinder or ring magnet as its section in the robot's plane (z = 0) at
//! its place in the frame, with its name, and each coil pair of a coil system as its axis
//! through the centre (dashed). A uniform field has no shape; its arrow is drawn instead.

use super::plot::{DrawResult, WorldMap, de, label};
use super::style::{self, Scale};
use plotters::coord::Shift;
use plotters::prelude::*;
use rmcr::magnetics::{Source, SourceSet};
use rmcr::scenario::SimFrame;
use rmcr::units::MM;

/// A magnet's outline in the robot's plane at its place in `frame`, mm, with its name.
pub fn magnet_outlines(set: &SourceSet, frame: &SimFrame) -> Vec<(String, Vec<[f64; 2]>)> {
    magnets(set, frame).into_iter().map(|(n, o, _)| (n, o)).collect()
}

/// [`magnet_outlines`] with each magnet's in-plane polarization direction (degrees; None
/// when it points out of the plane).
pub fn magnets(set: &SourceSet, frame: &SimFrame) -> Vec<(String, Vec<[f64; 2]>, Option<f64>)> {
    set.sources
        .iter()
        .zip(&set.labels)
        .filter_map(|(src, name)| match src {
            Source::Cylinder(m) => {
                let home = m.frame().origin / MM;
                let at = frame
                    .drive
                    .as_ref()
                    .and_then(|d| d.placed.iter().find(|p| &p.name == name))
                    .map_or([home.x, home.y], |p| [p.position_mm[0], p.position_mm[1]]);
                let (dx, dy) = (at[0] - home.x, at[1] - home.y);
                let outline = super::field_map::outline(m, 0, 1).into_iter().map(|p| [p[0] + dx, p[1] + dy]).collect();
                let j = m.polarization();
                let dir = (j.x.hypot(j.y) > 1e-3 * j.norm()).then(|| j.y.atan2(j.x).to_degrees());
                Some((name.clone(), outline, dir))
            }
            _ => None,
        })
        .collect()
}

/// The centre of a closed outline (its first point repeated at the end), mm.
pub fn outline_centre(o: &[[f64; 2]]) -> [f64; 2] {
    let pts = if o.len() > 1 { &o[..o.len() - 1] } else { o };
    let n = pts.len().max(1) as f64;
    pts.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n])
}

/// Grows the world box `b` ([x0, y0, x1, y1], mm) to hold the magnets of `frames`.
pub fn include_magnets<'a>(b: [f64; 4], set: &SourceSet, frames: impl Iterator<Item = &'a SimFrame>) -> [f64; 4] {
    let mut b = b;
    for f in frames {
        for (_, outline) in magnet_outlines(set, f) {
            for p in outline {
                // room for the name under it
                b = [b[0].min(p[0] - 2.0), b[1].min(p[1] - 6.0), b[2].max(p[0] + 2.0), b[3].max(p[1] + 2.0)];
            }
        }
    }
    b
}

/// The in-plane axes of the coil pairs through the coil system's centre: (centre, unit
/// direction) in mm; the pair whose axis is along z is seen end-on and left out.
pub fn coil_axes(set: &SourceSet) -> Vec<([f64; 2], [f64; 2])> {
    let Ok(sys) = set.coil_system() else { return vec![] };
    sys.pairs
        .iter()
        .filter_map(|p| {
            let a = p.frame.rotation.column(2);
            let c = p.frame.origin / MM;
            let l = a[0].hypot(a[1]);
            (l > 1e-6).then(|| ([c.x, c.y], [a[0] / l, a[1] / l]))
        })
        .collect()
}

/// The part of the line through `c` along `d` inside the box `b`, if any (Liang–Barsky).
pub fn clip_line(c: [f64; 2], d: [f64; 2], b: [f64; 4]) -> Option<([f64; 2], [f64; 2])> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for (p, q) in [(-d[0], c[0] - b[0]), (d[0], b[2] - c[0]), (-d[1], c[1] - b[1]), (d[1], b[3] - c[1])] {
        if p.abs() < 1e-12 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| ([c[0] + t0 * d[0], c[1] + t0 * d[1]], [c[0] + t1 * d[0], c[1] + t1 * d[1]]))
}

/// Draws the sources of `set` as they are in `frame` on a panel showing the world box `b`.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &WorldMap,
    set: &SourceSet,
    frame: &SimFrame,
    b: [f64; 4],
    s: Scale,
) -> DrawResult {
    let dash = style::SOURCE.stroke_width(s.size(1.0));
    for (c, d) in coil_axes(set) {
        let Some((p, q)) = clip_line(c, d, b) else { continue };
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let n = ((len * map.px_per_mm) / (8.0 * s.0)).floor().max(1.0) as usize;
        for k in (0..n).step_by(2) {
            let at = |t: f64| map.px([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            area.draw(&PathElement::new(vec![at(k as f64 / n as f64), at((k + 1) as f64 / n as f64)], dash))
                .map_err(de)?;
        }
    }
    for (name, outline, dir) in magnets(set, frame) {
        let px: Vec<(i32, i32)> = outline.iter().map(|p| map.px(*p)).collect();
        area.draw(&Polygon::new(px.clone(), style::SOURCE.mix(0.3).filled())).map_err(de)?;
        area.draw(&PathElement::new(px.clone(), style::SOURCE.stroke_width(s.size(1.5)))).map_err(de)?;
        let c = outline_centre(&outline);
        if let Some(a) = dir {
            // the polarization, as the moment arrows of the robot's magnets
            let r = outline.iter().map(|p| (p[0] - c[0]).hypot(p[1] - c[1])).fold(0.0, f64::max);
            let t = a.to_radians();
            let from = [c[0] - 0.5 * r * t.cos(), c[1] - 0.5 * r * t.sin()];
            super::plot::arrow(area, map, from, a, r, &style::MOMENT, 2.0, s)?;
        }
        // the name centred under the outline
        let (bottom, mid) = (px.iter().map(|p| p.1).max().unwrap_or(0), map.px(c).0);
        let w = 0.6 * style::TICK * name.chars().count() as f64;
        label(area, (mid as f64 / s.0 - 0.5 * w, bottom as f64 / s.0 + 3.0), style::TICK, &name, s)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_clipped_to_the_box() {
        let b = [-10.0, -5.0, 10.0, 5.0];
        let (p, q) = clip_line([0.0, 0.0], [1.0, 0.0], b).unwrap();
        assert_eq!((p, q), ([-10.0, 0.0], [10.0, 0.0]));
        let (p, q) = clip_line([0.0, 0.0], [0.0, 1.0], b).unwrap();
        assert_eq!((p, q), ([0.0, -5.0], [0.0, 5.0]));
        assert!(clip_line([0.0, 20.0], [1.0, 0.0], b).is_none());
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let (p, q) = clip_line([0.0, 0.0], [s, s], b).unwrap();
        assert!((p[1] + 5.0).abs() < 1e-12 && (q[1] - 5.0).abs() < 1e-12);
    }

    /// The steering magnet of `magnet-steering` is drawn where the frame has carried it.
    #[test]
    fn the_magnet_follows_its_place_in_the_frame() {
        let scenario = rmcr::scenario::file::from_path(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/scenarios/magnet-steering.toml"
        )))
        .unwrap();
        let set = &scenario.drive.as_ref().unwrap().sources;
        let sim = rmcr::scenario::simulate::run(&scenario, rmcr::models::ModelKind::Rod).unwrap();
        let last = sim.frames.last().unwrap();
        let placed = last.drive.as_ref().unwrap().placed[0].position_mm;
        let [(name, outline, dir)] = magnets(set, last).try_into().unwrap();
        assert_eq!(name, "magnet");
        assert_eq!(dir, Some(180.0)); // polarization along −x
        let c = outline_centre(&outline);
        assert!((c[0] - placed[0]).abs() < 1e-9 && (c[1] - placed[1]).abs() < 1e-9, "{c:?} vs {placed:?}");
        // 20 mm × 20 mm, axis along x: its section is a 20 × 20 mm square
        let w = outline.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max)
            - outline.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        assert!((w - 20.0).abs() < 1e-9, "{w}");
        assert!(coil_axes(set).is_empty());
        let hcs = rmcr::magnetics::SourceSet::builtin("paper-hcs").unwrap();
        assert_eq!(coil_axes(&hcs).len(), 2); // x and y pairs; z is seen end-on
    }
}
