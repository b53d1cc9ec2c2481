//! Figures of a simulated sequence: the filmstrip (like the paper's Fig. 9), the animated
//! GIF, and the workspace overlay (like Fig. 10).

use super::plot::{
    DrawResult, Figure, LOOK, Look, Pose, WorldMap, arrow, de, draw_robot, label, register_font, scale_bar,
};
use super::size::{CSS_DPI, FigureSize};
use super::style::{self, Scale};
use crate::commands::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use rmcr::magnetics::SourceSet;
use rmcr::models::EventKind;
use rmcr::robot::Robot;
use rmcr::scenario::{SimFrame, Simulation};
use rmcr::units::MM;
use std::path::Path;

/// The drawable pose of a frame.
pub fn pose(f: &SimFrame) -> Pose<'_> {
    Pose {
        centerline_mm: &f.centerline_mm,
        modules: f.modules.iter().map(|m| (m.center_mm, m.axis_angle_deg, m.moment_angle_deg)).collect(),
    }
}

/// World box holding every shape of `frames`, widened for module bodies and arrows.
pub fn bounds<'a>(robot: &Robot, frames: impl Iterator<Item = &'a SimFrame>) -> [f64; 4] {
    let margin = robot.modules().map(|m| m.length / MM).fold(3.0, f64::max) * 0.7;
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for f in frames {
        for p in &f.centerline_mm {
            b = [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])];
        }
    }
    [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin]
}

/// Short description of what a frame's step does, e.g. "psi MRM-1 0 → -225 deg".
fn step_caption(sim: &Simulation, step: &str) -> String {
    match sim.steps.iter().find(|s| s.name == step) {
        Some(s) if s.unit == "deg" => format!("{}: {} {:.0}° → {:.0}°", s.name, s.control, s.from, s.to),
        Some(s) => format!("{}: {} {:.0} → {:.0} {}", s.name, s.control, s.from, s.to, s.unit),
        None => format!("{step}: field ramped up"),
    }
}

/// The field arrow centred at `at` (figure units), with its magnitude.
fn field_arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (f64, f64),
    f: &SimFrame,
    s: Scale,
) -> DrawResult {
    // a map in figure units, y up
    let map = WorldMap { top_left_mm: [0.0, 0.0], px_per_mm: s.0, origin_px: (0, 0) };
    let a = f.field_deg.to_radians();
    let c = [at.0, -at.1];
    let from = [c[0] - 16.0 * a.cos(), c[1] - 16.0 * a.sin()];
    arrow(area, &map, from, f.field_deg, 32.0, &style::FIELD, 3.0, s)?;
    label(area, (at.0 + 22.0, at.1 - 6.0), style::LABEL, &format!("B {:.1} mT", f.field_mt), s)
}

/// The shape at the end of every step (Fig. 9), with events marked.
pub struct Filmstrip<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// The simulation.
    pub sim: &'a Simulation,
    /// Figure title.
    pub title: String,
    /// The scenario's field sources, drawn beside the robot (None: a uniform field only).
    pub sources: Option<&'a SourceSet>,
}

/// [`bounds`] grown to hold the magnets of `sources` in `frames`.
fn bounds_with<'a>(
    robot: &Robot,
    sources: Option<&SourceSet>,
    frames: impl Iterator<Item = &'a SimFrame> + Clone,
) -> [f64; 4] {
    let b = bounds(robot, frames.clone());
    sources.map_or(b, |set| super::sources::include_magnets(b, set, frames))
}

const PANEL: (u32, u32) = (300, 330);

impl Filmstrip<'_> {
    fn grid(&self) -> (u32, u32) {
        let n = self.sim.steps.len() as u32 + 1;
        let cols = n.min(4);
        (cols, n.div_ceil(cols))
    }
}

