//! The common shape of the measured test files (docs/VERIFY.md): `# key: value` comment lines
//! (the test's name, the units …), one header line naming the columns, then one row per
//! reading. Values are trimmed; blank lines are skipped.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::VerifyError;
use crate::program::intake::Units;

/// A measured test file read into its fields and rows.
#[derive(Clone, Debug)]
pub struct TestFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// The `# key: value` fields (keys in lower case), each with its line.
    pub fields: BTreeMap<String, (String, usize)>,
    /// The header's column names, in lower case.
    pub columns: Vec<String>,
    /// The rows: (line, fields).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// Largest measured test file read, bytes (a ball-bar trace of 3,600 readings is ~100 kB).
const MAX_BYTES: u64 = 64 << 20;

impl TestFile {
    /// Reads `path`.
    ///
    /// # Errors
    /// [`VerifyError`] naming the file and line.
    pub fn read(path: &Path) -> Result<Self, VerifyError> {
        let meta = std::fs::metadata(path).map_err(VerifyError::io("read", path))?;
        if meta.is_dir() {
            let reason = "is a directory, not a measured test file: name the files in it (e.g. tests/*.csv)".into();
            return Err(VerifyError::Test { path: path.into(), reason });
        }
        let size = meta.len();
        if size > MAX_BYTES {
            let reason = format!("{size} bytes, longer than {MAX_BYTES}: not a measured test file");
            return Err(VerifyError::Test { path: path.into(), reason });
        }
        let text = std::fs::read_to_string(path).map_err(VerifyError::io("read", path))?;
        Self::parse(path, &text)
    }

