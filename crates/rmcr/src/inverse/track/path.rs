//! A tip path to track: rows of time, tip angle and optionally tip position, read from CSV
//! with errors naming the file, the line and the column.
//!
//! Header (docs/inverse.md, "Tracking"): `t_s` and `tip_angle_deg` (required), `tip_x_mm`
//! and `tip_y_mm` (optional, both or neither). Times strictly increasing; angles unwrapped
//! along the path (300 after 290, not −60). Lines starting with `#` and blank lines are
//! skipped.

use super::super::Target;
use crate::input::csv::CsvTable;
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
        let t = CsvTable::parse(text, file, "expected 't_s,tip_angle_deg' or 't_s,tip_angle_deg,tip_x_mm,tip_y_mm'")?;
        let (mut time, mut angle, mut x, mut y) = (None, None, None, None);
        for (c, name) in t.names.iter().enumerate() {
            let slot = match *name {
                "t_s" => &mut time,
                "tip_angle_deg" => &mut angle,
                "tip_x_mm" => &mut x,
                "tip_y_mm" => &mut y,
                _ => {
                    return Err(
                        t.header_error(c, "unknown column; valid: t_s, tip_angle_deg, tip_x_mm, tip_y_mm".into())
                    );
                }
            };
            *slot = Some(c);
        }
        let missing = |what: &str| t.header_message(format!("missing column '{what}'"));
        let time = time.ok_or_else(|| missing("t_s"))?;
        let angle = angle.ok_or_else(|| missing("tip_angle_deg"))?;
        let position = match (x, y) {
            (Some(x), Some(y)) => Some((x, y)),
            (None, None) => None,
            (Some(_), None) => return Err(missing("tip_y_mm (tip_x_mm is given)")),
            (None, Some(_)) => return Err(missing("tip_x_mm (tip_y_mm is given)")),
        };
        const SAMPLE: &str = "every sample needs a value";
        let mut samples = Vec::new();
        for &line in &t.lines {
            let row = t.row(line)?;
            let t_s = t.value(&row, time, SAMPLE)?;
            if let Some(prev) = samples.last().map(|s: &PathSample| s.t_s)
                && t_s <= prev
            {
                return Err(t.error(
                    Some(row.line),
                    t.column_key(time),
                    format!("time {t_s} s does not follow {prev} s: times must increase"),
                ));
            }
            let p = position.map(|(x, y)| Ok::<_, Error>([t.value(&row, x, SAMPLE)?, t.value(&row, y, SAMPLE)?]));
            let target = Target::new(t.value(&row, angle, SAMPLE)?, p.transpose()?)?;
            samples.push(PathSample { line: row.line, t_s, target });
        }
        if samples.is_empty() {
            return Err(t.no_rows("no samples after the header"));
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
