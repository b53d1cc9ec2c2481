//! Shared plumbing for the plotters figures: the embedded font, writing one drawing as both
//! SVG and PNG, a world-millimetre → pixel map, and the robot drawn with plotters
//! primitives (so the same code makes SVG, PNG and GIF frames).

use super::size::{CSS_DPI, FigureSize, Fitted, SVG_SUPERSAMPLE, finish_svg};
use super::style::{self, Scale};
use crate::commands::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use rmcr::robot::Robot;
use rmcr::units::MM;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Registers DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TTF shipped by the dejavu crate; failure would be a build bug.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A drawing error from any backend, as text.
pub type DrawResult = Result<(), String>;

/// Turns a plotters error into text.
pub fn de<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Natural size, figure units (CSS pixels at scale 1).
    fn size(&self) -> (u32, u32);
    /// Draws on `root`, an area of `size()` figure units at `s` backend pixels each.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult;
}

/// Draws `fig` fitted on a page of `page_px` backend pixels at `k` backend pixels per CSS
/// pixel.
fn draw_fitted<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &impl Figure,
    fitted: &Fitted,
    k: f64,
) -> DrawResult {
    root.fill(&WHITE).map_err(de)?;
    let (w0, h0) = fig.size();
    let s = Scale(fitted.scale * k);
    let area = root.clone().shrink(
        ((fitted.offset.0 * k).round() as i32, (fitted.offset.1 * k).round() as i32),
        (s.size(w0 as f64), s.size(h0 as f64)),
    );
    fig.draw(&area, s)?;
    root.present().map_err(de)
}

/// The SVG of `fig` at `size`: drawn [`SVG_SUPERSAMPLE`] times finer than its CSS pixels,
/// so every coordinate falls on 1/8 pixel, then scaled back by its viewBox.
pub fn svg_string(fig: &impl Figure, size: &FigureSize) -> Result<String, String> {
    register_font();
    let fitted = size.fit(dims(fig));
    let k = SVG_SUPERSAMPLE;
    let page = ((fitted.page.0 * k).round() as u32, (fitted.page.1 * k).round() as u32);
    let mut doc = String::new();
    draw_fitted(SVGBackend::with_string(&mut doc, page).into_drawing_area(), fig, &fitted, k)?;
    Ok(finish_svg(&doc, &fitted, Some(fitted.scale * k)))
}

fn dims(fig: &impl Figure) -> (f64, f64) {
    let (w, h) = fig.size();
    (w as f64, h as f64)
}

/// Writes `fig` as an SVG file at `size`.
pub fn write_svg(fig: &impl Figure, path: &Path, size: &FigureSize) -> Result<(), CliError> {
    let doc = svg_string(fig, size).map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
    crate::commands::write_file(path, &doc)
}

/// Writes `fig` as a PNG file at `size` (`size.dpi` pixels per inch).
pub fn write_png(fig: &impl Figure, path: &Path, size: &FigureSize) -> Result<(), CliError> {
    register_font();
    let fail = |e: String| CliError::Other(format!("{}: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
    }
    let fitted = size.fit(dims(fig));
    let page = size.raster_px(&fitted).map_err(CliError::Other)?;
    draw_fitted(BitMapBackend::new(path, page).into_drawing_area(), fig, &fitted, size.dpi / CSS_DPI).map_err(fail)
}

/// Writes `fig` as `dir/stem.svg` and `dir/stem.png`; returns both paths.
pub fn write_svg_png(fig: &impl Figure, dir: &Path, stem: &str, size: &FigureSize) -> Result<Vec<PathBuf>, CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::Other(format!("{}: {e}", dir.display())))?;
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    write_svg(fig, &svg, size)?;
    write_png(fig, &png, size)?;
    Ok(vec![svg, png])
}

/// Millimetres in the robot plane (y up) → pixels (y down) inside a panel.
#[derive(Debug, Clone, Copy)]
pub struct WorldMap {
    /// World point at the panel's top-left corner, mm.
    pub top_left_mm: [f64; 2],
    /// Pixels per mm.
    pub px_per_mm: f64,
    /// The panel's top-left pixel.
    pub origin_px: (i32, i32),
}

