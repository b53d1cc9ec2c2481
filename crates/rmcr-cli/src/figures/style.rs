//! The one plot style of every figure: the font, its sizes, the line widths and the
//! colours, shared by the plotters figures (SVG, PNG, GIF) and the SVG drawn directly
//! (the robot of `solve --svg`, the mechanism charts). Sizes are in figure units (CSS
//! pixels of the figure at its natural size); [`Scale`] turns them into backend pixels.

use plotters::style::RGBColor;

/// The font family written into SVG text (DejaVu Sans is also embedded for PNG and GIF).
pub const FONT_FAMILY: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// Font size of a figure's title.
pub const TITLE: f64 = 17.0;
/// Font size of a panel caption and an axis label.
pub const LABEL: f64 = 13.0;
/// Font size of tick labels and notes.
pub const TICK: f64 = 12.0;

/// Width of a data line.
pub const LINE: f64 = 2.0;

/// The RMCR's series (and the first of a chart).
pub const RMCR: RGBColor = RGBColor(0x1f, 0x4e, 0x9a);
/// The MCR's series (and the second of a chart).
pub const MCR: RGBColor = RGBColor(0xc0, 0x39, 0x2b);
/// The silicone rod.
pub const ROD: RGBColor = RGBColor(0xe3, 0x9b, 0x5a);
/// The rod's centreline drawn over it.
pub const ROD_LINE: RGBColor = RGBColor(0x7a, 0x4a, 0x1e);
/// A module's body.
pub const BODY: RGBColor = RGBColor(0x9f, 0xb7, 0xd9);
/// A module's outline.
pub const BODY_EDGE: RGBColor = RGBColor(0x2d, 0x4d, 0x7a);
/// A magnet's moment arrow.
pub const MOMENT: RGBColor = RGBColor(0xc0, 0x39, 0x2b);
/// The field arrow, and an attach event.
pub const FIELD: RGBColor = RGBColor(0x1f, 0x6f, 0x3f);
/// A detach event.
pub const DETACH: RGBColor = RGBColor(0x8e, 0x44, 0xad);
/// Any other event (a snap).
pub const SNAP: RGBColor = RGBColor(0xd3, 0x54, 0x00);
/// A field source (steering magnet, coil) drawn beside the robot.
pub const SOURCE: RGBColor = RGBColor(0x55, 0x55, 0x55);
/// Text.
pub const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);

/// The colour of the `i`-th series of a chart.
pub fn series(i: usize) -> RGBColor {
    [RMCR, MCR, FIELD, DETACH, SNAP][i % 5]
}

/// `#rrggbb` of a colour, for SVG written directly.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Backend pixels per figure unit: 1 for an SVG or PNG at its natural size, more for a
/// larger PNG (`--dpi`, `--width`) and for the SVG, which is drawn finer than its pixels
/// (plotters places everything on whole backend pixels) and scaled back by its viewBox.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale(pub f64);

impl Scale {
    /// `v` figure units in backend pixels, rounded.
    pub fn px(self, v: f64) -> i32 {
        (v * self.0).round() as i32
    }
    /// [`Scale::px`] for a size (at least 1).
    pub fn size(self, v: f64) -> u32 {
        (v * self.0).round().max(1.0) as u32
    }
    /// A point in figure units, in backend pixels.
    pub fn at(self, x: f64, y: f64) -> (i32, i32) {
        (self.px(x), self.px(y))
    }
    /// A font size in figure units, in backend pixels.
    pub fn font(self, v: f64) -> f64 {
        v * self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_rounds_to_backend_pixels() {
        let s = Scale(8.0);
        assert_eq!(s.px(12.34), 99);
        assert_eq!(s.size(0.01), 1);
        assert_eq!(s.at(1.0, 2.5), (8, 20));
        assert_eq!(hex(RMCR), "#1f4e9a");
    }
}
