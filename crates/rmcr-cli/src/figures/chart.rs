//! A small XY chart drawn straight to SVG: axes with round-number ticks, lines, markers with
//! optional error bars, shaded polygons and a legend. Enough for the mechanism figures
//! (design region, stiffness fit, SMA response) without system fonts.

use super::svg::escape;
use std::fmt::Write;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A polyline.
    Line,
    /// A dashed polyline.
    Dashed,
    /// A thin polyline (drawn over thicker ones, still showing them).
    Thin,
    /// Circles.
    Markers,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Points.
    pub points: Vec<[f64; 2]>,
    /// CSS colour.
    pub color: String,
    /// Drawing style.
    pub style: Style,
}

/// An XY chart.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Filled polygons (points, colour, opacity), drawn first.
    pub areas: Vec<(Vec<[f64; 2]>, String, f64)>,
    /// Annotations: (point, text).
    pub notes: Vec<([f64; 2], String)>,
    /// Arrows (from, to, CSS colour), drawn over the series.
    pub arrows: Vec<([f64; 2], [f64; 2], String)>,
    /// Fixed x range instead of the data range.
    pub x_range: Option<[f64; 2]>,
    /// Fixed y range instead of the data range.
    pub y_range: Option<[f64; 2]>,
}

impl Chart {
    /// An empty chart with a title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Chart { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Default::default() }
    }

    /// Adds a series.
    pub fn add(&mut self, label: &str, points: Vec<[f64; 2]>, color: &str, style: Style) -> &mut Self {
        self.series.push(Series { label: label.into(), points, color: color.into(), style });
        self
    }

    /// Renders the chart as an SVG document `w` × `h` pixels.
    pub fn svg(&self, w: f64, h: f64) -> String {
        let (ml, mr, mt, mb) = (70.0, 20.0, 40.0, 55.0);
        let all = self.series.iter().flat_map(|s| s.points.iter()).chain(self.areas.iter().flat_map(|a| a.0.iter()));
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in all.filter(|p| p[0].is_finite() && p[1].is_finite()) {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let xr = self.x_range.unwrap_or_else(|| pad([lo[0], hi[0]]));
        let (pw, ph) = (w - ml - mr, h - mt - mb);
        // the legend gets a band of its own above the data (unless the y range is fixed)
        let entries = self.series.iter().filter(|s| !s.label.is_empty()).count() as f64;
        let band = if entries > 0.0 { 16.0 * entries + 8.0 } else { 0.0 };
        let yr = self.y_range.unwrap_or_else(|| {
            let r = pad([lo[1], hi[1]]);
            [r[0], r[1] + (r[1] - r[0]) * band / (ph - band).max(1.0)]
        });
        let px = |p: [f64; 2]| (ml + (p[0] - xr[0]) / (xr[1] - xr[0]) * pw, mt + (yr[1] - p[1]) / (yr[1] - yr[0]) * ph);
        let mut b = String::new();
        let font = format!(r#"font-family="{}""#, super::style::FONT_FAMILY);
        let _ = writeln!(
            b,
            r#"<defs><clipPath id="plot"><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}"/></clipPath></defs>"#
        );
        for (pts, color, opacity) in &self.areas {
            let d: Vec<String> = pts.iter().map(|p| px(*p)).map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
            let _ = writeln!(
                b,
                r#"<polygon clip-path="url(#plot)" points="{}" fill="{color}" fill-opacity="{opacity}" stroke="none"/>"#,
                d.join(" ")
            );
        }
        for t in ticks(xr) {
            let (x, _) = px([t, yr[0]]);
            let _ = writeln!(
                b,
                r##"<line x1="{x:.2}" y1="{mt}" x2="{x:.2}" y2="{:.2}" stroke="#e5e5e5"/><text x="{x:.2}" y="{:.2}" {font} font-size="12" text-anchor="middle">{}</text>"##,
                mt + ph,
                mt + ph + 16.0,
                fmt_tick(t)
            );
        }
        for t in ticks(yr) {
            let (_, y) = px([xr[0], t]);
            let _ = writeln!(
                b,
                r##"<line x1="{ml}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#e5e5e5"/><text x="{:.2}" y="{:.2}" {font} font-size="12" text-anchor="end">{}</text>"##,
                ml + pw,
                ml - 6.0,
                y + 4.0,
                fmt_tick(t)
            );
        }
        let _ = writeln!(b, r##"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##);
        for s in &self.series {
            let pts: Vec<(f64, f64)> =
                s.points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(|p| px(*p)).collect();
            match s.style {
                Style::Line | Style::Dashed | Style::Thin => {
                    let d: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
                    let dash = if s.style == Style::Dashed { r#" stroke-dasharray="6 4""# } else { "" };
                    let width = if s.style == Style::Thin { "1.2" } else { "2" };
                    let _ = writeln!(
                        b,
                        r#"<polyline clip-path="url(#plot)" points="{}" fill="none" stroke="{}" stroke-width="{width}"{dash}/>"#,
                        d.join(" "),
                        s.color
                    );
                }
                Style::Markers => {
                    for (x, y) in pts {
                        let _ = writeln!(
                            b,
                            r#"<circle clip-path="url(#plot)" cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{}"/>"#,
                            s.color
                        );
                    }
                }
            }
        }
        for (from, to, color) in &self.arrows {
            let ((x0, y0), (x1, y1)) = (px(*from), px(*to));
            let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
            if !(len > 1.0) {
                continue;
            }
            // a head 9 px long, 3.5 px either side of the shaft
            let (ux, uy) = ((x1 - x0) / len, (y1 - y0) / len);
            let (bx, by) = (x1 - 9.0 * ux, y1 - 9.0 * uy);
            let _ = writeln!(
                b,
                r#"<line clip-path="url(#plot)" x1="{x0:.2}" y1="{y0:.2}" x2="{bx:.2}" y2="{by:.2}" stroke="{color}" stroke-width="1.5"/><polygon clip-path="url(#plot)" points="{x1:.2},{y1:.2} {:.2},{:.2} {:.2},{:.2}" fill="{color}"/>"#,
                bx - 3.5 * uy,
                by + 3.5 * ux,
                bx + 3.5 * uy,
                by - 3.5 * ux
            );
        }
        for (p, text) in &self.notes {
            let (x, y) = px(*p);
            // to the right of the point, wrapped at words to stay inside the figure
            let tx = x + 8.0;
            let lines = wrap(text, ((w - tx - 8.0) / 6.8).max(12.0) as usize);
            let mut spans = String::new();
            for (i, line) in lines.iter().enumerate() {
                let _ = write!(
                    spans,
                    r#"<tspan x="{tx:.2}" dy="{}">{}</tspan>"#,
                    if i == 0 { 0.0 } else { 14.0 },
                    escape(line)
                );
            }
            let _ = writeln!(
                b,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="5" fill="none" stroke="#000" stroke-width="2"/><text x="{tx:.2}" y="{:.2}" {font} font-size="12">{spans}</text>"##,
                y - 8.0 - 14.0 * (lines.len() as f64 - 1.0),
            );
        }
        let mut ly = mt + 16.0;
        let longest = self.series.iter().map(|s| s.label.chars().count()).max().unwrap_or(0) as f64;
        let lx = ml + pw - 26.0 - 6.8 * longest;
        for s in self.series.iter().filter(|s| !s.label.is_empty()) {
            let _ = writeln!(
                b,
                r##"<rect x="{:.2}" y="{:.2}" width="12" height="4" fill="{}"/><text x="{:.2}" y="{:.2}" {font} font-size="12">{}</text>"##,
                lx,
                ly - 6.0,
                s.color,
                lx + 18.0,
                ly,
                escape(&s.label)
            );
            ly += 16.0;
        }
        let _ = writeln!(
            b,
            r#"<text x="{:.2}" y="24" {font} font-size="15" text-anchor="middle">{}</text>"#,
            w / 2.0,
            escape(&self.title)
        );
        let _ = writeln!(
            b,
            r#"<text x="{:.2}" y="{:.2}" {font} font-size="13" text-anchor="middle">{}</text>"#,
            ml + pw / 2.0,
            h - 14.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            b,
            r#"<text transform="translate(18 {:.2}) rotate(-90)" {font} font-size="13" text-anchor="middle">{}</text>"#,
            mt + ph / 2.0,
            escape(&self.y_label)
        );
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{b}</svg>\n"
        )
    }
}

/// Several charts side by side in one SVG, each `w` × `h`.
pub fn row(charts: &[Chart], w: f64, h: f64) -> String {
    let mut body = String::new();
    for (i, c) in charts.iter().enumerate() {
        let inner = c
            .svg(w, h)
            .replace("clipPath id=\"plot\"", &format!("clipPath id=\"plot{i}\""))
            .replace("url(#plot)", &format!("url(#plot{i})"));
        let start = inner.find("<rect width").unwrap_or(0);
        let end = inner.rfind("</svg>").unwrap_or(inner.len());
        let _ = writeln!(body, r#"<g transform="translate({:.0} 0)">{}</g>"#, i as f64 * w, &inner[start..end]);
    }
    let tw = w * charts.len() as f64;
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{tw:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {tw:.0} {h:.0}\">\n{body}</svg>\n"
    )
}

/// `text` in lines of at most `width` characters, broken at spaces (a longer word keeps its
/// own line).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![];
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

fn pad(r: [f64; 2]) -> [f64; 2] {
    if !r[0].is_finite() || !r[1].is_finite() {
        return [0.0, 1.0];
    }
    let span = r[1] - r[0];
    let m = if span > 0.0 { 0.05 * span } else { 0.5 * r[0].abs().max(1.0) };
    [r[0] - m, r[1] + m]
}

fn ticks(r: [f64; 2]) -> Vec<f64> {
    let span = r[1] - r[0];
    if !(span > 0.0) {
        return vec![];
    }
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|f| f * mag).find(|s| span / s <= 8.0).unwrap_or(10.0 * mag);
    let mut t = (r[0] / step).ceil() * step;
    let mut out = vec![];
    while t <= r[1] + 1e-9 * step && out.len() < 20 {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn fmt_tick(t: f64) -> String {
    let s = format!("{t:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_wrap_at_words_and_legends_sit_above_the_data() {
        assert_eq!(wrap("softest feasible spring, N = 20", 18), vec!["softest feasible", "spring, N = 20"]);
        assert_eq!(wrap("short", 18), vec!["short"]);
        let mut c = Chart::new("t", "x", "y");
        c.add("one", vec![[0.0, 0.0], [1.0, 1.0]], "#000", Style::Line);
        c.add("two", vec![[0.0, 1.0], [1.0, 0.0]], "#f00", Style::Line);
        let svg = c.svg(400.0, 300.0);
        roxmltree::Document::parse(&svg).unwrap();
        // the highest data point (y = 1) lies below the last legend line
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let legend_y = doc
            .descendants()
            .filter(|n| n.has_tag_name("text") && n.text() == Some("two"))
            .map(|n| n.attribute("y").unwrap().parse::<f64>().unwrap())
            .next()
            .unwrap();
        let top_data = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline"))
            .flat_map(|n| {
                n.attribute("points")
                    .unwrap()
                    .split(' ')
                    .map(|p| p.split(',').nth(1).unwrap().parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(top_data > legend_y + 4.0, "data at {top_data}, legend at {legend_y}");
    }
}
