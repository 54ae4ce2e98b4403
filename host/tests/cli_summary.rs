//! The one-screen summary `simulate` and `calibrate` lead with (issue 27, GUM 7.2.6): it is
//! the first block of standard output, at most 40 lines on the default machine, before every
//! table; it says what was run, carries the headline figures as the files hold them, rounded
//! to two significant digits of their spread, and every flag.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::{hexcal, scratch};
use serde_json::Value;

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
const SAMPLE_BOTH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv");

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
    assert!(stdout[end..].starts_with("\n\n"), "no blank line after the summary:\n{}", &stdout[end..]);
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
        // A figure calibration makes worse in more than 5 % of the trial pairs is marked.
        let share = a["worse_than_nominal"][k]["share"].as_f64().filter(|s| *s > 0.05);
        let (values, mark) = line.split_once("  ! ").map_or((line, None), |(v, m)| (v, Some(m)));
        assert_eq!(mark, share.map(|s| format!("worse in {} of trial pairs", percent(s))).as_deref(), "{line}");
        assert!(
            values.contains(&format!(" {c} µm / ")) && values.ends_with(&format!(" {n} µm")),
            "{name}: {c} / {n}: {line}"
        );
        checked += 1;
    }
    checked
}

/// A share as the summary states it: whole per cent, one decimal below 10 %.
fn percent(share: f64) -> String {
    let p = 100.0 * share;
    if p < 9.95 { format!("{p:.1} %") } else { format!("{p:.0} %") }
}

/// The headline figures of `run` the calibrated model does worse on in more than 5 % of the
/// trial pairs, as the summary's flag names them (`name (share %)`).
fn worse_headline(run: &Value) -> Vec<String> {
    let a = &run["acceptance"];
    let names = a["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap());
    names
        .enumerate()
        .filter(|(_, n)| n.ends_with(".G_bidirectional") || n.ends_with(".A") || n.ends_with(".AP"))
        .filter_map(|(k, n)| {
            let share = a["worse_than_nominal"][k]["share"].as_f64().filter(|s| *s > 0.05)?;
            Some(format!("{n} ({})", percent(share)))
        })
        .collect()
}

/// The flag naming the headline figures worse after calibration, as `run` gives them.
fn worse_headline_flag(run: &Value) -> String {
    format!(
        "    - headline figures worse after calibration in more than 5 % of the trial pairs (marked !): {}\n",
        worse_headline(run).join(", ")
    )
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
        worse_headline_flag(&run),
    ] {
        assert!(block.contains(&flag), "the summary lacks the flag `{flag}`:\n{block}");
    }
    assert!(!worse_headline(&run).is_empty(), "the default machine has headline figures calibration makes worse");
    assert!(!block.contains("§8 validation was not run"), "the paper's model runs the §8 validation:\n{block}");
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
    if !worse_headline(&mc).is_empty() {
        assert!(block.contains(&worse_headline_flag(&mc)), "{block}");
    }
    // Residuals flagged against the budget do not flag the calibration: calibration.json's
    // `flagged` (a failed physical check) stays false, and the summary says so.
    assert_eq!(cal["flagged"], false);
    let flagged = |key: &str| cal["judgement"][key].as_array().unwrap().iter().filter(|p| p["flagged"] == true).count();
    let count = flagged("points") + flagged("steps");
    let residuals = block.lines().find(|l| l.contains("residual(s) or fit(s)"));
    assert_eq!(residuals.is_some(), count > 0, "{count} flagged residuals or fits:\n{block}");
    if let Some(line) = residuals {
        assert!(line.contains(&format!("{count} residual(s) or fit(s) beyond what the budget explains")), "{line}");
        assert!(line.contains("they do not flag the calibration") && !line.contains(" flagged residual"), "{line}");
    }
}

