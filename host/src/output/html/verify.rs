//! The report's sections on the comparison with the nominal model (worse after calibration),
//! the measured tests held against the prediction (`hexcal verify`) and the conformity
//! statements with their decision rule.

use std::path::Path;

use crate::output::html::page::{Source, escape, number, para, section, table, text};
use crate::output::worse::flagged_groups;
use crate::propagation::summary::RunSummary;
use crate::propagation::worse::FLAG_SHARE;
use crate::verify::Verification;
use crate::verify::compare::Verdict;

/// The verification a `hexcal verify` report holds, and where its `verification.json` was
/// written (`--out`): the numbers of its sections carry their pointers into that file only
/// when it was written.
#[derive(Clone, Copy, Debug)]
pub struct Verified<'a> {
    /// The verification.
    pub verification: &'a Verification,
    /// Its `verification.json`, when written.
    pub json: Option<&'a Path>,
}

impl Verified<'_> {
    /// A number cell: marked with its pointer into `verification.json` when that file is
    /// written, else a bare number.
    fn cell(&self, pointer: &str, value: f64, scale: f64, digits: usize) -> String {
        if self.json.is_some() {
            return number(Source::Verification, pointer, value, scale, digits);
        }
        let shown = if value.is_finite() { format!("{:.*}", digits, value * scale) } else { "—".into() };
        format!("<td class=\"n\">{shown}</td>")
    }

    /// Where the sections' numbers come from, as the report states it.
    fn data_source(&self) -> String {
        match self.json {
            Some(json) => para(&format!("The numbers of this section are those of {}.", json.display())),
            None => para(
                "No verification.json was written (the run had no --out): the numbers of this section are this report's own, with no data file beside them.",
            ),
        }
    }

    /// The warnings of the verification, one paragraph each.
    fn warnings(&self) -> String {
        self.verification.warnings.iter().map(|w| para(&format!("Warning: {w}"))).collect()
    }
}

/// µm per mm or µrad per rad, and the unit shown, of acceptance figure `name`.
fn scale_of(name: &str) -> (f64, &'static str) {
    let q = crate::acceptance::figure_quantity(name);
    (q.display_scale(), q.display_symbol())
}

/// For every acceptance figure, the probability that the calibrated model does worse than
/// the nominal one on the same trial, the figures above 5 % flagged with what it means.
#[must_use]
pub fn worse_after_calibration(s: &RunSummary) -> String {
    let Some(a) = &s.acceptance else { return String::new() };
    if a.worse_than_nominal.is_empty() {
        return String::new();
    }
    let pairs = a.worse_than_nominal.iter().map(|w| w.pairs).max().unwrap_or(0);
    let mut body = para(&format!(
        "Trial i of the calibrated run (its recovered model) beside trial i of the nominal model, up to {pairs} pairs: both run the same tests on the same true machine, each with its own machine and instrument errors. A pair counts as worse when the calibrated figure's magnitude is the larger. Figures worse in more than {:.0} % of the pairs are flagged.",
        100.0 * FLAG_SHARE
    ));
    let flagged: Vec<String> = flagged_groups(a)
        .iter()
        .map(|(names, sentence)| format!("<li>{}: {}</li>", escape(&names.join(", ")), escape(sentence)))
        .collect();
    if flagged.is_empty() {
        body += &para("No figure is worse after calibration in more than 5 % of the pairs.");
    } else {
        body += &format!("<ul class=\"flagged\">\n{}\n</ul>\n", flagged.join("\n"));
    }
    let rows: Vec<Vec<String>> = a
        .names
        .iter()
        .zip(&a.worse_than_nominal)
        .enumerate()
        .map(|(k, (name, w))| {
            vec![
                text(name),
                number(
                    Source::Summary,
                    &format!("/acceptance/worse_than_nominal/{k}/share"),
                    w.share.unwrap_or(f64::NAN),
                    100.0,
                    1,
                ),
                number(Source::Summary, &format!("/acceptance/worse_than_nominal/{k}/pairs"), w.pairs as f64, 1.0, 0),
                text(if w.flagged() { "flagged" } else { "" }),
            ]
        })
        .collect();
    body += &table("Worse after calibration", &["figure", "P(calibrated worse), %", "pairs", ""], &rows);
    section("worse", "8. Worse after calibration", &body)
}

