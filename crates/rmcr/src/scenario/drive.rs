//! Scenarios driven by real field sources: a sources set (built-in `paper-hcs` or a sources
//! file) makes the robot's field; `coils` steps set the three-axis coil system's currents
//! (for a target centre field, or explicitly), `move` steps translate a magnet or coil.
//! See `docs/scenarios.md` ("Real field sources").
//!
//! Along a step the controls are interpolated linearly — the centre field in magnitude and
//! direction (so a field turn stays a turn, the currents following as I = M⁻¹B with M the
//! coils' centre field per ampere), explicit currents component-wise, a source's position
//! along the straight segment — and the model follows the equilibrium through every
//! increment with the source of each path point. On the ramp of frame 0 the sources are
//! raised from zero with every other load by the controls' load factor.

use super::{Action, Scenario};
use crate::input::bounds::{ANGLE_DEG, COIL_CURRENT_A, FIELD_MT, POSITION_MM};
use crate::input::{self, SourceText};
use crate::magnetics::{FieldSource, Source, SourceSet};
use crate::units::{MM, MT};
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// Position increment of `move` steps when a file gives none, mm.
pub const DEFAULT_RESOLUTION_MM: f64 = 1.0;

/// How the coil system is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoilSetting {
    /// Currents solved for an in-plane centre field: magnitude (T) and direction (rad CCW
    /// from +x).
    Field {
        /// Centre-field magnitude, T.
        magnitude: f64,
        /// Direction, rad.
        angle: f64,
    },
    /// Explicit currents of the x, y and z pairs, A.
    Currents([f64; 3]),
}

/// What a `coils` step asks for (absolute targets; unset parts keep their value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoilTarget {
    /// A centre field: new magnitude (T) and/or direction (rad).
    Field {
        /// Target magnitude, T.
        to_magnitude: Option<f64>,
        /// Target direction, rad.
        to_angle: Option<f64>,
    },
    /// Explicit currents, A.
    Currents([f64; 3]),
}

/// The sources of a scenario, placed, in their initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// The source set (shifted by the scenario's `sources_offset_mm`).
    pub sources: SourceSet,
    /// Initial coil setting (None when the set has no three-axis coil system).
    pub coils: Option<CoilSetting>,
    /// Inverse of the coils' centre field per ampere, A/T.
    per_ampere_inv: Option<Matrix3<f64>>,
}

/// The driven controls at one point of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct DriveState {
    pub coils: Option<CoilSetting>,
    /// Centre of every source, m.
    pub positions: Vec<Vector3<f64>>,
    pub per_ampere_inv: Option<Matrix3<f64>>,
}

impl DriveState {
    fn currents(&self, c: &CoilSetting) -> [f64; 3] {
        match (c, &self.per_ampere_inv) {
            (CoilSetting::Currents(i), _) => *i,
            (CoilSetting::Field { magnitude, angle }, Some(inv)) => {
                let i = inv * Vector3::new(angle.cos(), angle.sin(), 0.0) * *magnitude;
                [i.x, i.y, i.z]
            }
            (CoilSetting::Field { .. }, None) => [0.0; 3],
        }
    }

    pub fn lerp(&self, to: &DriveState, s: f64) -> DriveState {
        let coils = match (&self.coils, &to.coils) {
            (
                Some(CoilSetting::Field { magnitude: m0, angle: a0 }),
                Some(CoilSetting::Field { magnitude: m1, angle: a1 }),
            ) => Some(CoilSetting::Field { magnitude: m0 + (m1 - m0) * s, angle: a0 + (a1 - a0) * s }),
            (Some(a), Some(b)) => {
                let (i0, i1) = (self.currents(a), self.currents(b));
                Some(CoilSetting::Currents(std::array::from_fn(|k| i0[k] + (i1[k] - i0[k]) * s)))
            }
            _ => None,
        };
        DriveState {
            coils,
            positions: self.positions.iter().zip(&to.positions).map(|(a, b)| a + (b - a) * s).collect(),
            per_ampere_inv: self.per_ampere_inv,
        }
    }
}

