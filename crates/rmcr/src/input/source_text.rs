//! Located errors for one source text: byte offsets to lines, the dotted key at an offset,
//! TOML (serde) errors turned into `file:line: key: message`, and checked numbers.

use super::bounds::{ANGLE_DEG, Bound};
use crate::error::Readable;
use crate::{Error, Result};
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

/// Turns byte offsets into lines and keys, and builds located errors, for one source text.
#[derive(Debug, Clone, Copy)]
pub struct SourceText<'a> {
    /// The text.
    pub text: &'a str,
    /// How to name the file in messages.
    pub file: &'a str,
}

impl<'a> SourceText<'a> {
    /// The text `text` of the file called `file` in messages.
    pub fn new(text: &'a str, file: &'a str) -> Self {
        SourceText { text, file }
    }

    /// One-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    /// An [`Error::Input`] at the start of `span`.
    pub fn error(&self, span: Range<usize>, key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Input {
            file: self.file.to_string(),
            line: Some(self.line_of(span.start)),
            key: key.into(),
            message: message.into(),
        }
    }

    /// An [`Error::Input`] without a position (a key that is missing altogether).
    pub fn error_no_line(&self, key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Input { file: self.file.to_string(), line: None, key: key.into(), message: message.into() }
    }

    /// Deserialises the whole text, turning TOML and serde errors into located ones that
    /// name the dotted key (`parts[2].reprogrammable`), never the value.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        toml::from_str(self.text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = readable_message(e.message());
            let mut key = self.key_at(span.start);
            // serde names a missing key in backticks; the span is its table.
            if let Some(missing) = message.strip_prefix("missing field `").and_then(|m| m.split('`').next()) {
                key = if key.is_empty() { missing.to_string() } else { format!("{key}.{missing}") };
            }
            Error::Input { file: self.file.to_string(), line: Some(self.line_of(span.start)), key, message }
        })
    }

    /// The dotted path of the key at byte `offset`: the key written there, or the key whose
    /// value is there (`steps[3].reprogram.to_deg`), under the table in effect.
    pub fn key_at(&self, offset: usize) -> String {
        KeyScan::default().run(self.text, offset)
    }

    /// A finite number satisfying `ok`, else a located error saying `expected` (for rules
    /// that depend on other values, such as inner < outer diameter).
    pub fn number(&self, v: &Spanned<f64>, key: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("{} is out of range: expected {expected}", Readable(x))))
        }
    }

    /// A number inside `bound`, else a located error naming the bound.
    pub fn bounded(&self, v: &Spanned<f64>, key: &str, bound: &Bound) -> Result<f64> {
        bound.check(&what_of(key), *v.get_ref()).map_err(|m| self.error(v.span(), key, m))
    }

    /// An angle in degrees inside [`ANGLE_DEG`].
    pub fn angle_deg(&self, v: &Spanned<f64>, key: &str) -> Result<f64> {
        self.bounded(v, key, &ANGLE_DEG)
    }

    /// `N` numbers, each inside `bound` (`[x, y]`, `[x, y, z]`).
    pub fn vector<const N: usize>(&self, v: &Spanned<Vec<f64>>, key: &str, bound: &Bound) -> Result<[f64; N]> {
        let xs = v.get_ref();
        if xs.len() != N {
            let names = ["x", "y", "z"][..N.min(3)].join(", ");
            return Err(self.error(
                v.span(),
                key,
                format!("expected {N} numbers [{names}], got {} value(s)", xs.len()),
            ));
        }
        let mut out = [0.0; N];
        for (i, (o, x)) in out.iter_mut().zip(xs).enumerate() {
            *o = bound
                .check(&what_of(key), *x)
                .map_err(|m| self.error(v.span(), key, format!("component {} of {N}: {m}", i + 1)))?;
        }
        Ok(out)
    }

    /// An error unless `n ≤ max` (how many `what` a file may hold).
    pub fn at_most(&self, key: &str, n: usize, max: usize, what: &str) -> Result<()> {
        if n > max {
            return Err(self.error_no_line(key, format!("the file has {n} {what}; at most {max} are allowed")));
        }
        Ok(())
    }
}

