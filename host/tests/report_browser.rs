//! The report in a browser: a real Chromium renders and prints the simulation's and the
//! verification's reports, and `--pdf` without Chromium says what to install.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::path::PathBuf;
use std::process::Command;

mod common;
mod report_support;

use hexcal::cli::report::{find_chromium, headless_flags};
use report_support::*;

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
