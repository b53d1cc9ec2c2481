//! Charts: tip angle and tip position along the sequences (like the paper's Fig. 11), and
//! the maps of a workspace sweep.

use super::plot::{DrawResult, Figure, de};
use super::style::{self, Scale};
use plotters::coord::Shift;
use plotters::prelude::*;
use rmcr::scenario::Simulation;
use rmcr::scenario::sweep::Sweep;

/// One labelled series.
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// The simulation.
    pub sim: &'a Simulation,
}

fn color(i: usize) -> RGBColor {
    style::series(i)
}

/// Ranges of x and y on equal axes: the box `b` ([x0, y0, x1, y1]) widened along one axis
/// so that a plot area of `w` × `h` pixels has as many pixels per unit along both, with
/// `top_px` pixels of that area kept free above the data (for a legend).
pub fn equal_axes(b: [f64; 4], w: u32, h: u32, top_px: f64) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let [x0, y0, x1, y1] = b;
    let h_data = (h as f64 - top_px).max(10.0);
    let k = (w as f64 / (x1 - x0).max(1e-9)).min(h_data / (y1 - y0).max(1e-9));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hw, hh) = (0.5 * w as f64 / k, 0.5 * h_data / k);
    ((cx - hw)..(cx + hw), (cy - hh)..(cy + hh + top_px / k))
}

/// Tip angle along each sequence, with the step boundaries of the first.
pub struct TipAngleChart<'a> {
    /// Series (RMCR first).
    pub series: Vec<Series<'a>>,
    /// Base angle, degrees: when given, each series is also drawn (dotted) as it is with the
    /// base turned 180° about its axis, a ↦ 2·base − a.
    pub mirror_about_deg: Option<f64>,
}

/// (x, tip angle) of every frame of step `st` of `sim`, x the control the step drives (its
/// value at each increment: the increments are equal), or the time for a heat step; with
/// the x-axis label.
pub fn against_control(sim: &Simulation, st: &rmcr::scenario::StepRecord) -> (String, Vec<(f64, f64)>) {
    let frames = &sim.frames[st.first_frame..=st.last_frame];
    let before = &sim.frames[st.first_frame.saturating_sub(1)];
    if frames.iter().any(|f| f.heat.is_some()) {
        let pts = std::iter::once(before).chain(frames).map(|f| (f.t_s, f.tip.angle_deg)).collect();
        return ("time (s)".to_string(), pts);
    }
    let n = frames.len() as f64;
    let mut pts = vec![(st.from, before.tip.angle_deg)];
    pts.extend(
        frames.iter().enumerate().map(|(k, f)| (st.from + (st.to - st.from) * (k + 1) as f64 / n, f.tip.angle_deg)),
    );
    let unit = if st.unit == "deg" { "°" } else { st.unit };
    (format!("{} ({unit})", st.control), pts)
}

/// Width of one step's panel, pixels.
const STEP_PANEL_PX: u32 = 190;

