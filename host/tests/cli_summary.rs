//! The one-screen summary `simulate` and `calibrate` lead with (issue 27, GUM 7.2.6): it is
//! the first block of standard output, at most 40 lines on the default machine, before every
//! table; it says what was run, carries the headline figures as the files hold them, rounded
//! to two significant digits of their spread, and every flag.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::{hexcal, scratch};
use serde_json::Value;

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");

/// The summary's last line.
const END: &str = "  (the full tables follow; the output files keep every figure at full precision)";

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The summary block of `stdout`: from its first line, "Summary", to its last; checks that
/// it is the first block, fits one screen and comes before every table in `tables`.
fn summary<'a>(stdout: &'a str, tables: &[&str]) -> &'a str {
    assert!(stdout.starts_with("Summary\n"), "the output does not lead with the summary:\n{stdout}");
    let end = stdout.find(END).unwrap_or_else(|| panic!("no end of the summary:\n{stdout}")) + END.len();
    let block = &stdout[..end];
    assert!(block.lines().count() <= 40, "{} lines:\n{block}", block.lines().count());
    for table in tables {
        let at = stdout.find(table).unwrap_or_else(|| panic!("no `{table}` in the output"));
        assert!(at > end, "`{table}` comes before the end of the summary");
    }
    block
}

/// `x` at the decimal place of two significant digits of `u` (GUM 7.2.6), as printed.
fn rounded(x: f64, u: f64) -> String {
    let mut d = 1 - u.log10().floor() as i32;
    if (u * 10f64.powi(d)).round() >= 100.0 {
        d -= 1;
    }
    let r = (x * 10f64.powi(d)).round() / 10f64.powi(d);
    format!("{:.*}", d.max(0) as usize, if r == 0.0 { 0.0 } else { r })
}

/// Every headline acceptance figure (bidirectional G, A, AP) of `run` (a summary.json) is in
/// `block` with its calibrated and nominal p95 as stated; how many.
fn check_headline_figures(block: &str, run: &Value) -> usize {
    let a = &run["acceptance"];
    let names = a["names"].as_array().unwrap();
    let mut checked = 0;
    for (k, name) in names.iter().map(|n| n.as_str().unwrap()).enumerate() {
        if !(name.ends_with(".G_bidirectional") || name.ends_with(".A") || name.ends_with(".AP")) {
            continue;
        }
        let stated = |model: &str| {
            let s = &a[model][k];
            rounded(s["p95"].as_f64().unwrap() * 1e3, s["std"].as_f64().unwrap() * 1e3)
        };
        let line = block.lines().find(|l| l.trim_start().starts_with(&format!("{name} "))).unwrap_or_else(|| {
            panic!("{name} is not in the summary:\n{block}");
        });
        let (c, n) = (stated("calibrated"), stated("nominal"));
        assert!(
            line.contains(&format!(" {c} µm / ")) && line.ends_with(&format!(" {n} µm")),
            "{name}: {c} / {n}: {line}"
        );
        checked += 1;
    }
    checked
}

/// How many figures of `run` the calibrated model does worse on in more than 5 % of pairs.
fn worse_count(run: &Value) -> usize {
    let w = run["acceptance"]["worse_than_nominal"].as_array().unwrap();
    w.iter().filter(|w| w["share"].as_f64().is_some_and(|s| s > 0.05)).count()
}

