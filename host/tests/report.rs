//! The HTML report: every marked number in it is the run's own (read back from summary.json,
//! the machine file and calibration.json), and a real browser renders and prints it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use hexcal::cli::report::{find_chromium, headless_flags};

fn hexcal(args: &[&str], env: &[(&str, &str)]) -> (bool, String, String) {
    common::hexcal_env(args, env)
}

fn temp(name: &str) -> PathBuf {
    common::scratch("report", name)
}

/// The value of attribute `name` in the opening tag `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn machine_json(path: &Path) -> serde_json::Value {
    let value: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::to_value(value).unwrap()
}

/// Checks every marked number of `html` against its source; returns how many there are.
fn check_numbers(html: &str, sources: &[(&str, serde_json::Value)]) -> usize {
    let mut checked = 0;
    for piece in html.split("<td class=\"n\"").skip(1) {
        let (tag, rest) = piece.split_once('>').unwrap();
        let Some(src) = attr(tag, "data-src") else { continue };
        let shown = rest.split("</td>").next().unwrap();
        let key = attr(tag, "data-key").unwrap().replace("&quot;", "\"");
        let scale: f64 = attr(tag, "data-scale").unwrap().parse().unwrap();
        let digits: usize = attr(tag, "data-digits").unwrap().parse().unwrap();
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
        let want = if value.is_finite() { format!("{:.*}", digits, value * scale) } else { "—".into() };
        assert_eq!(shown, want, "{src}{key}");
        checked += 1;
    }
    checked
}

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
    println!("{n} numbers checked");
}

/// The shipped measured test files (docs/samples/tests).
fn sample_tests() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/tests");
    let mut files: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path().display().to_string()).collect();
    files.sort();
    files
}

/// `hexcal verify` of the shipped tests against the run in `run` with limits, into `out`,
/// with the report (and the PDF when `pdf`).
fn verify_report(run: &Path, out: &Path, pdf: Option<&Path>) -> PathBuf {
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
    let (ok, _, err) = hexcal(&args, &[]);
    assert!(ok, "{err}");
    report
}

#[test]
fn the_verification_report_has_the_verification_and_conformity_sections_with_their_numbers() {
    let run = temp("verify-run");
    let (ok, _, err) = hexcal(&["simulate", "--trials", "300", "--out", run.to_str().unwrap()], &[]);
    assert!(ok, "{err}");
    let out = temp("verify-out");
    let html = std::fs::read_to_string(verify_report(&run, &out, None)).unwrap();
    let sources = [
        ("summary", json(&run.join("summary.json"))),
        ("machine", machine_json(&run.join("machine.toml"))),
        ("verification", json(&out.join("verification.json"))),
    ];
    let n = check_numbers(&html, &sources);
    for id in ["acceptance", "worse", "verification", "conformity", "reproduce"] {
        assert!(html.contains(&format!("<section id=\"{id}\">")), "section {id}");
    }
    // 103 figures × 7 numbers, and 2 limits × 6.
    assert_eq!(html.matches("data-src=\"verification\"").count(), 103 * 7 + 2 * 6, "the verification's numbers");
    assert!(html.contains("Decision rule (ISO/IEC 17025 §7.1.3): ISO 14253-1 guarded acceptance"), "the rule stated");
    assert!(html.contains("/acceptance/worse_than_nominal/0/share"), "the comparison with the nominal model");
    println!("{n} numbers checked");
}

#[test]
fn a_pdf_without_chromium_is_refused_with_what_to_install() {
    let out = temp("nochromium");
    let empty = temp("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let (ok, _, err) = hexcal(
        &["simulate", "--trials", "50", "--no-contributions", "--pdf", out.with_extension("pdf").to_str().unwrap()],
        &[("PATH", empty.to_str().unwrap())],
    );
    assert!(!ok && err.contains("--pdf needs headless Chromium") && err.contains("apt-get install chromium"), "{err}");
    assert!(!out.with_extension("pdf").exists());
}

/// `/Type /Page` objects of a PDF (not the `/Pages` tree).
fn pdf_pages(pdf: &[u8]) -> usize {
    let text = String::from_utf8_lossy(pdf);
    text.match_indices("/Type /Page").filter(|(i, _)| !text[i + 11..].starts_with('s')).count()
}

#[test]
fn a_real_browser_renders_and_prints_the_report() {
    let Some(chromium) = find_chromium() else {
        eprintln!("SKIPPED: no Chromium (apt-get install chromium, or set HEXCAL_CHROMIUM); .ci/run installs it");
        return;
    };
    let out = temp("browser");
    let report = out.join("report.html");
    let pdf = out.join("report.pdf");
    let (ok, _, err) = hexcal(
        &[
            "simulate",
            "--trials",
            "300",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--pdf",
            pdf.to_str().unwrap(),
        ],
        &[],
    );
    assert!(ok, "{err}");
    let profile = out.join("profile");
    let url = format!("file://{}", report.canonicalize().unwrap().display());
    let dom = Command::new(&chromium).args(headless_flags(&profile)).arg("--dump-dom").arg(&url).output().unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    // Every figure has a drawn SVG, every table has rows: as the browser parsed them.
    let figures: Vec<&str> = dom.split("<figure").skip(1).map(|f| f.split("</figure>").next().unwrap()).collect();
    assert_eq!(figures.len(), 15, "figures in the DOM");
    for f in &figures {
        let svg = f.split("<svg").nth(1).unwrap_or_else(|| panic!("a figure without an SVG: {}", &f[..80]));
        assert!(svg.len() > 2_000 && svg.contains("<text"), "an empty figure");
    }
    let tables: Vec<&str> = dom.split("<table").skip(1).collect();
    assert!(tables.len() >= 12, "{} tables", tables.len());
    for t in &tables {
        let body = t.split("<tbody>").nth(1).unwrap().split("</tbody>").next().unwrap();
        assert!(body.contains("<tr>") && body.contains("<td"), "an empty table");
    }
    // The verification report: its two sections render with rows, and it prints.
    let verified = temp("browser-verify");
    let vpdf = verified.join("report.pdf");
    let vreport = verify_report(&out, &verified, Some(&vpdf));
    let vurl = format!("file://{}", vreport.canonicalize().unwrap().display());
    let vdom = Command::new(&chromium).args(headless_flags(&profile)).arg("--dump-dom").arg(&vurl).output().unwrap();
    let vdom = String::from_utf8_lossy(&vdom.stdout);
    for id in ["worse", "verification", "conformity"] {
        let body = vdom.split(&format!("<section id=\"{id}\">")).nth(1).unwrap_or_else(|| panic!("section {id}"));
        let body = body.split("</section>").next().unwrap();
        let rows = body.split("<tbody>").nth(1).unwrap().split("</tbody>").next().unwrap();
        assert!(rows.matches("<tr>").count() >= 2 && rows.contains("<td"), "section {id} has rows");
    }
    assert!(pdf_pages(&std::fs::read(&vpdf).unwrap()) > 15, "the verification report prints");
    let bytes = std::fs::read(&pdf).unwrap();
    let pages = pdf_pages(&bytes);
    println!("PDF: {pages} A4 pages, {} bytes", bytes.len());
    assert!((15..=40).contains(&pages), "{pages} pages");
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    let status = Command::new(&chromium)
        .args(headless_flags(&profile))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1200,1600")
        .arg(&url)
        .output()
        .unwrap();
    assert!(status.status.success());
    let png = std::fs::read(&shot).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 20_000, "screenshot");
    println!("screenshot: {}", shot.display());
}
