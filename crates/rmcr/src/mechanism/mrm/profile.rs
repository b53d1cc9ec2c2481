//! Heating-current profiles: a sequence of (current, duration) segments, from a short spec
//! (`130:5,0:10` = 130 mA for 5 s, then 0 mA for 10 s) or a CSV file with the columns
//! `current_ma,duration_s` (a header line; `#` lines are comments).

use crate::input::bounds::{DURATION_S, HEAT_CURRENT_MA};
use crate::input::csv::CsvTable;
use crate::{Error, Result};

/// Piecewise-constant current against time.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentProfile {
    /// Segments as (current A, duration s).
    pub segments: Vec<(f64, f64)>,
}

impl CurrentProfile {
    /// Parses `MA:S,MA:S,...`.
    pub fn parse_spec(spec: &str) -> Result<Self> {
        let mut segments = vec![];
        for (i, part) in spec.split(',').enumerate() {
            let bad = |m: String| Error::Input {
                file: "<current profile>".into(),
                line: None,
                key: format!("segment {}", i + 1),
                message: m,
            };
            let (ma, s) = part
                .split_once(':')
                .ok_or_else(|| bad(format!("'{part}' is not CURRENT_MA:DURATION_S, e.g. 130:5")))?;
            let ma: f64 = ma.trim().parse().map_err(|_| bad(format!("current '{ma}' is not a number of mA")))?;
            let s: f64 = s.trim().parse().map_err(|_| bad(format!("duration '{s}' is not a number of seconds")))?;
            segments.push(check(ma, s).map_err(bad)?);
        }
        Ok(CurrentProfile { segments })
    }

    /// Reads a CSV profile with columns `current_ma,duration_s`; errors name file, line, column.
    pub fn from_csv(text: &str, file: &str) -> Result<Self> {
        let t = CsvTable::parse(text, file, "expected 'current_ma,duration_s' and rows")?;
        let col = |n: &str| {
            t.names.iter().position(|c| *c == n).ok_or_else(|| {
                t.header_message(format!("missing column '{n}'; the header has: {}", t.names.join(", ")))
            })
        };
        let (ci, di) = (col("current_ma")?, col("duration_s")?);
        let mut segments = vec![];
        for &line in &t.lines {
            let row = t.row(line)?;
            const WHY: &str = "every segment needs a current and a duration";
            let (ma, s) = (t.value(&row, ci, WHY)?, t.value(&row, di, WHY)?);
            segments.push(check(ma, s).map_err(|m| {
                t.error(Some(row.line), t.column_key(if m.starts_with("current") { ci } else { di }), m)
            })?);
        }
        if segments.is_empty() {
            return Err(t.no_rows("no rows after the header"));
        }
        Ok(CurrentProfile { segments })
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.1).sum()
    }

    /// Current at time `t` (A); 0 after the end.
    pub fn current_at(&self, t: f64) -> f64 {
        let mut start = 0.0;
        for &(i, d) in &self.segments {
            if t < start + d {
                return i;
            }
            start += d;
        }
        0.0
    }
}

fn check(ma: f64, s: f64) -> std::result::Result<(f64, f64), String> {
    let ma = HEAT_CURRENT_MA.check("current", ma).map_err(|e| format!("current: {e}"))?;
    let s = DURATION_S.check("duration", s).map_err(|e| format!("duration: {e}"))?;
    Ok((ma * 1e-3, s))
}