impl Figure for TipAngleChart<'_> {
    fn size(&self) -> (u32, u32) {
        let steps = self.series.first().map_or(1, |s| s.sim.steps.len().max(1)) as u32;
        (90 + STEP_PANEL_PX * steps, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            let (a, b) = (s.sim.summary.tip_angle_min_deg, s.sim.summary.tip_angle_max_deg);
            lo = lo.min(a);
            hi = hi.max(b);
            if let Some(m) = self.mirror_about_deg {
                lo = lo.min(2.0 * m - b);
                hi = hi.max(2.0 * m - a);
            }
        }
        let pad = 0.06 * (hi - lo).max(10.0);
        let model = self.series.first().map_or("?", |s| s.sim.summary.model.as_str());
        let caption = format!(
            "Tip angle against the control each step drives ({model} model){}",
            if self.mirror_about_deg.is_some() { "; dotted: base turned 180° about its axis" } else { "" }
        );
        let root = root.margin(s.size(6.0), 0, 0, 0);
        let root = root.titled(&caption, ("sans-serif", s.font(style::TITLE))).map_err(de)?;
        let (legend, body) = root.split_vertically(s.size(26.0 * self.series.len() as f64 + 8.0));
        for (i, se) in self.series.iter().enumerate() {
            let c = color(i);
            let y = 10.0 + 26.0 * i as f64;
            legend
                .draw(&PathElement::new(
                    vec![s.at(80.0, y + 7.0), s.at(110.0, y + 7.0)],
                    c.stroke_width(s.size(style::LINE)),
                ))
                .map_err(de)?;
            super::plot::label(
                &legend,
                (118.0, y),
                style::LABEL,
                &format!(
                    "{} ({}): {} … {}°",
                    se.label,
                    se.sim.summary.model,
                    super::plot::tick(se.sim.summary.tip_angle_min_deg.round()),
                    super::plot::tick(se.sim.summary.tip_angle_max_deg.round())
                ),
                s,
            )?;
        }
        let Some(first) = self.series.first() else { return Ok(()) };
        let steps = &first.sim.steps;
        let (axis, panels) = body.split_horizontally(s.size(90.0));
        let cells = panels.split_evenly((1, steps.len().max(1)));
        for (st, cell) in steps.iter().zip(&cells) {
            let (xlabel, pts) = against_control(first.sim, st);
            let (x0, x1) = (pts.first().map_or(0.0, |p| p.0), pts.last().map_or(1.0, |p| p.0));
            let (xa, xb) = if x0 < x1 {
                (x0, x1)
            } else if x0 > x1 {
                (x1, x0)
            } else {
                (x0 - 1.0, x0 + 1.0)
            };
            let reversed = x0 > x1;
            let mut chart = ChartBuilder::on(cell)
                .caption(&st.name, ("sans-serif", s.font(style::LABEL)))
                .margin_right(s.size(8.0))
                .x_label_area_size(s.size(44.0))
                .y_label_area_size(0)
                .build_cartesian_2d(if reversed { (-xb)..(-xa) } else { xa..xb }, (lo - pad)..(hi + pad))
                .map_err(de)?;
            let flip = move |x: f64| if reversed { -x } else { x };
            chart
                .configure_mesh()
                .x_desc(xlabel)
                .x_labels(4)
                .y_labels(8)
                .x_label_formatter(&|v| super::plot::tick(if reversed { -*v } else { *v }))
                .y_label_formatter(&|_| String::new())
                .label_style(("sans-serif", s.font(11.0)))
                .axis_desc_style(("sans-serif", s.font(style::TICK)))
                .bold_line_style(RGBColor(0xe5, 0xe5, 0xe5).stroke_width(s.size(1.0)))
                .light_line_style(WHITE.mix(0.0))
                .axis_style(BLACK.stroke_width(s.size(1.0)))
                .draw()
                .map_err(de)?;
            for (i, se) in self.series.iter().enumerate() {
                let c = color(i);
                let Some(own) = se.sim.steps.iter().find(|o| o.name == st.name) else { continue };
                let (_, pts) = against_control(se.sim, own);
                if let Some(m) = self.mirror_about_deg {
                    chart
                        .draw_series(
                            pts.iter()
                                .step_by(3)
                                .map(|(x, a)| Circle::new((flip(*x), 2.0 * m - a), s.size(1.0), c.mix(0.6).filled())),
                        )
                        .map_err(de)?;
                }
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|(x, a)| (flip(*x), *a)),
                        c.stroke_width(s.size(style::LINE)),
                    ))
                    .map_err(de)?;
            }
        }
        // the shared tip-angle axis on the left
        let mut y = ChartBuilder::on(&axis)
            .caption(" ", ("sans-serif", s.font(style::LABEL)))
            .x_label_area_size(s.size(44.0))
            .y_label_area_size(s.size(84.0))
            .build_cartesian_2d(0f64..1.0, (lo - pad)..(hi + pad))
            .map_err(de)?;
        y.configure_mesh()
            .disable_x_mesh()
            .disable_y_mesh()
            .x_labels(0)
            .y_labels(8)
            .y_desc("tip angle (°, unwrapped)")
            .y_label_formatter(&|v| super::plot::tick(v.round()))
            .label_style(("sans-serif", s.font(11.0)))
            .axis_desc_style(("sans-serif", s.font(style::TICK)))
            .axis_style(BLACK.stroke_width(s.size(1.0)))
            .draw()
            .map_err(de)?;
        Ok(())
    }
}

