//! The report's section for `hexcal calibrate --method both`: the simultaneous
//! identification at the measured poses, and the two calibrations side by side, each
//! parameter's difference against the uncertainty of the difference.

use crate::output::agreement::{AGREEMENT_FALSE_ALARM, Compared};
use crate::output::calibration::CalibrationResult;
use crate::output::html::page::{Source, number, para, section, table, text};

/// The two calibrations of one measurement, compared.
#[derive(Clone, Copy, Debug)]
pub struct MethodsCompared<'a> {
    /// The simultaneous calibration (the report's calibration is the sequential one).
    pub simultaneous: &'a CalibrationResult,
    /// The parameters side by side, in `methods.csv`'s order.
    pub rows: &'a [Compared],
    /// |z| at or below which the two agree.
    pub threshold: f64,
}

/// The simultaneous identification of each strut at the measured poses.
fn identification(r: &CalibrationResult) -> String {
    let Some(struts) = &r.identification else { return String::new() };
    let rows: Vec<Vec<String>> = struts
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let k = |f: &str| format!("/identification/{i}/{f}");
            vec![
                text(&s.strut.to_string()),
                number(Source::Simultaneous, &k("iterations"), f64::from(s.iterations), 1.0, 0),
                number(Source::Simultaneous, &k("rms_mm"), s.rms_mm, 1e3, 2),
                number(
                    Source::Simultaneous,
                    &format!("/identification/{i}/singular_values/0"),
                    s.singular_values[0],
                    1.0,
                    4,
                ),
                number(
                    Source::Simultaneous,
                    &format!("/identification/{i}/singular_values/6"),
                    s.singular_values[6],
                    1.0,
                    3,
                ),
            ]
        })
        .collect();
    table(
        "Simultaneous identification per strut at the measured poses: iterations, RMS residual (µm), smallest and largest singular value of the column-scaled Jacobian",
        &["strut", "iterations", "RMS", "smallest σ", "largest σ"],
        &rows,
    )
}

/// One parameter's row: both values, the difference, the uncertainties, z and the verdict.
fn row(k: usize, c: &Compared, threshold: f64) -> Vec<String> {
    let scale = crate::machine::params::quantity(k).display_scale();
    let key = |f: &str| format!("/parameters/{k}/{f}");
    let csv = |f: &str| format!("/{k}/{f}");
    let u = |src: Source, pointer: String, v: Option<f64>| {
        v.map_or_else(|| text("—"), |v| number(src, &pointer, v, scale, 2))
    };
    vec![
        text(&c.name),
        number(Source::Calibration, &key("calibrated"), c.sequential, 1.0, 6),
        number(Source::Simultaneous, &key("calibrated"), c.simultaneous, 1.0, 6),
        number(Source::Methods, &csv("difference"), c.difference(), scale, 2),
        u(Source::Calibration, key("u"), c.u.map(|u| u.sequential)),
        u(Source::Simultaneous, key("u"), c.u.map(|u| u.simultaneous)),
        u(Source::Methods, csv("u_combined"), c.u.map(|u| u.sequential.hypot(u.simultaneous))),
        u(Source::Methods, csv("u_difference"), c.u.map(|u| u.difference)),
        text(&c.z().map_or_else(|| "—".to_owned(), |z| format!("{z:.2}"))),
        text(c.verdict(threshold)),
    ]
}

/// The section: the identification, and the parameters side by side.
#[must_use]
pub fn methods(m: &MethodsCompared<'_>) -> String {
    let mut body = para(&format!(
        "The same measurement calibrated twice: by the sequential method (the calibration above) and by simultaneous identification of the joints and initial lengths from the pose set's measured poses (docs/METHODS.md; outputs in simultaneous/). The difference is sequential − simultaneous; its standard uncertainty u(diff) comes from the two Monte Carlo runs' paired trials (trial i of both draws the same errors for the frames and the spindle, which the methods share), beside the combined uncertainty √(u_seq² + u_sim²). The two agree on a parameter when |z| = |diff| / u(diff) ≤ {:.2}, a {} % family-wise rate over the {} parameters; \"shared\" marks a parameter both compute by the same step.",
        m.threshold,
        AGREEMENT_FALSE_ALARM * 100.0,
        m.rows.len()
    ));
    if m.rows.iter().all(|r| r.u.is_none()) {
        body +=
            &para("No Monte Carlo ran (--no-monte-carlo): there are no uncertainties to compare the differences with.");
    } else {
        let disagree = m.rows.iter().filter(|r| r.verdict(m.threshold) == "no").count();
        body += &para(&format!("{disagree} of {} parameters disagree.", m.rows.len()));
    }
    body += &identification(m.simultaneous);
    let rows: Vec<Vec<String>> = m.rows.iter().enumerate().map(|(k, c)| row(k, c, m.threshold)).collect();
    body += &table(
        "Sequential against simultaneous calibration: both values, the difference and the standard uncertainties (µm, µrad for the axis), z and the verdict",
        &["parameter", "sequential", "simultaneous", "diff", "u seq", "u sim", "u comb", "u diff", "z", "agree"],
        &rows,
    );
    section("methods", "The two methods side by side", &body)
}