impl Figure for Filmstrip<'_> {
    fn size(&self) -> (u32, u32) {
        let (c, r) = self.grid();
        (c * PANEL.0, r * PANEL.1 + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        label(root, (10.0, 10.0), style::TITLE, &self.title, s)?;
        let (cols, _) = self.grid();
        let ends: Vec<&SimFrame> = self.sim.step_ends().collect();
        let world = bounds_with(self.robot, self.sources, ends.iter().copied());
        let (pw, ph) = (PANEL.0 as f64, PANEL.1 as f64);
        for (i, f) in ends.iter().enumerate() {
            let (col, row) = ((i as u32 % cols) as f64, (i as u32 / cols) as f64);
            let origin = (col * pw, row * ph + 40.0);
            let map =
                WorldMap::fit(world, s.at(origin.0 + 10.0, origin.1 + 50.0), s.size(pw - 20.0), s.size(ph - 60.0));
            root.draw(&Rectangle::new(
                [s.at(origin.0, origin.1), s.at(origin.0 + pw - 2.0, origin.1 + ph - 2.0)],
                RGBColor(0xcc, 0xcc, 0xcc).stroke_width(s.size(1.0)),
            ))
            .map_err(de)?;
            let letter = (b'a' + (i as u8 % 26)) as char;
            label(
                root,
                (origin.0 + 8.0, origin.1 + 6.0),
                style::LABEL,
                &format!("({letter}) {}", step_caption(self.sim, &f.step)),
                s,
            )?;
            label(
                root,
                (origin.0 + 8.0, origin.1 + 24.0),
                style::TICK,
                &format!("tip {:.0}°{}", f.tip.angle_deg, if f.in_contact { ", modules in contact" } else { "" }),
                s,
            )?;
            if f.field_mt > 0.0 || self.sources.is_none() {
                field_arrow(root, (origin.0 + pw - 90.0, origin.1 + 60.0), f, s)?;
            }
            scale_bar(root, &map, (origin.0 + pw - 100.0, origin.1 + 96.0), 50.0, s)?;
            if let Some(set) = self.sources {
                super::sources::draw(root, &map, set, f, world, s)?;
            }
            draw_robot(root, &map, self.robot, &pose(f), &LOOK, true, s)?;
            for (line, e) in self.sim.events.iter().filter(|e| e.step == f.step).enumerate() {
                let at = &self.sim.frames[e.frame];
                let c = match at.modules.as_slice() {
                    [a, b, ..] => [0.5 * (a.center_mm[0] + b.center_mm[0]), 0.5 * (a.center_mm[1] + b.center_mm[1])],
                    _ => at.tip.position_mm,
                };
                let color = match e.kind {
                    EventKind::Attach => style::FIELD,
                    EventKind::Detach => style::DETACH,
                    _ => style::SNAP,
                };
                root.draw(&Circle::new(map.px(c), s.size(12.0), color.stroke_width(s.size(3.0)))).map_err(de)?;
                let kind = format!("{:?}", e.kind).to_lowercase();
                label(
                    root,
                    (origin.0 + 8.0, origin.1 + ph - 22.0 - 16.0 * line as f64),
                    style::TICK,
                    &format!("{kind} at {} = {:.1} {}", e.control, e.value, e.unit).replace(" deg", "°"),
                    s,
                )?;
            }
        }
        Ok(())
    }
}