/// Tip positions along each sequence, on equal axes; with `mirror`, also the same workspace
/// after a 180° rotation of the base about its axis (dotted).
pub struct TipPositionChart<'a> {
    /// Series (RMCR first).
    pub series: Vec<Series<'a>>,
    /// Base position, mm, and base angle, degrees (the mirror line).
    pub base: ([f64; 2], f64),
    /// Draw the mirror image too (`--mirror`, and in `rmcr reproduce`).
    pub mirror: bool,
}

/// `p` mirrored across the line through `base` at `angle_deg`.
pub fn mirror(p: [f64; 2], base: [f64; 2], angle_deg: f64) -> [f64; 2] {
    let a = angle_deg.to_radians();
    let (t0, t1) = (a.cos(), a.sin());
    let d = [p[0] - base[0], p[1] - base[1]];
    let along = d[0] * t0 + d[1] * t1;
    [base[0] + 2.0 * along * t0 - d[0], base[1] + 2.0 * along * t1 - d[1]]
}

/// Pixels of the legend band above the data (one line per series).
const LEGEND_LINE_PX: f64 = 22.0;

impl Figure for TipPositionChart<'_> {
    fn size(&self) -> (u32, u32) {
        (760, 680)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        let (base, angle) = self.base;
        let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for se in &self.series {
            for f in &se.sim.frames {
                let p = f.tip.position_mm;
                let both = [p, mirror(p, base, angle)];
                for q in if self.mirror { &both[..] } else { &both[..1] } {
                    b = [b[0].min(q[0]), b[1].min(q[1]), b[2].max(q[0]), b[3].max(q[1])];
                }
            }
        }
        b = [b[0].min(base[0]), b[1].min(base[1]), b[2].max(base[0]), b[3].max(base[1])];
        let pad = 0.05 * (b[2] - b[0]).max(b[3] - b[1]).max(10.0);
        let [x0, y0, x1, y1] = [b[0] - pad, b[1] - pad, b[2] + pad, b[3] + pad];
        let models: Vec<&str> = self.series.iter().map(|se| se.sim.summary.model.as_str()).collect();
        let caption = format!(
            "Tip position along the sequence ({} model){}",
            models.first().copied().unwrap_or("?"),
            if self.mirror { "; dotted: base turned 180° about its axis" } else { "" }
        );
        // Equal axes: the plot area's pixels per mm are made the same along x and y by
        // widening one range, after a first layout has measured the plot area; the legend
        // gets a band of its own above the data.
        let legend_px = s.0 * (LEGEND_LINE_PX * (self.series.len() + 1) as f64 + 12.0);
        let mut chart = equal_xy_chart(root, &caption, s, [x0, y0, x1, y1], legend_px)?;
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let (hw, hh) = (0.5 * (xr.end - xr.start), 0.5 * (yr.end - yr.start));
        mesh(&mut chart, "x (mm)", "y (mm)", s)?;
        let a = angle.to_radians();
        let l = 0.25 * (hw + hh);
        let base_line = BLACK.stroke_width(s.size(3.0));
        let key = move |(x, y): (i32, i32), c: ShapeStyle| PathElement::new(vec![(x, y), (x + s.px(20.0), y)], c);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(base[0] - l * a.cos(), base[1] - l * a.sin()), (base[0], base[1])],
                base_line,
            )))
            .map_err(de)?
            .label("base (the robot's clamped end)")
            .legend(move |p| key(p, base_line));
        for (i, se) in self.series.iter().enumerate() {
            let c = color(i);
            let line = c.stroke_width(s.size(style::LINE));
            chart
                .draw_series(LineSeries::new(
                    se.sim.frames.iter().map(|f| (f.tip.position_mm[0], f.tip.position_mm[1])),
                    line,
                ))
                .map_err(de)?
                .label(format!(
                    "{} ({}): box {:.0} × {:.0} mm",
                    se.label, se.sim.summary.model, se.sim.summary.tip_spread_mm[0], se.sim.summary.tip_spread_mm[1]
                ))
                .legend(move |p| key(p, line));
            if self.mirror {
                // the mirrored workspace, drawn as dots (a dashed look on every backend)
                chart
                    .draw_series(se.sim.frames.iter().step_by(3).map(|f| {
                        let p = mirror(f.tip.position_mm, base, angle);
                        Circle::new((p[0], p[1]), s.size(1.0), c.mix(0.6).filled())
                    }))
                    .map_err(de)?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, s)?;
        Ok(())
    }
}

