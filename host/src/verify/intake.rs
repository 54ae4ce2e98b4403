//! What the measured test files must be before their readings are read: each file named
//! once on the command line, and in each only the `# key:` fields of its format, none its
//! test cannot use (docs/VERIFY.md).

use std::path::{Path, PathBuf};

use super::error::VerifyError;
use super::file::TestFile;
use super::stated;
use crate::config::Tests;

/// The `# key:` fields every format has; the pose file adds its angle units and the U of its
/// angle figures, a ball-bar trace its plane, direction and nominal radius.
const COMMON_FIELDS: [&str; 4] = ["test", "units", "instrument", "expanded_uncertainty"];

/// The format of `test`'s files and its fields.
#[must_use]
pub fn fields_of(test: &str) -> (&'static str, Vec<&'static str>) {
    let (format, own): (&str, &[&str]) = if test.starts_with("circle_") {
        ("a ball-bar trace", &["plane", "direction", "nominal_radius"])
    } else if test.starts_with("axis_") {
        ("a positioning run", &[])
    } else {
        ("the pose file", &["angle_units", stated::FIELDS[1]])
    };
    (format, COMMON_FIELDS.iter().chain(own).copied().collect())
}

/// Refuses a U field for angles (`# expanded_uncertainty_angle:`) in a file whose test has no
/// angle figures (a ball-bar trace, a positioning run): it would be accepted and ignored, and
/// a U meant for figures of another file left unstated.
///
/// # Errors
/// [`VerifyError::Line`] naming the file, the line and the test.
pub fn refuse_unusable_fields(f: &TestFile, tests: &Tests, test: &str) -> Result<(), VerifyError> {
    let key = stated::FIELDS[1];
    let Some((text, line)) = f.fields.get(key) else { return Ok(()) };
    let starts = crate::acceptance::test_starts(tests);
    let names = crate::acceptance::figure_names(tests);
    let Some(i) = starts.iter().position(|(n, _)| n == test) else { return Ok(()) };
    let end = starts.get(i + 1).map_or(names.len(), |(_, at)| *at);
    if names[starts[i].1..end].iter().any(|n| n.ends_with("_rad")) {
        return Ok(());
    }
    let (format, _) = fields_of(test);
    let reason = format!(
        "`# {key}: {text}`: test {test} has no angle figures, so this U would apply to nothing ({format} states the U of its lengths with `# {}:`; the angle U is the pose file's)",
        stated::FIELDS[0]
    );
    Err(VerifyError::Line { path: f.path.clone(), line: *line, reason })
}

/// Refuses a measured test file named twice on the command line (compared by canonical
/// path: `tests/a.csv` and `./tests/a.csv` are one file), which would otherwise be taken for
/// two files measuring the same test.
///
/// # Errors
/// [`VerifyError::Usage`] beginning with the file, as given the second time.
pub fn refuse_named_twice(paths: &[PathBuf]) -> Result<(), VerifyError> {
    let canonical: Vec<PathBuf> =
        paths.iter().map(|p| std::fs::canonicalize(p).unwrap_or_else(|_| p.clone())).collect();
    for (i, c) in canonical.iter().enumerate() {
        if let Some(first) = canonical[..i].iter().position(|d| d == c) {
            let (a, b) = (shown(&paths[first]), shown(&paths[i]));
            let also = if a == b { "twice".to_string() } else { format!("twice (also as {a})") };
            return Err(VerifyError::Usage(format!(
                "{b}: the same measured test file is named {also} on the command line; name each file once"
            )));
        }
    }
    Ok(())
}

/// A path as the messages show it.
fn shown(p: &Path) -> String {
    p.display().to_string()
}
