//! Contact in 3D (docs/rod3d.md, "Contact"): module capsules, rod-element capsules and the
//! obstacles, kept apart by the IPC barrier of the planar model,
//! b(g) = −κ (g − ĝ)² ln(g/ĝ) for 0 < g < ĝ.
//!
//! A capsule pair adds the barrier of its four point–segment primitives (an end point of one
//! axis against the other axis — the planar rule, so in-plane answers are the planar
//! model's), plus, when the axes are closest at interior points of both (possible only out of
//! the plane), the correction b(g_ll) − b(g_min) with g_ll the line–line gap and g_min the
//! smallest primitive gap. The correction vanishes where the interior case begins (there
//! g_ll = g_min), so the energy stays continuous, and it is infinite at g_ll = 0, so crossing
//! skew capsules are kept apart. Obstacles: a plane (end points of every capsule axis), a
//! sphere (exact point–segment distance of its centre), a vessel (a tube of radius R around
//! a polyline; points every ≤ 0.25 mm along every capsule axis must stay within R − r of
//! the centreline).

use super::Rod3dModel;
use super::chain_rule::Scratch;
use super::geometry::{self, const3, interior_case, line_line_jet, point_segment_jet, var3};
use super::layout::{Frames, Kind, Layout};
use crate::models::rod::contact::Barrier;
use crate::models::rod::jet::Jet;
use crate::{Error, Result};
use nalgebra::Vector3;

/// The capsule around the axis from `offset0` to `offset1` along `element`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    pub element: usize,
    pub offset0: f64,
    pub offset1: f64,
    pub radius: f64,
}

impl Body {
    pub fn ends(&self, layout: &Layout, f: &Frames) -> (Vector3<f64>, Vector3<f64>) {
        (layout.point(f, self.element, self.offset0), layout.point(f, self.element, self.offset1))
    }
}

/// A pair of capsules that may touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pair {
    pub a: Body,
    pub b: Body,
    /// Module indices when both are modules (attach/detach events).
    pub modules: Option<(usize, usize)>,
}

/// A fixed obstacle the robot must not enter (frictionless).
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// The half-space behind a plane through `point` (m) with unit `normal` pointing to
    /// the free side.
    Plane {
        /// Name in reports.
        name: String,
        /// A point of the plane, m.
        point: Vector3<f64>,
        /// Unit normal toward the robot's side.
        normal: Vector3<f64>,
    },
    /// A solid ball.
    Sphere {
        /// Name in reports.
        name: String,
        /// Centre, m.
        centre: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A vessel: the robot lives inside the tube of `radius` (m) around the polyline
    /// `centreline` (m).
    Vessel {
        /// Name in reports.
        name: String,
        /// Centreline points, m (at least two).
        centreline: Vec<Vector3<f64>>,
        /// Lumen radius, m.
        radius: f64,
    },
}

impl Obstacle {
    /// The obstacle's name.
    pub fn name(&self) -> &str {
        match self {
            Obstacle::Plane { name, .. } | Obstacle::Sphere { name, .. } | Obstacle::Vessel { name, .. } => name,
        }
    }

    /// Checks sizes and directions, normalising a plane's normal.
    pub(crate) fn validated(mut self) -> Result<Self> {
        let name = self.name().to_string();
        let bad = |what: &str, v: f64, expected: &str| {
            Error::out_of_range(format!("{what} of obstacle '{name}'"), v, expected.to_string())
        };
        match &mut self {
            Obstacle::Plane { normal, point, .. } => {
                let n = normal.norm();
                if !(n.is_finite() && n > 0.0 && point.iter().all(|x| x.is_finite())) {
                    return Err(bad("normal length", n, "a finite non-zero normal and a finite point"));
                }
                *normal /= n;
            }
            Obstacle::Sphere { radius, centre, .. } => {
                if !(radius.is_finite() && *radius > 0.0 && centre.iter().all(|x| x.is_finite())) {
                    return Err(bad("radius (m)", *radius, "> 0 with a finite centre"));
                }
            }
            Obstacle::Vessel { centreline, radius, .. } => {
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(bad("radius (m)", *radius, "> 0"));
                }
                if centreline.len() < 2 || !centreline.iter().flatten().all(|x| x.is_finite()) {
                    return Err(bad("centreline points", centreline.len() as f64, "at least two finite points"));
                }
            }
        }
        Ok(self)
    }
}

