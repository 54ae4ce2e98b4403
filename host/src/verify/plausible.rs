//! Stated uncertainties and specification limits checked against the prediction and the
//! measured figures, to catch a unit slip (a value meant in µm written in mm, or the other way
//! round) without refusing what a user means. A value is refused only where a slip is the
//! likely reading: it is far out of scale as given, and the same number read in µm (µrad)
//! would be plausible. Otherwise a value out of scale is taken as given, with a note.
//!
//! - A `--spec` limit beyond [`MULTIPLE`] times the largest magnitude any of the prediction's
//!   trials gave its figure (every machine would conform) is refused when it is written in mm
//!   (rad) and the same number in µm (µrad) is at or above the figure's measured value and its
//!   U (for a figure not measured: at or above its U and 1/[`MULTIPLE`] of the prediction's
//!   scale): `--spec "axis_X.A<=200 mm"` meant as µm. A limit written in µm (µrad), or one
//!   whose µm reading would itself be refused, is the user's own: a note.
//! - A U larger than every figure its test measured and than the prediction's scale (the
//!   largest trial magnitude) of its figures is refused when written in mm (rad) and the same
//!   number in µm (µrad) is below both: `# expanded_uncertainty: 1.4` in a millimetre file
//!   meant as µm. Otherwise a note: such a U decides every conformity as undecided or
//!   non-conform.
//! - A limit not above its own U can never be found conforming: a note.
//! - A U below [`SMALLEST_U`] µm (µrad), which the outputs would print as 0.00, and a limit or
//!   U beyond 1 km (1000 rad) are refused: no test instrument is that exact, no figure of a
//!   machine that large.

use super::Prediction;
use super::error::VerifyError;
use super::file::TestFile;
use super::formats::{MeasuredTest, traced_by};
use super::gross::{MULTIPLE, largest};
use super::stated::{FIELDS, Statement};
use crate::planning::target::Limit;

/// The smallest U accepted, µm (µrad): half the outputs' resolution of 0.01 µm (µrad), below
/// which U would print as 0.00.
pub const SMALLEST_U: f64 = 0.005;

/// The largest limit or U accepted: 1 km for lengths (mm), 1000 rad for angles (rad), with
/// its text.
fn absurd(angular: bool) -> (f64, &'static str) {
    if angular { (1e3, "1000 rad") } else { (1e6, "1 km") }
}

/// Display scale (µm per mm, µrad per rad) and symbol.
fn display(angular: bool) -> (f64, &'static str) {
    if angular { (1e6, "µrad") } else { (1e3, "µm") }
}

/// `value` (mm or rad) in µm or µrad with its symbol, to 10⁻⁴ of them (in exponent notation
/// beyond 10⁹ or below 10⁻⁴ of them).
fn shown(angular: bool, value: f64) -> String {
    let (scale, symbol) = display(angular);
    let x = value * scale;
    if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
        return format!("{x:.3e} {symbol}");
    }
    let text = format!("{x:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} {symbol}")
}

/// The prediction's scale of `figure`: the largest magnitude of its trial values.
fn scale_of(prediction: &Prediction, figure: &str) -> Option<f64> {
    let names = &prediction.summary.acceptance.as_ref()?.names;
    names.iter().position(|n| n == figure).and_then(|k| largest(prediction, k)).filter(|s| *s > 0.0)
}

/// `value` (mm or rad) read as the same number in µm (µrad): what a value written in the
/// base unit (mm, rad) was probably meant to be.
fn as_micro(angular: bool, value: f64) -> f64 {
    value / display(angular).0
}

/// Of two (figure, magnitude), the larger; the first of equal ones (`axis_X.A` before the
/// `axis_X.A_down` equal to it).
fn first_largest<'a>(a: (&'a str, f64), b: (&'a str, f64)) -> (&'a str, f64) {
    if b.1 > a.1 { b } else { a }
}

/// Whether a `--spec` or `--uncertainty` text ends in the base unit (mm, rad).
fn in_base_unit(text: &str) -> bool {
    let t = text.trim_end();
    t.ends_with("mm") || (t.ends_with("rad") && !t.ends_with("urad") && !t.ends_with("µrad"))
}

