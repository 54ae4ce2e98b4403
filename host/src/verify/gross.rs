//! Measured figures out of all proportion to the prediction: a figure that is not finite, or
//! whose magnitude exceeds [`MULTIPLE`] times the largest magnitude any of the prediction's
//! trials gave it, is refused as a reading out of scale (most likely the units of the
//! values: deviations in µm in a millimetre file, a pose's position shifted), not reported as
//! a machine worse than predicted.

use super::Prediction;
use super::error::VerifyError;
use super::formats::MeasuredTest;

/// How many times the largest magnitude of the prediction's trials a measured figure may
/// reach before it is refused: generous, as a machine several times worse than its budget is
/// a finding, not a mistake.
pub const MULTIPLE: f64 = 20.0;

/// The largest magnitude of figure `k` over the prediction's trials (finite values only).
pub(super) fn largest(prediction: &Prediction, k: usize) -> Option<f64> {
    prediction.rows.iter().filter_map(|r| r.get(k).copied()).filter(|v| v.is_finite()).map(f64::abs).reduce(f64::max)
}

/// Refuses a measured figure that is not finite or beyond [`MULTIPLE`] times the largest
/// magnitude of the prediction's trials.
///
/// # Errors
/// [`VerifyError::Test`] naming the file(s), the figure, its value, the bound and the likely
/// cause.
pub fn check(prediction: &Prediction, tests: &[MeasuredTest]) -> Result<(), VerifyError> {
    let Some(names) = prediction.summary.acceptance.as_ref().map(|a| &a.names) else { return Ok(()) };
    for t in tests {
        let path = std::path::PathBuf::from(t.files.join(" and "));
        for m in &t.figures {
            let q = crate::acceptance::figure_quantity(&m.name);
            let (scale, unit) = (q.display_scale(), q.display_symbol());
            let cause = "check the units of the values (a deviation column in µm in a file in mm, a `radius` column holding deviations, positions or angles in other units than stated)";
            if !m.value.is_finite() {
                let reason = format!("{} is {}: the readings are out of scale; {cause}", m.name, m.value);
                return Err(VerifyError::Test { path, reason });
            }
            let Some(max) = names.iter().position(|n| *n == m.name).and_then(|k| largest(prediction, k)) else {
                continue;
            };
            if max > 0.0 && m.value.abs() > MULTIPLE * max {
                let reason = format!(
                    "{} = {:.6e} {unit} is beyond {MULTIPLE} × the largest of the prediction's trial values ({:.4} {unit}): not a machine worse than predicted but a reading out of scale; {cause}",
                    m.name,
                    m.value * scale,
                    max * scale
                );
                return Err(VerifyError::Test { path, reason });
            }
        }
    }
    Ok(())
}
