//! `hexcal verify`'s outputs: checked before any work and written all or nothing, a forced
//! run replacing everything of the earlier one, a report without `--out`, and a signal while
//! the PDF prints.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;
mod verify_support;

use verify_support::*;

#[test]
fn outputs_are_checked_before_any_work_and_written_all_or_nothing() {
    let mc = sample_calibration().join("montecarlo");
    let files = sample_tests();
    let spec = ["--spec", "circle_XY.G_bidirectional<=150um"];
    // A report that cannot be written: refused before the table, and no --out.
    let missing = common::scratch("verify", "no-such-dir").join("r.html");
    let r = missing.display().to_string();
    refused(&files, &mc, &[&spec[..], &["--report", &r]].concat(), &format!("--report {r}: cannot write into"));
    // An --out that is a measured file is the input.
    let (ok, _, err) = verify(&files[..1], &mc, &["--out", &files[0]]);
    assert!(!ok && err.contains(&format!("--out {}", files[0])), "{err}");
    // A report that fails after the work (the PDF printer fails): neither --out's files nor the
    // HTML are left.
    let out = common::scratch("verify", "all-or-nothing");
    let (o, html) = (out.display().to_string(), out.join("report.html").display().to_string());
    let pdf = out.join("report.pdf").display().to_string();
    let args = [
        "verify",
        &files[0],
        &files[1],
        "--prediction",
        mc.to_str().unwrap(),
        "--out",
        &o,
        "--report",
        &html,
        "--pdf",
        &pdf,
    ];
    let (ok, stdout, err) = common::hexcal_env(&args, &[("HEXCAL_CHROMIUM", "/bin/false")]);
    assert!(!ok && err.contains(&format!("printing {pdf} with /bin/false")), "{err}");
    assert!(!stdout.contains("verification written") && !stdout.contains("report written"), "{stdout}");
    assert!(!out.exists(), "nothing of the run is left: {:?}", std::fs::read_dir(&out).map(|d| d.count()));
    // An earlier verification is refused before the table; with --force it is replaced only
    // when everything is written.
    let (ok, _, err) = verify(&files[..2], &mc, &["--out", &o]);
    assert!(ok, "{err}");
    let before = std::fs::read(out.join("verification.json")).unwrap();
    let (ok, stdout, err) = verify(&files, &mc, &["--out", &o]);
    assert!(
        !ok && err
            == format!(
                "hexcal: --out {o} holds an earlier verification (verification.json, verification.csv): give another directory, or --force to replace it\n"
            ),
        "{err}"
    );
    assert!(stdout.is_empty(), "refused before the table: {stdout}");
    let args = [
        "verify",
        &files[0],
        &files[1],
        &files[6],
        "--prediction",
        mc.to_str().unwrap(),
        "--out",
        &o,
        "--force",
        "--pdf",
        &pdf,
    ];
    let (ok, _, err) = common::hexcal_env(&args, &[("HEXCAL_CHROMIUM", "/bin/false")]);
    assert!(!ok && err.contains("printing"), "{err}");
    assert_eq!(std::fs::read(out.join("verification.json")).unwrap(), before, "the earlier verification is unchanged");
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // An existing file at --report is refused unless --force; with --force, a run whose PDF
    // fails leaves it as it was, and no partial file.
    let signed = out.join("signed.html");
    std::fs::write(&signed, "old\n").unwrap();
    let s = signed.display().to_string();
    let (ok, stdout, err) = verify(&files[..2], &mc, &["--report", &s]);
    assert!(
        !ok && err == format!("hexcal: --report {s}: the file exists: give another name, or --force to replace it\n"),
        "{err}"
    );
    assert!(stdout.is_empty(), "refused before the table: {stdout}");
    let mcs = mc.display().to_string();
    let args = ["verify", &files[0], &files[1], "--prediction", &mcs, "--report", &s, "--pdf", &pdf, "--force"];
    let (ok, _, err) = common::hexcal_env(&args, &[("HEXCAL_CHROMIUM", "/bin/false")]);
    assert!(!ok && err.contains(&format!("printing {pdf} with /bin/false")), "{err}");
    assert_eq!(std::fs::read_to_string(&signed).unwrap(), "old\n", "the earlier --report file is untouched");
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn a_forced_run_leaves_nothing_of_the_earlier_run_it_did_not_write_again() {
    let mc = prediction();
    let files = sample_tests();
    let out = common::scratch("verify", "stale");
    let o = out.display().to_string();
    let html = out.join("report.html").display().to_string();
    let (ok, _, err) = verify(&files[..2], &mc, &["--out", &o, "--report", &html]);
    assert!(ok, "{err}");
    assert_eq!(names_in(&out), ["report.html", "verification.csv", "verification.json"]);
    let v = json(&out.join("verification.json"));
    assert_eq!(v["written"], serde_json::json!(["verification.json", "verification.csv", "report.html"]));
    let report = std::fs::read(out.join("report.html")).unwrap();
    std::fs::write(out.join("notes.txt"), "the operator's\n").unwrap();
    // A forced run that fails after its work (the PDF printer fails) leaves the earlier run
    // whole, its report included.
    let pdf = out.join("r.pdf").display().to_string();
    let mcs = mc.display().to_string();
    let args = ["verify", &files[0], &files[1], "--prediction", &mcs, "--out", &o, "--force", "--pdf", &pdf];
    let (ok, _, err) = common::hexcal_env(&args, &[("HEXCAL_CHROMIUM", "/bin/false")]);
    assert!(!ok && err.contains("printing"), "{err}");
    assert_eq!(std::fs::read(out.join("report.html")).unwrap(), report, "the earlier report is untouched");
    // A forced run without --report: the earlier run's report, which would now sit beside
    // another run's verification.json, is removed; a file the run did not write is kept.
    let (ok, _, err) = verify(&files[..2], &mc, &["--out", &o, "--force"]);
    assert!(ok, "{err}");
    assert_eq!(names_in(&out), ["notes.txt", "verification.csv", "verification.json"]);
    assert_eq!(
        json(&out.join("verification.json"))["written"],
        serde_json::json!(["verification.json", "verification.csv"])
    );
}

/// A killed run's partial files are named as such, and a forced run removes them, with the
/// HTML a PDF was being printed from, before its own outputs.
#[test]
fn a_killed_runs_leftovers_are_named_and_removed_by_force() {
    let mc = prediction();
    let files = sample_tests();
    let out = common::scratch("verify", "killed");
    let o = out.display().to_string();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("verification.csv.partial"), "").unwrap();
    let pdf = out.join("report.pdf");
    std::fs::write(out.join("report.pdf.source.html"), "<html>the killed run's report</html>").unwrap();
    std::fs::write(out.join("report.pdf.partial"), "%PDF-").unwrap();
    let (ok, _, err) = verify(&files[..2], &mc, &["--out", &o]);
    assert!(
        !ok && err.contains("the partial files of an interrupted verification (verification.csv.partial)"),
        "{err}"
    );
    let p = pdf.display().to_string();
    let mcs = mc.display().to_string();
    let args = ["verify", &files[0], &files[1], "--prediction", &mcs, "--out", &o, "--pdf", &p, "--force"];
    let (ok, _, err) = common::hexcal_env(&args, &[("HEXCAL_CHROMIUM", "/bin/false")]);
    assert!(!ok && err.contains("printing"), "{err}");
    assert!(names_in(&out).is_empty(), "nothing of either run is left: {:?}", names_in(&out));
}

