//! Stated uncertainties and specification limits out of all proportion to the prediction,
//! as the readings are checked ([`super::gross`]): a U (a file's `# expanded_uncertainty:` or
//! `# expanded_uncertainty_angle:` line, `--uncertainty`) or a `--spec` limit more than
//! [`MULTIPLE`] times the largest magnitude any of the prediction's trials gave its figure,
//! or a U larger than the largest figure its test measured, is refused as a value in the
//! wrong unit (`# expanded_uncertainty: 1.4` in a millimetre file meant as µm,
//! `--spec "axis_X.A<=200 mm"` meant as µm), naming where it was given and what was probably
//! meant. Such a U would decide every conformity as undecided or non-conform, such a limit
//! every one as conform.

use super::Prediction;
use super::error::VerifyError;
use super::file::TestFile;
use super::formats::{MeasuredTest, traced_by};
use super::gross::{MULTIPLE, largest};
use super::stated::{FIELDS, Statement};
use crate::planning::target::Limit;

/// `value` (mm or rad) of `figure` in µm or µrad with its symbol, to 10⁻⁴ of them.
fn shown(figure: &str, value: f64) -> String {
    let q = crate::acceptance::figure_quantity(figure);
    let text = format!("{:.4}", value * q.display_scale());
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} {}", q.display_symbol())
}

/// The prediction's scale of `figure`: the largest magnitude of its trial values.
fn scale_of(prediction: &Prediction, figure: &str) -> Option<f64> {
    let names = &prediction.summary.acceptance.as_ref()?.names;
    names.iter().position(|n| n == figure).and_then(|k| largest(prediction, k)).filter(|s| *s > 0.0)
}

/// `value` (mm or rad) read as the same number in µm (µrad): what a value written in the
/// figure's base unit (mm, rad) was probably meant to be.
fn as_micro(figure: &str, value: f64) -> f64 {
    value / crate::acceptance::figure_quantity(figure).display_scale()
}

/// Why a value of `what` (a limit or U) on the figures `figures` is out of scale, beside
/// the largest figure measured of them (name, magnitude), if it is.
fn doubt(
    prediction: &Prediction,
    what: &str,
    value: f64,
    figures: &[&str],
    measured: Option<(&str, f64)>,
) -> Option<String> {
    let scale = figures.iter().filter_map(|f| scale_of(prediction, f).map(|s| (*f, s))).reduce(first_largest);
    if let Some((figure, s)) = scale.filter(|(_, s)| value > MULTIPLE * s) {
        return Some(format!(
            "{what} {} is beyond {MULTIPLE} × the prediction's scale of {figure} (its largest trial value, {})",
            shown(figure, value),
            shown(figure, s)
        ));
    }
    let (figure, m) = measured.filter(|(_, m)| value > *m)?;
    Some(format!(
        "{what} {} is larger than every figure its test measured (the largest, {figure}, is {})",
        shown(figure, value),
        shown(figure, m)
    ))
}

/// Of two (figure, magnitude), the larger; the first of equal ones (`axis_X.A` before the
/// `axis_X.A_down` equal to it).
fn first_largest<'a>(a: (&'a str, f64), b: (&'a str, f64)) -> (&'a str, f64) {
    if b.1 > a.1 { b } else { a }
}

/// Refuses a `--spec` limit beyond [`MULTIPLE`] times the prediction's scale of its figure.
///
/// # Errors
/// [`VerifyError::Usage`] beginning `--spec` and the text given, with the limit in µm
/// (µrad), the prediction's scale and, for a limit written in mm (rad), the same number in
/// µm (µrad) when that fits.
pub fn check_limits(prediction: &Prediction, limits: &[Limit]) -> Result<(), VerifyError> {
    for l in limits {
        let Some(why) = doubt(prediction, "the limit", l.limit, &[l.figure.as_str()], None) else { continue };
        let micro = as_micro(&l.figure, l.limit);
        let base = in_base_unit(&l.text);
        let hint = if base && doubt(prediction, "", micro, &[l.figure.as_str()], None).is_none() {
            let unit = if l.figure.ends_with("_rad") { "urad" } else { "um" };
            format!("did you mean {} (`{}<={}{unit}`)?", shown(&l.figure, micro), l.figure, number(micro, &l.figure))
        } else {
            "check the value and its unit".into()
        };
        return Err(VerifyError::Usage(format!(
            "--spec `{}`: {why}: every machine would conform to it; {hint}",
            l.text
        )));
    }
    Ok(())
}

