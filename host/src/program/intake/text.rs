//! What a measurement file's text is before it is parsed (a CSV, a dataset, or neither), how
//! a line is named, and how a value from the file is shown in a message.

use std::path::Path;

use super::{IntakeError, Units};

/// Largest coordinate accepted, mm: 10 km, beyond the reach of any laser tracker (the
/// longest reach about 80 m) even with a units mistake (a millimetre file read as metres
/// stays below it, so the physical checks can name the mistake), and far below where
/// arithmetic on it loses the micrometre.
pub const MAX_COORDINATE_MM: f64 = 1e7;

/// Longest piece of the file's own text a message repeats, characters; longer text is cut
/// and its length stated.
pub const MAX_SHOWN_CHARS: usize = 60;

/// `text` on one line: control characters (a newline, an escape sequence) escaped.
#[must_use]
pub fn shown_line(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// `text` as a message shows it: at most [`MAX_SHOWN_CHARS`] characters, control
/// characters escaped, and the length of what was cut.
#[must_use]
pub fn shown(text: &str) -> String {
    let head: String = text.chars().take(MAX_SHOWN_CHARS).collect();
    let mut out = shown_line(&head);
    let count = text.chars().count();
    if count > MAX_SHOWN_CHARS {
        out += &format!("… ({count} characters)");
    }
    out
}

/// What a file's text is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A JSON object: a hexcal dataset.
    Dataset,
    /// Anything else that is text: a tracker CSV.
    Csv,
}

/// Classifies `text` (the file `path`): a dataset or a CSV; an empty file, binary data and a
/// JSON array are refused for what they are.
///
/// # Errors
/// [`IntakeError::NotMeasurements`] saying what the file is.
pub fn classify(path: &Path, text: &str) -> Result<FileKind, IntakeError> {
    let bad = |reason: String| IntakeError::NotMeasurements { path: path.into(), reason };
    if text.trim().is_empty() {
        return Err(bad(format!("the file is empty ({} bytes of white space at most)", text.len())));
    }
    if let Some((at, c)) = text.char_indices().find(|(_, c)| c.is_control() && !matches!(c, '\n' | '\r' | '\t')) {
        return Err(bad(format!("binary data (control character {} at byte {at}), not text", c.escape_default())));
    }
    match text.trim_start().chars().next() {
        Some('{') => Ok(FileKind::Dataset),
        Some('[') => Err(bad(
            "a JSON array; a dataset is a JSON object (`hexcal simulate --export-dataset`), a tracker export a CSV"
                .into(),
        )),
        _ => Ok(FileKind::Csv),
    }
}

/// The line (from 1) at byte `byte` of `text`, counted on from an earlier answer: lines are
/// counted once however many records are read.
#[derive(Debug, Default)]
pub struct LineCounter {
    byte: usize,
    line: usize,
}

impl LineCounter {
    /// The line of the record that starts at or after byte `byte` (where the CSV reader says a
    /// record begins): comment lines (`#`) and blank lines before it are skipped, as the
    /// reader skips them.
    pub fn record_line(&mut self, text: &str, byte: usize) -> usize {
        let mut at = byte.min(text.len());
        while let Some(rest) = text.get(at..) {
            let skipped = rest.starts_with('#') || rest.starts_with('\n') || rest.starts_with("\r\n");
            match rest.find('\n') {
                Some(i) if skipped => at += i + 1,
                _ => break,
            }
        }
        self.line(text, at)
    }

    /// The line holding byte `byte` (at or after the last byte asked about).
    pub fn line(&mut self, text: &str, byte: usize) -> usize {
        let end = byte.min(text.len());
        if end >= self.byte {
            self.line += text.as_bytes()[self.byte..end].iter().filter(|b| **b == b'\n').count();
            self.byte = end;
        }
        self.line + 1
    }
}

/// `value` (read as `text` in `units`) converted to mm, or why it cannot be a coordinate: not
/// finite, or beyond [`MAX_COORDINATE_MM`].
///
/// # Errors
/// The reason, showing the file's text.
pub fn coordinate_mm(text: &str, value: f64, units: Units) -> Result<f64, String> {
    let mm = value * units.mm();
    if !value.is_finite() {
        return Err(format!("`{}` is not finite", shown(text)));
    }
    if mm.is_nan() || mm.abs() > MAX_COORDINATE_MM {
        return Err(format!(
            "`{}` {units} is beyond the reach of any tracker (|coordinate| ≤ {MAX_COORDINATE_MM:e} mm)",
            shown(text)
        ));
    }
    Ok(mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_text_is_cut_and_control_characters_escaped() {
        let long = "N".repeat(10_000_000);
        let s = shown(&long);
        assert!(s.len() < 100 && s.ends_with("… (10000000 characters)"), "{s}");
        assert_eq!(shown("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
        assert_eq!(shown("ST0.R1"), "ST0.R1");
    }

    #[test]
    fn empty_binary_and_array_files_are_named_for_what_they_are() {
        let p = Path::new("m.csv");
        let e = |t: &str| classify(p, t).unwrap_err().to_string();
        assert!(e("").contains("m.csv: not a measurement file: the file is empty"), "{}", e(""));
        assert!(e(" \n\n").contains("empty"));
        assert!(e("\0\0\u{7f}ELF").contains("binary data (control character \\u{0} at byte 0)"), "{}", e("\0"));
        assert!(e("[1, 2]").contains("a JSON array"));
        assert_eq!(classify(p, " {\"schema\": 1}").unwrap(), FileKind::Dataset);
        assert_eq!(classify(p, "# units: mm\nname,x,y,z\n").unwrap(), FileKind::Csv);
    }

    #[test]
    fn lines_are_counted_from_the_text() {
        let text = "a\nb\n\nc\n";
        let mut c = LineCounter::default();
        assert_eq!(c.line(text, 0), 1);
        assert_eq!(c.line(text, 2), 2);
        assert_eq!(c.line(text, 5), 4);
        let csv = "# units: mm\n\n# more\nname,x\n";
        assert_eq!(LineCounter::default().record_line(csv, 0), 4);
    }

    #[test]
    fn coordinates_beyond_any_tracker_are_refused() {
        assert_eq!(coordinate_mm("2", 2.0, Units::In).unwrap(), 50.8);
        let e = coordinate_mm("1e308", 1e308, Units::Mm).unwrap_err();
        assert!(e.contains("`1e308` mm is beyond the reach of any tracker") && e.len() < 120, "{e}");
        assert!(coordinate_mm("1e300", 1e300, Units::M).is_err());
        assert!(coordinate_mm("3000", 3000.0, Units::M).is_ok(), "a millimetre file read as metres reaches the checks");
        assert!(coordinate_mm("NaN", f64::NAN, Units::Mm).unwrap_err().contains("not finite"));
    }
}
