//! The size of a written figure (`--width`, `--height`, `--dpi`): a figure keeps its layout
//! and is scaled as a whole; given both a width and a height it is fitted inside them and
//! centred on white.
//!
//! Lengths are CSS pixels (96 per inch) or `mm`, `cm`, `in`, `pt`; an SVG carries them as its
//! `width`/`height` (so `--width 89mm` is a figure 89 mm wide on the page), a PNG or GIF has
//! width × dpi / 96 pixels per CSS pixel.

/// CSS pixels per inch.
pub const CSS_DPI: f64 = 96.0;
/// Finer grid of the SVG figures drawn with plotters, which puts every point on a whole
/// backend pixel: they are drawn this many times larger and scaled back by the viewBox, so
/// their coordinates fall on 1/8 pixel.
pub const SVG_SUPERSAMPLE: f64 = 8.0;
/// The largest PNG or GIF frame, pixels (width × height).
pub const MAX_PIXELS: f64 = 1e8;

/// A unit of a length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unit {
    /// CSS pixels (1/96 in).
    Px,
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Inches.
    In,
    /// Points (1/72 in).
    Pt,
}

impl Unit {
    /// CSS pixels per unit.
    pub fn css_px(self) -> f64 {
        match self {
            Unit::Px => 1.0,
            Unit::Mm => CSS_DPI / 25.4,
            Unit::Cm => CSS_DPI / 2.54,
            Unit::In => CSS_DPI,
            Unit::Pt => CSS_DPI / 72.0,
        }
    }
    /// The SVG suffix ("" for pixels).
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Px => "",
            Unit::Mm => "mm",
            Unit::Cm => "cm",
            Unit::In => "in",
            Unit::Pt => "pt",
        }
    }
}

/// A length with its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Length {
    /// The number.
    pub value: f64,
    /// Its unit.
    pub unit: Unit,
}

/// Bounds of a figure's width and height, CSS pixels (1 mm to about 5 m).
pub const LENGTH_CSS_PX: (f64, f64) = (4.0, 20000.0);

impl Length {
    /// In CSS pixels.
    pub fn css_px(&self) -> f64 {
        self.value * self.unit.css_px()
    }

    /// Parses `800`, `800px`, `89mm`, `8.9cm`, `3.5in`, `252pt`.
    pub fn parse(s: &str) -> Result<Length, String> {
        let t = s.trim();
        // the unit is the trailing run of letters (so `1e3` is a number, `1e3mm` too)
        let split = t.trim_end_matches(|c: char| c.is_ascii_alphabetic()).len();
        let (num, unit) = t.split_at(split);
        let not_a_length = || format!("'{s}' is not a length (e.g. 800, 89mm, 3.5in)");
        if num.trim().is_empty() {
            return Err(not_a_length());
        }
        let unit = match unit.trim() {
            "" | "px" => Unit::Px,
            "mm" => Unit::Mm,
            "cm" => Unit::Cm,
            "in" => Unit::In,
            "pt" => Unit::Pt,
            u => return Err(format!("'{s}': unknown unit '{u}'; use px (or none), mm, cm, in or pt")),
        };
        let value: f64 = num.trim().parse().map_err(|_| not_a_length())?;
        let l = Length { value, unit };
        let px = l.css_px();
        if !(px >= LENGTH_CSS_PX.0 && px <= LENGTH_CSS_PX.1) {
            return Err(format!(
                "'{s}' is out of range: expected {} ≤ length ≤ {} CSS pixels (1 mm to about 5 m)",
                LENGTH_CSS_PX.0, LENGTH_CSS_PX.1
            ));
        }
        Ok(l)
    }

