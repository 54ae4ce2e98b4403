//! What the report tests share: running `hexcal`, reading every marked number of a report
//! back from its sources, and the verification report of the shipped measured tests.
#![allow(dead_code)] // each test file uses its own part
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test support: failures should stop loudly

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

/// `hexcal ARGS` with `env` added: (success, stdout, stderr).
pub fn hexcal(args: &[&str], env: &[(&str, &str)]) -> (bool, String, String) {
    common::hexcal_env(args, env)
}

/// A fresh scratch path `name` of the report tests.
pub fn temp(name: &str) -> PathBuf {
    common::scratch("report", name)
}

/// The value of attribute `name` in the opening tag `tag`.
pub fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

/// A JSON file, read.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A TOML file, read as JSON.
pub fn machine_json(path: &Path) -> serde_json::Value {
    let value: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::to_value(value).unwrap()
}

/// Checks every marked number of `html` against its source; returns how many there are.
pub fn check_numbers(html: &str, sources: &[(&str, serde_json::Value)]) -> usize {
    let mut checked = 0;
    for piece in html.split("<td class=\"n\"").skip(1) {
        let (tag, rest) = piece.split_once('>').unwrap();
        let Some(src) = attr(tag, "data-src") else { continue };
        let shown = rest.split("</td>").next().unwrap();
        let key = attr(tag, "data-key").unwrap().replace("&quot;", "\"");
        let scale: f64 = attr(tag, "data-scale").unwrap().parse().unwrap();
        let digits: i32 = attr(tag, "data-digits").unwrap().parse().unwrap();
        let doc = &sources.iter().find(|(n, _)| *n == src).unwrap_or_else(|| panic!("source {src}")).1;
        let at = doc.pointer(&key).unwrap_or_else(|| panic!("{src}{key} is not in the file"));
        let value = match attr(tag, "data-rms") {
            Some(range) => {
                let (a, b) = range.split_once('-').unwrap();
                let (a, b): (usize, usize) = (a.parse().unwrap(), b.parse().unwrap());
                let v: Vec<f64> = at.as_array().unwrap()[a..b].iter().map(|x| x.as_f64().unwrap()).collect();
                (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
            }
            None => at.as_f64().unwrap_or(f64::NAN),
        };
        let want = if value.is_finite() { shown_as(value * scale, digits) } else { "—".into() };
        assert_eq!(shown, want, "{src}{key}");
        checked += 1;
    }
    checked
}

/// `x` with `digits` decimals; negative digits round to tens, hundreds … (GUM 7.2.6 rounding
/// of a stated value to its uncertainty's decimal place), half away from zero.
pub fn shown_as(x: f64, digits: i32) -> String {
    let s = 10f64.powi(digits);
    let r = (x * s).round() / s;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{:.*}", digits.max(0) as usize, r)
}

/// `/Type /Page` objects of a PDF (not the `/Pages` tree).
pub fn pdf_pages(pdf: &[u8]) -> usize {
    let text = String::from_utf8_lossy(pdf);
    text.match_indices("/Type /Page").filter(|(i, _)| !text[i + 11..].starts_with('s')).count()
}

/// The shipped measured test files (docs/samples/tests).
pub fn sample_tests() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/tests");
    let mut files: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path().display().to_string()).collect();
    files.sort();
    files
}

/// `hexcal verify` of the shipped tests against the run in `run` with limits (G_XY's not
/// met: exit status 4), into `out`,
/// with the report (and the PDF when `pdf`).
pub fn verify_report(run: &Path, out: &Path, pdf: Option<&Path>) -> PathBuf {
    let report = out.join("report.html");
    let (r, o, p) = (report.display().to_string(), out.display().to_string(), run.display().to_string());
    let pdf_text = pdf.map(|p| p.display().to_string());
    let mut args = vec!["verify"];
    let files = sample_tests();
    args.extend(files.iter().map(String::as_str));
    args.extend([
        "--prediction",
        &p,
        "--spec",
        "circle_XY.G_bidirectional<=150um",
        "--spec",
        "pose_P1.AP<=100um",
        "--uncertainty",
        "pose_P1.AP=5um",
        "--out",
        &o,
        "--report",
        &r,
    ]);
    if let Some(pdf) = &pdf_text {
        args.extend(["--pdf", pdf]);
    }
    // G_XY does not conform to 150 µm: exit status 4, the report written all the same.
    let ended = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(&args).output().unwrap();
    assert_eq!(ended.status.code(), Some(4), "{}", String::from_utf8_lossy(&ended.stderr));
    report
}
