//! The robot as rmcr draws it: the rod at its true diameter, module bodies to scale,
//! each magnet's moment as an arrow, the field arrow, labels and a scale bar.

use super::style::{self, hex};
use super::svg::{Bounds, Canvas};
use rmcr::models::Equilibrium;
use rmcr::robot::{Part, Robot};
use rmcr::units::MM;

/// What to draw beside the robot.
pub struct Scene<'a> {
    pub robot: &'a Robot,
    pub eq: &'a Equilibrium,
    /// Field magnitude (mT) and direction (deg), for the field arrow.
    pub field_mt: f64,
    pub field_deg: f64,
    pub title: String,
}

const ARROW_MM: f64 = 9.0;

/// SVG of one equilibrium.
pub fn svg(scene: &Scene) -> String {
    let eq = scene.eq;
    let rod_d = scene.robot.segments().map(|s| s.outer_diameter / MM).fold(1.0, f64::max);
    let mut b = Bounds::empty();
    for p in &eq.centerline_mm {
        b.include(*p, rod_d);
    }
    for m in &eq.modules {
        b.include(m.center_mm, ARROW_MM + 2.0);
    }
    // room for the title, the field arrow and the scale bar
    b.include([b.min[0], b.max[1] + 10.0], 0.0);
    b.include([b.min[0] - 4.0, b.min[1] - 12.0], 0.0);
    b.include([b.max[0] + 4.0, b.min[1]], 0.0);
    let size = b.size();
    let px_per_mm = (900.0 / size[0].max(size[1])).clamp(4.0, 14.0);
    let mut c = Canvas::new(b, px_per_mm);

    // base clamp
    let base = eq.centerline_mm[0];
    let ba = scene.robot.base.angle;
    let (bx, by) = (ba.cos(), ba.sin());
    c.polyline(&[[base[0] - 5.0 * by, base[1] + 5.0 * bx], [base[0] + 5.0 * by, base[1] - 5.0 * bx]], 1.2, "#555", 1.0);
    // rod
    c.polyline(&eq.centerline_mm, rod_d, &hex(style::ROD), 0.9);
    c.polyline(&eq.centerline_mm, 0.15, &hex(style::ROD_LINE), 1.0);
    // modules
    let mut mi = 0;
    for part in &scene.robot.parts {
        if let Part::Module(m) = part {
            let st = &eq.modules[mi];
            mi += 1;
            c.capsule(
                st.center_mm,
                st.axis_angle_deg,
                m.length / MM,
                m.diameter / MM,
                &hex(style::BODY),
                &hex(style::BODY_EDGE),
            );
            c.arrow(st.center_mm, st.moment_angle_deg, ARROW_MM, &hex(style::MOMENT), 2.5);
            // label beside the body, on its left-hand side
            let n = (st.axis_angle_deg + 90.0).to_radians();
            let off = m.diameter / MM * 0.5 + 3.0;
            let at = [st.center_mm[0] + off * n.cos(), st.center_mm[1] + off * n.sin()];
            c.text(at, 0.0, 4.0, style::LABEL, "middle", &st.name);
        }
    }
    c.dot(eq.tip.position_mm, 3.0, "#222");

    // field arrow, top left
    let fa = [b.min[0] + 8.0, b.max[1] - 8.0];
    let fdir = scene.field_deg.to_radians();
    let from = [fa[0] - 4.0 * fdir.cos(), fa[1] - 4.0 * fdir.sin()];
    c.arrow(from, scene.field_deg, 8.0, &hex(style::FIELD), 3.0);
    c.text(
        [fa[0] + 7.0, fa[1]],
        0.0,
        5.0,
        style::LABEL,
        "start",
        &format!("B = {:.2} mT at {:.0}°", scene.field_mt, scene.field_deg),
    );
    // scale bar, bottom left
    let sb = [b.min[0] + 3.0, b.min[1] + 5.0];
    c.polyline(&[sb, [sb[0] + 10.0, sb[1]]], 0.6, "#222", 1.0);
    c.text([sb[0] + 5.0, sb[1]], 0.0, -6.0, style::TICK, "middle", "10 mm");
    // title
    c.text([b.min[0] + 3.0, b.max[1] - 1.0], 0.0, 14.0, style::TITLE, "start", &scene.title);
    c.text(
        [b.max[0] - 3.0, b.min[1] + 5.0],
        0.0,
        0.0,
        12.0,
        "end",
        &format!(
            "tip ({:.1}, {:.1}) mm, {:.1}° · {}{}",
            eq.tip.position_mm[0],
            eq.tip.position_mm[1],
            eq.tip.angle_deg,
            eq.model,
            if eq.stable { ", stable" } else { ", UNSTABLE" }
        ),
    );
    c.finish()
}
