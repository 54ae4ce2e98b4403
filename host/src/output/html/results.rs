//! The report's result sections: the parameters, the contributions, the acceptance tests and
//! the workspace map.

use hexcal_core::hexapod::layout::{GROUPS, Quantity};

use crate::output::html::page::{Source, number, para, rounded, section, table, text};
use crate::output::rounding::{U_DIGITS, decimals};
use crate::propagation::summary::{AcceptanceReport, RunSummary};

/// µm per mm or µrad per rad, and the unit shown.
fn scale_of(q: Quantity) -> (f64, &'static str) {
    (q.display_scale(), q.display_symbol())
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
            let (scale, unit) = scale_of(crate::machine::params::quantity(k));
            let p = |f: &str| format!("/parameters/{k}/monte_carlo/{f}");
            let m = &r.monte_carlo;
            // Two significant digits of u, and every value of the row to its decimal place.
            let d = decimals(m.std * scale, U_DIGITS).unwrap_or(2);
            vec![
                text(&r.name),
                text(unit),
                number(Source::Summary, &format!("/parameters/{k}/true_value"), r.true_value, 1.0, 6),
                rounded(Source::Summary, &p("mean"), m.mean, scale, d),
                rounded(Source::Summary, &p("std"), m.std, scale, d),
                rounded(Source::Summary, &p("symmetric_low"), m.symmetric_low, scale, d),
                rounded(Source::Summary, &p("symmetric_high"), m.symmetric_high, scale, d),
                rounded(Source::Summary, &p("shortest_low"), m.shortest_low, scale, d),
                rounded(Source::Summary, &p("shortest_high"), m.shortest_high, scale, d),
                r.linear_u.map_or(text("—"), |u| {
                    let d = decimals(u * scale, U_DIGITS).unwrap_or(2);
                    rounded(Source::Summary, &format!("/parameters/{k}/linear_u"), u, scale, d)
                }),
                r.validation.map_or(text("—"), |v| {
                    number(Source::Summary, &format!("/parameters/{k}/validation/tolerance"), v.tolerance, scale, 2)
                }),
                r.validation.map_or(text("—"), |v| {
                    let worst = if v.d_low >= v.d_high { "d_low" } else { "d_high" };
                    number(
                        Source::Summary,
                        &format!("/parameters/{k}/validation/{worst}"),
                        v.d_low.max(v.d_high),
                        scale,
                        2,
                    )
                }),
                text(r.validation.map_or("—", |v| v.verdict.text())),
            ]
        })
        .collect();
    let body = para(&format!(
        "Errors of the recovered parameters (recovered − true) over {} trials: the mean, the standard uncertainty u, the probabilistically symmetric and the shortest 95 % coverage intervals (GUM S1 §7.7), the linearised propagation's u and its §8 validation: δ from the stated significant digits of that u, the larger of the differences between the two methods' interval ends, and the verdict, which is \"not assessed\" when the Monte Carlo's own numerical tolerance of the interval ends exceeds δ/5 (GUM S1 §8.2). True values in mm (the axis direction cosines dimensionless); base joints in M, platform joints in S, nose and axis in PR.",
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
            "δ",
            "max(d_low, d_high)",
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
    head.extend(GROUPS.iter().map(|g| format!("{}, RMS u", g.title)));
    let rows: Vec<Vec<String>> = c
        .sources
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut row = vec![text(name)];
            for g in &GROUPS {
                let scale = g.quantity().display_scale();
                let rms = crate::output::report::group_rms(&c.u[i], g);
                row.push(format!(
                    "<td class=\"n\" data-src=\"summary\" data-key=\"/contributions/u/{i}\" data-rms=\"{}-{}\" data-scale=\"{scale:e}\" data-digits=\"2\">{:.2}</td>",
                    g.start,
                    g.end,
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

/// What the ISO test standards' figures mean on a parallel-kinematic machine.
pub const SCOPE_NOTE: &str = "Scope for a parallel-kinematic machine: ISO 230-2 and ISO 230-4 are written for machines whose axes move one at a time, each axis's slide carrying its own errors. On a hexapod every X, Y or Z move (and every circle) moves all six struts at once, so a linear or circular figure here measures the combined errors of the struts and joints along that path, not of one axis; the figures are computed as the standards define them, and are comparable between hexapods measured the same way, not with a serial machine's axis figures.";

/// One acceptance table: the figures whose names `pick` accepts, calibrated beside nominal.
fn figure_table(a: &AcceptanceReport, caption: &str, pick: impl Fn(&str) -> bool) -> String {
    let rows: Vec<Vec<String>> = a
        .names
        .iter()
        .enumerate()
        .filter(|(_, n)| pick(n))
        .map(|(k, name)| {
            let (scale, unit) = scale_of(crate::acceptance::figure_quantity(name));
            let c = |f: &str| format!("/acceptance/calibrated/{k}/{f}");
            let n = |f: &str| format!("/acceptance/nominal/{k}/{f}");
            let (cal, nom) = (&a.calibrated[k], &a.nominal[k]);
            let signed = crate::acceptance::figure_is_signed(name);
            let mut row = vec![text(name), text(unit)];
            row.extend(distribution_cells(cal, &c, scale, signed));
            row.extend(distribution_cells(nom, &n, scale, signed));
            row
        })
        .collect();
    table(
        caption,
        &[
            "figure",
            "unit",
            "calibrated: mean",
            "sd",
            "p95 (signed: 95 % interval)",
            "nominal: mean",
            "sd",
            "p95 (signed: 95 % interval)",
        ],
        &rows,
    )
}

/// Mean, standard deviation and p95 (a signed figure: its symmetric 95 % interval) of a
/// figure's predicted distribution across calibrations, rounded to two significant digits of
/// the deviation; `at` gives each quantity's JSON pointer.
fn distribution_cells(
    s: &crate::propagation::stats::Summary,
    at: &dyn Fn(&str) -> String,
    scale: f64,
    signed: bool,
) -> [String; 3] {
    let d = decimals(s.std * scale, U_DIGITS).unwrap_or(2);
    let tail = if signed {
        let low = rounded(Source::Summary, &at("symmetric_low"), s.symmetric_low, scale, d);
        let high = rounded(Source::Summary, &at("symmetric_high"), s.symmetric_high, scale, d);
        // One cell holding two marked numbers would not read back: the interval as a nested row.
        format!("<td><table class=\"interval\"><tr>{low}{high}</tr></table></td>")
    } else {
        rounded(Source::Summary, &at("p95"), s.p95, scale, d)
    };
    [
        rounded(Source::Summary, &at("mean"), s.mean, scale, d),
        rounded(Source::Summary, &at("std"), s.std, scale, d),
        tail,
    ]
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
        "The predicted distribution of each figure across calibrations ({} calibrated trials) beside the nominal (uncalibrated) model's ({} trials): its mean, its standard deviation sd — the spread of the figure from one calibration to another, not the uncertainty of a measurement of the figure — and its 95th percentile (for a figure that takes either sign, its probabilistically symmetric 95 % interval instead), each rounded to two significant digits of sd. The model is quasi-static: no feed rate, servo lag, friction or backlash is simulated, so the two directions of a test differ by the random strut errors only.",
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
        "Circular tests (ISO 230-4): radius {} mm, {} readings per direction, clockwise and counter-clockwise; {}. G is the circular deviation per direction and bidirectional; the centre offset is the least-squares centre's distance from the pivot; F_max and F_min are the radial deviations, the largest and smallest reading minus the nominal radius over both directions.",
        t.ball_bar_radius_mm,
        t.ball_bar_points,
        circles.join("; ")
    ));
    body += &para(&a.conditions.circle_note());
    body += &figure_table(a, "Circular tests (ISO 230-4)", |n| n.starts_with("circle_"));
    body += &para(&format!(
        "Linear positioning (ISO 230-2): X and Y over ± {} mm, Z over ± {} mm through the home position, {} targets {}, {} bidirectional runs; A accuracy, R repeatability, B reversal, E systematic positioning error, M mean positioning error (bidirectional); A_up/A_down, R_up/R_down, E_up/E_down the same per direction of approach; B_mean the mean reversal value.",
        t.linear_half_travel_mm,
        t.linear_half_travel_z_mm,
        t.linear_targets,
        if t.linear_target_spacing.is_equal() { "equally spaced" } else { "at ISO 230-2's unequal intervals" },
        t.linear_runs
    ));
    body += &para(SCOPE_NOTE);
    body +=
        &figure_table(a, "Linear positioning (ISO 230-2)", |n| n.starts_with("axis_") && !n.contains("mean_error_"));
    if let Some(p) = &t.pose_test {
        body += &para(&format!(
            "Pose accuracy and repeatability (ISO 9283): five poses in a cube of edge {} mm centred at ({}, {}, {}) mm, {} approaches each; AP, RP position accuracy and repeatability, AP_a/b/c and RP_a/b/c orientation accuracy and repeatability about M's x, y, z.",
            p.cube_side_mm, p.cube_centre_mm[0], p.cube_centre_mm[1], p.cube_centre_mm[2], p.cycles
        ));
        body += &para(&a.conditions.pose_note());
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
        "The tool's position and orientation error over {} grid poses of the workspace ({} left out), from the first {} trials: the p95 of the error's norm at each pose, its largest value and where, and its RMS over the grid. The numerical standard uncertainty of a p95 (GUM S1 §7.9.4, {} blocks) is {}.",
        m.calibrated.poses.len(),
        m.excluded.len(),
        m.trials,
        m.blocks,
        m.largest_p95_numerical_u_mm().map_or(
            crate::propagation::map::NUMERICAL_NOT_AVAILABLE.to_string(),
            |u| format!("at most {:.1} µm", u * 1e3)
        )
    )) + &table(
        "Workspace map: p95 of the tool's error",
        &["model", "largest position p95, µm", "at", "RMS, µm", "largest orientation p95, µrad", "at", "RMS, µrad"],
        &rows,
    ) + plots;
    section("map", "7. Accuracy over the workspace", &body)
}