/// The driven controls of a frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameDrive {
    /// Source set name.
    pub sources: String,
    /// Currents of the x, y, z coil pairs, A (with a coil system).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coil_currents_a: Option<[f64; 3]>,
    /// The coils' field at their centre, mT.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coil_field_mt: Option<[f64; 3]>,
    /// Centre of every movable source (magnets, loops, coils, pairs), mm.
    pub placed: Vec<PlacedSource>,
}

/// A movable source's place in a frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlacedSource {
    /// Source name (`name` key in the sources file, else `sources[N]`).
    pub name: String,
    /// Kind.
    pub kind: &'static str,
    /// Centre, mm.
    pub position_mm: [f64; 3],
}

fn movable(s: &Source) -> bool {
    !matches!(s, Source::System(_) | Source::Uniform(_))
}

impl Drive {
    /// Drives `sources` with the coils initially set to `coils` (None: the currents of the
    /// set as read). Refuses a coil setting beyond a current limit.
    pub fn new(sources: SourceSet, coils: Option<CoilSetting>) -> Result<Drive> {
        let sys = sources.coil_system().ok();
        let per_ampere_inv = match sys {
            Some(s) => Some(s.field_per_ampere().try_inverse().ok_or_else(|| Error::Invalid {
                message: "the coil system's centre field matrix is singular (pairs not independent)".into(),
            })?),
            None => None,
        };
        let coils = match (sys, coils) {
            (None, Some(_)) => return Err(no_coils(&sources.name)),
            (None, None) => None,
            (Some(s), None) => Some(CoilSetting::Currents(s.currents())),
            (Some(_), Some(c)) => Some(c),
        };
        let d = Drive { sources, coils, per_ampere_inv };
        if let Some(c) = &d.coils {
            d.check(c)?;
        }
        Ok(d)
    }

    pub(super) fn initial(&self) -> DriveState {
        DriveState {
            coils: self.coils,
            positions: self.sources.sources.iter().map(|s| s.position().unwrap_or_else(Vector3::zeros)).collect(),
            per_ampere_inv: self.per_ampere_inv,
        }
    }

    /// Whether the whole set is uniform (then any model can take it as a uniform field).
    pub fn is_uniform(&self) -> bool {
        self.sources.is_uniform()
    }

    /// The field of a uniform set, T.
    pub(super) fn uniform_b(&self) -> Vector3<f64> {
        self.sources.field(&Vector3::zeros())
    }

    /// The currents of a coil setting, refusing ([`Error::CurrentLimit`]) any beyond its
    /// pair's limit.
    pub fn check(&self, c: &CoilSetting) -> Result<[f64; 3]> {
        let st = self.initial();
        let i = st.currents(c);
        let mut sys = self.sources.coil_system()?.clone();
        sys.set_currents(i)?;
        Ok(i)
    }

    /// The coil setting after `target`, from `now`.
    pub fn resolve(&self, now: &CoilSetting, target: &CoilTarget) -> CoilSetting {
        match target {
            CoilTarget::Currents(i) => CoilSetting::Currents(*i),
            CoilTarget::Field { to_magnitude, to_angle } => {
                let (m, a) = match now {
                    CoilSetting::Field { magnitude, angle } => (*magnitude, *angle),
                    CoilSetting::Currents(_) => {
                        let b = self.centre_field(now);
                        (Vector2::new(b.x, b.y).norm(), b.y.atan2(b.x))
                    }
                };
                CoilSetting::Field { magnitude: to_magnitude.unwrap_or(m), angle: to_angle.unwrap_or(a) }
            }
        }
    }

