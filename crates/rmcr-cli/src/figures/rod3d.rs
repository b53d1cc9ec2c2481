//! A 3D equilibrium of the `rod3d` model drawn to scale in four views on one SVG: the
//! three orthographic projections (top x–y, front x–z, side y–z) and an isometric oblique
//! view, all at the same mm scale, with the obstacles (a vessel as its projected lumen, a
//! sphere as its disc, a plane as its edge where it is seen edge-on).

use super::svg::{Bounds, Canvas};
use rmcr::models::rod3d::{ModuleState3, Obstacle, Rod3dEquilibrium};
use rmcr::robot::{Part, Robot};
use rmcr::scenario::Simulation;
use rmcr::units::MM;

/// One shape of the robot in 3D: its centreline and modules, mm.
pub struct Shape3<'a> {
    pub centerline_mm: &'a [[f64; 3]],
    pub modules: &'a [ModuleState3],
    pub tip_mm: [f64; 3],
}

impl<'a> Shape3<'a> {
    /// The shape of a 3D equilibrium.
    pub fn of(eq: &'a Rod3dEquilibrium) -> Self {
        Shape3 { centerline_mm: &eq.centerline_mm, modules: &eq.modules, tip_mm: eq.tip.position_mm }
    }
}

/// What to draw: shapes in order, the last in full colour and the earlier ones faded.
pub struct Scene3<'a> {
    pub robot: &'a Robot,
    pub shapes: Vec<Shape3<'a>>,
    pub obstacles: &'a [Obstacle],
    pub title: String,
    /// The lower-right caption after the last shape's tip position.
    pub note: String,
}

impl<'a> Scene3<'a> {
    /// One 3D equilibrium.
    pub fn of_equilibrium(
        robot: &'a Robot,
        eq: &'a Rod3dEquilibrium,
        obstacles: &'a [Obstacle],
        title: String,
    ) -> Self {
        let note = format!("{}{}", eq.model, if eq.stable { ", stable" } else { ", UNSTABLE" });
        Scene3 { robot, shapes: vec![Shape3::of(eq)], obstacles, title, note }
    }

    /// A simulation in 3D (frames with their `space` block and centreline): the ends of
    /// frame 0 and of every step, and up to `extra` more frames spread over the run, faded,
    /// the last frame in full colour. None when the frames have no 3D centreline.
    pub fn of_simulation(
        robot: &'a Robot,
        sim: &'a Simulation,
        obstacles: &'a [Obstacle],
        title: String,
        extra: usize,
    ) -> Option<Self> {
        let n = sim.frames.len();
        let stride = n.div_ceil(extra.max(1)).max(1);
        let ends: Vec<usize> = std::iter::once(0).chain(sim.steps.iter().map(|s| s.last_frame)).collect();
        let mut shapes = Vec::new();
        for (i, f) in sim.frames.iter().enumerate() {
            if i + 1 != n && i % stride != 0 && !ends.contains(&i) {
                continue;
            }
            let sp = f.space.as_ref().filter(|s| !s.centerline_mm.is_empty())?;
            shapes.push(Shape3 { centerline_mm: &sp.centerline_mm, modules: &sp.modules, tip_mm: sp.tip.position_mm });
        }
        let last = sim.frames.last()?;
        let note = format!(
            "{}, frame {} of {}{}",
            sim.summary.model,
            last.index,
            n - 1,
            if sim.summary.all_converged_stable { "" } else { " — some frames unconverged or unstable" }
        );
        (!shapes.is_empty()).then_some(Scene3 { robot, shapes, obstacles, title, note })
    }
}

/// A view: its name and the projection of a point (mm) on the drawing plane.
struct View {
    name: &'static str,
    project: fn([f64; 3]) -> [f64; 2],
}

const VIEWS: [View; 4] = [
    View { name: "top (x–y)", project: |p| [p[0], p[1]] },
    View { name: "front (x–z)", project: |p| [p[0], p[2]] },
    View { name: "side (y–z)", project: |p| [p[1], p[2]] },
    View {
        name: "oblique (isometric)",
        project: |p| {
            let s = std::f64::consts::FRAC_1_SQRT_2;
            [s * (p[0] - p[1]), (2.0f64 / 3.0).sqrt() * p[2] - (1.0f64 / 6.0).sqrt() * (p[0] + p[1])]
        },
    },
];

fn mm(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x / MM, v.y / MM, v.z / MM]
}