/// Writes the animated GIF of a whole sequence: every frame up to `max_frames` (always the
/// step ends), with the field arrow and a caption.
///
/// Frames are drawn into an RGB buffer and mapped onto a fixed 6×6×6 colour cube, which is
/// exact enough for flat figure colours and far faster than per-frame quantisation.
pub fn write_gif(
    robot: &Robot,
    sim: &Simulation,
    sources: Option<&SourceSet>,
    path: &Path,
    max_frames: usize,
    size: &FigureSize,
) -> Result<(), CliError> {
    register_font();
    let fail = |e: String| CliError::Other(format!("{}: {e}", path.display()));
    let natural = (480.0, 520.0);
    let fitted = size.fit(natural);
    let (w, h) = size.raster_px(&fitted).map_err(CliError::Other)?;
    if w > u16::MAX as u32 || h > u16::MAX as u32 {
        return Err(fail(format!("a GIF is at most {} pixels wide and high, not {w} × {h}", u16::MAX)));
    }
    let s = Scale(fitted.scale * size.dpi / CSS_DPI);
    let offset = s.at(fitted.offset.0 / fitted.scale, fitted.offset.1 / fitted.scale);
    let world = bounds_with(robot, sources, sim.frames.iter());
    let stride = sim.frames.len().div_ceil(max_frames.max(1)).max(1);
    let ends: Vec<usize> = std::iter::once(0).chain(sim.steps.iter().map(|s| s.last_frame)).collect();
    let level = |v: u8| ((v as u32 * 5 + 127) / 255) as u8;
    let palette: Vec<u8> = (0..216u32).flat_map(|i| [i / 36, (i / 6) % 6, i % 6].map(|c| (c * 51) as u8)).collect();
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut enc =
        gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &palette).map_err(|e| fail(de(e)))?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(|e| fail(de(e)))?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    for (i, f) in sim.frames.iter().enumerate() {
        if i % stride != 0 && !ends.contains(&i) {
            continue;
        }
        {
            let page = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            page.fill(&WHITE).map_err(|e| fail(de(e)))?;
            let root = page.clone().shrink(offset, (s.size(natural.0), s.size(natural.1)));
            let map = WorldMap::fit(world, s.at(10.0, 70.0), s.size(natural.0 - 20.0), s.size(natural.1 - 80.0));
            label(&root, (10.0, 8.0), 16.0, &step_caption(sim, &f.step), s).map_err(fail)?;
            let psi: Vec<String> = f.modules.iter().map(|m| format!("{} ψ {:.0}°", m.name, m.psi_deg)).collect();
            let caption = format!("{}  · field {:.0}°  · tip {:.0}°", psi.join(", "), f.field_deg, f.tip.angle_deg);
            label(&root, (10.0, 30.0), style::LABEL, &caption, s).map_err(fail)?;
            if f.field_mt > 0.0 || sources.is_none() {
                field_arrow(&root, (natural.0 - 110.0, 80.0), f, s).map_err(fail)?;
            }
            scale_bar(&root, &map, (natural.0 - 120.0, 116.0), 60.0, s).map_err(fail)?;
            if let Some(set) = sources {
                super::sources::draw(&root, &map, set, f, world, s).map_err(fail)?;
            }
            draw_robot(&root, &map, robot, &pose(f), &LOOK, true, s).map_err(fail)?;
            page.present().map_err(|e| fail(de(e)))?;
        }
        let indexed: Vec<u8> = rgb.chunks_exact(3).map(|p| level(p[0]) * 36 + level(p[1]) * 6 + level(p[2])).collect();
        let mut frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, &indexed, None);
        frame.delay = if ends.contains(&i) { 60 } else { 6 }; // hundredths of a second
        enc.write_frame(&frame).map_err(|e| fail(de(e)))?;
    }
    Ok(())
}

/// One panel of an [`Overlay`]: title, robot, simulation and the scenario's sources.
pub type OverlayPanel<'a> = (String, &'a Robot, &'a Simulation, Option<&'a SourceSet>);

/// Shapes along the path and the tip trajectory, one panel per robot (Fig. 10).
pub struct Overlay<'a> {
    /// The panels.
    pub panels: Vec<OverlayPanel<'a>>,
}

const OVERLAY_PANEL: (u32, u32) = (460, 460);