/// Maps of one or more sweeps: reached tip positions, and the distribution of tip directions.
pub struct SweepMaps<'a> {
    /// (label, sweep), RMCR first.
    pub sweeps: Vec<(String, &'a Sweep)>,
}

impl Figure for SweepMaps<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        let (left, right) = root.split_horizontally(s.size(620.0));
        let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for (_, sw) in &self.sweeps {
            let t = sw.stats.tip_bbox_mm;
            if t.iter().all(|x| x.is_finite()) {
                b = [b[0].min(t[0]), b[1].min(t[1]), b[2].max(t[2]), b[3].max(t[3])];
            }
        }
        if !b.iter().all(|x| x.is_finite()) {
            b = [-1.0, -1.0, 1.0, 1.0];
        }
        let pad = 0.05 * (b[2] - b[0]).max(b[3] - b[1]) + 2.0;
        let b = [b[0] - pad, b[1] - pad, b[2] + pad, b[3] + pad];
        let model = self.sweeps.first().map_or("?", |sw| sw.1.model.as_str());
        let legend_px = s.0 * (LEGEND_LINE_PX * self.sweeps.len() as f64 + 12.0);
        let caption = format!("Reachable tip positions ({model} model)");
        let mut chart = equal_xy_chart(&left, &caption, s, b, legend_px)?;
        mesh(&mut chart, "x (mm)", "y (mm)", s)?;
        for (i, (name, sw)) in self.sweeps.iter().enumerate() {
            let c = color(i);
            chart
                .draw_series(
                    sw.samples
                        .iter()
                        .filter(|p| p.ok)
                        .filter_map(|p| p.tip_mm)
                        .map(|t| Circle::new((t[0], t[1]), s.size(2.0), c.mix(0.5).filled())),
                )
                .map_err(de)?
                .label(format!("{name}: {:.0} mm² ({} points)", sw.stats.reachable_area_mm2, sw.stats.reached))
                .legend(move |(x, y)| Circle::new((x + s.px(10.0), y), s.size(4.0), c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, s)?;

        // tip direction histogram, 10° bins of the wrapped angle, fraction of each sweep's points
        let hist: Vec<Vec<f64>> = self
            .sweeps
            .iter()
            .map(|(_, sw)| {
                let mut h = vec![0.0; 36];
                let pts: Vec<f64> = sw.samples.iter().filter(|p| p.ok).filter_map(|p| p.tip_angle_deg).collect();
                for a in &pts {
                    h[((a.rem_euclid(360.0) / 10.0) as usize).min(35)] += 1.0 / pts.len().max(1) as f64;
                }
                h
            })
            .collect();
        // the bars fill the lower part; the legend has the band above them
        let top = hist.iter().flatten().fold(0.01f64, |a, b| a.max(*b)) * 1.1;
        let mut chart = ChartBuilder::on(&right)
            .caption(format!("Tip directions reached ({model} model)"), ("sans-serif", s.font(style::TITLE)))
            .margin(s.size(12.0))
            .x_label_area_size(s.size(40.0))
            .y_label_area_size(s.size(50.0))
            .build_cartesian_2d(0f64..360f64, 0f64..top * (1.0 + 0.12 * self.sweeps.len() as f64))
            .map_err(de)?;
        mesh(&mut chart, "tip direction (°, wrapped to 0–360)", "fraction of points", s)?;
        for (i, ((name, sw), h)) in self.sweeps.iter().zip(&hist).enumerate() {
            let c = color(i);
            let w = 10.0 / self.sweeps.len() as f64;
            chart
                .draw_series(h.iter().enumerate().map(|(k, v)| {
                    let x0 = 10.0 * k as f64 + w * i as f64;
                    Rectangle::new([(x0, 0.0), (x0 + w, *v)], c.mix(0.7).filled())
                }))
                .map_err(de)?
                .label(format!("{name}: {:.0}% of directions", 100.0 * sw.stats.direction_coverage))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - s.px(4.0)), (x + s.px(12.0), y + s.px(4.0))], c.filled())
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle, s)?;
        Ok(())
    }
}

