//! The conditions a tracker CSV states in its header lines (docs/MEASUREMENTS.md):
//!
//! ```text
//! # units: mm
//! # temperature_c: 20.1
//! # pressure_hpa: 1012.5
//! # humidity_percent: 45
//! # measured_on: 2026-12-01
//! # tracker_serial: T-123
//! ```
//!
//! A `#` line `key: value` (or `key = value`) whose key is one of
//! [`CONDITION_KEYS`](crate::config::conditions::CONDITION_KEYS) is checked and kept with its
//! line; any other `#` line is a comment, as it always was.

use std::path::Path;

use super::IntakeError;
use super::text::{shown, shown_line};
use crate::config::conditions::MeasurementConditions;

/// Longest value of a header line, characters: an identification, never a paragraph.
pub const MAX_CONDITION_CHARS: usize = 200;

/// The conditions stated by `text`'s `#` lines (`path` names the file in messages).
///
/// # Errors
/// [`IntakeError::Conditions`] naming the line of a value that is empty, longer than
/// [`MAX_CONDITION_CHARS`], not a number, out of range, not a date, or different from an
/// earlier line's.
pub fn stated_conditions(path: &Path, text: &str) -> Result<MeasurementConditions, IntakeError> {
    let mut out = MeasurementConditions::default();
    for (i, line) in text.lines().enumerate() {
        let Some(comment) = line.trim_start().strip_prefix('#') else { continue };
        let Some((key, value)) = comment.split_once([':', '=']) else { continue };
        let key = key.trim().to_ascii_lowercase();
        let bad = |reason: String| IntakeError::Conditions { path: path.into(), line: i + 1, reason };
        let value = value.trim();
        if value.chars().count() > MAX_CONDITION_CHARS {
            return Err(bad(format!(
                "{}: `{}` is longer than {MAX_CONDITION_CHARS} characters",
                shown(&key),
                shown(value)
            )));
        }
        out.state(&key, value, i + 1).map_err(|reason| bad(shown_line(&reason)))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_lines_are_read_with_their_lines_and_other_comments_left_alone() {
        let text = "# simulated: seed 7\n# units: mm\n# Temperature_C = 20.1\n# measured_on: 2026-12-01\nname,x,y,z\n";
        let c = stated_conditions(Path::new("m.csv"), text).unwrap();
        assert_eq!(c.temperature_c.map(|t| (t.value, t.line)), Some((20.1, 3)));
        assert_eq!(c.measured_on[0].line, 4);
        let e = stated_conditions(Path::new("m.csv"), "# units: mm\n# humidity_percent: 140\nname,x,y,z\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "m.csv: line 2: humidity_percent: 140 % is outside what a calibration laboratory's environment can be (0 to 100 %)"
        );
    }
}
