//! The report's result sections: the parameters, the contributions, the acceptance tests and
//! the workspace map.

use crate::output::html::page::{Source, number, para, section, table, text};
use crate::output::report::GROUPS;
use crate::propagation::summary::{AcceptanceReport, RunSummary};

/// µm per mm or µrad per rad, and the unit shown.
fn scale_of(unit: &str) -> (f64, &'static str) {
    if unit == "rad" { (1e6, "µrad") } else { (1e3, "µm") }
}

/// The parameter table: true value, error statistics, the 95 % intervals, the linearised u
/// and the §8 verdict.
#[must_use]
pub fn parameters(s: &RunSummary) -> String {
    let rows: Vec<Vec<String>> = s
        .parameters
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let (scale, unit) = scale_of(&r.unit);
            let p = |f: &str| format!("/parameters/{k}/monte_carlo/{f}");
            let m = &r.monte_carlo;
            vec![
                text(&r.name),
                text(unit),
                number(Source::Summary, &format!("/parameters/{k}/true_value"), r.true_value, 1.0, 6),
                number(Source::Summary, &p("mean"), m.mean, scale, 2),
                number(Source::Summary, &p("std"), m.std, scale, 2),
                number(Source::Summary, &p("symmetric_low"), m.symmetric_low, scale, 2),
                number(Source::Summary, &p("symmetric_high"), m.symmetric_high, scale, 2),
                number(Source::Summary, &p("shortest_low"), m.shortest_low, scale, 2),
                number(Source::Summary, &p("shortest_high"), m.shortest_high, scale, 2),
                r.linear_u.map_or(text("—"), |u| {
                    number(Source::Summary, &format!("/parameters/{k}/linear_u"), u, scale, 2)
                }),
                text(r.validation.map_or("—", |v| if v.validated { "validated" } else { "differs" })),
            ]
        })
        .collect();
    let body = para(&format!(
        "Errors of the recovered parameters (recovered − true) over {} trials: the mean, the standard uncertainty u, the probabilistically symmetric and the shortest 95 % coverage intervals (GUM S1 §7.7), the linearised propagation's u and its §8 validation. True values in mm (the axis direction cosines dimensionless); base joints in M, platform joints in S, nose and axis in PR.",
        s.trials
    )) + &table(
        "Parameter errors",
        &[
            "parameter",
            "unit",
            "true value",
            "mean",
            "u",
            "symmetric 95 % low",
            "high",
            "shortest 95 % low",
            "high",
            "u (linear)",
            "GUM S1 §8",
        ],
        &rows,
    );
    section("parameters", "4. The calibrated parameters and their uncertainty", &body)
}

/// The contribution table: each source's u of the acceptance figures chosen and its RMS u
/// over each parameter group.
#[must_use]
pub fn contributions(s: &RunSummary, plot: &str) -> String {
    let Some(c) = &s.contributions else { return String::new() };
    let mut head = vec!["source".to_string()];
    head.extend(GROUPS.iter().map(|(g, _)| format!("{g}, RMS u")));
    let rows: Vec<Vec<String>> = c
        .sources
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut row = vec![text(name)];
            for (g, range) in &GROUPS {
                let scale = if *g == "spindle axis" { 1e6 } else { 1e3 };
                let rms = crate::output::report::group_rms(&c.u[i], range);
                row.push(format!(
                    "<td class=\"n\" data-src=\"summary\" data-key=\"/contributions/u/{i}\" data-rms=\"{}-{}\" data-scale=\"{scale:e}\" data-digits=\"2\">{:.2}</td>",
                    range.start,
                    range.end,
                    rms * scale
                ));
            }
            row
        })
        .collect();
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    let body = para(&format!(
        "Each source alone ({} trials per source): the RMS of the standard uncertainties over each parameter group, µm (µrad for the spindle axis). The instrument is the laser tracker (and, in the acceptance tests, the test instruments); the machine is the two half-strut budgets.",
        c.trials
    )) + &table("Contributions", &head, &rows)
        + plot;
    section("contributions", "5. What the uncertainty comes from", &body)
}

/// One acceptance table: the figures whose names `pick` accepts, calibrated beside nominal.
fn figure_table(a: &AcceptanceReport, caption: &str, pick: impl Fn(&str) -> bool) -> String {
    let rows: Vec<Vec<String>> = a
        .names
        .iter()
        .enumerate()
        .filter(|(_, n)| pick(n))
        .map(|(k, name)| {
            let (scale, unit) = scale_of(crate::acceptance::figure_unit(name));
            let c = |f: &str| format!("/acceptance/calibrated/{k}/{f}");
            let n = |f: &str| format!("/acceptance/nominal/{k}/{f}");
            let (cal, nom) = (&a.calibrated[k], &a.nominal[k]);
            vec![
                text(name),
                text(unit),
                number(Source::Summary, &c("mean"), cal.mean, scale, 2),
                number(Source::Summary, &c("std"), cal.std, scale, 2),
                number(Source::Summary, &c("p95"), cal.p95, scale, 2),
                number(Source::Summary, &n("mean"), nom.mean, scale, 2),
                number(Source::Summary, &n("std"), nom.std, scale, 2),
                number(Source::Summary, &n("p95"), nom.p95, scale, 2),
            ]
        })
        .collect();
    table(caption, &["figure", "unit", "calibrated mean", "u", "p95", "nominal mean", "u", "p95"], &rows)
}