/// An x–y chart of positions with its title, in the shared style.
fn xy_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    s: Scale,
    xr: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
) -> Result<Chart2d<'a, DB>, String> {
    ChartBuilder::on(area)
        .caption(caption, ("sans-serif", s.font(style::TITLE)))
        .margin(s.size(14.0))
        .x_label_area_size(s.size(42.0))
        .y_label_area_size(s.size(52.0))
        .build_cartesian_2d(xr, yr)
        .map_err(de)
}

/// [`xy_chart`] on equal axes holding the box `b` with `top_px` free above the data: the
/// plot area is measured on a scratch drawing of the same size first (nothing is drawn
/// twice).
fn equal_xy_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    s: Scale,
    b: [f64; 4],
    top_px: f64,
) -> Result<Chart2d<'a, DB>, String> {
    let mut scratch = String::new();
    let (w, h) = {
        let probe = SVGBackend::with_string(&mut scratch, area.dim_in_pixel()).into_drawing_area();
        xy_chart(&probe, caption, s, b[0]..b[2], b[1]..b[3])?.plotting_area().dim_in_pixel()
    };
    let (xr, yr) = equal_axes(b, w, h, top_px);
    xy_chart(area, caption, s, xr, yr)
}

type Chart2d<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// The axes, tick labels and grid of every chart, in the shared style.
fn mesh<'a, DB: DrawingBackend + 'a>(chart: &mut Chart2d<'a, DB>, x: &str, y: &str, s: Scale) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc(x)
        .y_desc(y)
        .label_style(("sans-serif", s.font(style::TICK)))
        .axis_desc_style(("sans-serif", s.font(style::LABEL)))
        .x_label_formatter(&|v| super::plot::tick(*v))
        .y_label_formatter(&|v| super::plot::tick(*v))
        .bold_line_style(RGBColor(0xe5, 0xe5, 0xe5).stroke_width(s.size(1.0)))
        .light_line_style(WHITE.mix(0.0))
        .axis_style(BLACK.stroke_width(s.size(1.0)))
        .set_all_tick_mark_size(s.size(5.0))
        .draw()
        .map_err(de)
}

/// The legend, in the band kept free above the data.
fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart2d<'a, DB>, at: SeriesLabelPosition, s: Scale) -> DrawResult {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.stroke_width(s.size(1.0)))
        .label_font(("sans-serif", s.font(style::LABEL)))
        .legend_area_size(s.size(30.0))
        .margin(s.size(5.0))
        .position(at)
        .draw()
        .map_err(de)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Equal axes: as many pixels per mm along x as along y, the box held, the free band on
    /// top.
    #[test]
    fn equal_axes_give_one_scale_and_hold_the_box() {
        let b = [-50.0, -10.0, 50.0, 80.0];
        for (w, h, top) in [(600, 500, 40.0), (300, 900, 0.0), (1000, 200, 20.0)] {
            let (xr, yr) = equal_axes(b, w, h, top);
            let kx = w as f64 / (xr.end - xr.start);
            let ky = h as f64 / (yr.end - yr.start);
            assert!((kx / ky - 1.0).abs() < 1e-12, "{w}×{h}: {kx} vs {ky}");
            assert!(xr.start <= b[0] + 1e-9 && xr.end >= b[2] - 1e-9);
            assert!(yr.start <= b[1] + 1e-9 && yr.end - top / ky >= b[3] - 1e-9);
        }
    }
}