    /// The coils' field at their centre for a setting, T.
    pub fn centre_field(&self, c: &CoilSetting) -> Vector3<f64> {
        match self.sources.coil_system() {
            Ok(sys) => sys.field_per_ampere() * Vector3::from(self.initial().currents(c)),
            Err(_) => Vector3::zeros(),
        }
    }

    /// The field source at a driven state.
    pub(super) fn source(&self, st: &DriveState) -> Arc<dyn FieldSource> {
        let mut set = self.sources.clone();
        for (s, p) in set.sources.iter_mut().zip(&st.positions) {
            if movable(s) {
                let _ = s.set_position(*p); // positions come from validated steps
            }
        }
        if let (Some(c), Ok(sys)) = (&st.coils, set.coil_system_mut()) {
            for (pair, i) in sys.pairs.iter_mut().zip(st.currents(c)) {
                pair.current = i;
            }
        }
        Arc::new(set)
    }

    /// Increments needed between two states: the centre field turns by at most
    /// `res_angle` (rad) and changes by at most `res_b` (T), sources move by at most
    /// `res_len` (m) per increment.
    pub(super) fn increments(&self, a: &DriveState, b: &DriveState, res_angle: f64, res_b: f64, res_len: f64) -> f64 {
        let mut n: f64 = 0.0;
        match (&a.coils, &b.coils) {
            (
                Some(CoilSetting::Field { magnitude: m0, angle: a0 }),
                Some(CoilSetting::Field { magnitude: m1, angle: a1 }),
            ) => {
                n = n.max(((a1 - a0).abs() / res_angle).ceil()).max(((m1 - m0).abs() / res_b).ceil());
            }
            (Some(x), Some(y)) => {
                n = n.max(((self.centre_field(y) - self.centre_field(x)).norm() / res_b).ceil());
            }
            _ => {}
        }
        for (p, q) in a.positions.iter().zip(&b.positions) {
            n = n.max(((q - p).norm() / res_len).ceil());
        }
        n
    }

    /// What a frame records of a driven state.
    pub(super) fn frame(&self, st: &DriveState) -> FrameDrive {
        let currents = st.coils.map(|c| st.currents(&c));
        let field = st.coils.map(|c| (self.centre_field(&c) / MT).into());
        let placed = self
            .sources
            .sources
            .iter()
            .zip(&st.positions)
            .zip(&self.sources.labels)
            .filter(|((s, _), _)| movable(s))
            .map(|((s, p), name)| PlacedSource { name: name.clone(), kind: s.kind(), position_mm: (p / MM).into() })
            .collect();
        FrameDrive { sources: self.sources.name.clone(), coil_currents_a: currents, coil_field_mt: field, placed }
    }
}

fn no_coils(set: &str) -> Error {
    Error::Invalid { message: format!("source set '{set}' has no helmholtz-system to set currents of") }
}

/// `[coils]` (initial) or a step's `coils = { ... }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCoils {
    field_mt: Option<Spanned<f64>>,
    angle_deg: Option<Spanned<f64>>,
    to_deg: Option<Spanned<f64>>,
    current_a: Option<Spanned<Vec<f64>>>,
}

/// A step's `move = { source, to_mm }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMove {
    source: Spanned<String>,
    to_mm: Spanned<Vec<f64>>,
}

