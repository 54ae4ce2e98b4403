//! The calibration certificate page (ISO/IEC 17025 §7.8): the identifications, the
//! traceability statement, the environment, the calibrated parameters rounded as GUM 7.2.6
//! asks, the tool-point uncertainty over the workspace, the parameters' correlation, the
//! statement on conformity, and the signature block. A field the standard requires that the
//! certificate file lacks is listed on the page as missing.

use crate::config::certificate::{Certificate, Environment, Instrument};
use crate::config::conditions::Provenance;
use crate::output::calibration::{CalibrationResult, ParameterResult};
use crate::output::html::page::{Source, escape, para, rounded, section, table, text};
use crate::output::rounding::{U_DIGITS, decimals};
use crate::propagation::summary::RunSummary;

/// What the certificate page is made of.
pub struct CertificatePage<'a> {
    /// The laboratory's certificate file.
    pub certificate: &'a Certificate,
    /// The environment known: the certificate file's completed by the measurement file's
    /// header lines.
    pub environment: &'a Environment,
    /// Where each field of the certificate came from, by dotted key.
    pub from: &'a Provenance,
    /// The verification whose conformity statements the page carries, and its file.
    pub verification: Option<(&'a crate::verify::Verification, &'a std::path::Path)>,
    /// The calibration.
    pub calibration: &'a CalibrationResult,
    /// The Monte Carlo around the measured machine, when it ran.
    pub summary: Option<&'a RunSummary>,
    /// The largest correlations between parameters: (name, name, r).
    pub correlations: &'a [(String, String, f64)],
    /// The machine file's name for the machine.
    pub machine_name: &'a str,
}

fn or_missing(v: Option<&String>) -> String {
    v.map_or_else(|| "<span class=\"missing\">missing</span>".into(), |s| escape(s))
}

/// `value` followed by where the field `key` came from, when recorded.
fn sourced(p: &CertificatePage<'_>, key: &str, value: String) -> String {
    match p.from.get(key) {
        Some(origin) => format!("{value} <span class=\"from\">({})</span>", escape(&origin.to_string())),
        None => value,
    }
}

fn row(label: &str, value: String) -> Vec<String> {
    vec![text(label), format!("<td>{value}</td>")]
}

/// An instrument's identification; `required` marks its absent fields as missing (the
/// tracker's), else they read "not stated" (a reflector's, whose traceability is the tracker's).
fn instrument_text(i: &Instrument, required: bool) -> String {
    let absent = |v: Option<&String>| if required || v.is_some() { or_missing(v) } else { "not stated".into() };
    let mut parts = vec![absent(i.model.as_ref()), format!("serial {}", absent(i.serial.as_ref()))];
    parts.push(format!("calibration certificate {}", absent(i.certificate.as_ref())));
    if let Some(d) = &i.calibrated_on {
        parts.push(format!("calibrated {}", escape(d)));
    }
    if let Some(d) = &i.due {
        parts.push(format!("due {}", escape(d)));
    }
    parts.push(format!("traceable to {}", absent(i.traceability.as_ref())));
    parts.join(", ")
}

/// The tracker's identification, followed by where each of its fields came from.
fn tracker_text(p: &CertificatePage<'_>) -> String {
    let mut text = instrument_text(&p.certificate.tracker, true);
    let stated: Vec<String> = p
        .from
        .iter()
        .filter(|(k, _)| k.starts_with("tracker."))
        .map(|(k, origin)| format!("{} from the {origin}", k.trim_start_matches("tracker.")))
        .collect();
    if !stated.is_empty() {
        text += &format!(" <span class=\"from\">({})</span>", escape(&stated.join("; ")));
    }
    text
}

/// The identifications: certificate, laboratory, customer, item, instruments, dates.
fn identification(p: &CertificatePage<'_>) -> String {
    let c = p.certificate;
    let mut rows = vec![
        row("certificate number", or_missing(c.number.as_ref())),
        row("date of issue", or_missing(c.issued.as_ref())),
        row(
            "laboratory",
            format!("{}, {}", or_missing(c.laboratory.name.as_ref()), or_missing(c.laboratory.address.as_ref())),
        ),
    ];
    if let Some(a) = &c.laboratory.accreditation {
        rows.push(row("accreditation", escape(a)));
    }
    rows.push(row(
        "customer",
        format!("{}, {}", or_missing(c.customer.name.as_ref()), or_missing(c.customer.address.as_ref())),
    ));
    let item = &c.item;
    rows.push(row(
        "item calibrated",
        format!(
            "{} — {} {}, serial {}, at {}",
            escape(p.machine_name),
            or_missing(item.manufacturer.as_ref()),
            item.model.as_deref().map(escape).unwrap_or_default(),
            or_missing(item.serial.as_ref()),
            or_missing(item.location.as_ref())
        ),
    ));
    if let Some(cond) = &item.condition {
        rows.push(row("condition of the item", escape(cond)));
    }
    let dates = if c.measured_on.is_empty() { or_missing(None) } else { escape(&c.measured_on.join(", ")) };
    rows.push(row("dates of measurement", sourced(p, "measured_on", dates)));
    rows.push(row("laser tracker", tracker_text(p)));
    for i in &c.instruments {
        rows.push(row(i.kind.as_deref().unwrap_or("instrument"), instrument_text(i, false)));
    }
    table("Identification", &["", ""], &rows)
}

