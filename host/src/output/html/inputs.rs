//! The report's first sections: the machine and plan, the error budget and its assumptions,
//! and the method.

use crate::config::MachineConfig;
use crate::output::html::page::{Source, escape, number, para, section, table, text};
use crate::procedure::budget::rss_mm;
use crate::propagation::summary::RunSummary;

/// Rows of "key, value" for every scalar and short array of a TOML table.
fn key_values(value: &toml::Value, prefix: &str, rows: &mut Vec<Vec<String>>) {
    let Some(table) = value.as_table() else { return };
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(_) => key_values(v, &key, rows),
            toml::Value::Array(a) if a.iter().any(toml::Value::is_table) => {
                rows.push(vec![text(&key), text(&format!("{} entries (machine file below)", a.len()))]);
            }
            other => rows.push(vec![text(&key), text(&other.to_string())]),
        }
    }
}

/// The machine and the measurement plan, from the machine file, with the whole file at the
/// end of the report.
#[must_use]
pub fn machine(config: &MachineConfig, summary: Option<&RunSummary>) -> String {
    let mut body = para(&format!("Machine: {}.", config.name));
    let value = toml::Value::try_from(config).unwrap_or(toml::Value::Boolean(false));
    for (key, title) in
        [("geometry", "Nominal geometry"), ("plan", "Measurement plan"), ("true_machine", "Simulated physical machine")]
    {
        let mut rows = Vec::new();
        if let Some(v) = value.get(key) {
            key_values(v, "", &mut rows);
        }
        body += &table(
            &format!("{title} ([{key}] of the machine file; lengths mm, angles degrees)"),
            &["key", "value"],
            &rows,
        );
    }
    if let Some(s) = summary {
        let caps: Vec<String> = s
            .cap_half_angle_deg
            .iter()
            .enumerate()
            .map(|(i, c)| number(Source::Summary, &format!("/cap_half_angle_deg/{i}"), *c, 1.0, 1))
            .collect();
        let mut row = vec![text("cap half-angle, °")];
        row.extend(caps);
        body += &table(
            "Each strut's sweep: the half-angle of the cap it covers about its base joint",
            &["", "strut 0", "strut 1", "strut 2", "strut 3", "strut 4", "strut 5"],
            &[row],
        );
    }
    section("machine", "1. The machine and the measurement plan", &body)
}

/// The error budget: the paper's Tables 1 and 2, the tracker's MPE and the test instruments,
/// each with its stated assumption.
#[must_use]
pub fn budget(config: &MachineConfig) -> String {
    let b = &config.budget;
    let mut body = para(
        "Every error is drawn afresh in every Monte Carlo trial from the distribution named, within ± the bound given (GUM Supplement 1, §6.4: a rectangular distribution for a bound without further knowledge). The half-strut budgets are the paper's Tables 1 and 2 (Jokiel, Ziegert and Bieg 2001); the tracker's maximum permissible error (MPE) is an assumption of the order of a current laser tracker's stated accuracy (docs/BUDGET.md).",
    );
    for (title, key, list) in [
        ("Table 1. Base joint half strut uncertainty", "base_half", &b.base_half),
        ("Table 2. Platform joint half strut uncertainty", "platform_half", &b.platform_half),
    ] {
        let mut rows: Vec<Vec<String>> = list
            .iter()
            .enumerate()
            .map(|(i, c)| {
                vec![
                    text(&c.name),
                    number(Source::Machine, &format!("/budget/{key}/{i}/bound_mm"), c.bound_mm, 1.0, 3),
                    text(&format!("{:?}", c.distribution)),
                ]
            })
            .collect();
        rows.push(vec![text("RSS"), format!("<td class=\"n\">{:.3}</td>", rss_mm(list)), text("")]);
        body += &table(title, &["uncertainty component", "value (mm)", "distribution"], &rows);
    }
    let t = &b.tracker;
    let rows = vec![
        vec![
            text("distance"),
            number(Source::Machine, "/budget/tracker/distance_a_mm", t.distance_a_mm, 1.0, 4),
            number(Source::Machine, "/budget/tracker/distance_b_mm_per_m", t.distance_b_mm_per_m, 1.0, 4),
        ],
        vec![
            text("transverse"),
            number(Source::Machine, "/budget/tracker/transverse_a_mm", t.transverse_a_mm, 1.0, 4),
            number(Source::Machine, "/budget/tracker/transverse_b_mm_per_m", t.transverse_b_mm_per_m, 1.0, 4),
        ],
    ];
    body += &table(
        &format!("Laser tracker MPE ± (a + b·L), {:?} within the bound (an assumption)", t.distribution),
        &["direction", "a (mm)", "b (mm/m)"],
        &rows,
    );
    let tests = &config.tests;
    let rows = vec![
        vec![
            text("ball bar, one reading"),
            number(Source::Machine, "/tests/ball_bar_reading_mm", tests.ball_bar_reading_mm, 1e3, 2),
            text("µm, uniform"),
        ],
        vec![
            text("laser interferometer, a"),
            number(Source::Machine, "/tests/interferometer_a_mm", tests.interferometer_a_mm, 1e3, 2),
            text("µm, uniform"),
        ],
        vec![
            text("laser interferometer, b"),
            number(Source::Machine, "/tests/interferometer_b_mm_per_m", tests.interferometer_b_mm_per_m, 1e3, 2),
            text("µm/m, uniform"),
        ],
    ];
    body += &table(
        "Acceptance-test instruments (assumptions of the order of their makers' statements)",
        &["instrument", "bound", "unit"],
        &rows,
    );
    section("budget", "2. The error budget and its assumptions", &body)
}