impl WorldMap {
    /// A map fitting `bounds` ([x0, y0, x1, y1] mm) into a `w` × `h` pixel panel at `origin`,
    /// same scale on both axes, centred.
    pub fn fit(bounds: [f64; 4], origin: (i32, i32), w: u32, h: u32) -> Self {
        let (bw, bh) = ((bounds[2] - bounds[0]).max(1e-6), (bounds[3] - bounds[1]).max(1e-6));
        let s = (w as f64 / bw).min(h as f64 / bh);
        let (cx, cy) = (0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3]));
        WorldMap { top_left_mm: [cx - 0.5 * w as f64 / s, cy + 0.5 * h as f64 / s], px_per_mm: s, origin_px: origin }
    }

    /// Pixel of a world point.
    pub fn px(&self, p: [f64; 2]) -> (i32, i32) {
        (
            self.origin_px.0 + ((p[0] - self.top_left_mm[0]) * self.px_per_mm).round() as i32,
            self.origin_px.1 + ((self.top_left_mm[1] - p[1]) * self.px_per_mm).round() as i32,
        )
    }
}

/// A robot pose to draw: centreline and modules (centre, axis angle, moment angle), mm/deg.
pub struct Pose<'a> {
    /// Centreline, mm.
    pub centerline_mm: &'a [[f64; 2]],
    /// (centre, axis angle, moment angle) per module.
    pub modules: Vec<([f64; 2], f64, f64)>,
}

/// Colours of a robot drawing.
pub struct Look {
    /// Rod colour.
    pub rod: RGBColor,
    /// Module body fill.
    pub body: RGBColor,
    /// Moment arrows.
    pub arrow: RGBColor,
    /// Opacity of everything.
    pub alpha: f64,
}

/// The default look.
pub const LOOK: Look = Look { rod: style::ROD, body: style::BODY, arrow: style::MOMENT, alpha: 1.0 };

/// Draws the robot: the rod at its diameter, module capsules to scale, moment arrows.
pub fn draw_robot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &WorldMap,
    robot: &Robot,
    pose: &Pose,
    look: &Look,
    arrows: bool,
    s: Scale,
) -> DrawResult {
    let rod_d = robot.segments().map(|s| s.outer_diameter / MM).fold(0.5, f64::max);
    let w = ((rod_d * map.px_per_mm).round() as u32).max(1);
    let pts: Vec<(i32, i32)> = pose.centerline_mm.iter().map(|p| map.px(*p)).collect();
    area.draw(&PathElement::new(pts, look.rod.mix(look.alpha).stroke_width(w))).map_err(de)?;
    for (m, (c, axis, moment)) in robot.modules().zip(&pose.modules) {
        let poly = capsule(*c, *axis, m.length / MM, m.diameter / MM);
        let px: Vec<(i32, i32)> = poly.iter().map(|p| map.px(*p)).collect();
        area.draw(&Polygon::new(px.clone(), look.body.mix(look.alpha).filled())).map_err(de)?;
        let mut outline = px;
        outline.push(outline[0]);
        area.draw(&PathElement::new(outline, style::BODY_EDGE.mix(look.alpha).stroke_width(s.size(1.0))))
            .map_err(de)?;
        if arrows {
            arrow(area, map, *c, *moment, 0.6 * m.length / MM, &look.arrow, 2.0, s)?;
        }
    }
    Ok(())
}

/// A stadium outline (capsule) centred at `c`, mm.
fn capsule(c: [f64; 2], axis_deg: f64, length: f64, diameter: f64) -> Vec<[f64; 2]> {
    let r = 0.5 * diameter;
    let half = (0.5 * length - r).max(0.0);
    let a = axis_deg.to_radians();
    let (t, n) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
    let mut out = Vec::with_capacity(26);
    for (end, sign) in [(half, 1.0), (-half, -1.0)] {
        let e = [c[0] + t[0] * end, c[1] + t[1] * end];
        for k in 0..=12 {
            let phi = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 12.0;
            let (u, v) = (sign * phi.cos(), sign * phi.sin());
            out.push([e[0] + r * (u * t[0] + v * n[0]), e[1] + r * (u * t[1] + v * n[1])]);
        }
    }
    out
}