/// Spacing of the sample points along capsule axes for vessel walls, m: the wall of a
/// centreline bent at radius ρ is missed between samples by at most h²/(8ρ) (0.8 µm at
/// ρ = 10 mm).
const VESSEL_SAMPLE: f64 = 0.25e-3;

/// The capsule of element `k`: modules from r to l − r (their end caps complete the body),
/// flexible elements over their whole length.
pub(crate) fn body_of(layout: &Layout, k: usize) -> Body {
    let e = &layout.elements[k];
    match e.kind {
        Kind::Module { module } => {
            let r = layout.modules[module].radius;
            Body { element: k, offset0: r, offset1: e.length - r, radius: r }
        }
        Kind::Flexible { radius, .. } => Body { element: k, offset0: 0.0, offset1: e.length, radius },
    }
}

/// Every capsule pair that may touch: module pairs with a flexible element between them,
/// module–element and (with `self_contact`) element–element pairs at least 2(r_a + r_b)
/// apart along the rod (closer ones meet by construction at a joint or end cap).
pub(crate) fn pairs(layout: &Layout, self_contact: bool) -> Vec<Pair> {
    let mut out = Vec::new();
    let n = layout.elements.len();
    for i in 0..n {
        for j in i + 1..n {
            let (ei, ej) = (&layout.elements[i], &layout.elements[j]);
            let (bi, bj) = (body_of(layout, i), body_of(layout, j));
            let modules = match (ei.kind, ej.kind) {
                (Kind::Module { module: a }, Kind::Module { module: b }) => Some((a, b)),
                _ => None,
            };
            let include = match (ei.kind, ej.kind) {
                (Kind::Module { .. }, Kind::Module { .. }) => {
                    layout.elements[i + 1..j].iter().any(|e| matches!(e.kind, Kind::Flexible { .. }))
                }
                (Kind::Flexible { .. }, Kind::Flexible { .. }) if !self_contact => false,
                _ => ej.s_start - (ei.s_start + ei.length) >= 2.0 * (bi.radius + bj.radius) - 1e-12,
            };
            if include {
                out.push(Pair { a: bi, b: bj, modules });
            }
        }
    }
    out
}

/// Sample points (element, offset, radius) of every capsule axis for the obstacles.
pub(crate) fn samples(layout: &Layout, spacing: f64) -> Vec<(usize, f64, f64)> {
    let mut out = Vec::new();
    for k in 0..layout.elements.len() {
        let b = body_of(layout, k);
        let n = (((b.offset1 - b.offset0) / spacing).ceil() as usize).max(1);
        for s in 0..=n {
            out.push((k, b.offset0 + (b.offset1 - b.offset0) * s as f64 / n as f64, b.radius));
        }
    }
    out
}

/// Per obstacle, the sample points it is checked at.
pub(crate) fn obstacle_samples(layout: &Layout, obstacle: &Obstacle) -> Vec<(usize, f64, f64)> {
    match obstacle {
        Obstacle::Vessel { .. } => samples(layout, VESSEL_SAMPLE),
        _ => samples(layout, f64::INFINITY),
    }
}

impl Rod3dModel {
    pub(crate) fn has_contact(&self) -> bool {
        !self.pairs.is_empty() || !self.obstacles.is_empty()
    }

    /// Surface gap of capsule pair `p`, m.
    pub(crate) fn pair_gap(&self, p: &Pair, f: &Frames) -> f64 {
        let (a0, a1) = p.a.ends(&self.layout, f);
        let (b0, b1) = p.b.ends(&self.layout, f);
        geometry::segment_segment(&a0, &a1, &b0, &b1) - p.a.radius - p.b.radius
    }

    /// Gaps (m) of obstacle `o` at its sample points (sphere: per capsule), with the point
    /// or segment they belong to, by calling `visit(gap, element, offset0, offset1)`.
    fn obstacle_gaps(&self, o: usize, f: &Frames, mut visit: impl FnMut(f64, usize, f64, f64, f64)) {
        let layout = &self.layout;
        match &self.obstacles[o].0 {
            Obstacle::Plane { point, normal, .. } => {
                for &(k, a, r) in &self.obstacles[o].1 {
                    visit(normal.dot(&(layout.point(f, k, a) - point)) - r, k, a, a, r);
                }
            }
            Obstacle::Sphere { centre, radius, .. } => {
                for k in 0..layout.elements.len() {
                    let b = body_of(layout, k);
                    let (p0, p1) = b.ends(layout, f);
                    visit(
                        geometry::point_segment(centre, &p0, &p1) - radius - b.radius,
                        k,
                        b.offset0,
                        b.offset1,
                        b.radius,
                    );
                }
            }
            Obstacle::Vessel { centreline, radius, .. } => {
                for &(k, a, r) in &self.obstacles[o].1 {
                    let p = layout.point(f, k, a);
                    let d = centreline
                        .windows(2)
                        .map(|w| geometry::point_segment(&p, &w[0], &w[1]))
                        .fold(f64::INFINITY, f64::min);
                    visit(radius - r - d, k, a, a, r);
                }
            }
        }
    }