    /// Parses the text of a file (`path` names it in messages).
    ///
    /// # Errors
    /// A field given twice, no header, a row with another number of fields than the header.
    pub fn parse(path: &Path, text: &str) -> Result<Self, VerifyError> {
        let bad = |line: usize, reason: String| VerifyError::Line { path: path.into(), line, reason };
        let mut file = Self { path: path.into(), fields: BTreeMap::new(), columns: Vec::new(), rows: Vec::new() };
        // A byte-order mark, as spreadsheet programs write at the start of UTF-8 text, is not
        // part of the first line.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() {
                continue;
            }
            if let Some(comment) = trimmed.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once(':') {
                    let key = key.trim().to_ascii_lowercase();
                    // A comment of prose ("# made by …: …") is not a field: keys are one word.
                    if key.is_empty() || key.contains(' ') {
                        continue;
                    }
                    if let Some((_, first)) = file.fields.insert(key.clone(), (value.trim().to_string(), line)) {
                        return Err(bad(line, format!("`{key}` given twice (first on line {first})")));
                    }
                }
                continue;
            }
            let values: Vec<String> = trimmed.split(',').map(|v| v.trim().to_string()).collect();
            if file.columns.is_empty() {
                file.columns = values.iter().map(|v| v.to_ascii_lowercase()).collect();
                continue;
            }
            if values.len() != file.columns.len() {
                return Err(bad(line, format!("{} fields, the header has {}", values.len(), file.columns.len())));
            }
            file.rows.push((line, values));
        }
        if file.columns.is_empty() {
            return Err(bad(text.lines().count().max(1), "no header line".into()));
        }
        if file.rows.is_empty() {
            return Err(VerifyError::Test { path: path.into(), reason: "no readings".into() });
        }
        Ok(file)
    }

    /// Field `key`, required.
    ///
    /// # Errors
    /// [`VerifyError::Test`] saying which line to add.
    pub fn field(&self, key: &str, example: &str) -> Result<(&str, usize), VerifyError> {
        self.fields.get(key).map(|(v, l)| (v.as_str(), *l)).ok_or_else(|| VerifyError::Test {
            path: self.path.clone(),
            reason: format!("no `# {key}:` line (e.g. `# {key}: {example}`)"),
        })
    }

    /// The test the file names (`# test:`).
    ///
    /// # Errors
    /// As [`TestFile::field`].
    pub fn test(&self) -> Result<&str, VerifyError> {
        self.field("test", "circle_XY").map(|(v, _)| v)
    }

    /// The length units (`# units:`), as the tracker file states them.
    ///
    /// # Errors
    /// No units line, or units that are not mm, m or in.
    pub fn units(&self) -> Result<Units, VerifyError> {
        let (v, line) = self.field("units", "mm")?;
        Units::parse(v).ok_or_else(|| VerifyError::Line {
            path: self.path.clone(),
            line,
            reason: format!("unknown units `{v}` (mm, m or in)"),
        })
    }

    /// A number field, `None` when absent.
    ///
    /// # Errors
    /// A value that is not a finite number.
    pub fn number_field(&self, key: &str) -> Result<Option<f64>, VerifyError> {
        let Some((v, line)) = self.fields.get(key) else { return Ok(None) };
        parse_number(v).map(Some).ok_or_else(|| VerifyError::Line {
            path: self.path.clone(),
            line: *line,
            reason: format!("`{key}`: `{v}` {}", not_a_number(v)),
        })
    }

    /// Checks that every `# key:` field is one of `known` (the fields of the file's format).
    ///
    /// # Errors
    /// [`VerifyError::Line`] naming the first unknown key, its line and the known keys.
    pub fn only_fields(&self, format: &str, known: &[&str]) -> Result<(), VerifyError> {
        let unknown = self.fields.iter().filter(|(k, _)| !known.contains(&k.as_str())).min_by_key(|(_, (_, l))| *l);
        let Some((key, (_, line))) = unknown else { return Ok(()) };
        Err(VerifyError::Line {
            path: self.path.clone(),
            line: *line,
            reason: format!(
                "unknown field `# {key}:` (the fields of {format} are {}; a comment of prose has more than one word before a colon, or none)",
                known.join(", ")
            ),
        })
    }

    /// The index of column `name`, required.
    ///
    /// # Errors
    /// [`VerifyError::Test`] naming the column and the header.
    pub fn column(&self, name: &str) -> Result<usize, VerifyError> {
        self.columns.iter().position(|c| c == name).ok_or_else(|| VerifyError::Test {
            path: self.path.clone(),
            reason: format!("no `{name}` column (the header is `{}`)", self.columns.join(",")),
        })
    }

    /// Checks that the header holds only `allowed` columns, each once.
    ///
    /// # Errors
    /// [`VerifyError::Test`] naming the column.
    pub fn only_columns(&self, allowed: &[&str]) -> Result<(), VerifyError> {
        for (i, c) in self.columns.iter().enumerate() {
            if !allowed.contains(&c.as_str()) {
                return Err(VerifyError::Test {
                    path: self.path.clone(),
                    reason: format!("unknown column `{c}` (the columns are {})", allowed.join(", ")),
                });
            }
            if self.columns[..i].contains(c) {
                return Err(VerifyError::Test { path: self.path.clone(), reason: format!("column `{c}` twice") });
            }
        }
        Ok(())
    }

    /// The number in column `k` of a row, times `scale`.
    ///
    /// # Errors
    /// [`VerifyError::Line`] naming the line and column.
    pub fn number(&self, line: usize, row: &[String], k: usize, scale: f64) -> Result<f64, VerifyError> {
        let text = row.get(k).map_or("", String::as_str);
        parse_number(text).map(|v| v * scale).ok_or_else(|| VerifyError::Line {
            path: self.path.clone(),
            line,
            reason: format!("{}: `{text}` {}", self.columns.get(k).map_or("?", String::as_str), not_a_number(text)),
        })
    }
}

/// Why `text` is not read as a number: "is not finite" for one that overflows or is `inf`
/// or `NaN`, "is not a number" otherwise.
fn not_a_number(text: &str) -> &'static str {
    if text.trim().parse::<f64>().is_ok() { "is not finite" } else { "is not a number" }
}

/// A finite number, or `None`.
fn parse_number(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}