/// The headline figures for the summary: each circle's bidirectional G, each axis's
/// accuracy A and the centre pose's ISO 9283 accuracy, calibrated beside nominal.
#[must_use]
pub fn headline(s: &RunSummary) -> String {
    let Some(a) = &s.acceptance else { return String::new() };
    let pick =
        |n: &str| n.ends_with(".G_bidirectional") || (n.starts_with("axis_") && n.ends_with(".A")) || n == "pose_P1.AP";
    figure_table(a, "Headline acceptance figures (details in section 6)", pick)
}

/// The acceptance tests in ISO 230-4, ISO 230-2 and ISO 9283 terms, calibrated against
/// nominal, with their plots.
#[must_use]
pub fn acceptance(s: &RunSummary, config: &crate::config::MachineConfig, plots: &str) -> String {
    let Some(a) = &s.acceptance else { return String::new() };
    let t = &config.tests;
    let mut body = para(&format!(
        "Each figure over the calibrated trials ({} with every test run) beside the nominal (uncalibrated) model ({} trials). The model is quasi-static: no feed rate, servo lag, friction or backlash is simulated, so the two directions of a test differ by the random strut errors only.",
        a.calibrated.iter().map(|c| c.trials).max().unwrap_or(0),
        a.nominal_trials + a.nominal_failures
    ));
    for (test, n) in a.not_run.iter().chain(&a.nominal_not_run) {
        body += &para(&format!("{test} could not run in {n} trials (a command outside the stroke)."));
    }
    let circles: Vec<String> = t
        .ball_bar
        .iter()
        .map(|b| {
            format!(
                "{} plane about ({}, {}, {}) mm",
                crate::acceptance::plane_name(b.plane),
                b.centre_mm[0],
                b.centre_mm[1],
                b.centre_mm[2]
            )
        })
        .collect();
    body += &para(&format!(
        "Circular tests (ISO 230-4): radius {} mm, {} readings per direction, clockwise and counter-clockwise; {}. G is the circular deviation per direction and bidirectional; the centre offset is the least-squares centre's distance from the pivot.",
        t.ball_bar_radius_mm,
        t.ball_bar_points,
        circles.join("; ")
    ));
    body += &figure_table(a, "Circular tests (ISO 230-4)", |n| n.starts_with("circle_"));
    body += &para(&format!(
        "Linear positioning (ISO 230-2): X and Y over ± {} mm, Z over ± {} mm through the home position, {} targets, {} bidirectional runs; A accuracy, R repeatability, B reversal, E systematic positioning error, M mean positioning error.",
        t.linear_half_travel_mm, t.linear_half_travel_z_mm, t.linear_targets, t.linear_runs
    ));
    body +=
        &figure_table(a, "Linear positioning (ISO 230-2)", |n| n.starts_with("axis_") && !n.contains("mean_error_"));
    if let Some(p) = &t.pose_test {
        body += &para(&format!(
            "Pose accuracy and repeatability (ISO 9283): five poses in a cube of edge {} mm centred at ({}, {}, {}) mm, {} approaches each; AP, RP position accuracy and repeatability, AP_a/b/c and RP_a/b/c orientation accuracy and repeatability about M's x, y, z.",
            p.cube_side_mm, p.cube_centre_mm[0], p.cube_centre_mm[1], p.cube_centre_mm[2], p.cycles
        ));
        body += &figure_table(a, "Pose accuracy and repeatability (ISO 9283)", |n| n.starts_with("pose_"));
    }
    body += plots;
    section("acceptance", "6. The acceptance tests", &body)
}

/// The workspace map: per model, the largest and RMS p95 and where, with the heat maps.
#[must_use]
pub fn map(s: &RunSummary, plots: &str) -> String {
    let Some(m) = &s.map else { return String::new() };
    let rows: Vec<Vec<String>> = [("calibrated", &m.calibrated), ("nominal", &m.nominal)]
        .into_iter()
        .map(|(label, model)| {
            let worst = |w: &Option<crate::propagation::map::Worst>, key: &str, scale: f64| -> Vec<String> {
                w.as_ref().map_or_else(
                    || vec![text("—"), text("—")],
                    |w| {
                        let [x, y, z] = w.pose.position_mm;
                        let [a, b, c] = w.pose.orientation_deg;
                        vec![
                            number(Source::Summary, &format!("/map/{label}/{key}/value"), w.value, scale, 1),
                            text(&format!("({x}, {y}, {z}) mm, A {a}° B {b}° C {c}°")),
                        ]
                    },
                )
            };
            let mut row = vec![text(label)];
            row.extend(worst(&model.worst_p95_mm, "worst_p95_mm", 1e3));
            row.push(number(Source::Summary, &format!("/map/{label}/rms_p95_mm"), model.rms_p95_mm, 1e3, 1));
            row.extend(worst(&model.worst_p95_rad, "worst_p95_rad", 1e6));
            row.push(number(Source::Summary, &format!("/map/{label}/rms_p95_rad"), model.rms_p95_rad, 1e6, 1));
            row
        })
        .collect();
    let body = para(&format!(
        "The tool's position and orientation error over {} grid poses of the workspace ({} left out), from the first {} trials: the p95 of the error's norm at each pose, its largest value and where, and its RMS over the grid. The numerical standard uncertainty of a p95 (GUM S1 §7.9.4, {} blocks) is at most {:.1} µm.",
        m.calibrated.poses.len(),
        m.excluded.len(),
        m.trials,
        m.blocks,
        m.calibrated.largest_p95_numerical_u_mm.max(m.nominal.largest_p95_numerical_u_mm) * 1e3
    )) + &table(
        "Workspace map: p95 of the tool's error",
        &["model", "largest position p95, µm", "at", "RMS, µm", "largest orientation p95, µrad", "at", "RMS, µrad"],
        &rows,
    ) + plots;
    section("map", "7. Accuracy over the workspace", &body)
}