    /// Smallest surface gap over every capsule pair and obstacle, m; `None` when something
    /// interpenetrates.
    pub(crate) fn min_gap(&self, f: &Frames) -> Option<f64> {
        let mut min = f64::INFINITY;
        for p in &self.pairs {
            let (a0, a1) = p.a.ends(&self.layout, f);
            let (b0, b1) = p.b.ends(&self.layout, f);
            let radii = p.a.radius + p.b.radius;
            let half = 0.5 * ((p.a.offset1 - p.a.offset0) + (p.b.offset1 - p.b.offset0));
            if (0.5 * (a0 + a1 - b0 - b1)).norm() - half - radii >= min {
                continue;
            }
            let g = geometry::segment_segment(&a0, &a1, &b0, &b1) - radii;
            if !(g > 0.0) {
                return None;
            }
            min = min.min(g);
        }
        let mut ok = true;
        for o in 0..self.obstacles.len() {
            self.obstacle_gaps(o, f, |g, _, _, _, _| {
                ok &= g > 0.0;
                min = min.min(g);
            });
        }
        ok.then_some(min)
    }

    /// Normal force (N) of a capsule pair: Σ −b′ over its active primitives.
    pub(crate) fn pair_force(&self, p: &Pair, f: &Frames) -> f64 {
        let (a0, a1) = p.a.ends(&self.layout, f);
        let (b0, b1) = p.b.ends(&self.layout, f);
        let radii = p.a.radius + p.b.radius;
        let reach = self.barrier.reach;
        let mut force = 0.0;
        let mut g_min = f64::INFINITY;
        for (q, s0, s1) in [(a0, b0, b1), (a1, b0, b1), (b0, a0, a1), (b1, a0, a1)] {
            let g = geometry::point_segment(&q, &s0, &s1) - radii;
            g_min = g_min.min(g);
            if g > 0.0 && g < reach {
                force -= self.barrier.eval(g).1;
            }
        }
        if interior_case(&a0, &a1, &b0, &b1) {
            let g = geometry::segment_segment(&a0, &a1, &b0, &b1) - radii;
            if g > 0.0 && g < reach {
                force -= self.barrier.eval(g).1;
                if g_min < reach {
                    force += self.barrier.eval(g_min).1;
                }
            }
        }
        force
    }

    /// Normal force (N) on obstacle `o`.
    pub(crate) fn obstacle_force(&self, o: usize, f: &Frames) -> (f64, f64) {
        let (mut force, mut gap) = (0.0, f64::INFINITY);
        self.obstacle_gaps(o, f, |g, _, _, _, _| {
            gap = gap.min(g);
            if g > 0.0 && g < self.barrier.reach {
                force -= self.barrier.eval(g).1;
            }
        });
        (force, gap)
    }

