//! Contact between bodies: every module is a capsule (a segment swept by a disc of its
//! radius, total length = module length), every flexible element a capsule of
//! the tube's outer radius. Contacts module–module and module–rod are kept apart by the
//! smooth IPC barrier (Li et al., "Incremental Potential Contact", ACM TOG 2020)
//!
//! b(g) = −κ (g − ĝ)² ln(g/ĝ)  for 0 < g < ĝ,  0 beyond,
//!
//! on the surface gap g of each primitive pair (an end point of one capsule axis against
//! the other axis). In the plane two disjoint segments are closest at an end point of one
//! of them, so these four primitives give the exact capsule distance. The barrier is C²,
//! infinite at g = 0, and the Newton line search never accepts a state with g ≤ 0, so
//! nothing ever penetrates. Pairs that touch by construction (a module and the rod near
//! its own ends) are excluded.

use super::RodModel;
use super::discretization::{ElementKind, Frames, Layout};
use super::energy::{Local, Scratch};
use super::jet::Jet;
use crate::geometry::{point_segment_distance_2d as point_segment, segment_distance_2d as segment_segment};
use nalgebra::Vector2;

/// A body: the capsule around the axis from `offset0` to `offset1` along element `element`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    pub element: usize,
    pub offset0: f64,
    pub offset1: f64,
    pub radius: f64,
}

/// A pair of bodies that may touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pair {
    pub a: Body,
    pub b: Body,
    /// Module indices when both bodies are modules (attach/detach events).
    pub modules: Option<(usize, usize)>,
}

/// IPC barrier settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Barrier {
    /// Reach ĝ, m.
    pub reach: f64,
    /// Stiffness κ, N/m.
    pub stiffness: f64,
}

impl Barrier {
    /// b, b′, b″ at gap `g` (0 < g < ĝ).
    pub fn eval(&self, g: f64) -> (f64, f64, f64) {
        let u = g - self.reach;
        let l = (g / self.reach).ln();
        let k = self.stiffness;
        (-k * u * u * l, -k * (2.0 * u * l + u * u / g), -k * (2.0 * l + 4.0 * u / g - u * u / (g * g)))
    }
}

/// All pairs of `layout` that may touch: every module pair with a flexible element between
/// them, and every module against every flexible element at least 2(R + r) away along the
/// rod (closer elements meet the module's end cap by construction).
pub(crate) fn pairs(layout: &Layout) -> Vec<Pair> {
    let body = |k: usize| -> Body {
        let e = &layout.elements[k];
        match e.kind {
            ElementKind::Module { module } => {
                let r = layout.modules[module].radius;
                Body { element: k, offset0: r, offset1: e.length - r, radius: r }
            }
            ElementKind::Flexible { radius, .. } => Body { element: k, offset0: 0.0, offset1: e.length, radius },
        }
    };
    let mut out = Vec::new();
    for (i, mi) in layout.modules.iter().enumerate() {
        for (j, mj) in layout.modules.iter().enumerate().skip(i + 1) {
            let flexible_between = layout.elements[mi.element + 1..mj.element]
                .iter()
                .any(|e| matches!(e.kind, ElementKind::Flexible { .. }));
            if flexible_between {
                out.push(Pair { a: body(mi.element), b: body(mj.element), modules: Some((i, j)) });
            }
        }
        let m = &layout.elements[mi.element];
        for (k, e) in layout.elements.iter().enumerate() {
            let ElementKind::Flexible { radius, .. } = e.kind else { continue };
            let separation =
                if k < mi.element { m.s_start - (e.s_start + e.length) } else { e.s_start - (m.s_start + m.length) };
            if separation >= 2.0 * (mi.radius + radius) - 1e-12 {
                out.push(Pair { a: body(mi.element), b: body(k), modules: None });
            }
        }
    }
    out
}

/// Distance from point (vars 0, 1) to segment (vars 2–5) as a jet.
pub(crate) fn point_segment_jet(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> Jet<6> {
    let v = |x: f64, i| Jet::<6>::var(x, i);
    let (px, py, ax, ay, bx, by) = (v(p.x, 0), v(p.y, 1), v(a.x, 2), v(a.y, 3), v(b.x, 4), v(b.y, 5));
    let e = b - a;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 { (p - a).dot(&e) / l2 } else { 0.0 };
    if t <= 0.0 {
        ((px - ax) * (px - ax) + (py - ay) * (py - ay)).sqrt()
    } else if t >= 1.0 {
        ((px - bx) * (px - bx) + (py - by) * (py - by)).sqrt()
    } else {
        let (ex, ey) = (bx - ax, by - ay);
        let c = ex * (py - ay) - ey * (px - ax);
        (c * c * (ex * ex + ey * ey).recip()).sqrt()
    }
}

impl Body {
    pub fn ends(&self, layout: &Layout, f: &Frames) -> (Vector2<f64>, Vector2<f64>) {
        (layout.point(f, self.element, self.offset0), layout.point(f, self.element, self.offset1))
    }
}

/// One pair's state: surface gap and barrier normal force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairState {
    pub gap: f64,
    pub normal_force: f64,
}