/// The method: the sequential calibration and the GUM S1 Monte Carlo, with the run's trial
/// count, seed and verdicts.
#[must_use]
pub fn method(summary: &RunSummary) -> String {
    let mut body = String::from("<ol>\n");
    for step in [
        "Frames from gauge points: the machine frame M from the worktable plane, the X-axis line and the origin; the platform reference frame PR from three gauge points on the platform.",
        "Base and platform joint centres: sphere fits to the gauge point's positions while one strut is held at a fixed length and the platform swept (one sweep per strut).",
        "The spindle nose and axis: a plane and circle fit to a point on the spindle turned about its axis.",
        "Initial strut lengths: the mean of the repeated home measurements.",
        "The Monte Carlo (GUM Supplement 1): every trial draws all errors afresh, repeats the whole calibration and records the recovered parameters' errors.",
        "The acceptance tests: each trial's recovered model commands the test paths on the simulated physical machine, whose strut errors are drawn again (the machine's uncertainty the second time); the test instruments read with their own errors.",
    ] {
        body += &format!("<li>{}</li>\n", escape(step));
    }
    body += "</ol>\n";
    let validation = crate::output::report::validation_counts(summary);
    let adaptive = summary.adaptive.as_ref().map_or(
        "a fixed number of trials (the adaptive procedure of GUM S1 §7.9 was not used: hexcal simulate --adaptive runs it)".to_string(),
        |a| format!("the adaptive procedure of GUM S1 §7.9: {} blocks of {} trials, converged: {}, worst ratio 2·s/δ {:.3} ({}); stopping rule: {}", a.blocks, a.block_size, a.converged, a.worst_ratio, a.worst, a.criterion),
    );
    let rows = vec![
        vec![text("trials (M)"), number(Source::Summary, "/trials", summary.trials as f64, 1.0, 0)],
        vec![text("failed trials"), format!("<td class=\"n\">{}</td>", summary.failures.len())],
        vec![text("master seed"), number(Source::Summary, "/seed", summary.seed as f64, 1.0, 0)],
        vec![
            text("coverage probability"),
            number(Source::Summary, "/coverage_probability", summary.coverage_probability, 1.0, 2),
        ],
        vec![text("trial count"), text(&adaptive)],
        vec![text("GUM S1 §8: the linearised propagation against the Monte Carlo"), text(&validation)],
    ];
    body += &table("The Monte Carlo run", &["", ""], &rows);
    section("method", "3. The method", &body)
}