    /// The SVG attribute value.
    fn attr(&self) -> String {
        format!("{}{}", trim(self.value), self.unit.suffix())
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The size asked for a written figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSize {
    /// Width, or the natural width (scaled with the height when only that is given).
    pub width: Option<Length>,
    /// Height, likewise.
    pub height: Option<Length>,
    /// Pixels per inch of PNG and GIF output (96: one pixel per CSS pixel).
    pub dpi: f64,
}

impl Default for FigureSize {
    fn default() -> Self {
        FigureSize { width: None, height: None, dpi: CSS_DPI }
    }
}

/// A figure of natural size `natural` (figure units) placed on its page.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// The page, CSS pixels.
    pub page: (f64, f64),
    /// CSS pixels per figure unit.
    pub scale: f64,
    /// The figure's top-left corner on the page, CSS pixels (non-zero when fitted into a
    /// page of another aspect ratio).
    pub offset: (f64, f64),
    /// The SVG `width` and `height` attributes.
    pub svg_attrs: (String, String),
}

impl FigureSize {
    /// Places a figure of natural size `natural` (figure units = CSS pixels at scale 1).
    pub fn fit(&self, natural: (f64, f64)) -> Fitted {
        let (w0, h0) = natural;
        let unit = self.width.or(self.height).map_or(Unit::Px, |l| l.unit);
        let (scale, page) = match (self.width, self.height) {
            (None, None) => (1.0, natural),
            (Some(w), None) => {
                let s = w.css_px() / w0;
                (s, (w.css_px(), h0 * s))
            }
            (None, Some(h)) => {
                let s = h.css_px() / h0;
                (s, (w0 * s, h.css_px()))
            }
            (Some(w), Some(h)) => ((w.css_px() / w0).min(h.css_px() / h0), (w.css_px(), h.css_px())),
        };
        let offset = (0.5 * (page.0 - w0 * scale), 0.5 * (page.1 - h0 * scale));
        let attr = |given: Option<Length>, css: f64| {
            given.map_or_else(|| Length { value: css / unit.css_px(), unit }.attr(), |l| l.attr())
        };
        Fitted { scale, offset, svg_attrs: (attr(self.width, page.0), attr(self.height, page.1)), page }
    }