/// The quantity a key names, without its unit suffix: `outer_diameter_mm` → `outer diameter`.
pub fn what_of(key: &str) -> String {
    const UNITS: [&str; 22] = [
        "_w_per_m2_k",
        "_mpa_per_c",
        "_mn_per_mm",
        "_mj_per_k",
        "_ka_per_m",
        "_kg_m3",
        "_mn_mm",
        "_a_m2",
        "_deg",
        "_mpa",
        "_gpa",
        "_mm",
        "_mt",
        "_mn",
        "_ma",
        "_mj",
        "_t",
        "_g",
        "_s",
        "_a",
        "_c",
        "_n",
    ];
    let last = key.rsplit('.').next().unwrap_or(key);
    let last = last.split('[').next().unwrap_or(last);
    let bare = UNITS.iter().find_map(|u| last.strip_suffix(u)).unwrap_or(last);
    bare.replace('_', " ")
}

/// serde's wording, in the user's terms.
fn readable_message(m: &str) -> String {
    let mut m = m
        .trim()
        .replace("expected f64", "expected a number")
        .replace("expected i64", "expected a whole number")
        .replace("expected a boolean", "expected true or false")
        .replace("expected a sequence", "expected an array [ ... ]")
        .replace("expected a map", "expected a table");
    if let Some(i) = m.find("expected struct ") {
        m.replace_range(i.., "expected a table");
    }
    if let Some(i) = m.find("data did not match any variant of untagged enum") {
        let what = if m[i..].contains("Num") { "a number or an array of numbers" } else { "a name or an inline table" };
        m.replace_range(i.., &format!("expected {what}"));
    }
    m
}

/// A small TOML scanner that tracks, up to an offset, the table in effect and the keys
/// of nested inline tables, to name the key at that offset.
#[derive(Default)]
struct KeyScan {
    /// The header in effect, with array-of-table indices (`parts[2]`, `sma`).
    header: Vec<String>,
    /// How many `[[name]]` tables so far, by dotted name.
    arrays: HashMap<String, usize>,
    /// Open inline tables (their keys) and arrays (`None`).
    stack: Vec<Option<String>>,
    /// The last key read, before its `=`.
    pending: Option<String>,
    /// The key whose value is being read.
    current: Option<String>,
    /// Whether the next token is a key (line start, after `{` or a comma in a table).
    expecting_key: bool,
}

impl KeyScan {
    fn path(&self, last: Option<&str>) -> String {
        let mut parts = self.header.clone();
        parts.extend(self.stack.iter().flatten().cloned());
        parts.extend(last.map(str::to_string));
        parts.join(".")
    }

    fn in_table(&self) -> bool {
        !matches!(self.stack.last(), Some(None))
    }

    fn set_header(&mut self, name: &str, array: bool) {
        let parts: Vec<String> = name.split('.').map(|p| p.trim().trim_matches(['"', '\'']).to_string()).collect();
        self.header.clear();
        let mut prefix = String::new();
        for (i, p) in parts.iter().enumerate() {
            prefix = if prefix.is_empty() { p.clone() } else { format!("{prefix}.{p}") };
            let count = if array && i + 1 == parts.len() {
                let c = self.arrays.entry(prefix.clone()).or_insert(0);
                *c += 1;
                Some(*c)
            } else {
                self.arrays.get(&prefix).copied()
            };
            self.header.push(match count {
                Some(n) => format!("{p}[{n}]"),
                None => p.clone(),
            });
        }
        self.stack.clear();
        self.current = None;
    }

