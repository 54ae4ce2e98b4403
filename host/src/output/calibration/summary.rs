//! What a calibration's one-screen summary states of the calibration itself, beside the
//! Monte Carlo's headline figures ([`crate::output::headline`]): the measurement and its
//! judgement, the corrections, the conformity its certificate carries, and the flags of all
//! three.

use std::fmt::Write as _;
use std::path::Path;

use crate::machine::params::quantity;
use crate::output::calibration::{CalibrationResult, ParameterResult};
use crate::output::rounding::{U_DIGITS, decimals, fixed};
use crate::verify::conformity::{Decision, SpecResult};

/// The summary's lines of the calibration `r`: the physical checks, the residuals judged and
/// flagged, and the corrections, significant and largest.
#[must_use]
pub fn render_calibration(r: &CalibrationResult) -> String {
    let j = &r.judgement;
    let steps = j.steps.iter().filter(|s| s.flagged).count();
    let points = j.flagged().count();
    let failed = r.checks.failures.len();
    let checks = if failed == 0 {
        format!("all {} physical checks passed", r.checks.made.len())
    } else {
        format!("{failed} physical check failure(s) (FLAGGED)")
    };
    let mut out = format!(
        "  measurement: {checks}; {} residuals in {} fits judged against the budget ({} simulated trials): {steps} fit(s) and {points} point(s) flagged",
        j.points.len(),
        j.steps.len(),
        j.trials
    );
    if !r.excluded.is_empty() || !r.left_out.is_empty() {
        let _ = write!(out, "; {} point(s) left out ({} by --exclude)", r.left_out.len(), r.excluded.len());
    }
    let _ = writeln!(out, "\n  corrections: {}", corrections(&r.parameters));
    out
}

/// How many corrections are significant (at least twice their u) and the largest length
/// correction, at two significant digits of its u.
fn corrections(rows: &[ParameterResult]) -> String {
    let lengths = rows.iter().enumerate().filter(|(k, _)| quantity(*k).display_symbol() == "µm");
    let Some((k, largest)) = lengths.max_by(|a, b| a.1.deviation.abs().total_cmp(&b.1.deviation.abs())) else {
        return "none".into();
    };
    let scale = quantity(k).display_scale();
    let Some(u) = largest.u else {
        return format!(
            "largest {} {} µm (no Monte Carlo: no uncertainty, no significance)",
            largest.name,
            fixed(largest.deviation * scale, 0)
        );
    };
    let significant = rows.iter().filter(|r| r.u.is_some_and(|u| r.deviation.abs() >= 2.0 * u)).count();
    let d = decimals(u * scale, U_DIGITS).unwrap_or(0);
    format!(
        "{significant} of {} parameters corrected by at least twice their u (the others are not significant); largest length correction {} {} µm (u {} µm)",
        rows.len(),
        largest.name,
        fixed(largest.deviation * scale, d),
        fixed(u * scale, d)
    )
}

/// The flags of the calibration `r`: residuals flagged against the budget (which, unlike a
/// failed physical check, leave calibration.json's `flagged` false), no Monte Carlo.
#[must_use]
pub fn calibration_flags(r: &CalibrationResult) -> Vec<String> {
    let mut flags = Vec::new();
    let flagged = r.judgement.flagged().count() + r.judgement.steps.iter().filter(|s| s.flagged).count();
    if flagged > 0 {
        flags.push(format!(
            "{flagged} residual(s) or fit(s) beyond what the budget explains (flagged in residuals.csv and the fit residuals below); they do not flag the calibration, which only a failed physical check does (calibration.json \"flagged\"); exclude a point with --exclude NAME only if its measurement was faulty"
        ));
    }
    if r.parameters.iter().all(|p| p.u.is_none()) {
        flags.push("no Monte Carlo (--no-monte-carlo): the parameters carry no uncertainty".into());
    }
    flags
}

/// A conformity statement's decision in words, or the prediction's probability for a
/// figure not measured.
fn decision(c: &SpecResult) -> String {
    match c.decision {
        Some(Decision::Conform) => "conforms".into(),
        Some(Decision::NonConform) => "does not conform".into(),
        Some(Decision::Undecided) => "undecided (within the guard band)".into(),
        None => format!("not measured (predicted to meet it in {:.0} % of trials)", 100.0 * c.probability_meets),
    }
}

/// The conformity line of the certificate's verification `file` (ISO 14253-1), and a flag
/// for every limit a measured figure does not conform to or is undecided on.
#[must_use]
pub fn render_conformity(file: &Path, conformity: &[SpecResult]) -> (String, Vec<String>) {
    let stated: Vec<String> = conformity.iter().map(|c| format!("{} {}", c.spec, decision(c))).collect();
    let line =
        format!("  conformity (from {}, ISO 14253-1 guarded acceptance): {}\n", file.display(), stated.join("; "));
    let flags = conformity
        .iter()
        .filter(|c| matches!(c.decision, Some(Decision::NonConform | Decision::Undecided)))
        .map(|c| format!("conformity: {} {}", c.spec, decision(c)))
        .collect();
    (line, flags)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(decision: Option<Decision>) -> SpecResult {
        SpecResult {
            spec: "circle_XY.G_bidirectional<=150um".into(),
            figure: "circle_XY.G_bidirectional".into(),
            limit: 0.15,
            measured: decision.map(|_| 0.16),
            expanded_uncertainty: Some(0.005),
            uncertainty_from: None,
            decision,
            trials: 200,
            probability_meets: 0.25,
            probability_conforming_test: None,
        }
    }

    #[test]
    fn a_non_conforming_or_undecided_limit_is_flagged_and_a_conforming_one_is_not() {
        let specs = [spec(Some(Decision::NonConform)), spec(Some(Decision::Conform)), spec(Some(Decision::Undecided))];
        let (line, flags) = render_conformity(Path::new("v.json"), &specs);
        assert!(line.contains("<=150um does not conform; circle_XY.G_bidirectional<=150um conforms;"), "{line}");
        assert_eq!(flags.len(), 2, "{flags:?}");
        assert!(flags[0].ends_with("does not conform") && flags[1].contains("undecided"), "{flags:?}");
        let (line, flags) = render_conformity(Path::new("v.json"), &[spec(None)]);
        assert!(line.contains("not measured (predicted to meet it in 25 % of trials)") && flags.is_empty(), "{line}");
    }
}
