//! `rmcr field map`: |B| over a plane with the deviation from the centre field (coils) or
//! log10 |B| and the field direction (magnets), on equal axes, drawn with
//! plotters (SVG or PNG; the DejaVu Sans font is embedded, no system fonts needed).

use super::plot::{DrawResult, Figure, de};
use super::style::{self, Scale};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use rmcr::magnetics::{FieldSource, SourceSet};
use rmcr::units::{MM, MT};

/// The plane of a map.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Plane {
    /// The x–y plane (normal z).
    Xy,
    /// The x–z plane (normal y).
    Xz,
    /// The y–z plane (normal x).
    Yz,
}

impl Plane {
    /// "xy", "xz" or "yz".
    pub fn name(&self) -> &'static str {
        match self {
            Plane::Xy => "xy",
            Plane::Xz => "xz",
            Plane::Yz => "yz",
        }
    }
    /// Indices of the horizontal axis, the vertical axis and the normal.
    fn axes(&self) -> [usize; 3] {
        match self {
            Plane::Xy => [0, 1, 2],
            Plane::Xz => [0, 2, 1],
            Plane::Yz => [1, 2, 0],
        }
    }
}

/// Sampled map: |B| and the deviation |B − B_c|/|B_c| on an n × n grid.
pub struct MapData {
    /// The plane.
    pub plane: Plane,
    /// Workspace centre, mm.
    pub centre_mm: [f64; 3],
    /// Field at the centre, mT.
    pub centre_b_mt: Vector3<f64>,
    /// Grid coordinates along the horizontal and vertical axes, mm.
    pub u_mm: Vec<f64>,
    /// See `u_mm`.
    pub v_mm: Vec<f64>,
    /// |B| in mT, index `j * n + i` for (u_i, v_j).
    pub b_mt: Vec<f64>,
    /// Deviation in per cent, same indexing.
    pub deviation_percent: Vec<f64>,
    /// Whether the set has a coil system (the deviation from the centre field means
    /// something only then); without one the second panel is log10 |B| with arrows.
    pub has_coils: bool,
    /// In-plane field direction on a coarse grid: (point, unit direction) in (u, v), mm.
    pub arrows: Vec<([f64; 2], [f64; 2])>,
    /// Outlines of the cylinder and ring magnets in the plane, (u, v) polygons in mm.
    pub outlines: Vec<Vec<[f64; 2]>>,
}