    fn run(mut self, text: &str, offset: usize) -> String {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let b = text.as_bytes();
        let mut i = 0;
        self.expecting_key = true;
        while i < offset {
            let c = b[i];
            match c {
                b'\n' => {
                    if self.stack.is_empty() {
                        self.expecting_key = true;
                        self.current = None;
                    }
                    i += 1;
                }
                b' ' | b'\t' | b'\r' => i += 1,
                b'#' => i = text[i..].find('\n').map_or(text.len(), |n| i + n),
                b'[' if self.stack.is_empty() && self.expecting_key => {
                    let array = b.get(i + 1) == Some(&b'[');
                    let start = i + if array { 2 } else { 1 };
                    let end = text[start..].find([']', '\n']).map_or(text.len(), |n| start + n);
                    self.set_header(&text[start..end], array);
                    // Past the closing bracket(s) only where they are there: an unclosed
                    // header ends at its line's end, and a multi-byte character may follow.
                    let close = if array { "]]" } else { "]" };
                    i = if text[end..].starts_with(close) { end + close.len() } else { end };
                    if offset < i {
                        return self.path(None);
                    }
                    self.expecting_key = false;
                }
                b'=' => {
                    self.current = self.pending.take();
                    self.expecting_key = false;
                    i += 1;
                }
                b'{' => {
                    self.stack.push(self.current.take());
                    self.expecting_key = true;
                    i += 1;
                }
                b'[' => {
                    self.stack.push(None);
                    i += 1;
                }
                b'}' | b']' => {
                    self.current = self.stack.pop().flatten();
                    self.expecting_key = false;
                    i += 1;
                }
                b',' => {
                    self.expecting_key = self.in_table() && !self.stack.is_empty();
                    i += 1;
                }
                _ => {
                    let (token, end) = token(text, i);
                    if self.expecting_key {
                        self.pending = Some(token);
                    }
                    i = end;
                }
            }
        }
        if self.expecting_key {
            let rest = &text[offset..];
            let skip = rest.len() - rest.trim_start_matches([' ', '\t']).len();
            let at = offset + skip;
            if self.stack.is_empty() && b.get(at) == Some(&b'[') {
                // A table header at the offset: its own path.
                let array = b.get(at + 1) == Some(&b'[');
                let start = at + if array { 2 } else { 1 };
                let end = text[start..].find([']', '\n']).map_or(text.len(), |n| start + n);
                self.set_header(&text[start..end], array);
                return self.path(None);
            }
            if at < text.len() && !matches!(b[at], b'\n' | b'#' | b'[' | b'{' | b'}' | b']' | b',' | b'=') {
                let (key, _) = token(text, at);
                return self.path(Some(&key));
            }
            return self.path(None);
        }
        let current = self.current.clone();
        self.path(current.as_deref())
    }
}