#[test]
fn a_report_without_out_points_at_no_verification_json() {
    let mc = prediction();
    let files = sample_tests();
    let dir = common::scratch("verify", "report-alone");
    std::fs::create_dir_all(&dir).unwrap();
    let report = dir.join("report.html");
    let (ok, _, err) = verify(&files[..2], &mc, &["--report", report.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert_eq!(names_in(&dir), ["report.html"], "no verification.json is written");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(!html.contains("data-src=\"verification\""), "no number points into a file that is not there");
    assert!(html.contains("No verification.json was written (the run had no --out)"), "the report says so");
    // With --out, the numbers point into its verification.json, which the report names.
    let out = common::scratch("verify", "report-with-out");
    let o = out.display().to_string();
    let (ok, _, err) = verify(&files[..2], &mc, &["--out", &o, "--report", out.join("r.html").to_str().unwrap()]);
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(out.join("r.html")).unwrap();
    assert!(html.contains("data-src=\"verification\""));
    assert!(
        html.contains(&format!("The numbers of this section are those of {o}/verification.json.")),
        "the source named"
    );
}

/// Whether process `pid` is gone (or a zombie no one reaps: it runs no more).
fn gone(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map_or(true, |s| s.rsplit_once(')').is_some_and(|(_, rest)| rest.trim_start().starts_with('Z')))
}

#[test]
fn a_signal_while_the_pdf_prints_stops_the_browser_and_leaves_the_earlier_outputs() {
    use std::os::unix::fs::PermissionsExt as _;
    let mc = prediction();
    let files = sample_tests();
    let out = common::scratch("verify", "signal");
    let o = out.display().to_string();
    let (ok, _, err) = verify(&files, &mc, &["--out", &o]);
    assert!(ok, "{err}");
    let before = std::fs::read(out.join("verification.json")).unwrap();
    // A browser that starts a helper, writes part of the PDF and hangs.
    let browser = common::scratch("verify", "hanging-browser.sh");
    let script = "#!/bin/sh\nfor a; do case $a in --print-to-pdf=*) out=${a#--print-to-pdf=};; esac; done\nprintf '%%PDF-1.4 part' > \"$out\"\nsleep 600 &\necho \"$$ $!\" > \"$MARKER.tmp\" && mv \"$MARKER.tmp\" \"$MARKER\"\nwait\n";
    std::fs::write(&browser, script).unwrap();
    std::fs::set_permissions(&browser, std::fs::Permissions::from_mode(0o755)).unwrap();
    let marker = common::scratch("verify", "browser-pids");
    for (signal, name, number) in
        [(rustix::process::Signal::TERM, "SIGTERM", 15), (rustix::process::Signal::INT, "SIGINT", 2)]
    {
        let _ = std::fs::remove_file(&marker);
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
            .arg("verify")
            .args(&files)
            .args(["--prediction", mc.to_str().unwrap(), "--out", &o, "--force"])
            .args([
                "--report",
                out.join("report.html").to_str().unwrap(),
                "--pdf",
                out.join("report.pdf").to_str().unwrap(),
            ])
            .env("HEXCAL_CHROMIUM", &browser)
            .env("MARKER", &marker)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Waits for the browser to be printing (no time limit asserted: a loaded machine is slow).
        while !marker.exists() {
            assert!(child.try_wait().unwrap().is_none(), "hexcal ended before the browser started");
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        rustix::process::kill_process(rustix::process::Pid::from_child(&child), signal).unwrap();
        let ended = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&ended.stderr);
        assert_eq!(ended.status.code(), Some(128 + number), "{err}");
        assert!(
            err.ends_with(&format!(
                "hexcal: stopped by {name}: the browser was stopped and the run's partial files removed\n"
            )),
            "{err}"
        );
        let pids = std::fs::read_to_string(&marker).unwrap();
        for pid in pids.split_whitespace() {
            assert!(gone(pid), "{name}: the browser's process {pid} still runs");
        }
        assert_eq!(names_in(&out), ["verification.csv", "verification.json"], "{name}: no partial file left");
        assert_eq!(
            std::fs::read(out.join("verification.json")).unwrap(),
            before,
            "{name}: the earlier verification is untouched"
        );
    }
}