/// The outline of a cylinder magnet cut by (or projected onto) the plane with axes
/// `iu`, `iv`: its axial section, a rectangle, or a circle when its axis is along the normal.
pub fn outline(m: &rmcr::magnetics::CylinderMagnet, iu: usize, iv: usize) -> Vec<[f64; 2]> {
    let c = m.frame().origin / MM;
    let axis = m.frame().rotation.column(2).into_owned();
    let (r, h) = (m.outer_radius() / MM, m.height() / MM);
    let a = [axis[iu], axis[iv]];
    let len = a[0].hypot(a[1]);
    if len < 1e-9 {
        return (0..=48)
            .map(|k| {
                let t = k as f64 / 48.0 * std::f64::consts::TAU;
                [c[iu] + r * t.cos(), c[iv] + r * t.sin()]
            })
            .collect();
    }
    let (ax, ay) = (a[0] / len, a[1] / len);
    let (px, py) = (-ay, ax);
    let hh = 0.5 * h * len;
    [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
        .iter()
        .map(|(sa, sp)| [c[iu] + sa * hh * ax + sp * r * px, c[iv] + sa * hh * ay + sp * r * py])
        .collect()
}

impl MapData {
    /// Samples `set` over the plane through its centre shifted by `offset_mm` along the normal.
    pub fn compute(set: &SourceSet, plane: Plane, offset_mm: f64, half_width_mm: f64, n: usize) -> Self {
        let c = set.centre() / MM;
        let [iu, iv, inormal] = plane.axes();
        let grid = |centre: f64| -> Vec<f64> {
            (0..n).map(|i| centre - half_width_mm + 2.0 * half_width_mm * i as f64 / (n - 1) as f64).collect()
        };
        let (u_mm, v_mm) = (grid(c[iu]), grid(c[iv]));
        let bc = set.field(&(c * MM)) / MT;
        let mut b = Vec::with_capacity(n * n);
        for v in &v_mm {
            for u in &u_mm {
                let mut p = c;
                p[iu] = *u;
                p[iv] = *v;
                p[inormal] += offset_mm;
                b.push(set.field(&(p * MM)) / MT);
            }
        }
        let reference =
            if bc.norm() > 0.0 { bc.norm() } else { b.iter().map(|x| x.norm()).fold(0.0, f64::max).max(1e-300) };
        let deviation_percent = b.iter().map(|x| (x - bc).norm() / reference * 100.0).collect();
        let step = (n / 16).max(1);
        let mut arrows = Vec::new();
        for j in (step / 2..n).step_by(step) {
            for i in (step / 2..n).step_by(step) {
                let f = b[j * n + i];
                let (fu, fv) = (f[iu], f[iv]);
                let l = fu.hypot(fv);
                if l > 0.0 && l.is_finite() {
                    arrows.push(([u_mm[i], v_mm[j]], [fu / l, fv / l]));
                }
            }
        }
        let outlines = set
            .sources
            .iter()
            .filter_map(|s| match s {
                rmcr::magnetics::Source::Cylinder(m) => Some(outline(m, iu, iv)),
                _ => None,
            })
            .collect();
        MapData {
            has_coils: set.coil_system().is_ok(),
            arrows,
            outlines,
            plane,
            centre_mm: [c.x, c.y, c.z],
            centre_b_mt: bc,
            u_mm,
            v_mm,
            b_mt: b.iter().map(|x| x.norm()).collect(),
            deviation_percent,
        }
    }

    /// Smallest |B|, mT.
    pub fn b_min_mt(&self) -> f64 {
        self.b_mt.iter().copied().fold(f64::INFINITY, f64::min)
    }
    /// Largest |B|, mT.
    pub fn b_max_mt(&self) -> f64 {
        self.b_mt.iter().copied().fold(0.0, f64::max)
    }
    /// Largest deviation, per cent.
    pub fn max_deviation_percent(&self) -> f64 {
        self.deviation_percent.iter().copied().fold(0.0, f64::max)
    }
}

/// Viridis-like colour for t in [0, 1].
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (t0, c0) = STOPS[k - 1];
    let (t1, c1) = STOPS[k];
    let w = (t - t0) / (t1 - t0);
    let c = |i: usize| (c0[i] + w * (c1[i] - c0[i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// Decimal digits of the colour bar's tick labels over `lo..hi`: enough for a tick step of
/// about a sixth of the span (so no two ticks print alike), the same for every tick.
pub fn bar_digits(lo: f64, hi: f64) -> usize {
    (-((hi - lo) / 6.0).log10()).ceil().clamp(0.0, 6.0) as usize
}

/// The two panels of a field map, with the set's name.
pub struct FieldMap<'a> {
    /// The sampled plane.
    pub data: &'a MapData,
    /// The source set's name.
    pub name: &'a str,
}

impl Figure for FieldMap<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        let data = self.data;
        let bc = data.centre_b_mt;
        let title = format!(
            "{}: {} plane, centre field ({:.3}, {:.3}, {:.3}) mT",
            self.name,
            data.plane.name(),
            bc.x,
            bc.y,
            bc.z
        );
        let root = root.titled(&title, ("sans-serif", s.font(20.0))).map_err(de)?;
        let (w, _) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w / 2);
        panel(&left, data, &data.b_mt, "|B| (mT)", false, s)?;
        if data.has_coils {
            panel(&right, data, &data.deviation_percent, "|B − B_centre| / |B_centre| (%)", false, s)?;
        } else {
            // magnets: the field falls by orders of magnitude, so log10 |B|, with the direction
            // (four decades below the strongest field, so a point where the field cancels does
            // not take the whole colour range)
            let top = data.b_max_mt().max(1e-12).log10();
            let log: Vec<f64> = data.b_mt.iter().map(|b| b.max(1e-12).log10().max(top - 4.0)).collect();
            panel(&right, data, &log, "log10 |B / mT| (4 decades) and the in-plane field direction", true, s)?;
        }
        Ok(())
    }
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &MapData,
    values: &[f64],
    caption: &str,
    arrows: bool,
    s: Scale,
) -> DrawResult {
    let err = de;
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (w, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(s.size(100.0)));
    let [iu, iv, _] = data.plane.axes();
    let n = data.u_mm.len();
    let (u0, u1) = (data.u_mm[0], data.u_mm[n - 1]);
    let (v0, v1) = (data.v_mm[0], data.v_mm[n - 1]);
    let (du, dv) = ((u1 - u0) / (n - 1) as f64, (v1 - v0) / (n - 1) as f64);
    // equal axes: the square grid is drawn square, centred in the panel (its plot area is
    // measured on a scratch drawing of the same size first, so nothing is drawn twice)
    fn layout<'a, B: DrawingBackend + 'a>(
        area: &'a DrawingArea<B, Shift>,
        caption: &str,
        s: Scale,
        ur: std::ops::Range<f64>,
        vr: std::ops::Range<f64>,
    ) -> Result<ChartContext<'a, B, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
        ChartBuilder::on(area)
            .caption(caption, ("sans-serif", s.font(style::LABEL + 2.0)))
            .margin(s.size(12.0))
            .x_label_area_size(s.size(40.0))
            .y_label_area_size(s.size(50.0))
            .build_cartesian_2d(ur, vr)
            .map_err(de)
    }
    let (ur, vr) = (u0 - du / 2.0..u1 + du / 2.0, v0 - dv / 2.0..v1 + dv / 2.0);
    let (mw, mh) = main.dim_in_pixel();
    let mut scratch = String::new();
    let (pw, ph) = {
        let probe = SVGBackend::with_string(&mut scratch, (mw, mh)).into_drawing_area();
        layout(&probe, caption, s, ur.clone(), vr.clone())?.plotting_area().dim_in_pixel()
    };
    let aspect = (u1 - u0 + du) / (v1 - v0 + dv);
    let (cut_w, cut_h) = if pw as f64 > ph as f64 * aspect {
        ((pw as f64 - ph as f64 * aspect).round() as u32, 0)
    } else {
        (0, (ph as f64 - pw as f64 / aspect).round() as u32)
    };
    let main = main.shrink((cut_w / 2, cut_h / 2), (mw - cut_w, mh - cut_h));
    let mut chart = layout(&main, caption, s, ur, vr)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("{} (mm)", AXIS_NAMES[iu]))
        .y_desc(format!("{} (mm)", AXIS_NAMES[iv]))
        .label_style(("sans-serif", s.font(style::TICK)))
        .axis_desc_style(("sans-serif", s.font(style::LABEL)))
        .axis_style(BLACK.stroke_width(s.size(1.0)))
        .set_all_tick_mark_size(s.size(5.0))
        .x_label_formatter(&|v| super::plot::tick(*v))
        .y_label_formatter(&|v| super::plot::tick(*v))
        .draw()
        .map_err(err)?;
    chart
        .draw_series((0..n * n).map(|k| {
            let (i, j) = (k % n, k / n);
            let (u, v) = (data.u_mm[i], data.v_mm[j]);
            let c = colour((values[k] - lo) / span);
            // a little wider than the cell, so that no seam of background shows between cells
            Rectangle::new([(u - 0.56 * du, v - 0.56 * dv), (u + 0.56 * du, v + 0.56 * dv)], c.filled())
        }))
        .map_err(err)?;
    let half = 0.45 * du * (n / 16).max(1) as f64;
    if arrows {
        for (p, d) in &data.arrows {
            let tail = (p[0] - half * d[0], p[1] - half * d[1]);
            let head = (p[0] + half * d[0], p[1] + half * d[1]);
            let wing = |s: f64| (head.0 - 0.4 * half * (d[0] - s * d[1]), head.1 - 0.4 * half * (d[1] + s * d[0]));
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![tail, head, wing(0.6), head, wing(-0.6)],
                    WHITE.stroke_width(s.size(1.0)),
                )))
                .map_err(err)?;
        }
    }
    for o in &data.outlines {
        let pts: Vec<(f64, f64)> = o.iter().map(|p| (p[0], p[1])).collect();
        chart.draw_series(std::iter::once(PathElement::new(pts, BLACK.stroke_width(s.size(2.0))))).map_err(err)?;
    }
    let top = if hi > lo { hi } else { lo + 1.0 };
    // one number of digits for every tick of the bar, as its tick step needs
    let digits = bar_digits(lo, top);
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(s.size(45.0))
        .margin_bottom(s.size(52.0))
        .margin_left(s.size(4.0))
        .set_label_area_size(LabelAreaPosition::Right, s.size(70.0))
        .build_cartesian_2d(0.0..1.0, lo..top)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|y| crate::commands::signed(*y, digits))
        .label_style(("sans-serif", s.font(style::TICK)))
        .axis_style(BLACK.stroke_width(s.size(1.0)))
        .set_all_tick_mark_size(s.size(5.0))
        .draw()
        .map_err(err)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|s| {
        let y0 = lo + (top - lo) * s as f64 / steps as f64;
        let y1 = lo + (top - lo) * (s as f64 + 1.1).min(steps as f64) / steps as f64;
        Rectangle::new([(0.0, y0), (1.0, y1)], colour(s as f64 / (steps - 1) as f64).filled())
    }))
    .map_err(err)?;
    Ok(())
}
