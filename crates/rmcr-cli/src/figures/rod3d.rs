//! A 3D equilibrium of the `rod3d` model drawn to scale in four views on one SVG: the
//! three orthographic projections (top x–y, front x–z, side y–z) and an isometric oblique
//! view, all at the same mm scale, with the obstacles (a vessel as its projected lumen, a
//! sphere as its disc, a plane as its edge where it is seen edge-on).

use super::svg::{Bounds, Canvas};
use rmcr::models::rod3d::{Obstacle, Rod3dEquilibrium};
use rmcr::robot::{Part, Robot};
use rmcr::units::MM;

/// What to draw.
pub struct Scene3<'a> {
    pub robot: &'a Robot,
    pub eq: &'a Rod3dEquilibrium,
    pub obstacles: &'a [Obstacle],
    pub title: String,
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
    out.push((scene.eq.centerline_mm.clone(), rod_d, "#e39b5a", 0.95));
    let modules: Vec<_> =
        scene.robot.parts.iter().filter_map(|p| if let Part::Module(m) = p { Some(m) } else { None }).collect();
    for (m, st) in modules.iter().zip(&scene.eq.modules) {
        let h = 0.5 * (m.length - m.diameter).max(0.0) / MM;
        let (c, a) = (st.center_mm, st.axis);
        let end = |s: f64| [c[0] + s * a[0], c[1] + s * a[1], c[2] + s * a[2]];
        out.push((vec![end(-h), end(h)], m.diameter / MM, "#9fb7d9", 0.95));
        let arrow = |s: f64| {
            [c[0] + s * st.moment_direction[0], c[1] + s * st.moment_direction[1], c[2] + s * st.moment_direction[2]]
        };
        out.push((vec![arrow(0.0), arrow(0.8 * m.length / MM)], 0.5, "#c0392b", 1.0));
    }
    out
}

/// SVG of one 3D equilibrium in four views (2 × 2 grid, one common scale).
pub fn svg(scene: &Scene3) -> String {
    let strokes = strokes(scene);
    // per view: bounds of its projection
    let boxes: Vec<Bounds> = VIEWS
        .iter()
        .map(|v| {
            let mut b = Bounds::empty();
            for (pts, w, ..) in &strokes {
                for p in pts {
                    b.include((v.project)(*p), 0.5 * w);
                }
            }
            b
        })
        .collect();
    let cell_w = boxes.iter().map(|b| b.size()[0]).fold(0.0, f64::max) + 16.0;
    let cell_h = boxes.iter().map(|b| b.size()[1]).fold(0.0, f64::max) + 20.0;
    let mut all = Bounds::empty();
    all.include([0.0, 0.0], 0.0);
    all.include([2.0 * cell_w, -2.0 * cell_h - 12.0], 0.0);
    let px_per_mm = (1100.0 / (2.0 * cell_w).max(2.0 * cell_h)).clamp(2.0, 14.0);
    let mut c = Canvas::new(all, px_per_mm);
    for (k, (v, b)) in VIEWS.iter().zip(&boxes).enumerate() {
        // the view's box placed in its cell (cells left to right, top to bottom)
        let origin = [(k % 2) as f64 * cell_w + 8.0, -((k / 2) as f64) * cell_h - 12.0 - 8.0];
        let shift = |p: [f64; 2]| [origin[0] + p[0] - b.min[0], origin[1] - (b.max[1] - p[1])];
        for (pts, w, color, op) in &strokes {
            let q: Vec<[f64; 2]> = pts.iter().map(|p| shift((v.project)(*p))).collect();
            c.polyline(&q, *w, color, *op);
        }
        c.dot(shift((v.project)(scene.eq.tip.position_mm)), 2.5, "#222");
        c.text([origin[0], origin[1] + 2.0], 0.0, 0.0, 13.0, "start", v.name);
    }
    let sb = [8.0, -2.0 * cell_h - 8.0];
    c.polyline(&[sb, [sb[0] + 10.0, sb[1]]], 0.6, "#222", 1.0);
    c.text([sb[0] + 5.0, sb[1]], 0.0, -6.0, 12.0, "middle", "10 mm");
    let t = &scene.eq.tip.position_mm;
    c.text([0.0, 0.0], 8.0, 16.0, 15.0, "start", &scene.title);
    c.text(
        [2.0 * cell_w, -2.0 * cell_h - 8.0],
        -8.0,
        0.0,
        12.0,
        "end",
        &format!(
            "tip ({:.1}, {:.1}, {:.1}) mm · {}{}",
            t[0],
            t[1],
            t[2],
            scene.eq.model,
            if scene.eq.stable { ", stable" } else { ", UNSTABLE" }
        ),
    );
    c.finish()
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
        svg(&Scene3 {
            robot: model.robot(),
            eq,
            obstacles: &obstacles,
            title: "paper-rmcr in the vessel phantom".into(),
        })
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