/// Reads `sources` (+ `sources_offset_mm`, `[coils]`): a built-in set name or a sources
/// file relative to `dir`.
pub(super) fn parse_drive(
    src: &SourceText,
    key: &Spanned<String>,
    offset: Option<&Spanned<Vec<f64>>>,
    coils: Option<&Spanned<RawCoils>>,
    dir: Option<&Path>,
) -> Result<Drive> {
    let mut set = match input::builtin_or_file_in(src, key, "sources", dir, &input::SOURCE_SETS)? {
        None => SourceSet::builtin(key.get_ref())?,
        Some(path) => SourceSet::from_path(&path)?,
    };
    if let Some(o) = offset {
        let d = src.vector::<3>(o, "sources_offset_mm", &POSITION_MM)?;
        let d = Vector3::from(d) * MM;
        for s in &mut set.sources {
            s.translate(&d);
        }
    }
    let setting = match coils {
        None => None,
        Some(c) => {
            if set.coil_system().is_err() {
                return Err(src.error(c.span(), "coils", no_coils(&set.name).to_string()));
            }
            let raw = c.get_ref();
            if let Some(t) = &raw.to_deg {
                return Err(src.error(
                    t.span(),
                    "coils.to_deg",
                    "the initial [coils] takes angle_deg (to_deg is for steps)",
                ));
            }
            Some(setting(src, raw, "coils", c.span(), raw.angle_deg.as_ref())?)
        }
    };
    Drive::new(set, setting).map_err(|e| match coils {
        Some(c) => src.error(c.span(), "coils", e.to_string()),
        None => src.error(key.span(), "sources", e.to_string()),
    })
}

/// A full setting from `field_mt` (+ angle) or `current_a`.
fn setting(
    src: &SourceText,
    raw: &RawCoils,
    key: &str,
    span: std::ops::Range<usize>,
    angle: Option<&Spanned<f64>>,
) -> Result<CoilSetting> {
    match target(src, raw, key, span, angle)? {
        CoilTarget::Currents(i) => Ok(CoilSetting::Currents(i)),
        CoilTarget::Field { to_magnitude, to_angle } => Ok(CoilSetting::Field {
            magnitude: to_magnitude.unwrap_or(0.0),
            angle: to_angle.unwrap_or(std::f64::consts::FRAC_PI_2),
        }),
    }
}

fn target(
    src: &SourceText,
    raw: &RawCoils,
    key: &str,
    span: std::ops::Range<usize>,
    angle: Option<&Spanned<f64>>,
) -> Result<CoilTarget> {
    let angle_key = if key == "coils" { "angle_deg" } else { "to_deg" };
    match (&raw.current_a, &raw.field_mt, angle) {
        (Some(c), None, None) => {
            let i = src.vector::<3>(c, &format!("{key}.current_a"), &COIL_CURRENT_A)?;
            Ok(CoilTarget::Currents(i))
        }
        (Some(c), _, _) => Err(src.error(
            c.span(),
            format!("{key}.current_a"),
            format!("give either current_a = [x, y, z] or field_mt / {angle_key}, not both"),
        )),
        (None, None, None) => Err(src.error(
            span,
            key,
            format!("coils needs field_mt and/or {angle_key} (a centre field), or current_a = [x, y, z]"),
        )),
        (None, m, a) => {
            let to_magnitude = match m {
                Some(m) => Some(src.bounded(m, &format!("{key}.field_mt"), &FIELD_MT)? * MT),
                None => None,
            };
            let to_angle = match a {
                Some(a) => Some(src.bounded(a, &format!("{key}.{angle_key}"), &ANGLE_DEG)?.to_radians()),
                None => None,
            };
            Ok(CoilTarget::Field { to_magnitude, to_angle })
        }
    }
}

/// A step's `coils = { ... }`; `now` is the coil setting before the step (updated), so the
/// current limits are checked against the resolved target, located at the step.
pub(super) fn parse_coil_step(
    src: &SourceText,
    drive: Option<&Drive>,
    now: &mut Option<CoilSetting>,
    raw: &Spanned<RawCoils>,
    prefix: &str,
) -> Result<Action> {
    let key = format!("{prefix}.coils");
    let Some(d) = drive else {
        return Err(src.error(
            raw.span(),
            &key,
            "a coils step needs the scenario's sources = \"paper-hcs\" (or a sources file with a helmholtz-system)",
        ));
    };
    let Some(cur) = now.as_ref() else {
        return Err(src.error(raw.span(), &key, no_coils(&d.sources.name).to_string()));
    };
    let r = raw.get_ref();
    if let Some(a) = &r.angle_deg {
        return Err(src.error(a.span(), format!("{key}.angle_deg"), "a coils step turns the field with to_deg"));
    }
    let t = target(src, r, &key, raw.span(), r.to_deg.as_ref())?;
    let next = d.resolve(cur, &t);
    d.check(&next).map_err(|e| src.error(raw.span(), &key, e.to_string()))?;
    *now = Some(next);
    Ok(Action::Coils { target: t })
}