/// `value` (mm or rad) as the number of µm (µrad), as a user would write it.
fn number(angular: bool, value: f64) -> String {
    let text = format!("{:.6}", value * display(angular).0);
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Checks every `--spec` limit against the prediction's scale of its figure, the measured
/// value and its U; returns the notes on limits taken as given (out of scale, or not above
/// their own U).
///
/// # Errors
/// [`VerifyError::Usage`] beginning `--spec` and the text given: a limit beyond 1 km
/// (1000 rad), or one out of scale whose µm (µrad) reading is plausible, with that reading.
pub fn check_limits(
    prediction: &Prediction,
    limits: &[Limit],
    tests: &[MeasuredTest],
    statements: &[Statement],
) -> Result<Vec<String>, VerifyError> {
    let mut notes = Vec::new();
    for l in limits {
        let (f, angular) = (l.figure.as_str(), l.figure.ends_with("_rad"));
        let refuse = |why: String| VerifyError::Usage(format!("--spec `{}`: {why}", l.text));
        if l.limit > absurd(angular).0 {
            let why = format!("the limit is beyond {}: no figure of a machine is that large", absurd(angular).1);
            return Err(refuse(format!("{why}; check the value and its unit")));
        }
        let measured = tests.iter().flat_map(|t| &t.figures).find(|m| m.name == l.figure);
        let u = match measured {
            Some(m) => m.expanded_uncertainty,
            None => statements.iter().find(|s| s.figure == l.figure).map(|s| s.u),
        };
        if let Some(u) = u.filter(|u| l.limit <= *u) {
            notes.push(format!(
                "--spec `{}`: the limit {} is not above its own U ({}): a measurement with this U can never be found conforming (that needs |x| ≤ L − U)",
                l.text,
                shown(angular, l.limit),
                shown(angular, u)
            ));
        }
        let Some(s) = scale_of(prediction, f).filter(|s| l.limit > MULTIPLE * s) else { continue };
        let why = format!(
            "the limit {} is beyond {MULTIPLE} × the prediction's scale of {f} (its largest trial value, {}): every machine would conform to it",
            shown(angular, l.limit),
            shown(angular, s)
        );
        let micro = as_micro(angular, l.limit);
        let floor = measured.map_or(s / MULTIPLE, |m| m.value.abs()).max(u.unwrap_or(0.0));
        if in_base_unit(&l.text) && micro >= floor {
            let unit = if angular { "urad" } else { "um" };
            let hint = format!("did you mean {} (`{f}<={}{unit}`)?", shown(angular, micro), number(angular, micro));
            return Err(refuse(format!("{why}; {hint}")));
        }
        notes.push(format!("--spec `{}`: {why}; taken as given", l.text));
    }
    Ok(notes)
}

/// What is made of a stated U.
enum Judged {
    /// Nothing to say.
    Fine,
    /// Taken as given, with this note.
    Note(String),
    /// Refused for this reason, with the µm (µrad) reading (mm or rad) when a unit slip is the
    /// likely reading.
    Refused(String, Option<f64>),
}

/// U (mm or rad) of the figures `figures` (angles when `angular`), beside the largest of them
/// measured; `slip` when U is written in the base unit (mm, rad), so that its µm (µrad)
/// reading may be what was meant.
fn judge(
    prediction: &Prediction,
    u: f64,
    angular: bool,
    figures: &[&str],
    measured: Option<(&str, f64)>,
    slip: bool,
) -> Judged {
    if u > absurd(angular).0 {
        return Judged::Refused(
            format!("U is beyond {}: no test instrument is that uncertain", absurd(angular).1),
            None,
        );
    }
    let smallest = as_micro(angular, SMALLEST_U);
    if u < smallest {
        let why = format!(
            "U = {} is below {}, the smallest the outputs print (it would read 0.00): no test instrument is that exact",
            shown(angular, u),
            shown(angular, smallest)
        );
        return Judged::Refused(why, None);
    }
    let scale = figures.iter().filter_map(|f| scale_of(prediction, f).map(|s| (*f, s))).reduce(first_largest);
    let Some((sf, s)) = scale.filter(|(_, s)| u > *s && measured.is_none_or(|(_, m)| u > m)) else {
        return Judged::Fine;
    };
    let beside = format!("the prediction's scale of {sf} (its largest trial value, {})", shown(angular, s));
    let why = match measured {
        Some((mf, m)) => format!(
            "U = {} is larger than every figure its test measured (the largest, {mf}, is {}) and than {beside}",
            shown(angular, u),
            shown(angular, m)
        ),
        None => format!("U = {} is larger than {beside}", shown(angular, u)),
    };
    let micro = as_micro(angular, u);
    if slip && micro >= smallest && micro < s && measured.is_none_or(|(_, m)| micro < m) {
        return Judged::Refused(format!("{why}: not the uncertainty of a test instrument"), Some(micro));
    }
    Judged::Note(format!("{why}: every decision on it is undecided or non-conform; taken as given"))
}

/// The figures of `test` of the kind of `figure` (lengths, or angles for `_rad`), and the
/// largest of them measured.
fn largest_measured(test: &MeasuredTest, angular: bool) -> Option<(&str, f64)> {
    test.figures
        .iter()
        .filter(|f| f.name.ends_with("_rad") == angular && f.value.is_finite())
        .map(|f| (f.name.as_str(), f.value.abs()))
        .reduce(first_largest)
}

/// Checks every stated U, `--uncertainty` statements and every file's U lines, against the
/// prediction's scale and the measured figures; returns the notes on those taken as given.
///
/// # Errors
/// [`VerifyError::Usage`] beginning `--uncertainty` and the text given, or
/// [`VerifyError::Line`] at the file's line: a U below [`SMALLEST_U`], beyond 1 km
/// (1000 rad), or out of scale where its µm (µrad) reading is plausible, with that reading.
pub fn check_uncertainties(
    prediction: &Prediction,
    tests: &[MeasuredTest],
    statements: &[Statement],
) -> Result<Vec<String>, VerifyError> {
    let mut notes = Vec::new();
    for s in statements {
        let angular = s.figure.ends_with("_rad");
        let test = tests.iter().find(|t| t.figures.iter().any(|f| f.name == s.figure));
        let measured = test.and_then(|t| largest_measured(t, angular));
        let figures = [s.figure.as_str()];
        let refuse = |why: String| VerifyError::Usage(format!("--uncertainty `{}`: {why}", s.text));
        match judge(prediction, s.u, angular, &figures, measured, in_base_unit(&s.text)) {
            Judged::Fine => {}
            Judged::Note(note) => notes.push(format!("--uncertainty `{}`: {note}", s.text)),
            Judged::Refused(why, None) => return Err(refuse(format!("{why}; check the value and its unit"))),
            Judged::Refused(why, Some(micro)) => {
                let unit = if angular { "urad" } else { "um" };
                let (meant, n) = (shown(angular, micro), number(angular, micro));
                return Err(refuse(format!("{why}; did you mean {meant} (`{}={n}{unit}`)?", s.figure)));
            }
        }
    }
    for t in tests {
        for p in &t.files {
            notes.extend(check_file(prediction, t, p)?);
        }
    }
    Ok(notes)
}

/// Checks the U lines of the file at `path` (one of `test`'s).
fn check_file(prediction: &Prediction, test: &MeasuredTest, path: &str) -> Result<Vec<String>, VerifyError> {
    let f = TestFile::read(std::path::Path::new(path))?;
    let mut notes = Vec::new();
    for (angular, key) in [(false, FIELDS[0]), (true, FIELDS[1])] {
        let Some(n) = f.number_field(key)? else { continue };
        let per_unit = if angular { super::poses::angle_scale(&f)? } else { f.units()?.mm() };
        let applies: Vec<&str> = test
            .figures
            .iter()
            .filter(|m| m.name.ends_with("_rad") == angular && traced_by(&m.name, &f))
            .map(|m| m.name.as_str())
            .collect();
        if applies.is_empty() {
            continue;
        }
        let measured = test
            .figures
            .iter()
            .filter(|m| applies.contains(&m.name.as_str()) && m.value.is_finite())
            .map(|m| (m.name.as_str(), m.value.abs()))
            .reduce(first_largest);
        let field = if angular { "angle_units" } else { "units" };
        let units = f.fields.get(field).map_or("", |(t, _)| t.as_str());
        let (text, line) = f.fields.get(key).map_or(("", 0), |(t, l)| (t.as_str(), *l));
        let u = n * per_unit;
        let slip = (as_micro(angular, n) / u - 1.0).abs() > 1e-9;
        let at = |why: String| format!("`# {key}: {text}`: read in the file's {field} ({units}), {why}");
        let reason = match judge(prediction, u, angular, &applies, measured, slip) {
            Judged::Fine => continue,
            Judged::Note(note) => {
                notes.push(format!("{}: line {line}: {}", f.path.display(), at(note)));
                continue;
            }
            Judged::Refused(why, None) => format!("{}; check the value and the file's `# {field}:`", at(why)),
            Judged::Refused(why, Some(micro)) => {
                let hint = format!("`# {key}: {}` in {units}", short(micro / per_unit));
                format!("{}; did you mean {} ({hint})?", at(why), shown(angular, micro))
            }
        };
        return Err(VerifyError::Line { path: f.path.clone(), line, reason });
    }
    Ok(notes)
}

/// `x` as a user would write it: up to 9 decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let text = format!("{x:.9}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}