    /// The pixel size of a PNG or GIF of `fitted`, refusing one beyond [`MAX_PIXELS`].
    pub fn raster_px(&self, fitted: &Fitted) -> Result<(u32, u32), String> {
        let k = self.dpi / CSS_DPI;
        let (w, h) = ((fitted.page.0 * k).round().max(1.0), (fitted.page.1 * k).round().max(1.0));
        if w * h > MAX_PIXELS {
            return Err(format!(
                "a {w} × {h} pixel image is more than the limit of {} pixels; lower --dpi or the size",
                MAX_PIXELS
            ));
        }
        Ok((w as u32, h as u32))
    }
}

/// Rewrites the root `<svg …>` of a document (its viewBox stays in backend pixels) to the
/// page size of `fitted`, the font family of every text to [`super::style::FONT_FAMILY`],
/// and gives every outlined `<rect>` without a stroke width (plotters writes none) the
/// width `rect_stroke` (backend pixels), one figure unit.
pub fn finish_svg(doc: &str, fitted: &Fitted, rect_stroke: Option<f64>) -> String {
    let Some(start) = doc.find("<svg") else { return doc.to_string() };
    let Some(len) = doc[start..].find('>') else { return doc.to_string() };
    let root = &doc[start..start + len];
    let view_box = root
        .find("viewBox=\"")
        .and_then(|i| root[i + 9..].find('"').map(|j| root[i + 9..i + 9 + j].to_string()))
        .unwrap_or_default();
    let new_root = format!(
        r#"<svg width="{}" height="{}" viewBox="{view_box}" xmlns="http://www.w3.org/2000/svg""#,
        fitted.svg_attrs.0, fitted.svg_attrs.1
    );
    let mut out = String::with_capacity(doc.len() + 64);
    out.push_str(&doc[..start]);
    out.push_str(&new_root);
    out.push_str(&doc[start + len..]);
    let family = format!("font-family=\"{}\"", super::style::FONT_FAMILY);
    let mut s = String::with_capacity(out.len());
    let mut rest = out.as_str();
    while let Some(i) = rest.find("font-family=\"") {
        s.push_str(&rest[..i]);
        let after = &rest[i + 13..];
        let end = after.find('"').map_or(after.len(), |j| j + 1);
        s.push_str(&family);
        rest = &after[end..];
    }
    s.push_str(rest);
    match rect_stroke {
        Some(w) => outline_rects(&s, w),
        None => s,
    }
}

/// `<rect … stroke="#…"/>` without `stroke-width` gets `stroke-width="w"`.
fn outline_rects(doc: &str, w: f64) -> String {
    let mut out = String::with_capacity(doc.len());
    let mut rest = doc;
    while let Some(i) = rest.find("<rect ") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find('>').map_or(rest.len(), |j| i + j + 1);
        let tag = &rest[i..end];
        if !tag.contains("stroke-width") && tag.contains("stroke=\"#") {
            let close = if tag.ends_with("/>") { tag.len() - 2 } else { tag.len() - 1 };
            out.push_str(&tag[..close]);
            out.push_str(&format!(" stroke-width=\"{}\"", trim(w)));
            out.push_str(&tag[close..]);
        } else {
            out.push_str(tag);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// An SVG drawn directly (its root's `width` and `height` its natural size, its viewBox in
/// the same units) at `size`: the root's width and height become the page's, the viewBox
/// stays, so the drawing scales exactly (and is centred when the page has another aspect).
pub fn resize_svg(doc: &str, size: &FigureSize) -> String {
    let attr = |name: &str| -> Option<f64> {
        let root = &doc[doc.find("<svg")?..];
        let root = &root[..root.find('>')?];
        let i = root.find(&format!(" {name}=\""))? + name.len() + 3;
        root[i..].split('"').next()?.parse().ok()
    };
    match (attr("width"), attr("height")) {
        (Some(w), Some(h)) => finish_svg(doc, &size.fit((w, h)), None),
        _ => doc.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_read_with_their_units_and_refuse_nonsense() {
        assert_eq!(Length::parse("800").unwrap().css_px(), 800.0);
        assert_eq!(Length::parse("800px").unwrap().css_px(), 800.0);
        assert!((Length::parse("25.4mm").unwrap().css_px() - 96.0).abs() < 1e-12);
        assert!((Length::parse("3.5 in").unwrap().css_px() - 336.0).abs() < 1e-12);
        assert!((Length::parse("72pt").unwrap().css_px() - 96.0).abs() < 1e-12);
        assert!(Length::parse("89furlong").unwrap_err().contains("unknown unit 'furlong'"));
        assert!(Length::parse("wide").unwrap_err().contains("not a length"));
        assert!(Length::parse("-5mm").unwrap_err().contains("out of range"));
        assert!(Length::parse("nan").unwrap_err().contains("not a length"));
        assert_eq!(Length::parse("1e3").unwrap().css_px(), 1000.0);
        assert!(Length::parse("1e9").unwrap_err().contains("out of range"));
    }

    #[test]
    fn a_figure_keeps_its_aspect_and_fits_inside_both_given_lengths() {
        let natural = (400.0, 200.0);
        let f = FigureSize::default().fit(natural);
        assert_eq!((f.page, f.scale, f.offset), ((400.0, 200.0), 1.0, (0.0, 0.0)));
        assert_eq!(f.svg_attrs, ("400".to_string(), "200".to_string()));
        let w = FigureSize { width: Length::parse("100mm").ok(), ..Default::default() }.fit(natural);
        assert!((w.page.0 / w.page.1 - 2.0).abs() < 1e-12);
        assert_eq!(w.svg_attrs, ("100mm".to_string(), "50mm".to_string()));
        let both =
            FigureSize { width: Length::parse("800").ok(), height: Length::parse("800").ok(), dpi: 96.0 }.fit(natural);
        assert_eq!((both.page, both.scale, both.offset), ((800.0, 800.0), 2.0, (0.0, 200.0)));
        let png = FigureSize { dpi: 300.0, ..Default::default() };
        assert_eq!(png.raster_px(&png.fit(natural)).unwrap(), (1250, 625));
        let huge = FigureSize { dpi: 2400.0, width: Length::parse("5000mm").ok(), height: None };
        assert!(huge.raster_px(&huge.fit(natural)).unwrap_err().contains("lower --dpi"));
    }

    #[test]
    fn the_svg_root_gets_the_page_size_and_text_the_font_family() {
        let doc = "<?xml version=\"1.0\"?>\n<svg width=\"3200\" height=\"1600\" viewBox=\"0 0 3200 1600\" xmlns=\"http://www.w3.org/2000/svg\">\n<text font-family=\"sans-serif\" x=\"1\">a</text><rect x=\"0\" fill=\"none\" stroke=\"#CCCCCC\"/><rect fill=\"#FFFFFF\" stroke=\"none\"/></svg>";
        let f = FigureSize { width: Length::parse("89mm").ok(), ..Default::default() }.fit((400.0, 200.0));
        let out = finish_svg(doc, &f, Some(8.0));
        assert!(out.contains(r##"<rect x="0" fill="none" stroke="#CCCCCC" stroke-width="8"/>"##), "{out}");
        assert!(out.contains(r##"<rect fill="#FFFFFF" stroke="none"/>"##), "{out}");
        assert!(out.contains(r#"<svg width="89mm" height="44.5mm" viewBox="0 0 3200 1600""#), "{out}");
        assert!(out.contains(&format!("font-family=\"{}\" x=\"1\"", super::super::style::FONT_FAMILY)), "{out}");
        roxmltree::Document::parse(&out).unwrap();
        let direct = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"400\" height=\"200\" viewBox=\"0 0 400.00 200.00\">\n</svg>\n";
        let size = FigureSize { width: Length::parse("8in").ok(), ..Default::default() };
        assert!(resize_svg(direct, &size).contains(r#"<svg width="8in" height="4in" viewBox="0 0 400.00 200.00""#));
        assert_eq!(resize_svg(direct, &FigureSize::default()).matches("width=\"400\"").count(), 1);
    }
}