/// A step's `move = { source = "NAME", to_mm = [x, y, z] }`.
pub(super) fn parse_move(
    src: &SourceText,
    drive: Option<&Drive>,
    raw: &Spanned<RawMove>,
    prefix: &str,
) -> Result<Action> {
    let key = format!("{prefix}.move.source");
    let r = raw.get_ref();
    let Some(d) = drive else {
        return Err(src.error(
            raw.span(),
            format!("{prefix}.move"),
            "a move step needs the scenario's sources = \"FILE\" naming a set with the source to move",
        ));
    };
    let name = r.source.get_ref();
    let movable_names: Vec<&str> =
        d.sources.sources.iter().zip(&d.sources.labels).filter(|(s, _)| movable(s)).map(|(_, l)| l.as_str()).collect();
    let valid = if movable_names.is_empty() { "none".to_string() } else { movable_names.join(", ") };
    let index = d.sources.index_of(name).ok_or_else(|| {
        src.error(
            r.source.span(),
            &key,
            format!("source set '{}' has no source '{name}'; movable sources: {valid}", d.sources.name),
        )
    })?;
    let s = &d.sources.sources[index];
    if !movable(s) {
        return Err(src.error(
            r.source.span(),
            &key,
            format!("source '{name}' is a {} and cannot be moved; movable sources: {valid}", s.kind()),
        ));
    }
    let to = Vector3::from(src.vector::<3>(&r.to_mm, &format!("{prefix}.move.to_mm"), &POSITION_MM)?) * MM;
    Ok(Action::Move { source: name.clone(), index, to })
}

/// Message for a model that cannot take the scenario's sources.
pub(super) fn pcc_refuses(set: &str) -> String {
    format!("the pcc model takes uniform fields only, and source set '{set}' is not uniform; use model = \"rod\"")
}

/// Control name, from, to, unit and increment count of a `coils` step; sets `to`'s coils.
pub(super) fn coil_step(
    scenario: &Scenario,
    cur: Option<&DriveState>,
    to: Option<&mut DriveState>,
    target: &CoilTarget,
) -> Result<(String, f64, f64, &'static str, f64)> {
    let d = scenario.drive.as_ref();
    let (Some(d), Some(now), Some(ds)) = (d, cur.and_then(|s| s.coils), to) else {
        return Err(Error::Invalid { message: "a coils step needs sources with a coil system".into() });
    };
    let next = d.resolve(&now, target);
    d.check(&next)?;
    ds.coils = Some(next);
    let n = d.increments(cur.unwrap_or(ds), ds, scenario.resolution, scenario.resolution_magnitude, 1.0);
    let polar = |c: &CoilSetting| {
        let b = d.centre_field(c);
        (Vector2::new(b.x, b.y).norm(), b.y.atan2(b.x))
    };
    let ((m0, a0), (m1, a1)) = match (now, next) {
        (CoilSetting::Field { magnitude: m0, angle: a0 }, CoilSetting::Field { magnitude: m1, angle: a1 }) => {
            ((m0, a0), (m1, a1))
        }
        _ => (polar(&now), polar(&next)),
    };
    Ok(match target {
        CoilTarget::Field { to_angle: Some(_), .. } => {
            ("coil field direction".into(), a0.to_degrees(), a1.to_degrees(), "deg", n)
        }
        CoilTarget::Field { .. } => ("coil field magnitude".into(), m0 / MT, m1 / MT, "mT", n),
        CoilTarget::Currents(_) => ("coil currents".into(), 0.0, 100.0, "%", n),
    })
}
