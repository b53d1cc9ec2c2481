//! A tip path to track: rows of time, tip angle and optionally tip position, read from CSV
//! with errors naming the file, the line and the column.
//!
//! Header (docs/inverse.md, "Tracking"): `t_s` and `tip_angle_deg` (required), `tip_x_mm`
//! and `tip_y_mm` (optional, both or neither). Times strictly increasing; angles unwrapped
//! along the path (300 after 290, not −60). Lines starting with `#` and blank lines are
//! skipped.

use super::super::Target;
use crate::{Error, Result};

/// One sample of a tip path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathSample {
    /// One-based line of the file (0 for samples made in memory).
    pub line: usize,
    /// Time, s.
    pub t_s: f64,
    /// Where the tip should be at that time.
    pub target: Target,
}

/// A tip path: samples in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct TipPath {
    /// The file's name, for errors.
    pub file: String,
    /// The samples, times strictly increasing.
    pub samples: Vec<PathSample>,
}

impl TipPath {
    /// A path made in memory from (time s, target) pairs; refuses times that are not finite
    /// or not strictly increasing, and a position given for some samples only.
    pub fn new(samples: Vec<(f64, Target)>) -> Result<TipPath> {
        let samples = samples.into_iter().map(|(t_s, target)| PathSample { line: 0, t_s, target }).collect();
        let path = TipPath { file: "<tip path>".into(), samples };
        path.check()?;
        Ok(path)
    }

    fn check(&self) -> Result<()> {
        let err = |s: &PathSample, k: usize, message: String| Error::Input {
            file: self.file.clone(),
            line: (s.line > 0).then_some(s.line),
            key: format!("sample {}", k + 1),
            message,
        };
        let Some(first) = self.samples.first() else {
            return Err(Error::Input {
                file: self.file.clone(),
                line: None,
                key: String::new(),
                message: "the tip path has no samples".into(),
            });
        };
        let with_position = first.target.tip_position_mm.is_some();
        for (k, s) in self.samples.iter().enumerate() {
            if !s.t_s.is_finite() {
                return Err(err(s, k, format!("time {} s is not finite", s.t_s)));
            }
            if k > 0 && s.t_s <= self.samples[k - 1].t_s {
                return Err(err(
                    s,
                    k,
                    format!("time {} s does not follow {} s: times must increase", s.t_s, self.samples[k - 1].t_s),
                ));
            }
            if s.target.tip_position_mm.is_some() != with_position {
                return Err(err(s, k, "a tip position is given for some samples only".into()));
            }
        }
        Ok(())
    }

    /// Whether the samples target a tip position too.
    pub fn has_position(&self) -> bool {
        self.samples.first().is_some_and(|s| s.target.tip_position_mm.is_some())
    }

    /// Reads CSV `text` (named `file` in errors).
    pub fn from_csv(text: &str, file: &str) -> Result<TipPath> {
        let err = |line: Option<usize>, key: String, message: String| Error::Input {
            file: file.to_string(),
            line,
            key,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, header) = lines.next().ok_or_else(|| {
            err(
                None,
                String::new(),
                "no header line: expected 't_s,tip_angle_deg' or 't_s,tip_angle_deg,tip_x_mm,tip_y_mm'".into(),
            )
        })?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let (mut t, mut angle, mut x, mut y) = (None, None, None, None);
        for (c, name) in names.iter().enumerate() {
            let key = format!("column {} ({name})", c + 1);
            if names[..c].contains(name) {
                return Err(err(Some(hline), key, "the column appears twice".into()));
            }
            let slot = match *name {
                "t_s" => &mut t,
                "tip_angle_deg" => &mut angle,
                "tip_x_mm" => &mut x,
                "tip_y_mm" => &mut y,
                _ => {
                    return Err(err(
                        Some(hline),
                        key,
                        "unknown column; valid: t_s, tip_angle_deg, tip_x_mm, tip_y_mm".into(),
                    ));
                }
            };
            *slot = Some(c);
        }
        let missing = |what: &str| err(Some(hline), String::new(), format!("missing column '{what}'"));
        let t = t.ok_or_else(|| missing("t_s"))?;
        let angle = angle.ok_or_else(|| missing("tip_angle_deg"))?;
        let position = match (x, y) {
            (Some(x), Some(y)) => Some((x, y)),
            (None, None) => None,
            (Some(_), None) => return Err(missing("tip_y_mm (tip_x_mm is given)")),
            (None, Some(_)) => return Err(missing("tip_x_mm (tip_y_mm is given)")),
        };
        let mut samples = Vec::new();
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(err(
                    Some(line),
                    String::new(),
                    format!("the row has {} cells, the header {} columns", cells.len(), names.len()),
                ));
            }
            let cell = |c: usize| -> Result<f64> {
                let key = format!("column {} ({})", c + 1, names[c]);
                let text = cells[c];
                if text.is_empty() {
                    return Err(err(Some(line), key, "empty cell: every sample needs a value".into()));
                }
                let v: f64 =
                    text.parse().map_err(|_| err(Some(line), key.clone(), format!("'{text}' is not a number")))?;
                if !v.is_finite() {
                    return Err(err(Some(line), key, format!("'{text}' is not finite")));
                }
                Ok(v)
            };
            let t_s = cell(t)?;
            if let Some(prev) = samples.last().map(|s: &PathSample| s.t_s)
                && t_s <= prev
            {
                return Err(err(
                    Some(line),
                    format!("column {} (t_s)", t + 1),
                    format!("time {t_s} s does not follow {prev} s: times must increase"),
                ));
            }
            let p = position.map(|(x, y)| Ok::<_, Error>([cell(x)?, cell(y)?])).transpose()?;
            let target = Target::new(cell(angle)?, p)?;
            samples.push(PathSample { line, t_s, target });
        }
        if samples.is_empty() {
            return Err(err(None, String::new(), "no samples after the header".into()));
        }
        let path = TipPath { file: file.to_string(), samples };
        path.check()?;
        Ok(path)
    }

    /// The CSV text of this path (4 decimals).
    pub fn to_csv(&self) -> String {
        let mut out = String::from(if self.has_position() {
            "t_s,tip_angle_deg,tip_x_mm,tip_y_mm\n"
        } else {
            "t_s,tip_angle_deg\n"
        });
        for s in &self.samples {
            out += &format!("{:.4},{:.4}", s.t_s, s.target.tip_angle_deg);
            if let Some(p) = s.target.tip_position_mm {
                out += &format!(",{:.4},{:.4}", p[0], p[1]);
            }
            out += "\n";
        }
        out
    }
}
