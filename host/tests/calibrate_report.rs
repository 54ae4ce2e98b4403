//! What `hexcal calibrate` records and reports: the error model of its simulations, the same
//! in calibration.json, calibrated.toml, measured.toml and the Monte Carlo's summary.json;
//! the report of `--method both`, every marked number of the two
//! calibrations and their comparison read back from calibration.json,
//! simultaneous/calibration.json and methods.csv; and a report of both that cannot be
//! printed leaving nothing behind.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod calibrate_support;

use std::path::Path;

use calibrate_support::{dir, hexcal, s};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The `budget.error_model` of a machine file (`paper` when it states none).
fn machine_error_model(path: &Path) -> String {
    let v: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.get("budget").and_then(|b| b.get("error_model")).and_then(toml::Value::as_str).unwrap_or("paper").to_owned()
}

#[test]
fn the_error_model_is_recorded_alike_in_every_output() {
    let d = dir("error-model");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    for model in ["paper", "physical"] {
        let out = d.join(model);
        let args = ["calibrate", sample, "--out", s(&out), "--error-model", model, "--judge-trials", "100"];
        let (ok, _, err) = hexcal(&[&args[..], &["--trials", "100", "--no-acceptance"]].concat());
        assert!(ok, "{model}: {err}");
        let recorded = json(&out.join("calibration.json"));
        assert_eq!(recorded["error_model"], model, "calibration.json");
        assert_eq!(machine_error_model(&out.join("calibrated.toml")), model, "calibrated.toml");
        assert_eq!(machine_error_model(&out.join("measured.toml")), model, "measured.toml");
        let summary = json(&out.join("montecarlo/summary.json"));
        assert_eq!(summary["error_model"]["preset"], model, "montecarlo/summary.json");
    }
}

/// `methods.csv` as JSON rows, each an object of its columns (numbers where they parse).
fn methods_rows(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows = lines
        .map(|l| {
            let cells = l.split(',').map(|c| c.parse::<f64>().map_or_else(|_| c.into(), serde_json::Value::from));
            serde_json::Value::Object(head.iter().map(|h| (*h).to_owned()).zip(cells).collect())
        })
        .collect();
    serde_json::Value::Array(rows)
}

/// The value of attribute `name` in the opening tag `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

/// Checks every number of `html` marked with one of `sources` against it; how many per
/// source.
fn check_numbers(html: &str, sources: &[(&str, serde_json::Value)]) -> Vec<usize> {
    let mut checked = vec![0; sources.len()];
    for piece in html.split("<td class=\"n\"").skip(1) {
        let (tag, rest) = piece.split_once('>').unwrap();
        let Some(src) = attr(tag, "data-src") else { continue };
        let Some(k) = sources.iter().position(|(n, _)| *n == src) else { continue };
        let key = attr(tag, "data-key").unwrap();
        let scale: f64 = attr(tag, "data-scale").unwrap().parse().unwrap();
        let digits: usize = attr(tag, "data-digits").unwrap().parse().unwrap();
        let value = sources[k].1.pointer(key).unwrap_or_else(|| panic!("{src}{key} is not in the file"));
        let value = value.as_f64().unwrap_or_else(|| panic!("{src}{key}: {value}"));
        let shown = rest.split("</td>").next().unwrap();
        assert_eq!(shown, format!("{:.*}", digits, value * scale), "{src}{key}");
        checked[k] += 1;
    }
    checked
}

#[test]
fn the_report_of_both_methods_shows_them_side_by_side_with_the_runs_numbers() {
    let d = dir("both-report");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv");
    let out = d.join("cal");
    let report = d.join("both.html");
    let args = ["calibrate", sample, "--method", "both", "--out", s(&out), "--report", s(&report)];
    let (ok, stdout, err) =
        hexcal(&[&args[..], &["--trials", "100", "--judge-trials", "100", "--no-acceptance"]].concat());
    assert!(ok, "{err}");
    assert!(stdout.contains(&format!("report written to {}", report.display())), "{stdout}");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("<section id=\"calibration\">") && html.contains("<section id=\"methods\">"), "sections");
    let sources = [
        ("calibration", json(&out.join("calibration.json"))),
        ("simultaneous", json(&out.join("simultaneous/calibration.json"))),
        ("methods", methods_rows(&out.join("methods.csv"))),
    ];
    let counts = check_numbers(&html, &sources);
    // The simultaneous half: 47 values and 47 u, 6 struts × 4 figures of the identification.
    assert_eq!(counts[1], 47 * 2 + 6 * 4, "simultaneous/calibration.json");
    // The comparison: each parameter's difference, combined u and u of the difference.
    assert_eq!(counts[2], 47 * 3, "methods.csv");
    // Each parameter's verdict, as methods.csv gives it, and the count that disagree.
    let agree: Vec<&str> = sources[2].1.as_array().unwrap().iter().map(|r| r["agree"].as_str().unwrap()).collect();
    let section = html.split("<section id=\"methods\">").nth(1).unwrap();
    let table = section.split("Sequential against simultaneous calibration:").nth(1).unwrap();
    let table = table.split("</table>").next().unwrap();
    assert_eq!(table.split("<tr>").skip(2).count(), 47, "a row per parameter");
    for (row, verdict) in table.split("<tr>").skip(2).zip(&agree) {
        assert!(row.contains(&format!("<td>{verdict}</td>")), "{verdict}: {row}");
    }
    let disagree = agree.iter().filter(|v| **v == "no").count();
    assert!(section.contains(&format!("{disagree} of 47 parameters disagree.")), "the count");
}

#[test]
fn a_report_of_both_methods_that_cannot_be_printed_leaves_nothing() {
    let d = dir("both-pdf");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv");
    let (out, html, pdf) = (d.join("cal"), d.join("both.html"), d.join("both.pdf"));
    let args = ["calibrate", sample, "--method", "both", "--out", s(&out), "--report", s(&html), "--pdf", s(&pdf)];
    let run = calibrate_support::hexcal_env(
        &[&args[..], &["--no-monte-carlo", "--judge-trials", "100"]].concat(),
        &[("HEXCAL_CHROMIUM", "/bin/false")],
    );
    assert!(!run.0, "{}", run.1);
    assert!(run.2.contains("printing") && run.2.contains("what it wrote into"), "{}", run.2);
    assert!(!out.exists() && !html.exists() && !pdf.exists(), "a failed report leaves no calibration and no report");
}
