//! The HTML report: every marked number in it is the run's own (read back from summary.json,
//! the machine file and calibration.json), and the calibration certificate page carries every
//! field (a real browser renders it).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
mod report_support;

use hexcal::cli::report::{find_chromium, headless_flags};
use report_support::*;

#[test]
fn the_reports_numbers_are_the_runs_numbers() {
    let out = temp("simulate");
    let report = out.join("report.html");
    let (ok, stdout, err) = hexcal(
        &["simulate", "--trials", "300", "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap()],
        &[],
    );
    assert!(ok, "{err}");
    assert!(stdout.contains("report written to"), "{stdout}");
    assert!(stdout.contains("Worse after calibration (calibrated against nominal model"), "{stdout}");
    let html = std::fs::read_to_string(&report).unwrap();
    // Self-contained: nothing to fetch (the SVG namespace name is an identifier, not a fetch).
    for fetch in ["<script", "<link", "<img", " src=\"", " href=\"", "@import", "url("] {
        assert!(!html.contains(fetch), "the report refers outside itself: {fetch}");
    }
    let sources = [("summary", json(&out.join("summary.json"))), ("machine", machine_json(&out.join("machine.toml")))];
    let n = check_numbers(&html, &sources);
    println!("{n} numbers checked against summary.json and machine.toml");
    assert!(n > 47 * 9 + 50, "{n} numbers");
    for id in
        ["summary", "machine", "budget", "method", "parameters", "contributions", "acceptance", "map", "reproduce"]
    {
        assert!(html.contains(&format!("<section id=\"{id}\">")), "section {id}");
    }
    assert_eq!(html.matches("<figure").count(), 6 + 9, "every plot inline");
    assert!(html.contains("hexcal simulate --trials 300"), "the command that reproduces it");
    assert!(html.contains("Scope for a parallel-kinematic machine"), "the scope note of ISO 230-2 on a hexapod");
}

#[test]
fn the_calibration_report_has_the_fit_diagnostics_and_the_calibrations_numbers() {
    let out = temp("calibrate");
    let report = out.join("report.html");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let (ok, _, err) = hexcal(
        &["calibrate", sample, "--out", out.to_str().unwrap(), "--trials", "300", "--report", report.to_str().unwrap()],
        &[],
    );
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(&report).unwrap();
    let mc = out.join("montecarlo");
    let sources = [
        ("summary", json(&mc.join("summary.json"))),
        ("machine", machine_json(&mc.join("machine.toml"))),
        ("calibration", json(&out.join("calibration.json"))),
    ];
    let n = check_numbers(&html, &sources);
    assert!(html.contains("<section id=\"calibration\">") && html.contains("Fit diagnostics per step"), "diagnostics");
    assert!(html.matches("data-src=\"calibration\"").count() > 47 * 4, "the calibrated parameters");
    assert!(html.contains("Physical checks of the measurement (docs/MEASUREMENTS.md): all 9 passed."), "the checks");
    println!("{n} numbers checked");
}

/// The certificate file the tests fill in: every field of ISO/IEC 17025 §7.8, or (`partial`)
/// without the tracker's traceability, the customer and the environment.
fn certificate_file(dir: &Path, partial: bool) -> PathBuf {
    let mut text = String::from(
        "number = \"HX-2026-0142\"\nissued = \"2026-12-17\"\nmeasured_on = [\"2026-12-15\"]\n\
         laboratory = { name = \"Example Metrology Lab\", address = \"1 Gauge Street\" }\n\
         item = { manufacturer = \"Example Hexapods\", model = \"H-1000\", serial = \"SN-0042\", location = \"Hall 3\" }\n\
         authorised_by = { name = \"A. Person\", function = \"head of laboratory\" }\n",
    );
    if partial {
        text += "tracker = { model = \"Tracker T\", serial = \"T-1\", certificate = \"TC-77\" }\n";
    } else {
        text += "customer = { name = \"Example Machine Builder\", address = \"2 Spindle Road\" }\n\
                 tracker = { model = \"Tracker T\", serial = \"T-1\", certificate = \"TC-77\", traceability = \"the SI metre\" }\n\
                 environment = { temperature_c = 20.4, pressure_hpa = 1013.2, humidity_percent = 45 }\n";
    }
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(if partial { "partial.toml" } else { "certificate.toml" });
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `calibrate` of the sample with a certificate; returns the report's HTML and the run's
/// directory.
fn calibrate_with_certificate(name: &str, partial: bool) -> (String, PathBuf) {
    let out = temp(name);
    let report = out.with_extension("html");
    let cert = certificate_file(&temp(&format!("{name}-cert")), partial);
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let args = ["calibrate", sample, "--out", out.to_str().unwrap(), "--trials", "2000", "--judge-trials", "200"];
    let mut args = args.to_vec();
    args.extend(["--report", report.to_str().unwrap(), "--certificate", cert.to_str().unwrap()]);
    let (ok, _, err) = hexcal(&args, &[]);
    assert!(ok, "{err}");
    (std::fs::read_to_string(&report).unwrap(), out)
}

#[test]
fn the_certificate_page_carries_every_field_and_the_calibrations_numbers() {
    let (html, out) = calibrate_with_certificate("certificate", false);
    let page = html.split("<section id=\"certificate\">").nth(1).unwrap().split("</section>").next().unwrap();
    for field in [
        "HX-2026-0142",
        "2026-12-17",
        "2026-12-15",
        "Example Metrology Lab",
        "Example Machine Builder",
        "SN-0042",
        "Tracker T",
        "TC-77",
        "traceable to the SI metre",
        "20.4 °C",
        "1013.2 hPa",
        "45 %",
        "reference temperature",
        "A. Person",
        "Signature",
        "Largest correlations between parameters",
        "Tool-point uncertainty over the workspace",
        "not significant",
    ] {
        assert!(page.contains(field), "the certificate lacks {field}");
    }
    assert!(!page.contains("class=\"missing\""), "nothing is missing");
    assert!(html.find("<section id=\"certificate\">") < html.find("<section id=\"summary\">"), "the first page");
    let sources = [
        ("summary", json(&out.join("montecarlo/summary.json"))),
        ("machine", machine_json(&out.join("montecarlo/machine.toml"))),
        ("calibration", json(&out.join("calibration.json"))),
    ];
    let n = check_numbers(page, &sources);
    assert!(n >= 47 * 5, "{n} numbers of the certificate checked");
    // Two significant digits of u: base0.x's u of about 0.12 mm shows as 0.12.
    let calibration = json(&out.join("calibration.json"));
    let u = calibration.pointer("/parameters/0/u").unwrap().as_f64().unwrap();
    assert!(page.contains(&format!(">{}</td>", shown_as(u, 2))), "u of base0.x to two digits");
}

#[test]
fn missing_certificate_fields_are_listed_never_left_blank() {
    let (html, _) = calibrate_with_certificate("certificate-partial", true);
    let page = html.split("<section id=\"certificate\">").nth(1).unwrap().split("</section>").next().unwrap();
    let list = page.split("does not give: ").nth(1).unwrap().split('<').next().unwrap();
    for key in ["customer.name", "customer.address", "tracker.traceability", "environment.temperature_c"] {
        assert!(list.contains(key), "{key} not listed as missing: {list}");
    }
    assert!(page.matches("class=\"missing\"").count() >= 5, "each missing field marked where it belongs");
}

#[test]
fn a_certificate_without_a_report_or_with_a_bad_file_is_refused_before_the_run() {
    let out = temp("certificate-refused");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let cert = certificate_file(&temp("certificate-refused-cert"), false);
    let (ok, _, err) =
        hexcal(&["calibrate", sample, "--out", out.to_str().unwrap(), "--certificate", cert.to_str().unwrap()], &[]);
    assert!(!ok && err.contains("--certificate is a page of the report"), "{err}");
    std::fs::write(&cert, "[environment]\ntemperature_c = 2000\n").unwrap();
    let report = out.with_extension("html");
    let args =
        ["calibrate", sample, "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap(), "--certificate"];
    let mut args = args.to_vec();
    args.push(cert.to_str().unwrap());
    let (ok, _, err) = hexcal(&args, &[]);
    assert!(!ok && err.contains("environment.temperature_c = 2000"), "{err}");
    assert!(!out.exists() && !report.exists(), "nothing written");
}

#[test]
fn a_real_browser_renders_the_certificate_page() {
    let Some(chromium) = find_chromium() else {
        eprintln!("SKIPPED: no Chromium (apt-get install chromium, or set HEXCAL_CHROMIUM); .ci/run installs it");
        return;
    };
    let (_, out) = calibrate_with_certificate("certificate-browser", false);
    let report = out.with_extension("html");
    let profile = out.join("profile");
    let url = format!("file://{}", report.canonicalize().unwrap().display());
    let dom = Command::new(&chromium).args(headless_flags(&profile)).arg("--dump-dom").arg(&url).output().unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    let page = dom.split("<section id=\"certificate\">").nth(1).unwrap().split("</section>").next().unwrap();
    for field in ["HX-2026-0142", "Example Metrology Lab", "TC-77", "A. Person", "Calibrated parameters"] {
        assert!(page.contains(field), "the rendered certificate lacks {field}");
    }
    let rows = page.split("<caption>Calibrated parameters</caption>").nth(1).unwrap().split("</table>").next().unwrap();
    assert_eq!(rows.matches("<tr>").count(), 48, "the header and 47 parameters, as the browser parsed them");
}