#[test]
fn too_few_trials_for_the_blocks_leave_the_numerical_u_not_available_and_a_physical_run_says_why_no_8() {
    let out = scratch("cli-summary", "few-physical");
    let args = ["simulate", "--trials", "20", "--error-model", "physical", "--no-contributions", "--out"];
    let (ok, stdout, err) = hexcal(&[&args[..], &[out.to_str().unwrap()]].concat());
    assert!(ok, "{err}");
    let block = summary(&stdout, &["parameter      unit"]);
    assert!(block.contains("(numerical u of a p95 not available: too few trials for the blocks)\n"), "{block}");
    assert!(!block.contains("≤ 0.0 µm"), "{block}");
    assert!(stdout.contains("blocks): not available (too few trials for the blocks)"), "the full output:\n{stdout}");
    let run = json(&out.join("summary.json"));
    for model in ["calibrated", "nominal"] {
        assert!(run["map"][model]["largest_p95_numerical_u_mm"].is_null(), "{model}: {}", run["map"][model]);
    }
    assert!(
        block.contains("    - the GUM S1 §8 validation was not run: the linearised propagation it compares with treats every reading's errors as independent, which the physical error model's are not"),
        "{block}"
    );
}

/// The labelled one-line-per-figure lines of two compared runs: every headline figure of
/// `runs` (their summary.json) on one line with both sides' calibrated / nominal p95.
fn check_compared_figures(block: &str, labels: [&str; 2], runs: [&Value; 2]) {
    let header = format!(
        "  acceptance figures, p95 across calibrations, calibrated model / nominal model: {} | {}\n",
        labels[0], labels[1]
    );
    assert!(block.contains(&header), "{header}:\n{block}");
    for label in labels {
        assert!(block.contains(&format!("\n    {label}: base joints ")), "{label}:\n{block}");
    }
    let a = &runs[0]["acceptance"];
    let mut checked = 0;
    for (k, name) in a["names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).enumerate() {
        if !(name.ends_with(".G_bidirectional") || name.ends_with(".A") || name.ends_with(".AP")) {
            continue;
        }
        let line = block.lines().find(|l| l.trim_start().starts_with(&format!("{name} "))).unwrap();
        let side = |run: &Value| {
            let s = &run["acceptance"];
            let st = |m: &str| rounded(s[m][k]["p95"].as_f64().unwrap() * 1e3, s[m][k]["std"].as_f64().unwrap() * 1e3);
            format!("{:>6} / {:>6} µm", st("calibrated"), st("nominal"))
        };
        let both = format!(" {} | {}", side(runs[0]), side(runs[1]));
        assert!(line.contains(&both), "{name}: `{both}`: {line}");
        checked += 1;
    }
    assert_eq!(checked, 11, "{block}");
}

#[test]
fn two_compared_simulations_label_each_side_and_show_both_sides_figures() {
    for (option, labels, second) in [
        ("--method", ["sequential", "simultaneous"], "simultaneous"),
        ("--error-model", ["paper", "physical"], "physical"),
    ] {
        let out = scratch("cli-summary", second);
        let o = out.to_str().unwrap();
        let (ok, stdout, err) =
            hexcal(&["simulate", "--trials", "60", option, "both", "--no-contributions", "--out", o]);
        assert!(ok, "{err}");
        let block = summary(&stdout, &["parameter      unit", "== the same trials"]);
        let runs = [json(&out.join("summary.json")), json(&out.join(second).join("summary.json"))];
        check_compared_figures(block, labels, [&runs[0], &runs[1]]);
        assert!(block.contains(&format!("  trials:  {} 60 run, ", labels[0])), "{block}");
        assert!(block.contains(&format!("; {} 60 run, ", labels[1])), "{block}");
        assert!(block.contains("    - both: 60 trials: the 95 % interval ends need"), "{block}");
    }
}

#[test]
fn calibrate_method_both_fits_one_screen_with_both_sides_labelled() {
    let out = scratch("cli-summary", "calibrate-both");
    let o = out.to_str().unwrap();
    let args = ["calibrate", SAMPLE_BOTH, "--out", o, "--trials", "100", "--judge-trials", "200", "--method", "both"];
    let (ok, stdout, err) = hexcal(&args);
    assert!(ok, "{err}");
    let block = summary(&stdout, &["Fit residuals against the budget"]);
    for label in ["  sequential measurement: ", "  sequential corrections: ", "  simultaneous measurement: "] {
        assert!(block.contains(label), "{label}:\n{block}");
    }
    let runs = [json(&out.join("montecarlo/summary.json")), json(&out.join("simultaneous/montecarlo/summary.json"))];
    check_compared_figures(block, ["sequential", "simultaneous"], [&runs[0], &runs[1]]);
}
