//! A minimal SVG canvas whose coordinates are millimetres in the robot's plane
//! (y up), mapped to pixels (y down). Drawing the robot needs exact geometry
//! (capsules to scale, arrows), which is simplest to write directly.

use std::fmt::Write;

/// Axis-aligned box in world millimetres.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Bounds {
    /// An empty box that grows with [`Bounds::include`].
    pub fn empty() -> Self {
        Bounds { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
    /// Grows the box to hold `p` widened by `r`.
    pub fn include(&mut self, p: [f64; 2], r: f64) {
        for ((lo, hi), x) in self.min.iter_mut().zip(self.max.iter_mut()).zip(p) {
            *lo = lo.min(x - r);
            *hi = hi.max(x + r);
        }
    }
    /// Width and height.
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

/// An SVG document drawn in world millimetres.
pub struct Canvas {
    bounds: Bounds,
    px_per_mm: f64,
    body: String,
}

impl Canvas {
    /// A canvas showing `bounds` at `px_per_mm`.
    pub fn new(bounds: Bounds, px_per_mm: f64) -> Self {
        Canvas { bounds, px_per_mm, body: String::new() }
    }

    /// Pixel coordinates of a world point.
    pub fn px(&self, p: [f64; 2]) -> (f64, f64) {
        ((p[0] - self.bounds.min[0]) * self.px_per_mm, (self.bounds.max[1] - p[1]) * self.px_per_mm)
    }

    /// Open polyline; `width_mm` is the stroke width in world units.
    pub fn polyline(&mut self, pts: &[[f64; 2]], width_mm: f64, color: &str, opacity: f64) {
        let mut d = String::new();
        for (i, p) in pts.iter().enumerate() {
            let (x, y) = self.px(*p);
            let _ = write!(d, "{}{x:.2},{y:.2}", if i == 0 { "" } else { " " });
        }
        let _ = writeln!(
            self.body,
            r#"<polyline points="{d}" fill="none" stroke="{color}" stroke-opacity="{opacity}" stroke-width="{:.2}" stroke-linecap="round" stroke-linejoin="round"/>"#,
            width_mm * self.px_per_mm
        );
    }

    /// A capsule (stadium) of total `length_mm` and `diameter_mm` centred at `c`, axis at
    /// `angle_deg`.
    pub fn capsule(&mut self, c: [f64; 2], angle_deg: f64, length_mm: f64, diameter_mm: f64, fill: &str, stroke: &str) {
        let (x, y) = self.px(c);
        let (w, h) = (length_mm * self.px_per_mm, diameter_mm * self.px_per_mm);
        let _ = writeln!(
            self.body,
            r#"<rect x="{:.2}" y="{:.2}" width="{w:.2}" height="{h:.2}" rx="{:.2}" fill="{fill}" stroke="{stroke}" stroke-width="1.2" transform="rotate({:.3} {x:.2} {y:.2})"/>"#,
            x - w / 2.0,
            y - h / 2.0,
            h / 2.0,
            -angle_deg
        );
    }

    /// An arrow from `from` along `angle_deg`, `length_mm` long.
    pub fn arrow(&mut self, from: [f64; 2], angle_deg: f64, length_mm: f64, color: &str, width_px: f64) {
        let a = angle_deg.to_radians();
        let to = [from[0] + length_mm * a.cos(), from[1] + length_mm * a.sin()];
        let (x0, y0) = self.px(from);
        let (x1, y1) = self.px(to);
        let head = (0.3 * length_mm * self.px_per_mm).clamp(4.0, 12.0);
        let (dx, dy) = ((x1 - x0), (y1 - y0));
        let n = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (ux, uy) = (dx / n, dy / n);
        let (bx, by) = (x1 - ux * head, y1 - uy * head);
        let (px, py) = (-uy * head * 0.45, ux * head * 0.45);
        let _ = writeln!(
            self.body,
            r#"<line x1="{x0:.2}" y1="{y0:.2}" x2="{bx:.2}" y2="{by:.2}" stroke="{color}" stroke-width="{width_px}"/><polygon points="{x1:.2},{y1:.2} {:.2},{:.2} {:.2},{:.2}" fill="{color}"/>"#,
            bx + px,
            by + py,
            bx - px,
            by - py
        );
    }

    /// Text at a world point, offset in pixels.
    pub fn text(&mut self, at: [f64; 2], dx_px: f64, dy_px: f64, size_px: f64, anchor: &str, s: &str) {
        let (x, y) = self.px(at);
        let _ = writeln!(
            self.body,
            r##"<text x="{:.2}" y="{:.2}" font-family="{}" font-size="{size_px}" text-anchor="{anchor}" fill="#222">{}</text>"##,
            x + dx_px,
            y + dy_px,
            super::style::FONT_FAMILY,
            escape(s)
        );
    }

    /// Circle of radius in pixels.
    pub fn dot(&mut self, at: [f64; 2], r_px: f64, color: &str) {
        let (x, y) = self.px(at);
        let _ = writeln!(self.body, r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r_px}" fill="{color}"/>"#);
    }

    /// The finished document.
    pub fn finish(self) -> String {
        let [w, h] = self.bounds.size();
        let (w, h) = (w * self.px_per_mm, h * self.px_per_mm);
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.2} {h:.2}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
            self.body
        )
    }
}

/// Escapes text for XML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
