//! `hexcal verify`'s exit status, for a script that gates on the verification: every output
//! is written first, then a finding a script must see ends the command with its own status
//! (docs/VERIFY.md, *Exit status*).

use crate::cli::CliError;
use crate::verify::Verification;
use crate::verify::conformity::Decision;

/// Exit status of a verification in which a measured figure does not conform to its limit.
pub const EXIT_NON_CONFORM: u8 = 4;
/// Exit status of a verification with an undecided conformity decision (within the guard
/// band) and none that does not conform.
pub const EXIT_UNDECIDED: u8 = 5;
/// Exit status of a verification whose measured figures, all decisions conforming (or no
/// limits), disagree with the prediction in the worse direction (`worse` or `mixed`).
pub const EXIT_WORSE_THAN_PREDICTED: u8 = 6;

/// The limits of `v` with decision `d`, as given.
fn specs_with(v: &Verification, d: Decision) -> Vec<&str> {
    v.conformity.iter().filter(|c| c.decision == Some(d)).map(|c| c.spec.as_str()).collect()
}

/// The finding that ends the command with a non-zero status, the most severe first:
/// a non-conforming figure, an undecided decision, a measurement worse than predicted;
/// `Ok` for a verification that conforms (or has no limit) and agrees with the prediction
/// (or is better than it).
///
/// # Errors
/// [`CliError::Finding`] with the status and what it is.
pub fn outcome(v: &Verification) -> Result<(), CliError> {
    let finding =
        |status: u8, what: String| Err(CliError::Finding { status, message: format!("{what} (exit status {status})") });
    let non_conform = specs_with(v, Decision::NonConform);
    if !non_conform.is_empty() {
        return finding(EXIT_NON_CONFORM, format!("does not conform: {}", non_conform.join(", ")));
    }
    let undecided = specs_with(v, Decision::Undecided);
    if !undecided.is_empty() {
        return finding(
            EXIT_UNDECIDED,
            format!("conformity undecided (within the guard band): {}", undecided.join(", ")),
        );
    }
    if matches!(v.overall.verdict.as_str(), "worse" | "mixed") {
        return finding(
            EXIT_WORSE_THAN_PREDICTED,
            format!(
                "the measurement disagrees with the prediction ({}): {} of {} figures outside their intervals",
                v.overall.verdict, v.overall.outside, v.overall.figures
            ),
        );
    }
    Ok(())
}
