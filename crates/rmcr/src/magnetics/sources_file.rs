//! Reading sources files (TOML). Every error names the file, the line and the key and
//! says what would be valid; unknown keys, and keys of another kind, are errors.
//!
//! ```toml
//! name = "bench"
//! [[sources]]
//! name = "big-coil"       # optional; scenarios move a source by name (default: "sources[N]")
//! kind = "coil"            # loop | coil | helmholtz | helmholtz-system | cylinder | dipole | uniform
//! radius_mm = 40.0
//! turns = 100
//! current_a = 1.0
//! position_mm = [0.0, 0.0, 0.0]
//! axis = [0.0, 0.0, 1.0]
//! ```

use super::sources::{Source, SourceSet};
use super::{CurrentLoop, CylinderMagnet, Dipole, FieldSource, Frame, HelmholtzPair, HelmholtzSystem, UniformField};
use crate::error::Readable;
use crate::input::SourceText;
use crate::input::bounds::{
    Bound, COIL_CURRENT_A, COIL_RADIUS_MM, DIAMETER_MM, FIELD_MT, MAGNET_HEIGHT_MM, MAX_CURRENT_A, MAX_SOURCES,
    POLARIZATION_T, POSITION_MM, SOURCE_MOMENT_A_M2, TURNS,
};
use crate::units::{MM, MT, MU0};
use crate::{Error, Result};
use nalgebra::Vector3;
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Option<Spanned<String>>,
    #[serde(default)]
    sources: Vec<RawSource>,
}

/// A number or a list of numbers (the kind decides which one a key needs).
#[derive(Deserialize)]
#[serde(untagged)]
enum Num {
    One(f64),
    Many(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSource {
    kind: Spanned<String>,
    name: Option<Spanned<String>>,
    radius_mm: Option<Spanned<Num>>,
    turns: Option<Spanned<Num>>,
    current_a: Option<Spanned<Num>>,
    max_current_a: Option<Spanned<Num>>,
    field_mt: Option<Spanned<Num>>,
    position_mm: Option<Spanned<Num>>,
    axis: Option<Spanned<Num>>,
    diameter_mm: Option<Spanned<Num>>,
    inner_diameter_mm: Option<Spanned<Num>>,
    height_mm: Option<Spanned<Num>>,
    polarization_t: Option<Spanned<Num>>,
    moment_a_m2: Option<Spanned<Num>>,
    b_mt: Option<Spanned<Num>>,
}

const KINDS: &str = "\"loop\", \"coil\", \"helmholtz\", \"helmholtz-system\", \"cylinder\", \"dipole\", \"uniform\"";

impl RawSource {
    fn keys(&self) -> [(&'static str, Option<Range<usize>>); 13] {
        let sp = |o: &Option<Spanned<Num>>| o.as_ref().map(|s| s.span());
        [
            ("radius_mm", sp(&self.radius_mm)),
            ("turns", sp(&self.turns)),
            ("current_a", sp(&self.current_a)),
            ("max_current_a", sp(&self.max_current_a)),
            ("field_mt", sp(&self.field_mt)),
            ("position_mm", sp(&self.position_mm)),
            ("axis", sp(&self.axis)),
            ("diameter_mm", sp(&self.diameter_mm)),
            ("inner_diameter_mm", sp(&self.inner_diameter_mm)),
            ("height_mm", sp(&self.height_mm)),
            ("polarization_t", sp(&self.polarization_t)),
            ("moment_a_m2", sp(&self.moment_a_m2)),
            ("b_mt", sp(&self.b_mt)),
        ]
    }
}

/// Keys each kind accepts (besides `kind`).
fn allowed(kind: &str) -> Option<&'static [&'static str]> {
    Some(match kind {
        "loop" | "coil" | "helmholtz" => &["radius_mm", "turns", "current_a", "position_mm", "axis"],
        "helmholtz-system" => &["radius_mm", "turns", "current_a", "max_current_a", "field_mt", "position_mm"],
        "cylinder" => &["diameter_mm", "inner_diameter_mm", "height_mm", "polarization_t", "position_mm", "axis"],
        "dipole" => &["moment_a_m2", "position_mm"],
        "uniform" => &["b_mt"],
        _ => return None,
    })
}

struct Ctx<'a> {
    src: SourceText<'a>,
    prefix: String,
    kind: &'a Spanned<String>,
}

impl Ctx<'_> {
    fn key(&self, k: &str) -> String {
        format!("{}.{k}", self.prefix)
    }

