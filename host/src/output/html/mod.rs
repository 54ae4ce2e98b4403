//! The calibration report (`--report FILE.html`): one self-contained HTML file — inline SVG
//! and CSS, no scripts, no network — with the machine and plan, the error budget and its
//! assumptions, the method, the parameters, the contributions, the acceptance tests, the
//! workspace map, the calibration's diagnostics (for `hexcal calibrate`) and what reproduces
//! it. Printable on A4 (docs/REPORT.md). Every number in a table carries the JSON file and
//! pointer it comes from, which the tests read back.

pub mod agreement;
mod calibration;
pub mod certificate;
pub mod deliver;
mod inputs;
pub mod page;
mod results;
pub mod staged;
pub mod statement;
mod verify;

pub use verify::Verified;

use std::fmt::Write as _;
use std::path::Path;

use crate::config::MachineConfig;
use crate::output::calibration::CalibrationResult;
use crate::output::error::OutputError;
use crate::propagation::summary::RunSummary;
use page::{escape, figure, para, section};

/// What a report is made of.
pub struct Report<'a> {
    /// The machine file the Monte Carlo ran on.
    pub config: &'a MachineConfig,
    /// The Monte Carlo's summary, when it ran.
    pub summary: Option<&'a RunSummary>,
    /// The calibration of a measured machine (`hexcal calibrate`).
    pub calibration: Option<&'a CalibrationResult>,
    /// The directory holding the run's SVG plots.
    pub plots_dir: Option<&'a Path>,
    /// The command line that made the run.
    pub command: &'a str,
    /// Measured tests held against the run, and conformity (`hexcal verify`).
    pub verification: Option<Verified<'a>>,
    /// The simultaneous calibration beside the sequential one (`hexcal calibrate --method
    /// both`).
    pub methods: Option<&'a agreement::MethodsCompared<'a>>,
    /// The calibration certificate page (`hexcal calibrate --certificate`), first in the
    /// report.
    pub certificate: Option<&'a certificate::CertificatePage<'a>>,
}

/// The plots, in the order the report shows them, with their captions.
const PLOTS: [(&str, &str); 6] = [
    ("ballbar_XY.svg", "Ball bar, XY plane: median radial deviation and 95 % envelope across trials, both directions."),
    ("ballbar_YZ.svg", "Ball bar, YZ plane."),
    ("ballbar_ZX.svg", "Ball bar, ZX plane."),
    (
        "histogram_circular_deviation.svg",
        "Circular deviation G across trials, calibrated, with the nominal model's marked.",
    ),
    ("histogram_parameters.svg", "Errors of selected parameters across trials."),
    ("contributions.svg", "The instrument's and the machine's shares of each parameter group's variance."),
];

fn read_plot(dir: &Path, name: &str) -> Result<Option<String>, OutputError> {
    let path = dir.join(name);
    if !path.exists() {
        return Ok(None);
    }
    std::fs::read_to_string(&path).map(Some).map_err(OutputError::io("reading the plot", &path))
}

/// The inline figures among `names` found in the plots directory.
fn figures(r: &Report<'_>, names: &[(&str, &str)]) -> Result<String, OutputError> {
    let Some(dir) = r.plots_dir else { return Ok(String::new()) };
    let mut out = String::new();
    for (name, caption) in names {
        if let Some(svg) = read_plot(dir, name)? {
            out += &figure(name, &svg, caption);
        }
    }
    Ok(out)
}

/// The heat maps of the workspace map, in the grid's orientation order.
fn map_figures(r: &Report<'_>, summary: &RunSummary) -> Result<String, OutputError> {
    let Some(m) = &summary.map else { return Ok(String::new()) };
    let names: Vec<(String, String)> = crate::output::heatmap::orientations(m)
        .iter()
        .map(|o| {
            let label = crate::output::heatmap::orientation_label(o);
            (format!("map_{label}.svg"), format!("p95 of the tool's position error, orientation A {}°, B {}°, C {}°: each horizontal slice, calibrated beside nominal; each model's worst pose ringed.", o[0], o[1], o[2]))
        })
        .collect();
    let refs: Vec<(&str, &str)> = names.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    figures(r, &refs)
}

fn reproduce(r: &Report<'_>) -> String {
    let now = crate::output::clock::utc_minutes(crate::output::clock::now_s());
    let mut body = para(&format!("Made by hexcal {} on {now}.", env!("CARGO_PKG_VERSION")));
    body += "<p>The command that reproduces it (the same seed gives the same numbers on any number of threads):</p>\n";
    let _ = writeln!(body, "<pre>{}</pre>", escape(r.command));
    let toml = toml::to_string(r.config).unwrap_or_default();
    body += "<h3>The machine file</h3>\n";
    let _ = writeln!(body, "<pre>{}</pre>", escape(&toml));
    section("reproduce", "How to reproduce this report", &body)
}

/// The report as HTML.
///
/// # Errors
/// [`OutputError`] when a plot cannot be read.
pub fn render(r: &Report<'_>) -> Result<String, OutputError> {
    let title = if r.calibration.is_some() { "Calibration report" } else { "Calibration uncertainty report" };
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}: {}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>{title}</h1>\n",
        escape(&r.config.name),
        page::STYLE
    );
    if let Some(c) = r.certificate {
        html += &certificate::certificate(c);
    }
    let intro = para(&format!(
        "{}. Sequential calibration (Jokiel, Ziegert and Bieg 2001) with a laser tracker; uncertainty by the Monte Carlo method of GUM Supplement 1; acceptance tests in the manner of ISO 230-4, ISO 230-2 and ISO 9283.",
        r.config.name
    ));
    let verdicts = r.verification.as_ref().map_or(String::new(), verify::summary);
    html += &section("summary", "Summary", &(intro + &verdicts + &r.summary.map_or(String::new(), results::headline)));
    if let Some(c) = r.calibration {
        html += &calibration::calibration(c);
    }
    if let Some(m) = r.methods {
        html += &agreement::methods(m);
    }
    html += &inputs::machine(r.config, r.summary);
    html += &inputs::budget(r.config);
    if let Some(s) = r.summary {
        html += &inputs::method(s);
        html += &results::parameters(s);
        html += &results::contributions(s, &figures(r, &PLOTS[5..])?);
        html += &results::acceptance(s, r.config, &figures(r, &PLOTS[..5])?);
        html += &results::map(s, &map_figures(r, s)?);
        html += &verify::worse_after_calibration(s);
    }
    if let Some(v) = &r.verification {
        html += &verify::verification(v);
        html += &verify::conformity(v);
    }
    html += &reproduce(r);
    html += "</body>\n</html>\n";
    Ok(html)
}

/// Writes the report to `path` by way of its partial name (never a file that looks complete
/// and is not).
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write(path: &Path, r: &Report<'_>) -> Result<(), OutputError> {
    let html = render(r)?;
    crate::output::rundir::write_atomic(path, html.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_numbers_carry_their_source() {
        assert_eq!(page::escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        let cell = page::number(page::Source::Summary, "/trials", 0.012345, 1e3, 2);
        assert_eq!(
            cell,
            "<td class=\"n\" data-src=\"summary\" data-key=\"/trials\" data-scale=\"1e3\" data-digits=\"2\">12.35</td>"
        );
        assert!(page::number(page::Source::Summary, "/x", f64::NAN, 1.0, 1).ends_with(">—</td>"));
    }
}