/// The bare word or quoted string starting at byte `i` (contents without quotes), and the
/// offset after it.
fn token(text: &str, i: usize) -> (String, usize) {
    let rest = &text[i..];
    for q in ["\"\"\"", "'''"] {
        if let Some(body) = rest.strip_prefix(q) {
            return match body.find(q) {
                Some(n) => (body[..n].to_string(), i + 2 * q.len() + n),
                None => (body.to_string(), text.len()),
            };
        }
    }
    let first = rest.chars().next().unwrap_or(' ');
    if first == '"' || first == '\'' {
        let mut escaped = false;
        for (n, ch) in rest.char_indices().skip(1) {
            if ch == '\n' {
                return (rest[1..n].to_string(), i + n);
            }
            if ch == first && !escaped {
                return (rest[1..n].to_string(), i + n + 1);
            }
            escaped = first == '"' && ch == '\\' && !escaped;
        }
        return (rest[1..].to_string(), text.len());
    }
    let n = rest
        .find([' ', '\t', '\r', '\n', '=', ',', '{', '}', '[', ']', '#'])
        .unwrap_or(rest.len())
        .max(first.len_utf8());
    (rest[..n].to_string(), i + n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(text: &str, at: &str) -> String {
        let src = SourceText::new(text, "t.toml");
        src.key_at(text.find(at).unwrap())
    }

    #[test]
    fn keys_are_named_with_their_tables_and_inline_tables() {
        let t = "name = \"x\"\n[base]\nangle_deg = 5\n[[parts]]\nkind = \"m\"\n[[parts]]\nreprogrammable = 1\nmagnet = { height_mm = 3, remanence_t = \"q\" }\n[[steps]]\nreprogram = { module = \"M\", to_deg = 7e9 }\n";
        assert_eq!(key(t, "\"x\""), "name");
        assert_eq!(key(t, "5"), "base.angle_deg");
        assert_eq!(key(t, "angle_deg"), "base.angle_deg");
        assert_eq!(key(t, "1\n"), "parts[2].reprogrammable");
        assert_eq!(key(t, "\"q\""), "parts[2].magnet.remanence_t");
        assert_eq!(key(t, "{ height"), "parts[2].magnet");
        assert_eq!(key(t, "7e9"), "steps[1].reprogram.to_deg");
        assert_eq!(key(t, "[[steps]]"), "steps[1]");
        // a multi-line array keeps its key; strings with brackets do not confuse the scan
        let t = "[[sources]]\nname = \"a [b] = {c\"\nposition_mm = [\n  1,\n  \"z\"\n]\n";
        assert_eq!(key(t, "\"z\""), "sources[1].position_mm");
    }

    #[test]
    fn an_unclosed_header_before_a_multibyte_character_is_scanned_without_a_panic() {
        // Found by fuzzing (fuzz/regressions/design_file): the scan stepped over the two
        // brackets an unclosed `[[` header never had, into the middle of `Ғ`.
        let t = "[[[ \n\u{492}\u{3ce}s = 1\n";
        for at in 0..=t.len() {
            SourceText::new(t, "t.toml").key_at(at);
        }
        assert_eq!(key("[[a\n\u{492}x = 1\n", "1"), "a[1].\u{492}x");
    }

    #[test]
    fn serde_errors_name_the_key_not_the_value() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Part {
            flag: Option<bool>,
            need: f64,
        }
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Top {
            #[serde(default)]
            parts: Vec<Part>,
        }
        let err = |t: &str| SourceText::new(t, "t.toml").parse::<Top>().unwrap_err().to_string();
        let e = err("[[parts]]\nneed = 1\n[[parts]]\nneed = 2\nflag = 1\n");
        assert!(e.starts_with("t.toml:5: parts[2].flag: ") && e.contains("true or false"), "{e}");
        let e = err("parts = 5\n");
        assert!(e.starts_with("t.toml:1: parts: ") && e.contains("array"), "{e}");
        let e = err("[[parts]]\nneed = 1\nneed = 2\n");
        assert!(e.starts_with("t.toml:3: parts[1].need: ") && e.contains("duplicate"), "{e}");
        let e = err("[[parts]]\nflag = true\n");
        assert!(e.contains("parts[1].need") && e.contains("missing"), "{e}");
        let e = err("[[parts]]\nneed = 1\ncolour = 2\n");
        assert!(e.starts_with("t.toml:3: parts[1].colour: ") && e.contains("unknown field"), "{e}");
    }

    #[test]
    fn numbers_outside_their_bounds_name_key_value_and_bound() {
        use crate::input::bounds::PART_LENGTH_MM;
        #[derive(serde::Deserialize)]
        struct T {
            length_mm: Spanned<f64>,
            force_mn: Spanned<Vec<f64>>,
        }
        let text = "length_mm = 1e308\nforce_mn = [nan, -5]\n";
        let src = SourceText::new(text, "t.toml");
        let t: T = src.parse().unwrap();
        let e = src.bounded(&t.length_mm, "parts[1].length_mm", &PART_LENGTH_MM).unwrap_err().to_string();
        assert_eq!(e, "t.toml:1: parts[1].length_mm: 1e308 is out of range: expected 0.01 ≤ length ≤ 10000 mm");
        let e = src.vector::<2>(&t.force_mn, "loads[1].force_mn", &crate::input::bounds::FORCE_MN);
        let e = e.unwrap_err().to_string();
        assert!(e.starts_with("t.toml:2: loads[1].force_mn: component 1 of 2: NaN is not a finite number"), "{e}");
    }
}