    /// The barrier energy of every pair and obstacle, with derivatives into `ws`.
    pub(crate) fn contact_energy(&self, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let reach = self.barrier.reach;
        let mut e = 0.0;
        for p in &self.pairs {
            let (a0, a1) = p.a.ends(layout, &ws.frames);
            let (b0, b1) = p.b.ends(layout, &ws.frames);
            let radii = p.a.radius + p.b.radius;
            let cheap = (0.5 * (a0 + a1 - b0 - b1)).norm() - 0.5 * ((a1 - a0).norm() + (b1 - b0).norm());
            if cheap - radii > reach {
                continue;
            }
            let pts = [
                (a0, p.a.element, p.a.offset0),
                (a1, p.a.element, p.a.offset1),
                (b0, p.b.element, p.b.offset0),
                (b1, p.b.element, p.b.offset1),
            ];
            let locals: Vec<(usize, f64)> = pts.iter().map(|&(_, k, a)| (k, a)).collect();
            let vars: [[Jet<12>; 3]; 4] = std::array::from_fn(|i| var3(&pts[i].0, 3 * i));
            // (point, segment start, segment end) as indices into `pts`
            let prims = [(0, 2, 3), (1, 2, 3), (2, 0, 1), (3, 0, 1)];
            let gaps = prims.map(|(q, s0, s1)| geometry::point_segment(&pts[q].0, &pts[s0].0, &pts[s1].0) - radii);
            let prim_jet = |i: usize| {
                let (q, s0, s1) = prims[i];
                point_segment_jet(&vars[q], &vars[s0], &vars[s1]) + (-radii)
            };
            for (i, &g) in gaps.iter().enumerate() {
                if !(g > 0.0 && g < reach) {
                    continue;
                }
                let (b, b1, b2) = self.barrier.eval(g);
                e += b;
                if derivatives {
                    ws.add_jet(layout, &locals, &[], &prim_jet(i).chain(b, b1, b2));
                }
            }
            if interior_case(&a0, &a1, &b0, &b1) {
                let g = geometry::segment_segment(&a0, &a1, &b0, &b1) - radii;
                if g < reach {
                    let i_min = (0..4).min_by(|&x, &y| gaps[x].total_cmp(&gaps[y])).unwrap_or(0);
                    let g_min = gaps[i_min];
                    let (b, b1, b2) = self.barrier.eval(g);
                    let (bm, bm1, bm2) = if g_min < reach { self.barrier.eval(g_min) } else { (0.0, 0.0, 0.0) };
                    e += b - bm;
                    if derivatives {
                        let mut corr = line_line_jet(&vars[0], &vars[1], &vars[2], &vars[3]) + (-radii);
                        corr = corr.chain(b, b1, b2);
                        if g_min < reach {
                            corr = corr - prim_jet(i_min).chain(bm, bm1, bm2);
                        }
                        ws.add_jet(layout, &locals, &[], &corr);
                    }
                }
            }
        }
        for o in 0..self.obstacles.len() {
            e += self.obstacle_energy(o, ws, derivatives);
        }
        e
    }

    fn obstacle_energy(&self, o: usize, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let reach = self.barrier.reach;
        let mut active = Vec::new();
        self.obstacle_gaps(o, &ws.frames, |g, k, a0, a1, r| {
            if g > 0.0 && g < reach {
                active.push((g, k, a0, a1, r));
            }
        });
        let mut e = 0.0;
        for (g, k, a0, a1, r) in active {
            let (b, b1, b2) = self.barrier.eval(g);
            e += b;
            if !derivatives {
                continue;
            }
            match &self.obstacles[o].0 {
                Obstacle::Plane { point, normal, .. } => {
                    let p = var3::<3>(&layout.point(&ws.frames, k, a0), 0);
                    let gj = p[0] * normal.x + p[1] * normal.y + p[2] * normal.z + (-normal.dot(point) - r);
                    ws.add_jet(layout, &[(k, a0)], &[], &gj.chain(b, b1, b2));
                }
                Obstacle::Sphere { centre, radius, .. } => {
                    let (p0, p1) = (layout.point(&ws.frames, k, a0), layout.point(&ws.frames, k, a1));
                    let d = point_segment_jet(&const3::<6>(centre), &var3(&p0, 0), &var3(&p1, 3));
                    let gj = d + (-radius - r);
                    ws.add_jet(layout, &[(k, a0), (k, a1)], &[], &gj.chain(b, b1, b2));
                }
                Obstacle::Vessel { centreline, radius, .. } => {
                    let p = layout.point(&ws.frames, k, a0);
                    let w = centreline
                        .windows(2)
                        .min_by(|x, y| {
                            geometry::point_segment(&p, &x[0], &x[1])
                                .total_cmp(&geometry::point_segment(&p, &y[0], &y[1]))
                        })
                        .expect("a validated vessel has a segment");
                    let d = point_segment_jet(&var3::<3>(&p, 0), &const3(&w[0]), &const3(&w[1]));
                    let gj = -d + (radius - r);
                    ws.add_jet(layout, &[(k, a0)], &[], &gj.chain(b, b1, b2));
                }
            }
        }
        e
    }
}

/// The barrier (re-exported for the model).
pub(crate) fn barrier(reach: f64, stiffness: f64) -> Barrier {
    Barrier { reach, stiffness }
}
