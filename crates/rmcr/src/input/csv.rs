//! The small CSV tables rmcr reads (calibration data, tip paths, SMA current profiles):
//! comma-separated, one header line of column names, lines starting with `#` and blank lines
//! skipped, every error naming the file, the one-based line and the column.
//!
//! Only the layout lives here; what each column means is the reader's business.

use crate::{Error, Result};

/// A table's header and its data lines, not yet parsed.
#[derive(Debug)]
pub struct CsvTable<'a> {
    file: &'a str,
    /// One-based line of the header.
    pub header_line: usize,
    /// The column names, trimmed, in file order.
    pub names: Vec<&'a str>,
    /// (one-based line, text) of every data line, in file order.
    pub lines: Vec<(usize, &'a str)>,
}

/// One data line split into its cells, one per column.
#[derive(Debug)]
pub struct CsvRow<'a> {
    /// One-based line in the file.
    pub line: usize,
    cells: Vec<&'a str>,
}

impl<'a> CsvTable<'a> {
    /// Splits `text` (named `file` in errors) into its header and data lines. A text with
    /// no header, or a header naming a column twice, is refused; `expected` completes the
    /// message of a missing header (`expected 't_s,tip_angle_deg'`).
    pub fn parse(text: &'a str, file: &'a str, expected: &str) -> Result<CsvTable<'a>> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let table = |header_line, names, lines| CsvTable { file, header_line, names, lines };
        let Some((header_line, header)) = lines.next() else {
            let t = table(0, Vec::new(), Vec::new());
            return Err(t.error(None, String::new(), format!("no header line: {expected}")));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let t = table(header_line, names, lines.collect());
        if let Some(c) = (0..t.names.len()).find(|&c| t.names[..c].contains(&t.names[c])) {
            return Err(t.header_error(c, "the column appears twice".into()));
        }
        Ok(t)
    }

    /// An input error at `line` (None: the whole file) and `key`.
    pub fn error(&self, line: Option<usize>, key: String, message: String) -> Error {
        Error::Input { file: self.file.to_string(), line, key, message }
    }

    /// `column 3 (tip_x_mm)`: how errors name column `c` (zero-based).
    pub fn column_key(&self, c: usize) -> String {
        format!("column {} ({})", c + 1, self.names[c])
    }

    /// An error about column `c` of the header.
    pub fn header_error(&self, c: usize, message: String) -> Error {
        self.error(Some(self.header_line), self.column_key(c), message)
    }

    /// An error about the header as a whole (a missing column, say).
    pub fn header_message(&self, message: String) -> Error {
        self.error(Some(self.header_line), String::new(), message)
    }

    /// An error about the table when it has no data lines.
    pub fn no_rows(&self, message: &str) -> Error {
        self.error(None, String::new(), message.into())
    }

    /// Data line `(line, text)` split into cells; a line with more or fewer cells than the
    /// header has columns is refused.
    pub fn row(&self, (line, text): (usize, &'a str)) -> Result<CsvRow<'a>> {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != self.names.len() {
            return Err(self.error(
                Some(line),
                String::new(),
                format!("the row has {} cells, the header {} columns", cells.len(), self.names.len()),
            ));
        }
        Ok(CsvRow { line, cells })
    }

    /// The number in column `c` of `row`: None for an empty cell when `required` is None,
    /// else the error `required` says; text that is not a finite number is refused.
    pub fn number(&self, row: &CsvRow<'_>, c: usize, required: Option<&str>) -> Result<Option<f64>> {
        let text = row.cells[c];
        let key = || self.column_key(c);
        if text.is_empty() {
            return match required {
                None => Ok(None),
                Some(why) => Err(self.error(Some(row.line), key(), format!("empty cell: {why}"))),
            };
        }
        let v: f64 =
            text.parse().map_err(|_| self.error(Some(row.line), key(), format!("'{text}' is not a number")))?;
        if !v.is_finite() {
            return Err(self.error(Some(row.line), key(), format!("'{text}' is not finite")));
        }
        Ok(Some(v))
    }

    /// [`CsvTable::number`] for a cell that must hold a value (`why` says why, for the error).
    pub fn value(&self, row: &CsvRow<'_>, c: usize, why: &str) -> Result<f64> {
        Ok(self.number(row, c, Some(why))?.unwrap_or_default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_located_errors() {
        let text = "# a comment\n\na, b ,c\n1,2,3\n\n# more\n4,,x\n5,6\n";
        let t = CsvTable::parse(text, "d.csv", "expected 'a,b,c'").unwrap();
        assert_eq!((t.header_line, t.names.clone()), (3, vec!["a", "b", "c"]));
        assert_eq!(t.lines.iter().map(|l| l.0).collect::<Vec<_>>(), [4, 7, 8]);
        let r = t.row(t.lines[0]).unwrap();
        assert_eq!(t.value(&r, 2, "x").unwrap(), 3.0);
        let r = t.row(t.lines[1]).unwrap();
        assert_eq!(t.number(&r, 1, None).unwrap(), None);
        let e = t.number(&r, 1, Some("b is needed")).unwrap_err().to_string();
        assert!(
            e.contains("d.csv") && e.contains('7') && e.contains("column 2 (b)") && e.contains("b is needed"),
            "{e}"
        );
        let e = t.number(&r, 2, None).unwrap_err().to_string();
        assert!(e.contains("column 3 (c)") && e.contains("'x' is not a number"), "{e}");
        let e = t.row(t.lines[2]).unwrap_err().to_string();
        assert!(e.contains('8') && e.contains("2 cells, the header 3 columns"), "{e}");
        let e = CsvTable::parse("a,b,a\n", "d.csv", "").unwrap_err().to_string();
        assert!(e.contains("column 3 (a)") && e.contains("twice"), "{e}");
        let e = CsvTable::parse("# only\n\n", "d.csv", "expected 'a,b'").unwrap_err().to_string();
        assert!(e.contains("no header line: expected 'a,b'"), "{e}");
        let inf = CsvTable::parse("a\ninf\n", "d.csv", "").unwrap();
        let e = inf.number(&inf.row(inf.lines[0]).unwrap(), 0, None).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }
}
