//! The `[[obstacles]]` of a scenario file: fixed, frictionless planes, spheres and vessels
//! the `rod3d` model keeps the robot out of (docs/scenarios.md, "Obstacles"). Every number
//! is checked against its bound and every error names the obstacle and its key.

use crate::Result;
use crate::input::SourceText;
use crate::input::bounds::{Bound, POSITION_MM};
use crate::models::rod3d::Obstacle;
use crate::units::MM;
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::HashMap;
use toml::Spanned;

/// Most obstacles a scenario may hold.
pub const MAX_OBSTACLES: usize = 1000;
/// Most centreline points of one vessel.
pub const MAX_VESSEL_POINTS: usize = 10_000;
/// Radius of a sphere or a vessel's lumen, mm.
pub const OBSTACLE_RADIUS_MM: Bound = Bound::above(0.0, 1e5, "mm");

/// `[[obstacles]]` as written: a name and exactly one shape.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObstacle {
    name: Spanned<String>,
    plane: Option<Spanned<RawPlane>>,
    sphere: Option<Spanned<RawSphere>>,
    vessel: Option<Spanned<RawVessel>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlane {
    point_mm: Spanned<Vec<f64>>,
    normal: Spanned<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    center_mm: Spanned<Vec<f64>>,
    radius_mm: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVessel {
    centerline_mm: Spanned<Vec<Spanned<Vec<f64>>>>,
    radius_mm: Spanned<f64>,
}

/// Reads every obstacle, in order (names unique).
pub(super) fn parse_obstacles(src: &SourceText, raw: &[RawObstacle]) -> Result<Vec<Obstacle>> {
    src.at_most("obstacles", raw.len(), MAX_OBSTACLES, "obstacles")?;
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::with_capacity(raw.len());
    for (i, o) in raw.iter().enumerate() {
        let prefix = format!("obstacles[{}]", i + 1);
        let name = o.name.get_ref().clone();
        if name.trim().is_empty() {
            return Err(src.error(o.name.span(), format!("{prefix}.name"), "obstacle name is empty"));
        }
        if let Some(first) = seen.insert(name.clone(), src.line_of(o.name.span().start)) {
            return Err(src.error(
                o.name.span(),
                format!("{prefix}.name"),
                format!("obstacle name '{name}' is already used on line {first}; obstacle names must be unique"),
            ));
        }
        let prefix = format!("{prefix} ('{name}')");
        out.push(obstacle(src, o, name, &prefix)?);
    }
    Ok(out)
}

fn obstacle(src: &SourceText, o: &RawObstacle, name: String, prefix: &str) -> Result<Obstacle> {
    let given: Vec<(&str, std::ops::Range<usize>)> = [
        o.plane.as_ref().map(|p| ("plane", p.span())),
        o.sphere.as_ref().map(|s| ("sphere", s.span())),
        o.vessel.as_ref().map(|v| ("vessel", v.span())),
    ]
    .into_iter()
    .flatten()
    .collect();
    match given.as_slice() {
        [] => {
            return Err(src.error(
                o.name.span(),
                prefix,
                "an obstacle needs one shape: plane = { point_mm, normal }, sphere = { center_mm, radius_mm } or \
                 vessel = { centerline_mm, radius_mm }",
            ));
        }
        [_] => {}
        [_, (k, span), ..] => {
            return Err(src.error(
                span.clone(),
                format!("{prefix}.{k}"),
                "an obstacle has one shape (plane, sphere or vessel); write each shape as its own [[obstacles]] table",
            ));
        }
    }
    let point = |v: &Spanned<Vec<f64>>, key: &str| -> Result<Vector3<f64>> {
        Ok(Vector3::from(src.vector::<3>(v, &format!("{prefix}.{key}"), &POSITION_MM)?) * MM)
    };
    if let Some(p) = &o.plane {
        let p = p.get_ref();
        let key = format!("{prefix}.plane.normal");
        let n = Vector3::from(src.vector::<3>(&p.normal, &key, &Bound::symmetric(1e5, ""))?);
        if !(n.norm() > 1e-12) {
            return Err(src.error(p.normal.span(), key, "the normal is zero; give the direction of the free side"));
        }
        return Ok(Obstacle::Plane { name, point: point(&p.point_mm, "plane.point_mm")?, normal: n.normalize() });
    }
    if let Some(s) = &o.sphere {
        let s = s.get_ref();
        let radius = src.bounded(&s.radius_mm, &format!("{prefix}.sphere.radius_mm"), &OBSTACLE_RADIUS_MM)? * MM;
        return Ok(Obstacle::Sphere { name, centre: point(&s.center_mm, "sphere.center_mm")?, radius });
    }
    let v = o.vessel.as_ref().map(|v| v.get_ref()).expect("one shape is given");
    let key = format!("{prefix}.vessel.centerline_mm");
    let pts = v.centerline_mm.get_ref();
    if pts.len() < 2 {
        return Err(src.error(
            v.centerline_mm.span(),
            key,
            format!("a vessel's centreline needs at least two points [x, y, z] (mm), got {}", pts.len()),
        ));
    }
    if pts.len() > MAX_VESSEL_POINTS {
        return Err(src.error(
            v.centerline_mm.span(),
            key,
            format!("a vessel's centreline has {} points; at most {MAX_VESSEL_POINTS} are allowed", pts.len()),
        ));
    }
    let mut centreline: Vec<Vector3<f64>> = Vec::with_capacity(pts.len());
    for (k, p) in pts.iter().enumerate() {
        let x = point(p, &format!("vessel.centerline_mm[{}]", k + 1))?;
        if let Some(prev) = centreline.last()
            && (x - prev).norm() < 1e-9
        {
            return Err(src.error(
                p.span(),
                format!("{key}[{}]", k + 1),
                format!("point {} repeats point {k}; consecutive centreline points must differ", k + 1),
            ));
        }
        centreline.push(x);
    }
    let radius = src.bounded(&v.radius_mm, &format!("{prefix}.vessel.radius_mm"), &OBSTACLE_RADIUS_MM)? * MM;
    Ok(Obstacle::Vessel { name, centreline, radius })
}