/// An arrow from `from` (mm) along `angle_deg`, `length` mm long, `width` figure units wide.
#[allow(clippy::too_many_arguments)]
pub fn arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &WorldMap,
    from: [f64; 2],
    angle_deg: f64,
    length: f64,
    color: &RGBColor,
    width: f64,
    s: Scale,
) -> DrawResult {
    let a = angle_deg.to_radians();
    let to = [from[0] + length * a.cos(), from[1] + length * a.sin()];
    let (p0, p1) = (map.px(from), map.px(to));
    let (dx, dy) = ((p1.0 - p0.0) as f64, (p1.1 - p0.1) as f64);
    let n = (dx * dx + dy * dy).sqrt().max(1e-9);
    let head = (0.35 * n).clamp(4.0 * s.0, 12.0 * s.0);
    let (ux, uy) = (dx / n, dy / n);
    let base = (p1.0 as f64 - ux * head, p1.1 as f64 - uy * head);
    let (qx, qy) = (-uy * head * 0.45, ux * head * 0.45);
    let r = |x: f64| x.round() as i32;
    area.draw(&PathElement::new(vec![p0, (r(base.0), r(base.1))], color.stroke_width(s.size(width)))).map_err(de)?;
    area.draw(&Polygon::new(
        vec![p1, (r(base.0 + qx), r(base.1 + qy)), (r(base.0 - qx), r(base.1 - qy))],
        color.filled(),
    ))
    .map_err(de)?;
    Ok(())
}

/// Text with its top-left corner at `at` (figure units), `size` figure units high.
pub fn label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (f64, f64),
    size: f64,
    text: &str,
    s: Scale,
) -> DrawResult {
    area.draw(&Text::new(
        text.to_string(),
        s.at(at.0, at.1),
        ("sans-serif", s.font(size)).into_font().color(&style::INK),
    ))
    .map_err(de)
}

/// The scale-bar length for `px_per_mm`: the largest of 1, 2, 5, 10, 20, 50, 100 mm that
/// is at most `max_px` long (at least 1 mm).
pub fn scale_bar_mm(px_per_mm: f64, max_px: f64) -> f64 {
    [100.0, 50.0, 20.0, 10.0, 5.0, 2.0, 1.0].into_iter().find(|l| l * px_per_mm <= max_px).unwrap_or(1.0)
}

/// A scale bar with its length in mm, its left end at `at` (figure units), at most `max`
/// figure units long.
pub fn scale_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &WorldMap,
    at: (f64, f64),
    max: f64,
    s: Scale,
) -> DrawResult {
    let mm = scale_bar_mm(map.px_per_mm, max * s.0);
    let len = (mm * map.px_per_mm).round() as i32;
    let (x, y) = s.at(at.0, at.1);
    let line = style::INK.stroke_width(s.size(2.0));
    area.draw(&PathElement::new(vec![(x, y), (x + len, y)], line)).map_err(de)?;
    for end in [x, x + len] {
        area.draw(&PathElement::new(vec![(end, y - s.px(4.0)), (end, y + s.px(4.0))], line)).map_err(de)?;
    }
    label(area, (at.0 + len as f64 / s.0 + 6.0, at.1 - 7.0), style::TICK, &format!("{mm:.0} mm"), s)
}

/// An axis tick label with the digits the value needs: `80`, `2.5`, `0.25`, and `−` for minus.
pub fn tick(v: f64) -> String {
    let digits = (0..4).find(|d| ((v * 10f64.powi(*d)).round() - v * 10f64.powi(*d)).abs() < 1e-6).unwrap_or(4);
    crate::commands::signed(v, digits as usize)
}