/// The environment and the reference temperature.
fn environment(p: &CertificatePage<'_>) -> String {
    let e = p.environment;
    let show = |key: &str, v: Option<f64>, unit: &str| {
        v.map_or_else(|| or_missing(None), |v| sourced(p, key, format!("{v} {unit}")))
    };
    let optional = |key: &str, v: Option<f64>, unit: &str| {
        v.map_or_else(|| "not stated".into(), |v| sourced(p, key, format!("{v} {unit}")))
    };
    let mut rows = vec![
        row("air temperature", show("environment.temperature_c", e.temperature_c, "°C")),
        row("air pressure", optional("environment.pressure_hpa", e.pressure_hpa, "hPa")),
        row("relative humidity", optional("environment.humidity_percent", e.humidity_percent, "%")),
    ];
    if e.machine_temperature_c.is_some() {
        rows.push(row("machine temperature", show("environment.machine_temperature_c", e.machine_temperature_c, "°C")));
    }
    rows.push(row("reference temperature", format!("{} °C", p.certificate.reference_temperature())));
    table("Environment during the measurement", &["", ""], &rows)
}

/// Whether a correction is significant: at least twice its standard uncertainty.
#[must_use]
pub fn significant(deviation: f64, u: f64) -> bool {
    deviation.abs() >= 2.0 * u
}

/// One calibrated parameter, rounded to two significant digits of its u.
fn parameter_row(k: usize, r: &ParameterResult) -> Vec<String> {
    let q = crate::machine::params::quantity(k);
    // A length in mm; a direction cosine (a small tilt) in µrad.
    let (scale, unit) = match q {
        hexcal_core::hexapod::layout::Quantity::Length => (1.0, q.symbol()),
        hexcal_core::hexapod::layout::Quantity::Angle => (q.display_scale(), q.display_symbol()),
    };
    let at = |f: &str| format!("/parameters/{k}/{f}");
    let Some(u) = r.u else {
        return vec![
            text(&r.name),
            text(unit),
            rounded(Source::Calibration, &at("calibrated"), r.calibrated, scale, 6),
        ];
    };
    let d = decimals(u * scale, U_DIGITS).unwrap_or(6);
    let dev_scale = q.display_scale();
    let dev_d = decimals(u * dev_scale, U_DIGITS).unwrap_or(2);
    vec![
        text(&r.name),
        text(unit),
        rounded(Source::Calibration, &at("calibrated"), r.calibrated, scale, d),
        rounded(Source::Calibration, &at("u"), u, scale, d),
        r.low95.map_or(text("—"), |v| rounded(Source::Calibration, &at("low95"), v, scale, d)),
        r.high95.map_or(text("—"), |v| rounded(Source::Calibration, &at("high95"), v, scale, d)),
        rounded(Source::Calibration, &at("deviation"), r.deviation, dev_scale, dev_d),
        text(if significant(r.deviation, u) { "significant" } else { "not significant (|correction| < 2u)" }),
    ]
}

/// The results: the parameters, the tool point over the workspace, the correlations.
fn results(p: &CertificatePage<'_>) -> String {
    let rows: Vec<Vec<String>> =
        p.calibration.parameters.iter().enumerate().map(|(k, r)| parameter_row(k, r)).collect();
    let mut body = para(&format!(
        "The calibrated kinematic parameters with their standard uncertainty u (two significant digits; GUM 7.2.6) and the probabilistically symmetric 95 % coverage interval of the true value (GUM S1 §7.7), from {} Monte Carlo trials around the measured machine; the value and the interval ends are rounded to u's decimal place. The correction is the change from the controller's model before the calibration, in µm (µrad for the axis); a correction smaller than twice its u is marked as not significant. Results refer to {} °C.",
        p.summary.map_or(0, |s| s.trials),
        p.certificate.reference_temperature()
    ));
    body += &table(
        "Calibrated parameters",
        &["parameter", "unit", "value", "u", "95 % low", "95 % high", "correction", "significance"],
        &rows,
    );
    if let Some(m) = p.summary.and_then(|s| s.map.as_ref()) {
        let worst =
            m.calibrated.worst_p95_mm.as_ref().map_or("—".to_string(), |w| format!("{:.0} µm", w.value * 1e3));
        body += &para(&format!(
            "Tool-point uncertainty over the workspace ({} grid poses, {} trials): the 95th percentile of the tool's position error with the calibrated model is at most {worst}, RMS over the grid {:.0} µm (the workspace map of the report gives it pose by pose).",
            m.calibrated.poses.len(),
            m.trials,
            m.calibrated.rms_p95_mm * 1e3
        ));
    }
    if !p.correlations.is_empty() {
        let rows: Vec<Vec<String>> = p
            .correlations
            .iter()
            .map(|(a, b, r)| vec![text(a), text(b), format!("<td class=\"n\">{r:.2}</td>")])
            .collect();
        body += &para(
            "The parameters are correlated: their uncertainties cannot be combined as if independent. The strongest correlations follow; montecarlo/correlation.csv holds the whole matrix.",
        );
        body += &table("Largest correlations between parameters", &["parameter", "parameter", "r"], &rows);
    }
    body
}