/// The measured tests against the prediction: each figure's value, percentile, score and
/// verdict, what could explain a disagreement, and the verdict over all of them.
#[must_use]
pub fn verification(r: &Verified<'_>) -> String {
    let v = r.verification;
    let mut body = r.warnings() + &r.data_source();
    body += &para(&format!(
        "The acceptance tests measured on the machine, each figure computed by the simulation's own code from the measured readings, against the predicted distribution of {} trials in {}. Score: {}. Verdict: {}.",
        v.trials, v.prediction, v.score, v.verdict_rule
    ));
    let files: Vec<String> = v
        .tests
        .iter()
        .map(|t| {
            format!(
                "{}: {} ({})",
                t.test,
                t.files.join(", "),
                t.instrument.as_deref().unwrap_or("instrument not stated")
            )
        })
        .collect();
    body += &format!(
        "<ul>\n{}\n</ul>\n",
        files.iter().map(|f| format!("<li>{}</li>", escape(f))).collect::<Vec<_>>().join("\n")
    );
    body += &para(&v.overall.statement);
    let rows: Vec<Vec<String>> = v
        .figures
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let (scale, unit) = scale_of(&f.name);
            let p = |k: &str| format!("/figures/{i}/{k}");
            let explain: Vec<String> =
                f.could_explain.iter().map(|s| format!("{} {:.0} %", s.source, 100.0 * s.share)).collect();
            vec![
                text(&f.name),
                text(unit),
                r.cell(&p("value"), f.value, scale, 2),
                r.cell(&p("mean"), f.mean, scale, 2),
                r.cell(&p("u"), f.u, scale, 2),
                r.cell(&p("low"), f.low, scale, 2),
                r.cell(&p("high"), f.high, scale, 2),
                r.cell(&p("percentile"), f.percentile, 1.0, 1),
                r.cell(&p("z"), f.z, 1.0, 2),
                text(f.verdict.text()),
                text(&explain.join(", ")),
            ]
        })
        .collect();
    body += &table(
        "Measured figures against the prediction",
        &[
            "figure",
            "unit",
            "measured",
            "predicted mean",
            "u",
            "95 % low",
            "high",
            "percentile",
            "z",
            "verdict",
            "could explain it",
        ],
        &rows,
    );
    section("verification", "9. The measured tests against the prediction", &body)
}

/// Each specification limit: the measured figure's decision with its guard band, and the
/// probability from the trials; the decision rule stated.
#[must_use]
pub fn conformity(r: &Verified<'_>) -> String {
    let v = r.verification;
    if v.conformity.is_empty() {
        return String::new();
    }
    let mut body = r.data_source();
    body += &para(&format!("Decision rule (ISO/IEC 17025 §7.1.3): {}", v.decision_rule));
    let rows: Vec<Vec<String>> = v
        .conformity
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (scale, unit) = scale_of(&c.figure);
            let p = |k: &str| format!("/conformity/{i}/{k}");
            vec![
                text(&c.spec),
                text(unit),
                r.cell(&p("limit"), c.limit, scale, 2),
                r.cell(&p("measured"), c.measured.unwrap_or(f64::NAN), scale, 2),
                r.cell(&p("expanded_uncertainty"), c.expanded_uncertainty.unwrap_or(f64::NAN), scale, 2),
                text(c.decision.map_or("not measured", |d| d.text())),
                r.cell(&p("probability_meets"), c.probability_meets, 100.0, 1),
                r.cell(&p("probability_conforming_test"), c.probability_conforming_test.unwrap_or(f64::NAN), 100.0, 1),
                r.cell(&p("trials"), c.trials as f64, 1.0, 0),
                text(c.uncertainty_from.as_deref().unwrap_or("")),
            ]
        })
        .collect();
    body += &table(
        "Conformity with the specification",
        &[
            "specification",
            "unit",
            "limit",
            "measured",
            "U (k = 2)",
            "decision",
            "P(meets), %",
            "P(conforming test), %",
            "trials",
            "U from",
        ],
        &rows,
    );
    section("conformity", "10. Conformity with the specification", &body)
}

/// The summary's lines on a verification: the overall statement, every measured figure's
/// verdict (those outside their intervals by name, the count of the consistent ones) and each
/// limit's decision with the predicted probability of meeting it.
#[must_use]
pub fn summary(r: &Verified<'_>) -> String {
    let v = r.verification;
    let mut body = r.warnings() + &para(&format!("Verification against the prediction: {}", v.overall.statement));
    let rows: Vec<Vec<String>> = [Verdict::Worse, Verdict::Better, Verdict::Consistent]
        .into_iter()
        .filter_map(|verdict| {
            let names: Vec<&str> = v.figures.iter().filter(|f| f.verdict == verdict).map(|f| f.name.as_str()).collect();
            let shown = if verdict == Verdict::Consistent && !names.is_empty() {
                "every other measured figure".to_string()
            } else {
                names.join(", ")
            };
            (!names.is_empty()).then(|| vec![text(verdict.text()), text(&names.len().to_string()), text(&shown)])
        })
        .collect();
    if !rows.is_empty() {
        body += &table("Verdicts of the measured figures", &["verdict", "figures", "which"], &rows);
    }
    let rows: Vec<Vec<String>> = v
        .conformity
        .iter()
        .enumerate()
        .map(|(i, c)| {
            vec![
                text(&c.spec),
                text(c.decision.map_or("not measured", |d| d.text())),
                r.cell(&format!("/conformity/{i}/probability_meets"), c.probability_meets, 100.0, 1),
            ]
        })
        .collect();
    if !rows.is_empty() {
        body +=
            &table("Conformity with the specification", &["specification", "decision", "predicted P(meets), %"], &rows);
    }
    body
}