/// Everything drawn, as (points in mm, width in mm, colour, opacity), in drawing order.
fn strokes(scene: &Scene3) -> Vec<(Vec<[f64; 3]>, f64, &'static str, f64)> {
    let mut out = Vec::new();
    for o in scene.obstacles {
        match o {
            Obstacle::Vessel { centreline, radius, .. } => {
                out.push((centreline.iter().map(mm).collect(), 2.0 * radius / MM, "#d6e6f5", 0.8));
                out.push((centreline.iter().map(mm).collect(), 0.1, "#6b8fb3", 1.0));
            }
            Obstacle::Sphere { centre, radius, .. } => out.push((vec![mm(centre)], 2.0 * radius / MM, "#c9c9c9", 0.8)),
            Obstacle::Plane { point, normal, .. } => {
                // a square patch of the plane around its point, 80 mm wide
                let n = normal.normalize();
                let a = if n.x.abs() < 0.9 { nalgebra::Vector3::x() } else { nalgebra::Vector3::y() };
                let (u, v) = (n.cross(&a).normalize() * 40.0 * MM, n.cross(&n.cross(&a)).normalize() * 40.0 * MM);
                let c = [point + u + v, point + u - v, point - u - v, point - u + v, point + u + v];
                out.push((c.iter().map(mm).collect(), 0.3, "#999999", 0.8));
            }
        }
    }
    let rod_d = scene.robot.segments().map(|s| s.outer_diameter / MM).fold(0.5, f64::max);
    let modules: Vec<_> =
        scene.robot.parts.iter().filter_map(|p| if let Part::Module(m) = p { Some(m) } else { None }).collect();
    for (k, shape) in scene.shapes.iter().enumerate() {
        let fade = if k + 1 == scene.shapes.len() { 1.0 } else { 0.3 };
        out.push((shape.centerline_mm.to_vec(), rod_d, "#e39b5a", 0.95 * fade));
        for (m, st) in modules.iter().zip(shape.modules) {
            let h = 0.5 * (m.length - m.diameter).max(0.0) / MM;
            let (c, a) = (st.center_mm, st.axis);
            let end = |s: f64| [c[0] + s * a[0], c[1] + s * a[1], c[2] + s * a[2]];
            out.push((vec![end(-h), end(h)], m.diameter / MM, "#9fb7d9", 0.95 * fade));
            let d = st.moment_direction;
            let arrow = |s: f64| [c[0] + s * d[0], c[1] + s * d[1], c[2] + s * d[2]];
            out.push((vec![arrow(0.0), arrow(0.8 * m.length / MM)], 0.5, "#c0392b", fade));
        }
    }
    out
}

/// The 2 × 2 grid of views at one common scale (mm, y up): per view the bounds of its
/// projection, and the cell size.
struct Grid {
    boxes: Vec<Bounds>,
    cell_w: f64,
    cell_h: f64,
}

