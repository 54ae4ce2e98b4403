//! The certificate's statement of conformity (ISO/IEC 17025 §7.8.6): for each specification
//! limit of the verification (`hexcal verify --spec`), the specification, the decision rule
//! (ISO 14253-1 guarded acceptance) and the result, the measured value and its guard band U
//! rounded as GUM 7.2.6 asks. A limit on a figure that was not measured gets no statement;
//! the prediction's probability is shown beside it as what it is.

use crate::output::html::page::{Source, escape, para, rounded, table, text};
use crate::output::rounding::{U_DIGITS, decimals};
use crate::verify::Verification;
use crate::verify::conformity::{Decision, SpecResult};

/// The certificate's words for a decision.
#[must_use]
pub fn result_text(decision: Option<Decision>) -> &'static str {
    match decision {
        Some(Decision::Conform) => "conforms",
        Some(Decision::NonConform) => "does not conform",
        Some(Decision::Undecided) => "no statement of conformity can be made: the value lies within the guard band",
        None => "not measured: no statement of conformity",
    }
}

/// One limit's row: specification, unit, limit, measured value, U, result, prediction.
fn row(i: usize, c: &SpecResult) -> Vec<String> {
    let q = crate::acceptance::figure_quantity(&c.figure);
    let (scale, unit) = (q.display_scale(), q.display_symbol());
    let at = |k: &str| format!("/conformity/{i}/{k}");
    // The measured value at the decimal place of U's two significant digits (GUM 7.2.6).
    let d = c.expanded_uncertainty.and_then(|u| decimals(u * scale, U_DIGITS)).unwrap_or(2);
    let limit_d = decimals(c.limit * scale, 3).unwrap_or(2).max(0);
    let absent = || text("—");
    vec![
        text(&c.spec),
        text(unit),
        rounded(Source::Verification, &at("limit"), c.limit, scale, limit_d),
        c.measured.map_or_else(absent, |m| rounded(Source::Verification, &at("measured"), m, scale, d)),
        c.expanded_uncertainty
            .map_or_else(absent, |u| rounded(Source::Verification, &at("expanded_uncertainty"), u, scale, d)),
        text(result_text(c.decision)),
        rounded(Source::Verification, &at("probability_meets"), c.probability_meets, 100.0, 1),
    ]
}

/// The statement of conformity: `verification` (read from `file`) when given, else the
/// sentence that none is made.
#[must_use]
pub fn conformity(verification: Option<&Verification>, file: Option<&std::path::Path>) -> String {
    let Some(v) = verification else {
        return para(
            "Statement of conformity: none is made; no specification limits were given (hexcal verify --prediction OUT/montecarlo --spec … --out DIR, then calibrate --certificate … --verification DIR/verification.json).",
        );
    };
    let tests: Vec<String> = v
        .tests
        .iter()
        .map(|t| {
            let by = t.instrument.as_deref().map_or(String::new(), |i| format!(" with {i}"));
            format!("{} ({}{by})", t.test, t.files.join(", "))
        })
        .collect();
    let mut body = para(&format!(
        "Statement of conformity (ISO/IEC 17025 §7.8.6) with the specification limits of the verification {}, made on the acceptance tests measured on the calibrated machine: {}.",
        file.map_or(String::new(), |f| f.display().to_string()),
        if tests.is_empty() { "none measured".to_owned() } else { tests.join("; ") }
    ));
    body += &para(&format!("Decision rule: {}", v.decision_rule));
    let rows: Vec<Vec<String>> = v.conformity.iter().enumerate().map(|(i, c)| row(i, c)).collect();
    body += &table(
        "Conformity with the specification",
        &["specification", "unit", "limit", "measured", "U (k = 2)", "result", "predicted P(meets), %"],
        &rows,
    );
    body += &format!(
        "<p>The measured value and U are rounded to U's two significant digits. The last column is the prediction's share of {} calibrated trials that meet the limit: a probability for machines like this one, not a statement on this one.</p>\n",
        escape(&v.trials.to_string())
    );
    body
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_decision_has_its_own_words() {
        assert_eq!(result_text(Some(Decision::Conform)), "conforms");
        assert_eq!(result_text(Some(Decision::NonConform)), "does not conform");
        assert!(result_text(Some(Decision::Undecided)).contains("guard band"));
        assert!(result_text(None).starts_with("not measured"));
    }

    #[test]
    fn no_verification_makes_no_statement() {
        assert!(conformity(None, None).contains("none is made"));
    }
}