/// Whether a `--spec` or `--uncertainty` text ends in the base unit (mm, rad).
fn in_base_unit(text: &str) -> bool {
    let t = text.trim_end();
    t.ends_with("mm") || (t.ends_with("rad") && !t.ends_with("urad") && !t.ends_with("µrad"))
}

/// `value` (mm or rad) of `figure` as the number of µm (µrad), as a user would write it.
fn number(value: f64, figure: &str) -> String {
    let q = crate::acceptance::figure_quantity(figure);
    let text = format!("{:.6}", value * q.display_scale());
    text.trim_end_matches('0').trim_end_matches('.').to_string()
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

/// Refuses a stated U out of scale: `--uncertainty` statements and every file's U lines.
///
/// # Errors
/// [`VerifyError::Usage`] beginning `--uncertainty` and the text given, or
/// [`VerifyError::Line`] at the file's line, with U in µm (µrad), the scale it is beyond and
/// what was probably meant.
pub fn check_uncertainties(
    prediction: &Prediction,
    tests: &[MeasuredTest],
    statements: &[Statement],
) -> Result<(), VerifyError> {
    for s in statements {
        let angular = s.figure.ends_with("_rad");
        let test = tests.iter().find(|t| t.figures.iter().any(|f| f.name == s.figure));
        let measured = test.and_then(|t| largest_measured(t, angular));
        let figures = [s.figure.as_str()];
        let Some(why) = doubt(prediction, "U =", s.u, &figures, measured) else { continue };
        let micro = as_micro(&s.figure, s.u);
        let hint = if in_base_unit(&s.text) && doubt(prediction, "", micro, &figures, measured).is_none() {
            let unit = if angular { "urad" } else { "um" };
            format!("did you mean {} (`{}={}{unit}`)?", shown(&s.figure, micro), s.figure, number(micro, &s.figure))
        } else {
            "check the value and its unit".into()
        };
        return Err(VerifyError::Usage(format!(
            "--uncertainty `{}`: {why}: not the uncertainty of a test instrument; {hint}",
            s.text
        )));
    }
    tests.iter().try_for_each(|t| t.files.iter().try_for_each(|p| check_file(prediction, t, p)))
}

/// Refuses the U lines of the file at `path` (one of `test`'s) out of scale.
fn check_file(prediction: &Prediction, test: &MeasuredTest, path: &str) -> Result<(), VerifyError> {
    let f = TestFile::read(std::path::Path::new(path))?;
    for (angular, key) in [(false, FIELDS[0]), (true, FIELDS[1])] {
        let Some(n) = f.number_field(key)? else { continue };
        let per_unit = if angular { super::poses::angle_scale(&f)? } else { f.units()?.mm() };
        let applies: Vec<&str> = test
            .figures
            .iter()
            .filter(|m| m.name.ends_with("_rad") == angular && traced_by(&m.name, &f))
            .map(|m| m.name.as_str())
            .collect();
        let measured = test
            .figures
            .iter()
            .filter(|m| applies.contains(&m.name.as_str()) && m.value.is_finite())
            .map(|m| (m.name.as_str(), m.value.abs()))
            .reduce(first_largest);
        let field = if angular { "angle_units" } else { "units" };
        let units = f.fields.get(field).map_or("", |(t, _)| t.as_str());
        let what = format!("read in the file's {field} ({units}), U =");
        let Some(why) = doubt(prediction, &what, n * per_unit, &applies, measured) else { continue };
        let (text, line) = f.fields.get(key).map_or(("", 0), |(t, l)| (t.as_str(), *l));
        let micro = n * if angular { 1e-6 } else { 1e-3 };
        let fits =
            (micro / (n * per_unit) - 1.0).abs() > 1e-9 && doubt(prediction, "", micro, &applies, measured).is_none();
        let hint = match applies.first().filter(|_| fits) {
            Some(figure) => {
                format!("did you mean {} (`# {key}: {}` in {units})?", shown(figure, micro), short(micro / per_unit))
            }
            None => format!("check the value and the file's `# {field}:`"),
        };
        let reason = format!("`# {key}: {text}`: {why}: not the uncertainty of a test instrument; {hint}");
        return Err(VerifyError::Line { path: f.path.clone(), line, reason });
    }
    Ok(())
}

/// `x` as a user would write it: up to 9 decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let text = format!("{x:.9}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}