impl Grid {
    fn of(strokes: &[(Vec<[f64; 3]>, f64, &'static str, f64)]) -> Grid {
        let boxes: Vec<Bounds> = VIEWS
            .iter()
            .map(|v| {
                let mut b = Bounds::empty();
                for (pts, w, ..) in strokes {
                    for p in pts {
                        b.include((v.project)(*p), 0.5 * w);
                    }
                }
                b
            })
            .collect();
        let cell_w = boxes.iter().map(|b| b.size()[0]).fold(0.0, f64::max) + 16.0;
        let cell_h = boxes.iter().map(|b| b.size()[1]).fold(0.0, f64::max) + 20.0;
        Grid { boxes, cell_w, cell_h }
    }

    /// The whole drawing: [0, 2 cell_w] × [−2 cell_h − 12, 0] mm.
    fn bounds(&self) -> Bounds {
        let mut all = Bounds::empty();
        all.include([0.0, 0.0], 0.0);
        all.include([2.0 * self.cell_w, -2.0 * self.cell_h - 12.0], 0.0);
        all
    }

    /// The top-left corner of view `k`'s cell (cells left to right, top to bottom).
    fn origin(&self, k: usize) -> [f64; 2] {
        [(k % 2) as f64 * self.cell_w + 8.0, -((k / 2) as f64) * self.cell_h - 12.0 - 8.0]
    }

    /// A point (mm) in view `k`, placed in the drawing.
    fn place(&self, k: usize, p: [f64; 3]) -> [f64; 2] {
        let (o, b, q) = (self.origin(k), &self.boxes[k], (VIEWS[k].project)(p));
        [o[0] + q[0] - b.min[0], o[1] - (b.max[1] - q[1])]
    }
}

/// SVG of one 3D equilibrium in four views (2 × 2 grid, one common scale).
pub fn svg(scene: &Scene3) -> String {
    let strokes = strokes(scene);
    let grid = Grid::of(&strokes);
    let (cell_w, cell_h) = (grid.cell_w, grid.cell_h);
    let px_per_mm = (1100.0 / (2.0 * cell_w).max(2.0 * cell_h)).clamp(2.0, 14.0);
    let mut c = Canvas::new(grid.bounds(), px_per_mm);
    for (k, v) in VIEWS.iter().enumerate() {
        let origin = grid.origin(k);
        let shift = |p: [f64; 2]| {
            let b = &grid.boxes[k];
            [origin[0] + p[0] - b.min[0], origin[1] - (b.max[1] - p[1])]
        };
        for (pts, w, color, op) in &strokes {
            let q: Vec<[f64; 2]> = pts.iter().map(|p| shift((v.project)(*p))).collect();
            c.polyline(&q, *w, color, *op);
        }
        if let Some(last) = scene.shapes.last() {
            c.dot(shift((v.project)(last.tip_mm)), 2.5, "#222");
        }
        c.text([origin[0], origin[1] + 2.0], 0.0, 0.0, 13.0, "start", v.name);
    }
    let sb = [8.0, -2.0 * cell_h - 8.0];
    c.polyline(&[sb, [sb[0] + 10.0, sb[1]]], 0.6, "#222", 1.0);
    c.text([sb[0] + 5.0, sb[1]], 0.0, -6.0, 12.0, "middle", "10 mm");
    let t = scene.shapes.last().map_or([f64::NAN; 3], |s| s.tip_mm);
    c.text([0.0, 0.0], 8.0, 16.0, 15.0, "start", &scene.title);
    c.text(
        [2.0 * cell_w, -2.0 * cell_h - 8.0],
        -8.0,
        0.0,
        12.0,
        "end",
        &format!("tip ({:.1}, {:.1}, {:.1}) mm · {}", t[0], t[1], t[2], scene.note),
    );
    c.finish()
}

/// `#rrggbb` at `opacity` over white.
fn rgb_over_white(color: &str, opacity: f64) -> plotters::style::RGBColor {
    let c = |i: usize| u8::from_str_radix(color.get(i..i + 2).unwrap_or("00"), 16).unwrap_or(0) as f64;
    let mix = |v: f64| (v * opacity + 255.0 * (1.0 - opacity)).round().clamp(0.0, 255.0) as u8;
    plotters::style::RGBColor(mix(c(1)), mix(c(3)), mix(c(5)))
}

/// The animated GIF of a simulation in 3D: every frame (or every k-th, at most
/// `max_frames`, and the end of every step) in the four views of [`svg`], at one scale and
/// framing for the whole run (the obstacles, the scale bar and the view names as in the
/// SVG). Frames without their 3D centreline are an error.
pub fn write_gif3(
    robot: &Robot,
    sim: &Simulation,
    obstacles: &[Obstacle],
    title: &str,
    path: &std::path::Path,
    max_frames: usize,
) -> Result<(), crate::commands::CliError> {
    use plotters::prelude::*;
    super::plot::register_font();
    let fail = |e: String| crate::commands::CliError::Other(format!("{}: {e}", path.display()));
    let mut shapes = Vec::with_capacity(sim.frames.len());
    for f in &sim.frames {
        let sp = f.space.as_ref().filter(|s| !s.centerline_mm.is_empty());
        let sp = sp.ok_or_else(|| fail(format!("frame {} has no 3D centreline", f.index)))?;
        shapes.push(Shape3 { centerline_mm: &sp.centerline_mm, modules: &sp.modules, tip_mm: sp.tip.position_mm });
    }
    // one framing for the run: the grid of every shape together
    let all = Scene3 { robot, shapes, obstacles, title: String::new(), note: String::new() };
    let grid = Grid::of(&strokes(&all));
    let b = grid.bounds();
    let [wmm, hmm] = b.size();
    let k = (760.0 / wmm.max(hmm)).clamp(1.0, 14.0);
    let (w, h) = ((wmm * k).ceil() as u32, (hmm * k).ceil() as u32);
    let px = |p: [f64; 2]| (((p[0] - b.min[0]) * k).round() as i32, ((b.max[1] - p[1]) * k).round() as i32);
    let stride = sim.frames.len().div_ceil(max_frames.max(1)).max(1);
    let ends: Vec<usize> = std::iter::once(0).chain(sim.steps.iter().map(|s| s.last_frame)).collect();
    let level = |v: u8| ((v as u32 * 5 + 127) / 255) as u8;
    let palette: Vec<u8> = (0..216u32).flat_map(|i| [i / 36, (i / 6) % 6, i % 6].map(|c| (c * 51) as u8)).collect();
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &palette)
        .map_err(|e| fail(super::plot::de(e)))?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(|e| fail(super::plot::de(e)))?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let de = super::plot::de;
    for (i, f) in sim.frames.iter().enumerate() {
        if i % stride != 0 && !ends.contains(&i) && i + 1 != sim.frames.len() {
            continue;
        }
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| fail(de(e)))?;
            let one = Scene3 {
                robot,
                shapes: vec![Shape3 {
                    centerline_mm: all.shapes[i].centerline_mm,
                    modules: all.shapes[i].modules,
                    tip_mm: all.shapes[i].tip_mm,
                }],
                obstacles,
                title: String::new(),
                note: String::new(),
            };
            let strokes = strokes(&one);
            for (v, view) in VIEWS.iter().enumerate() {
                for (pts, wmm, color, op) in &strokes {
                    let style = ShapeStyle {
                        color: rgb_over_white(color, *op).to_rgba(),
                        filled: pts.len() == 1,
                        stroke_width: (wmm * k).round().max(1.0) as u32,
                    };
                    let q: Vec<(i32, i32)> = pts.iter().map(|p| px(grid.place(v, *p))).collect();
                    if q.len() == 1 {
                        let r = (0.5 * wmm * k).round().max(1.0) as i32;
                        root.draw(&Circle::new(q[0], r, style)).map_err(|e| fail(de(e)))?;
                    } else {
                        root.draw(&PathElement::new(q, style)).map_err(|e| fail(de(e)))?;
                    }
                }
                let tip = px(grid.place(v, one.shapes[0].tip_mm));
                root.draw(&Circle::new(tip, 3, BLACK.filled())).map_err(|e| fail(de(e)))?;
                let o = px(grid.origin(v));
                let font = ("sans-serif", 13).into_font().color(&super::style::INK);
                root.draw(&Text::new(view.name.to_string(), (o.0, o.1 - 14), font)).map_err(|e| fail(de(e)))?;
            }
            let sb = px([8.0, -2.0 * grid.cell_h - 8.0]);
            let sb1 = (sb.0 + (10.0 * k).round() as i32, sb.1);
            root.draw(&PathElement::new(vec![sb, sb1], BLACK.stroke_width(2))).map_err(|e| fail(de(e)))?;
            let small = ("sans-serif", 12).into_font().color(&super::style::INK);
            root.draw(&Text::new("10 mm", (sb.0, sb.1 - 16), small.clone())).map_err(|e| fail(de(e)))?;
            let t = one.shapes[0].tip_mm;
            let caption = format!(
                "{title} · {} · frame {} · tip ({:.1}, {:.1}, {:.1}) mm · field [{:.1}, {:.1}, {:.1}] mT",
                f.step,
                f.index,
                t[0],
                t[1],
                t[2],
                f.space.as_ref().map_or(0.0, |s| s.field_mt[0]),
                f.space.as_ref().map_or(0.0, |s| s.field_mt[1]),
                f.space.as_ref().map_or(0.0, |s| s.field_mt[2]),
            );
            root.draw(&Text::new(caption, (6, 4), small)).map_err(|e| fail(de(e)))?;
            root.present().map_err(|e| fail(de(e)))?;
        }
        let indexed: Vec<u8> = rgb.chunks_exact(3).map(|p| level(p[0]) * 36 + level(p[1]) * 6 + level(p[2])).collect();
        let mut frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, &indexed, None);
        frame.delay = if ends.contains(&i) { 60 } else { 6 };
        enc.write_frame(&frame).map_err(|e| fail(super::plot::de(e)))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rmcr::models::rod3d::vessel::{reach_into_vessel, vessel_model, vessel_phantom};

    fn vessel_svg(frames: usize) -> String {
        let model = vessel_model().unwrap();
        let eqs = reach_into_vessel(&model, frames).unwrap();
        let eq = eqs.last().unwrap();
        let obstacles = [vessel_phantom()];
        svg(&Scene3::of_equilibrium(model.robot(), eq, &obstacles, "paper-rmcr in the vessel phantom".into()))
    }

    #[test]
    fn four_views_of_the_vessel_reach_are_drawn() {
        let s = vessel_svg(4);
        let doc = roxmltree::Document::parse(&s).unwrap();
        let lines = doc.descendants().filter(|n| n.has_tag_name("polyline")).count();
        // per view: the vessel (2), the rod, two modules with arrows (4)
        assert_eq!(lines % 4, 1, "{lines}"); // + the scale bar
        assert!(lines >= 4 * 7);
        for v in VIEWS.iter() {
            assert!(s.contains(v.name));
        }
    }

    /// Writes docs/img/rod3d-vessel.svg (`cargo test -p rmcr-cli figures::rod3d -- --ignored`).
    #[test]
    #[ignore]
    fn write_the_vessel_figure() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/img/rod3d-vessel.svg");
        std::fs::write(path, vessel_svg(100)).unwrap();
    }
}