/// The certificate page.
#[must_use]
pub fn certificate(p: &CertificatePage<'_>) -> String {
    let c = p.certificate;
    let missing = c.missing(p.environment);
    let mut body = String::new();
    if !missing.is_empty() {
        body += &format!(
            "<p class=\"missing\">Fields ISO/IEC 17025 §7.8 requires that the certificate file does not give: {}.</p>\n",
            escape(&missing.join(", "))
        );
    }
    for expired in c.expired() {
        body += &format!("<p class=\"missing\">Calibration status: {}.</p>\n", escape(&expired));
    }
    body += &identification(p);
    body += &para(
        "Method: the sequential kinematic calibration of a hexapod by laser tracker (Jokiel, Ziegert and Bieg, Precision Engineering 25 (2001) 48–55) as implemented by hexcal; measurement uncertainty evaluated by the Monte Carlo method of GUM Supplement 1 (JCGM 101:2008) with the error budget of the report's section 2.",
    );
    body += &para(
        "Traceability: the results are traceable to the SI metre through the laser tracker's calibration stated above; the tracker's maximum permissible errors enter the uncertainty through the error budget.",
    );
    body += &environment(p);
    body += &results(p);
    if let Some(d) = &c.deviations {
        body += &para(&format!("Deviations from the method: {d}"));
    }
    body += &crate::output::html::statement::conformity(p.verification.map(|(v, _)| v), p.verification.map(|(_, f)| f));
    body += &para(
        "The results relate only to the item calibrated. This certificate shall not be reproduced other than in full without the written approval of the laboratory.",
    );
    let a = &c.authorised_by;
    body += &format!(
        "<table class=\"signature\"><tr><td>Authorised by: {}<br>{}</td><td>Date: {}</td><td>Signature:<br><br>______________________</td></tr></table>\n",
        or_missing(a.name.as_ref()),
        or_missing(a.function.as_ref()),
        or_missing(c.issued.as_ref())
    );
    section("certificate", "Calibration certificate", &body)
}

/// The `n` largest correlations |r| between two different parameters of a run's
/// `correlation.csv`, largest first.
///
/// # Errors
/// [`crate::output::error::OutputError`] naming the file when it cannot be read or is not a square matrix of
/// numbers.
pub fn largest_correlations(
    path: &std::path::Path,
    n: usize,
) -> Result<Vec<(String, String, f64)>, crate::output::error::OutputError> {
    let text = std::fs::read_to_string(path)
        .map_err(crate::output::error::OutputError::io("reading the correlation matrix", path))?;
    let bad = || crate::output::error::OutputError::Io {
        action: "reading the correlation matrix",
        path: path.to_path_buf(),
        source: std::io::Error::other("not a square matrix of numbers with the parameters' names"),
    };
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().ok_or_else(bad)?.split(',').skip(1).collect();
    let mut pairs = Vec::new();
    for (i, line) in lines.enumerate() {
        let mut cells = line.split(',');
        let row = cells.next().ok_or_else(bad)?;
        for (j, cell) in cells.enumerate().skip(i + 1) {
            let r: f64 = cell.trim().parse().map_err(|_| bad())?;
            pairs.push((row.to_string(), (*names.get(j).ok_or_else(bad)?).to_string(), r));
        }
    }
    pairs.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()));
    pairs.truncate(n);
    Ok(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_correlations_come_first_off_the_diagonal() {
        let dir = std::env::temp_dir().join(format!("hexcal-corr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("correlation.csv");
        std::fs::write(&path, "parameter,a,b,c\na,1,0.2,-0.9\nb,0.2,1,0.5\nc,-0.9,0.5,1\n").unwrap();
        let top = largest_correlations(&path, 2).unwrap();
        assert_eq!(top, vec![("a".into(), "c".into(), -0.9), ("b".into(), "c".into(), 0.5)]);
        std::fs::write(&path, "parameter,a,b\na,1,x\nb,x,1\n").unwrap();
        assert!(largest_correlations(&path, 2).unwrap_err().to_string().contains("correlation"));
    }

    #[test]
    fn a_correction_below_twice_its_u_is_not_significant() {
        assert!(significant(0.5, 0.2));
        assert!(significant(-0.4, 0.2));
        assert!(!significant(0.39, 0.2));
    }
}