    fn need<'b>(&self, v: &'b Option<Spanned<Num>>, k: &str, what: &str) -> Result<&'b Spanned<Num>> {
        v.as_ref().ok_or_else(|| {
            self.src.error(
                self.kind.span(),
                self.key(k),
                format!("a {} source needs {k} ({what})", self.kind.get_ref()),
            )
        })
    }

    fn scalar(&self, v: &Spanned<Num>, k: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64> {
        match v.get_ref() {
            Num::One(x) if x.is_finite() && ok(*x) => Ok(*x),
            Num::One(x) => Err(self.src.error(
                v.span(),
                self.key(k),
                format!("{} is out of range: expected {expected}", Readable(*x)),
            )),
            Num::Many(_) => {
                Err(self.src.error(v.span(), self.key(k), format!("expected one number ({expected}), got a list")))
            }
        }
    }

    fn triple(&self, v: &Spanned<Num>, k: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<[f64; 3]> {
        match v.get_ref() {
            Num::Many(xs) if xs.len() == 3 => {
                for x in xs {
                    if !(x.is_finite() && ok(*x)) {
                        return Err(self.src.error(
                            v.span(),
                            self.key(k),
                            format!("{} is out of range: expected {expected}", Readable(*x)),
                        ));
                    }
                }
                Ok([xs[0], xs[1], xs[2]])
            }
            Num::Many(xs) => Err(self.src.error(
                v.span(),
                self.key(k),
                format!("expected three numbers [x, y, z] ({expected}), got {} value(s)", xs.len()),
            )),
            Num::One(_) => Err(self.src.error(
                v.span(),
                self.key(k),
                format!("expected three numbers [x, y, z] ({expected}), got one"),
            )),
        }
    }

    /// One number inside `bound`.
    fn scalar_in(&self, v: &Spanned<Num>, k: &str, bound: &Bound) -> Result<f64> {
        self.scalar(v, k, |x| bound.contains(x), &bound.describe(&crate::input::what_of(k)))
    }

    /// A vector whose length (norm) is inside `bound`, scaled by `scale`.
    fn vec3_in(&self, v: &Spanned<Num>, k: &str, bound: &Bound, scale: f64) -> Result<Vector3<f64>> {
        let xs = Vector3::from(self.triple(v, k, |_| true, "finite numbers")?);
        let n = xs.norm();
        if !bound.contains(n) {
            return Err(self.src.error(
                v.span(),
                self.key(k),
                format!("its length is {}: expected {}", Readable(n), bound.describe(&format!("|{k}|"))),
            ));
        }
        Ok(xs * scale)
    }

    fn position(&self, v: &Option<Spanned<Num>>) -> Result<Vector3<f64>> {
        let bound = |x: f64| POSITION_MM.contains(x);
        let expected = POSITION_MM.describe("coordinate");
        v.as_ref()
            .map(|v| self.triple(v, "position_mm", bound, &expected).map(|p| Vector3::from(p) * MM))
            .unwrap_or(Ok(Vector3::zeros()))
    }

    fn axis(&self, v: &Option<Spanned<Num>>) -> Result<Vector3<f64>> {
        match v {
            None => Ok(Vector3::z()),
            Some(v) => {
                let a = Vector3::from(self.triple(v, "axis", |_| true, "finite numbers")?);
                // Scaled first, so that neither [1e300, 1e300, 0] nor [1e-200, 0, 0] over- or
                // underflows on the way to a unit vector.
                let big = a.amax();
                if big == 0.0 {
                    return Err(self.src.error(v.span(), self.key("axis"), "the axis must be a non-zero vector"));
                }
                Ok((a / big).normalize())
            }
        }
    }

    fn turns(&self, v: &Spanned<Num>) -> Result<u32> {
        let ok = |x: f64| TURNS.contains(x) && x.fract() == 0.0;
        self.scalar(v, "turns", ok, &format!("a whole number of turns, {}", TURNS.describe("turns"))).map(|x| x as u32)
    }

    /// The current `i` (A) of `turns` turns of radius `r` (m) whose field at the centre is
    /// `per_ampere · turns · i / r`, refused beyond the models' field limit.
    fn centre_field(&self, c: &Spanned<Num>, i: f64, turns: u32, r: f64, per_ampere: f64) -> Result<()> {
        let b = per_ampere * turns as f64 * i.abs() / r;
        if b * 1e3 > FIELD_MT.max {
            let max = FIELD_MT.max * 1e-3 * r / (per_ampere * turns as f64);
            return Err(self.src.error(
                c.span(),
                self.key("current_a"),
                format!(
                    "{} A in {turns} turn(s) of radius {} mm makes {} T at the centre, beyond the {} T limit: at most {} A",
                    Readable(i),
                    Readable(r / MM),
                    Readable::sig(b, 4),
                    Readable(FIELD_MT.max * 1e-3),
                    Readable::sig(max, 4)
                ),
            ));
        }
        Ok(())
    }

    /// A library error from a constructor, placed at `span` and `k`.
    fn locate(&self, span: Range<usize>, k: &str, e: Error) -> Error {
        self.src.error(span, self.key(k), e.to_string())
    }
}

/// Parses a sources file from TOML text; `file` names the source in errors.
pub fn from_toml_str(text: &str, file: &str) -> Result<SourceSet> {
    let src = SourceText::new(text, file);
    let raw: RawFile = src.parse()?;
    let name = raw.name.map(|n| n.into_inner()).unwrap_or_else(|| crate::input::stem_or(file, "sources"));
    src.at_most("sources", raw.sources.len(), MAX_SOURCES, "sources")?;
    if raw.sources.is_empty() {
        return Err(
            src.error_no_line("sources", format!("no sources; add at least one [[sources]] table with kind = {KINDS}"))
        );
    }
    let mut sources = Vec::with_capacity(raw.sources.len());
    let mut labels: Vec<String> = Vec::with_capacity(raw.sources.len());
    for (i, r) in raw.sources.iter().enumerate() {
        let cx = Ctx { src, prefix: format!("sources[{}]", i + 1), kind: &r.kind };
        let kind = r.kind.get_ref().as_str();
        let Some(keys) = allowed(kind) else {
            return Err(src.error(
                r.kind.span(),
                cx.key("kind"),
                format!("unknown source kind '{kind}'; valid: {KINDS}"),
            ));
        };
        for (k, span) in r.keys() {
            if let Some(span) = span
                && !keys.contains(&k)
            {
                return Err(src.error(
                    span,
                    cx.key(k),
                    format!("'{k}' is not a key of a {kind} source; its keys: {}", keys.join(", ")),
                ));
            }
        }
        sources.push(source(&cx, r, kind)?);
        let label = match &r.name {
            None => cx.prefix.clone(),
            Some(n) => {
                let label = n.get_ref().trim().to_string();
                if label.is_empty() || labels.contains(&label) {
                    return Err(src.error(
                        n.span(),
                        cx.key("name"),
                        format!("source name '{label}' is empty or already used; names must be unique"),
                    ));
                }
                label
            }
        };
        labels.push(label);
    }
    Ok(SourceSet { name, sources, labels })
}

fn source(cx: &Ctx, r: &RawSource, kind: &str) -> Result<Source> {
    const POS: &str = "a number > 0";
    Ok(match kind {
        "loop" | "coil" | "helmholtz" => {
            let radius = cx.scalar_in(cx.need(&r.radius_mm, "radius_mm", POS)?, "radius_mm", &COIL_RADIUS_MM)? * MM;
            let turns = match (&r.turns, kind) {
                (None, "loop") => 1,
                (None, _) => cx.turns(cx.need(&r.turns, "turns", "a whole number ≥ 1")?)?,
                (Some(t), "loop") => {
                    let n = cx.turns(t)?;
                    if n != 1 {
                        return Err(cx.src.error(
                            t.span(),
                            cx.key("turns"),
                            "a loop has one turn; use kind = \"coil\" for N turns",
                        ));
                    }
                    1
                }
                (Some(t), _) => cx.turns(t)?,
            };
            let current = match &r.current_a {
                Some(c) => {
                    let i = cx.scalar_in(c, "current_a", &COIL_CURRENT_A)?;
                    // Centre field μ0 N I / (2R) of a loop; (4/5)^{3/2} μ0 N I / R of a pair.
                    let per_ampere = if kind == "helmholtz" { 0.8f64.powf(1.5) * MU0 } else { 0.5 * MU0 };
                    cx.centre_field(c, i, turns, radius, per_ampere)?;
                    i
                }
                None => 0.0,
            };
            let (position, axis) = (cx.position(&r.position_mm)?, cx.axis(&r.axis)?);
            if kind == "helmholtz" {
                Source::Helmholtz(HelmholtzPair::new(radius, turns, current, position, axis)?)
            } else {
                Source::Loop(CurrentLoop::new(radius, turns, current, position, axis)?)
            }
        }
        "helmholtz-system" => {
            let radius = cx.triple(
                cx.need(&r.radius_mm, "radius_mm", "three radii [x, y, z] > 0")?,
                "radius_mm",
                |x| COIL_RADIUS_MM.contains(x),
                &COIL_RADIUS_MM.describe("radius"),
            )?;
            let turns_v = cx.need(&r.turns, "turns", "three whole numbers [x, y, z] ≥ 1")?;
            let ok = |x: f64| TURNS.contains(x) && x.fract() == 0.0;
            let turns = cx.triple(turns_v, "turns", ok, "whole numbers of turns, 1 to 1e7")?.map(|x| x as u32);
            let max = match &r.max_current_a {
                Some(m) => {
                    cx.triple(m, "max_current_a", |x| MAX_CURRENT_A.contains(x), &MAX_CURRENT_A.describe("limit"))?
                }
                None => [f64::INFINITY; 3],
            };
            let frame = Frame { origin: cx.position(&r.position_mm)?, ..Frame::default() };
            let mut sys = HelmholtzSystem::new(frame, radius.map(|x| x * MM), turns, max)?;
            match (&r.current_a, &r.field_mt) {
                (Some(_), Some(f)) => {
                    return Err(cx.src.error(
                        f.span(),
                        cx.key("field_mt"),
                        "give either current_a or field_mt, not both",
                    ));
                }
                (Some(c), None) => {
                    let i =
                        cx.triple(c, "current_a", |x| COIL_CURRENT_A.contains(x), &COIL_CURRENT_A.describe("current"))?;
                    sys.set_currents(i).map_err(|e| cx.locate(c.span(), "current_a", e))?;
                    if sys.field(&sys.frame.origin).norm() * 1e3 > FIELD_MT.max {
                        return Err(cx.src.error(
                            c.span(),
                            cx.key("current_a"),
                            format!("these currents make more than the {} T limit at the centre", FIELD_MT.max * 1e-3),
                        ));
                    }
                }
                (None, Some(f)) => {
                    let b = cx.vec3_in(f, "field_mt", &FIELD_MT, MT)?;
                    sys.set_field(&b).map_err(|e| cx.locate(f.span(), "field_mt", e))?;
                }
                (None, None) => {}
            }
            Source::System(Box::new(sys))
        }
        "cylinder" => {
            let d = cx.scalar_in(cx.need(&r.diameter_mm, "diameter_mm", POS)?, "diameter_mm", &DIAMETER_MM)?;
            let di = match &r.inner_diameter_mm {
                Some(v) => cx.scalar(
                    v,
                    "inner_diameter_mm",
                    |x| (0.0..d).contains(&x),
                    &format!("0 ≤ inner diameter < diameter_mm = {d}"),
                )?,
                None => 0.0,
            };
            let h = cx.scalar_in(cx.need(&r.height_mm, "height_mm", POS)?, "height_mm", &MAGNET_HEIGHT_MM)?;
            let j = cx.vec3_in(
                cx.need(&r.polarization_t, "polarization_t", "[Jx, Jy, Jz] in tesla, |J| = Br")?,
                "polarization_t",
                &POLARIZATION_T,
                1.0,
            )?;
            let (position, axis) = (cx.position(&r.position_mm)?, cx.axis(&r.axis)?);
            Source::Cylinder(CylinderMagnet::new(d * MM, di * MM, h * MM, j, position, axis)?)
        }
        "dipole" => {
            let m = cx.vec3_in(
                cx.need(&r.moment_a_m2, "moment_a_m2", "[mx, my, mz] in A·m²")?,
                "moment_a_m2",
                &SOURCE_MOMENT_A_M2,
                1.0,
            )?;
            Source::Dipole(Dipole { position: cx.position(&r.position_mm)?, moment: m })
        }
        "uniform" => {
            let b = cx.vec3_in(cx.need(&r.b_mt, "b_mt", "[Bx, By, Bz] in mT")?, "b_mt", &FIELD_MT, MT)?;
            Source::Uniform(UniformField { b })
        }
        _ => unreachable!("kind checked by allowed()"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnetics::FieldSource;

    const GOOD: &str = r#"
name = "bench"

[[sources]]
kind = "loop"
radius_mm = 40.0
turns = 1
current_a = 1.0
position_mm = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]

[[sources]]
kind = "cylinder"
diameter_mm = 3.0
inner_diameter_mm = 1.0
height_mm = 3.3
polarization_t = [0.0, 0.0, 1.3]
position_mm = [0.0, 0.0, 20.0]
axis = [0.0, 0.0, 1.0]

[[sources]]
kind = "helmholtz-system"
radius_mm = [100, 115, 130]
turns = [200, 230, 260]
max_current_a = [5, 5, 5]
field_mt = [4.0, 0.0, 0.0]

[[sources]]
kind = "dipole"
moment_a_m2 = [0.0, 0.02, 0.0]
position_mm = [30.0, 0.0, 0.0]

[[sources]]
kind = "uniform"
b_mt = [0.0, 0.0, 0.1]

[[sources]]
kind = "helmholtz"
radius_mm = 50
turns = 10
current_a = 0.5
axis = [1, 0, 0]

[[sources]]
kind = "coil"
radius_mm = 10
turns = 30
"#;

    #[test]
    fn reads_every_kind() {
        let set = from_toml_str(GOOD, "bench.toml").unwrap();
        assert_eq!(set.name, "bench");
        let kinds: Vec<_> = set.sources.iter().map(Source::kind).collect();
        assert_eq!(kinds, ["loop", "cylinder", "helmholtz-system", "dipole", "uniform", "helmholtz", "coil"]);
        assert!((set.coil_system().unwrap().field(&Vector3::zeros()).x - 4e-3).abs() < 1e-12);
        assert!(set.field(&Vector3::new(0.001, 0.002, 0.003)).norm().is_finite());
    }

    fn err(text: &str) -> String {
        from_toml_str(text, "s.toml").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_key_and_what_is_valid() {
        let e = err("[[sources]]\nkind = \"loops\"\nradius_mm = 1\n");
        assert!(e.starts_with("s.toml:2: sources[1].kind") && e.contains("valid: \"loop\""), "{e}");
        let e = err("[[sources]]\nkind = \"loop\"\nradius_mm = -1\n");
        assert!(e.starts_with("s.toml:3: sources[1].radius_mm") && e.contains("0.001 ≤ radius"), "{e}");
        let e = err("[[sources]]\nkind = \"loop\"\nradius_mm = 1\ncolour = 3\n");
        assert!(e.starts_with("s.toml:4") && e.contains("colour"), "{e}");
        let e = err("[[sources]]\nkind = \"uniform\"\nb_mt = [1, 2, 3]\nradius_mm = 3\n");
        assert!(e.starts_with("s.toml:4: sources[1].radius_mm") && e.contains("not a key of a uniform source"), "{e}");
        let e = err(
            "[[sources]]\nkind = \"cylinder\"\ndiameter_mm = 3\ninner_diameter_mm = 3\nheight_mm = 1\npolarization_t = [0,0,1]\n",
        );
        assert!(e.starts_with("s.toml:4: sources[1].inner_diameter_mm") && e.contains("< diameter_mm"), "{e}");
        let e = err("[[sources]]\nkind = \"cylinder\"\ndiameter_mm = 3\nheight_mm = 1\n");
        assert!(e.starts_with("s.toml:2: sources[1].polarization_t") && e.contains("needs"), "{e}");
        let e = err("[[sources]]\nkind = \"dipole\"\nmoment_a_m2 = [1, 2]\n");
        assert!(e.starts_with("s.toml:3: sources[1].moment_a_m2") && e.contains("three numbers"), "{e}");
        let e = err("[[sources]]\nkind = \"loop\"\nradius_mm = 1\naxis = [0, 0, 0]\n");
        assert!(e.starts_with("s.toml:4: sources[1].axis") && e.contains("non-zero"), "{e}");
        let e = err("[[sources]]\nkind = \"loop\"\nradius_mm = 1\nturns = 5\n");
        assert!(e.contains("kind = \\\"coil\\\"") || e.contains("kind = \"coil\""), "{e}");
        let e = err("[[sources]]\nkind = \"coil\"\nradius_mm = 1\nturns = 2.5\n");
        assert!(e.starts_with("s.toml:4: sources[1].turns") && e.contains("whole number"), "{e}");
        let e = err(
            "[[sources]]\nkind = \"helmholtz-system\"\nradius_mm = [100, 100, 100]\nturns = [10, 10, 10]\nmax_current_a = [1, 1, 1]\nfield_mt = [0, 0, 8]\n",
        );
        assert!(e.starts_with("s.toml:6: sources[1].field_mt") && e.contains("z pair") && e.contains("limit"), "{e}");
        let e = err(
            "[[sources]]\nname = \"m\"\nkind = \"uniform\"\nb_mt = [0, 0, 1]\n[[sources]]\nname = \"m\"\nkind = \"uniform\"\nb_mt = [0, 0, 1]\n",
        );
        assert!(e.starts_with("s.toml:6: sources[2].name") && e.contains("already used"), "{e}");
        let named = from_toml_str("[[sources]]\nname = \"m\"\nkind = \"uniform\"\nb_mt = [0, 0, 1]\n[[sources]]\nkind = \"uniform\"\nb_mt = [0, 0, 1]\n", "s.toml").unwrap();
        assert_eq!(named.labels, ["m", "sources[2]"]);
        let e = err("name = \"x\"\n");
        assert!(e.contains("no sources"), "{e}");
        let e = err("[[sources]]\nkind = \"uniform\"\nb_mt = \"north\"\n");
        assert!(e.starts_with("s.toml:3"), "{e}");
    }
}