#[test]
fn simulate_leads_with_what_was_run_the_headline_figures_and_every_flag() {
    let out = scratch("cli-summary", "simulate");
    let (ok, stdout, err) = hexcal(&["simulate", "--trials", "200", "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let block = summary(
        &stdout,
        &[
            "Table 1.",
            "parameter      unit",
            "Acceptance tests (ISO 230-4",
            "Worse after calibration (calibrated against",
        ],
    );
    for what in [
        format!("  run:     simulate, 200 Monte Carlo trials, seed 1; outputs in {}\n", out.display()),
        "  machine: hexcal nominal 1 m-class hexapod".into(),
        " — the built-in default machine\n".into(),
        "  plan:    6 strut sweeps of 24 poses (reach 200 mm, tilt 10°), 2 tracker stations, 4×4 worktable".into(),
        "  plan:    6 strut sweeps of 24 poses".into(),
        "  method:  sequential (the paper's, strut by strut); error model: paper\n".into(),
        "  trials:  200 run, 0 failed\n".into(),
        "  tool point over the workspace (900 poses), p95 of the position error: calibrated model largest ".into(),
    ] {
        assert!(block.contains(&what), "the summary lacks `{what}`:\n{block}");
    }
    let run = json(&out.join("summary.json"));
    assert_eq!(check_headline_figures(block, &run), 3 + 3 + 5, "three circles, three axes, five poses");
    // The parameter groups' RMS u, two significant digits.
    let u: Vec<f64> =
        run["parameters"].as_array().unwrap().iter().map(|p| p["monte_carlo"]["std"].as_f64().unwrap()).collect();
    let rms =
        |r: std::ops::Range<usize>| (u[r.clone()].iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt() * 1e3;
    let base = rms(0..18);
    assert!(block.contains(&format!("base joints {} µm", rounded(base, base))), "base joints {base}:\n{block}");
    // The flags: too few trials, the §8 validation, worse after calibration.
    let names = run["acceptance"]["names"].as_array().unwrap().len();
    assert_eq!(names, 130, "the default machine's acceptance figures");
    let open =
        run["parameters"].as_array().unwrap().iter().filter(|p| p["validation"]["verdict"] == "not-assessed").count();
    assert!(open > 0, "200 trials cannot assess §8");
    for flag in [
        "    - 200 trials: the 95 % interval ends need at least 2000 (GUM S1 §7.2.2)".to_string(),
        format!("    - the §8 validation could not be assessed for {open} of 47 parameters"),
        format!(
            "    - worse after calibration: {} of {names} figures in more than 5 % of the trial pairs",
            worse_count(&run)
        ),
    ] {
        assert!(block.contains(&flag), "the summary lacks the flag `{flag}`:\n{block}");
    }
}

#[test]
fn a_run_without_tests_states_its_options_and_has_no_test_figures_nor_their_flags() {
    let (ok, stdout, err) =
        hexcal(&["simulate", "--trials", "2000", "--no-acceptance", "--no-contributions", "--seed", "3"]);
    assert!(ok, "{err}");
    let block = summary(&stdout, &["parameter      unit"]);
    assert!(block.contains("seed 3; no output directory (--out DIR writes the files)"), "{block}");
    assert!(block.contains("  options: no acceptance tests (--no-acceptance); no contribution runs"), "{block}");
    assert!(!block.contains("acceptance figures") && !block.contains("worse after"), "{block}");
    assert!(!block.contains("interval ends need"), "2000 trials are enough for the interval ends: {block}");
}

#[test]
fn calibrate_leads_with_the_calibration_its_figures_and_flags() {
    let out = scratch("cli-summary", "calibrate");
    let o = out.to_str().unwrap();
    let (ok, stdout, err) = hexcal(&["calibrate", SAMPLE, "--out", o, "--trials", "200", "--judge-trials", "200"]);
    assert!(ok, "{err}");
    let block =
        summary(&stdout, &["Calibrating ", "Fit residuals against the budget", "Calibrated parameters (deviation"]);
    let run = format!("  run:     calibrate {SAMPLE}, 200 Monte Carlo trials, seed 1; outputs in {o}\n");
    assert!(block.contains(&run), "{block}");
    assert!(block.contains("  options: 200 simulated trials judge the residuals\n"), "{block}");
    let cal = json(&out.join("calibration.json"));
    let rows = cal["parameters"].as_array().unwrap();
    let significant =
        rows.iter().filter(|r| r["deviation"].as_f64().unwrap().abs() >= 2.0 * r["u"].as_f64().unwrap()).count();
    let corrections = format!("  corrections: {significant} of 47 parameters corrected by at least twice their u");
    assert!(block.contains(&corrections), "{corrections}:\n{block}");
    let judged = cal["judgement"]["points"].as_array().unwrap().len();
    let measurement = format!("  measurement: all 9 physical checks passed; {judged} residuals in ");
    assert!(block.contains(&measurement), "{measurement}:\n{block}");
    let mc = json(&out.join("montecarlo/summary.json"));
    assert_eq!(check_headline_figures(block, &mc), 11);
    assert!(block.contains("    - 200 trials: the 95 % interval ends need at least 2000"), "{block}");
    let worse = format!("    - worse after calibration: {} of 130 figures", worse_count(&mc));
    assert!(block.contains(&worse), "{worse}:\n{block}");
}