impl RodModel {
    /// "the starting state interpenetrates (MRM-1 and Segment-2 overlap by 0.3 mm)": which
    /// bodies of state `theta` overlap, for error messages.
    pub(crate) fn interpenetration(&self, what: &str, theta: &[f64]) -> crate::Error {
        let mut nodes = Frames::default();
        self.layout.nodes(theta, &mut nodes);
        let name = |b: &Body| self.robot.parts[self.layout.elements[b.element].part].name().to_string();
        let overlap = self.pairs.iter().find_map(|p| {
            let ((a0, a1), (b0, b1)) = (p.a.ends(&self.layout, &nodes), p.b.ends(&self.layout, &nodes));
            let g = segment_segment(a0, a1, b0, b1) - p.a.radius - p.b.radius;
            (!(g > 0.0)).then(|| format!(" ({} and {} overlap by {:.3} mm)", name(&p.a), name(&p.b), -g * 1e3))
        });
        crate::Error::Invalid { message: format!("{what} interpenetrates{}", overlap.unwrap_or_default()) }
    }

    /// The smallest surface gap over all pairs, m; `None` when some pair interpenetrates.
    pub(crate) fn min_gap(&self, nodes: &Frames) -> Option<f64> {
        let mut min = f64::INFINITY;
        for p in &self.pairs {
            let (a0, a1) = p.a.ends(&self.layout, nodes);
            let (b0, b1) = p.b.ends(&self.layout, nodes);
            let radii = p.a.radius + p.b.radius;
            // A lower bound on the axis distance from the midpoints: a pair that cannot
            // lower the minimum (nor touch) needs no exact distance.
            let half_lengths = 0.5 * ((p.a.offset1 - p.a.offset0).abs() + (p.b.offset1 - p.b.offset0).abs());
            if (0.5 * (a0 + a1 - b0 - b1)).norm() - half_lengths - radii >= min {
                continue;
            }
            let g = segment_segment(a0, a1, b0, b1) - radii;
            if !(g > 0.0) {
                return None;
            }
            min = min.min(g);
        }
        Some(min)
    }

    pub(crate) fn feasible(&self, nodes: &Frames) -> bool {
        self.min_gap(nodes).is_some()
    }

    /// Gap and normal force of pair `p` (force Σ −b′ over its active primitives, N).
    pub(crate) fn pair_state(&self, p: &Pair, nodes: &Frames) -> PairState {
        let (a0, a1) = p.a.ends(&self.layout, nodes);
        let (b0, b1) = p.b.ends(&self.layout, nodes);
        let radii = p.a.radius + p.b.radius;
        let gap = segment_segment(a0, a1, b0, b1) - radii;
        let mut force = 0.0;
        for (q, s0, s1) in [(a0, b0, b1), (a1, b0, b1), (b0, a0, a1), (b1, a0, a1)] {
            let g = point_segment(q, s0, s1) - radii;
            if g > 0.0 && g < self.barrier.reach {
                force -= self.barrier.eval(g).1;
            }
        }
        PairState { gap, normal_force: force }
    }

    /// Σ of barriers over the active primitives, with derivatives into `ws`.
    pub(crate) fn contact_energy(&self, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for p in &self.pairs {
            let (a0, a1) = p.a.ends(layout, &ws.nodes);
            let (b0, b1) = p.b.ends(layout, &ws.nodes);
            let radii = p.a.radius + p.b.radius;
            // lower bound on the axis distance from the midpoints
            let cheap = (0.5 * (a0 + a1 - b0 - b1)).norm() - 0.5 * ((a1 - a0).norm() + (b1 - b0).norm());
            if cheap - radii > self.barrier.reach {
                continue;
            }
            let prims = [
                (a0, p.a, p.a.offset0, b0, b1, p.b),
                (a1, p.a, p.a.offset1, b0, b1, p.b),
                (b0, p.b, p.b.offset0, a0, a1, p.a),
                (b1, p.b, p.b.offset1, a0, a1, p.a),
            ];
            for (q, qb, qoff, s0, s1, sb) in prims {
                let g = point_segment(q, s0, s1) - radii;
                if !(g < self.barrier.reach) || g <= 0.0 {
                    continue;
                }
                let (b, b1, b2) = self.barrier.eval(g);
                if derivatives {
                    let d = point_segment_jet(q, s0, s1);
                    let en = d.chain(b, b1, b2);
                    let vars = [
                        Local::X(qb.element, qoff),
                        Local::Y(qb.element, qoff),
                        Local::X(sb.element, sb.offset0),
                        Local::Y(sb.element, sb.offset0),
                        Local::X(sb.element, sb.offset1),
                        Local::Y(sb.element, sb.offset1),
                    ];
                    ws.add_local(layout, &vars, &en);
                }
                e += b;
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_disjoint_segments_are_apart_not_crossing() {
        // A module's axis and a straight tip element on one line, 2 mm apart: the side tests
        // are pure round-off there (this read as "crossing", gap −(R + r), in a report of
        // paper-sequence).
        let t = Vector2::new(0.3_f64.cos(), 0.3_f64.sin());
        let o = Vector2::new(1e-3, -2e-3);
        let (p0, p1) = (o, o + 9e-3 * t);
        let (q0, q1) = (o + 11e-3 * t, o + 12e-3 * t);
        assert!((segment_segment(p0, p1, q0, q1) - 2e-3).abs() < 1e-15);
        // a real crossing, and touching collinear segments
        let n = Vector2::new(-t.y, t.x);
        assert_eq!(segment_segment(p0, p1, o + 4e-3 * t - n * 1e-3, o + 4e-3 * t + n * 1e-3), 0.0);
        assert!(segment_segment(p0, p1, p1, p1 + 1e-3 * t) < 1e-15);
    }
}