impl Figure for Overlay<'_> {
    fn size(&self) -> (u32, u32) {
        (OVERLAY_PANEL.0 * self.panels.len() as u32, OVERLAY_PANEL.1 + 30)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, s: Scale) -> DrawResult {
        // One scale for all panels, so the workspaces compare at a glance.
        let mut world = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for (_, robot, sim, sources) in &self.panels {
            let b = bounds_with(robot, *sources, sim.frames.iter());
            world = [world[0].min(b[0]), world[1].min(b[1]), world[2].max(b[2]), world[3].max(b[3])];
        }
        for (i, (title, robot, sim, sources)) in self.panels.iter().enumerate() {
            let (pw, ph) = (OVERLAY_PANEL.0 as f64, OVERLAY_PANEL.1 as f64);
            let origin = (i as f64 * pw, 0.0);
            let map = WorldMap::fit(world, s.at(origin.0 + 10.0, 40.0), s.size(pw - 20.0), s.size(ph - 20.0));
            label(root, (origin.0 + 10.0, 8.0), 15.0, title, s)?;
            scale_bar(root, &map, (origin.0 + pw - 110.0, 30.0), 60.0, s)?;
            let stride = (sim.frames.len() / 60).max(1);
            let ghost = RGBColor(0x7f, 0x8c, 0x8d).mix(0.35);
            for f in sim.frames.iter().step_by(stride) {
                let pts: Vec<(i32, i32)> = f.centerline_mm.iter().map(|p| map.px(*p)).collect();
                root.draw(&PathElement::new(pts, ghost.stroke_width(s.size(1.0)))).map_err(de)?;
            }
            if let (Some(set), Some(last)) = (sources, sim.frames.last()) {
                // the sources at the end, and each magnet's path as a thin line
                for (k, _) in super::sources::magnet_outlines(set, last).iter().enumerate() {
                    let path: Vec<(i32, i32)> = sim
                        .frames
                        .iter()
                        .filter_map(|f| {
                            super::sources::magnet_outlines(set, f).get(k).map(|o| super::sources::outline_centre(&o.1))
                        })
                        .map(|c| map.px(c))
                        .collect();
                    root.draw(&PathElement::new(path, style::SOURCE.mix(0.6).stroke_width(s.size(1.0)))).map_err(de)?;
                }
                super::sources::draw(root, &map, set, last, world, s)?;
            }
            let faint = Look { alpha: 0.5, ..LOOK };
            for f in sim.step_ends() {
                draw_robot(root, &map, robot, &pose(f), &faint, false, s)?;
            }
            let tip: Vec<(i32, i32)> = sim.frames.iter().map(|f| map.px(f.tip.position_mm)).collect();
            root.draw(&PathElement::new(tip, style::MCR.stroke_width(s.size(3.0)))).map_err(de)?;
            let sum = &sim.summary;
            label(
                root,
                (origin.0 + 10.0, ph + 6.0),
                style::LABEL,
                &format!(
                    "tip angle {:.0}° … {:.0}° (range {:.0}°), tip box {:.0} × {:.0} mm",
                    sum.tip_angle_min_deg,
                    sum.tip_angle_max_deg,
                    sum.tip_angle_range_deg,
                    sum.tip_spread_mm[0],
                    sum.tip_spread_mm[1]
                ),
                s,
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rmcr::models::ModelKind;
    use rmcr::scenario::{Scenario, SimEvent, simulate};

    /// `pcc` has no contact, so the attach/detach marks are checked on a real run with
    /// events added by hand.
    #[test]
    fn filmstrip_marks_events_in_their_step_panel() {
        register_font();
        let scenario = Scenario::builtin("paper-sequence").unwrap();
        let mut sim = simulate::run(&scenario, ModelKind::Pcc).unwrap();
        let tip = sim.frames[0].tip;
        for (kind, step, frame, value) in
            [(EventKind::Attach, "Step-2", 250, 25.0), (EventKind::Detach, "Step-4", 700, -120.0)]
        {
            sim.events.push(SimEvent {
                kind,
                step: step.into(),
                control: if step == "Step-2" { "psi MRM-2".into() } else { "psi MRM-1".into() },
                value,
                unit: "deg",
                frame,
                tip_before: tip,
                tip_after: tip,
                modules: Some(["MRM-2".into(), "MRM-1".into()]),
                module_distance_mm: Some(6.0),
                fold: None,
            });
        }
        let fig = Filmstrip { robot: &scenario.robot, sim: &sim, title: "t".into(), sources: None };
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
            fig.draw(&root, Scale(1.0)).unwrap();
            root.present().unwrap();
        }
        assert!(svg.contains("attach at psi MRM-2 = 25.0°"), "attach not labelled");
        assert!(svg.contains("detach at psi MRM-1 = -120.0°"), "detach not labelled");
        // one ring per event, in the event's colour
        assert_eq!(svg.matches("<circle").count(), 2);
    }
}
