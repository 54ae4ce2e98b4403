//! The expanded uncertainty U (k = 2) of a measured figure as the user states it: a file's
//! `# expanded_uncertainty:` (lengths, the file's units) or `# expanded_uncertainty_angle:`
//! (angles, the file's angle units) line, or `--uncertainty FIGURE=VALUE UNIT`. One rule for
//! both: U is finite and positive (a guard band of zero or less would decide conformity from
//! the bare value).

use std::str::FromStr;

use super::error::VerifyError;
use super::file::TestFile;
use crate::planning::error::TargetProblem;
use crate::planning::target::value_of;

/// The file fields that state U: lengths, then angles.
pub const FIELDS: [&str; 2] = ["expanded_uncertainty", "expanded_uncertainty_angle"];

/// Why a stated U is refused, for a file's line and `--uncertainty` alike.
pub const NOT_POSITIVE: &str = "an expanded uncertainty must be positive and finite (a guard band of zero would decide conformity from the bare value)";

/// Why a stated U that is not finite (`1e400`, `inf`) is refused.
pub const NOT_FINITE: &str = "an expanded uncertainty must be finite (this one is not)";

/// Whether `u` is a usable expanded uncertainty: finite and positive.
#[must_use]
pub fn usable(u: f64) -> bool {
    u.is_finite() && u > 0.0
}

/// Why `u` is not [`usable`]: [`NOT_FINITE`] or [`NOT_POSITIVE`].
fn unusable(u: f64) -> &'static str {
    if u.is_finite() { NOT_POSITIVE } else { NOT_FINITE }
}

/// The U that field `key` of `f` states, in the file's units; `None` when absent.
///
/// # Errors
/// [`VerifyError::Line`] naming the file, the line and its text: a value that is not a
/// number, or one that is not [`usable`].
pub fn from_file(f: &TestFile, key: &str) -> Result<Option<f64>, VerifyError> {
    let Some(u) = f.number_field(key)? else { return Ok(None) };
    if usable(u) {
        return Ok(Some(u));
    }
    let (text, line) = f.fields.get(key).map_or(("", 0), |(t, l)| (t.as_str(), *l));
    Err(VerifyError::Line { path: f.path.clone(), line, reason: format!("`# {key}: {text}`: {}", unusable(u)) })
}

/// Checks every U field of `f`, also those no figure of the file uses.
///
/// # Errors
/// As [`from_file`].
pub fn check_file(f: &TestFile) -> Result<(), VerifyError> {
    FIELDS.iter().try_for_each(|key| from_file(f, key).map(|_| ()))
}

/// One `--uncertainty FIGURE=VALUE UNIT`: U of one measured figure, in place of its file's.
#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    /// The figure, as the simulation names it (`pose_P1.AP`).
    pub figure: String,
    /// U, mm (rad for figures whose names end `_rad`).
    pub u: f64,
    /// The text the user gave.
    pub text: String,
}

/// `--uncertainty`'s syntax, as its errors quote it.
const SYNTAX: &str = "write FIGURE=VALUE UNIT, e.g. pose_P1.AP=5um or pose_P1.AP_a_rad=20urad";

impl FromStr for Statement {
    type Err = VerifyError;

    /// Reads `FIGURE=VALUE UNIT` (units um, mm, urad, rad).
    ///
    /// # Errors
    /// [`VerifyError::Usage`] beginning `--uncertainty` and the text given: no `=` (or a
    /// `--spec` limit's `<=`), no figure, no unit or another one, a length's U in an angle's
    /// unit, or a U that is not [`usable`].
    fn from_str(text: &str) -> Result<Self, VerifyError> {
        let bad = |why: String| VerifyError::Usage(format!("--uncertainty `{text}`: {why}"));
        if text.contains("<=") {
            return Err(bad(format!("{SYNTAX} (FIGURE<=VALUE UNIT is a limit: --spec)")));
        }
        let (figure, value) = text.split_once('=').ok_or_else(|| bad(SYNTAX.into()))?;
        let figure = figure.trim();
        if figure.is_empty() {
            return Err(bad(format!("no figure: {SYNTAX}")));
        }
        let quantity = crate::acceptance::figure_quantity(figure);
        let u = value_of(figure, quantity, value).map_err(|problem| match problem {
            TargetProblem::Unit(unit) if unit.is_empty() => bad(format!("no unit after the value: {SYNTAX}")),
            other => bad(other.to_string()),
        })?;
        if !usable(u) {
            return Err(bad(unusable(u).into()));
        }
        Ok(Self { figure: figure.to_string(), u, text: text.to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statements_quote_their_own_syntax_and_text() {
        let s: Statement = "pose_P1.AP=5um".parse().unwrap();
        assert_eq!((s.figure.as_str(), s.u), ("pose_P1.AP", 0.005));
        let s: Statement = "pose_P1.AP=5e-1um".parse().unwrap();
        assert_eq!((s.figure.as_str(), s.u), ("pose_P1.AP", 0.0005), "exponent notation");
        let s: Statement = "pose_P1.AP_a_rad = 20 urad".parse().unwrap();
        assert_eq!((s.figure.as_str(), s.u), ("pose_P1.AP_a_rad", 20e-6));
        for (text, says) in [
            ("pose_P1.AP", "write FIGURE=VALUE UNIT"),
            ("pose_P1.AP<=5um", "is a limit: --spec"),
            ("=5um", "no figure"),
            ("pose_P1.AP=5", "no unit after the value"),
            ("pose_P1.AP=5furlong", "unit `furlong` is not um, mm, urad or rad"),
            ("pose_P1.AP=abc um", "`abc um` is not a number"),
            ("pose_P1.AP=5urad", "pose_P1.AP is a length, not urad"),
            ("pose_P1.AP=0um", NOT_POSITIVE),
            ("pose_P1.AP=-1um", NOT_POSITIVE),
            ("pose_P1.AP=1e400um", NOT_FINITE),
            ("pose_P1.AP=-1e400um", NOT_FINITE),
        ] {
            let e = text.parse::<Statement>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("--uncertainty `{text}`: ")) && e.contains(says), "{text}: {e}");
            assert!(!e.contains("<=") || text.contains("<="), "no invented limit: {e}");
        }
    }
}
