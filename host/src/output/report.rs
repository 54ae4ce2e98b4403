//! The run summary as the terminal tables `hexcal simulate` prints.

use std::fmt::Write as _;

use crate::propagation::summary::{AcceptanceReport, Contributions, RunSummary};

fn scaled(v: f64, unit: &str) -> (f64, &'static str) {
    if unit == "rad" { (v * 1e6, "µrad") } else { (v * 1e3, "µm") }
}

/// The parameter table, errors in µm (µrad for the axis).
#[must_use]
pub fn render_parameters(summary: &RunSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Parameter errors (recovered − true) over {} trials, {} failed; 95 % coverage intervals (GUM S1 §7.7)",
        summary.trials,
        summary.failures.len()
    );
    let _ = writeln!(
        out,
        "{:<13} {:>5} {:>8} {:>8} {:>19} {:>19} {:>8} {:>8} {:>6}",
        "parameter", "unit", "mean", "u(MC)", "symmetric 95 %", "shortest 95 %", "max|e|", "u(lin)", "§8"
    );
    for r in &summary.parameters {
        let m = &r.monte_carlo;
        let (mean, unit) = scaled(m.mean, &r.unit);
        let f = |v: f64| scaled(v, &r.unit).0;
        let lin = r.linear_u.map_or("-".into(), |u| format!("{:.2}", f(u)));
        let verdict = r.validation.map_or("-", |v| if v.validated { "ok" } else { "differ" });
        let _ = writeln!(
            out,
            "{:<13} {:>5} {:>8.2} {:>8.2} [{:>7.2}, {:>7.2}] [{:>7.2}, {:>7.2}] {:>8.2} {:>8} {:>6}",
            r.name,
            unit,
            mean,
            f(m.std),
            f(m.symmetric_low),
            f(m.symmetric_high),
            f(m.shortest_low),
            f(m.shortest_high),
            f(m.max_abs),
            lin,
            verdict
        );
    }
    out
}

/// Groups of parameters for the contribution table: name and index range.
pub const GROUPS: [(&str, std::ops::Range<usize>); 5] = [
    ("base joints", 0..18),
    ("platform joints", 18..36),
    ("initial lengths", 36..42),
    ("spindle nose", 42..45),
    ("spindle axis", 45..47),
];

/// RMS of the standard uncertainties `u` over the parameter group `range`.
#[must_use]
pub fn group_rms(u: &[f64], range: &std::ops::Range<usize>) -> f64 {
    let group = u.get(range.clone()).unwrap_or(&[]);
    (group.iter().map(|x| x * x).sum::<f64>() / group.len().max(1) as f64).sqrt()
}

/// The contribution table: per source, the RMS standard uncertainty over each parameter group,
/// and its share of the variance summed over the sources.
#[must_use]
pub fn render_contributions(c: &Contributions) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Contributions ({} trials per source): RMS u over each group, µm (µrad for the axis), and share of variance",
        c.trials
    );
    let _ = write!(out, "{:<42}", "source");
    for (g, _) in &GROUPS {
        let _ = write!(out, " {g:>17}");
    }
    let _ = writeln!(out);
    // Shares are relative to the sum over the single-component sources (all but the first two).
    let totals: Vec<f64> =
        GROUPS.iter().map(|(_, r)| c.u.iter().skip(2).map(|u| group_rms(u, r).powi(2)).sum()).collect();
    for (name, u) in c.sources.iter().zip(&c.u) {
        let _ = write!(out, "{name:<42}");
        for ((_, r), total) in GROUPS.iter().zip(&totals) {
            let v = group_rms(u, r);
            let scale = if r.start >= 45 { 1e6 } else { 1e3 };
            let share = if *total > 0.0 { 100.0 * v * v / total } else { 0.0 };
            let _ = write!(out, " {:>8.2} ({:>5.1}%)", v * scale, share);
        }
        let _ = writeln!(out);
    }
    out
}

/// The acceptance figures (without the per-target errors): calibrated mean, u and 95th
/// percentile beside the nominal model's, in µm, and the instrument's and machine's shares.
#[must_use]
pub fn render_acceptance(a: &AcceptanceReport, contributions: Option<&Contributions>) -> String {
    let mut out = String::new();
    // Each test's figures are over the trials in which it ran: the header counts the trials,
    // a test that could not run in some is reported on its own line.
    let calibrated = a.calibrated.iter().map(|s| s.trials).max().unwrap_or(0);
    let nominal = a.nominal_trials + a.nominal_failures;
    let _ = writeln!(
        out,
        "Acceptance tests (ISO 230-4 circular, ISO 230-2 linear, ISO 9283 pose), µm (µrad for _rad): {calibrated} calibrated trials, {nominal} with the nominal model"
    );
    for (label, not_run, total) in [("calibrated", &a.not_run, calibrated), ("nominal", &a.nominal_not_run, nominal)] {
        for (test, n) in not_run {
            let rest = if *n >= total {
                "it has no figures".to_string()
            } else {
                format!("its figures are over the other {}", total - n)
            };
            let _ = writeln!(
                out,
                "  {test} could not run in {n} of the {label} trials (a command outside the stroke); {rest}"
            );
        }
    }
    let _ = writeln!(
        out,
        "{:<32} {:>9} {:>9} {:>9}   {:>9} {:>9} {:>9}   {:>8} {:>8}",
        "figure", "cal mean", "cal u", "cal p95", "nom mean", "nom u", "nom p95", "instr %", "mach %"
    );
    for (k, name) in a.names.iter().enumerate() {
        if name.contains("mean_error_") {
            continue;
        }
        let (Some(c), Some(n)) = (a.calibrated.get(k), a.nominal.get(k)) else { continue };
        let shares = contributions.and_then(|c| {
            let inst = c.figures_u.first()?.get(k)?.powi(2);
            let mach = c.figures_u.get(1)?.get(k)?.powi(2);
            let total = inst + mach;
            (total > 0.0).then(|| (100.0 * inst / total, 100.0 * mach / total))
        });
        let (si, sm) =
            shares.map_or(("-".to_string(), "-".to_string()), |(i, m)| (format!("{i:.0}"), format!("{m:.0}")));
        let k = if crate::acceptance::figure_unit(name) == "rad" { 1e6 } else { 1e3 };
        let _ = writeln!(
            out,
            "{:<32} {:>9.2} {:>9.2} {:>9.2}   {:>9.2} {:>9.2} {:>9.2}   {:>8} {:>8}",
            name,
            c.mean * k,
            c.std * k,
            c.p95 * k,
            n.mean * k,
            n.std * k,
            n.p95 * k,
            si,
            sm
        );
    }
    out
}

/// The spread of the fit residuals over the trials, µm.
#[must_use]
pub fn render_residuals(summary: &RunSummary) -> String {
    let mut out = String::from("Fit residuals over the trials, µm (mean, standard deviation, 95th percentile)\n");
    for (name, s) in &summary.fit_residuals {
        let _ = writeln!(out, "  {name:<40} {:>8.2} {:>8.2} {:>8.2}", s.mean * 1e3, s.std * 1e3, s.p95 * 1e3);
    }
    out
}

/// "(x, y, z) mm, A B C °" of a grid pose.
fn pose_text(p: &crate::acceptance::map::GridPose) -> String {
    let [x, y, z] = p.position_mm;
    let [a, b, c] = p.orientation_deg;
    format!("({x}, {y}, {z}) mm, A {a}° B {b}° C {c}°")
}

/// The workspace map's figures: per model, the largest and RMS p95 of the tool's position
/// error (µm) and orientation error (µrad), and where the largest sits.
#[must_use]
pub fn render_map(m: &crate::propagation::map::MapReport) -> String {
    let mut out = String::new();
    let poses = m.calibrated.poses.len();
    let _ = writeln!(
        out,
        "Workspace map: {poses} grid poses ({} left out), {} trials ({} calibrations failed); p95 of the tool's error",
        m.excluded.len(),
        m.trials,
        m.failed_calibrations
    );
    for e in &m.excluded {
        let _ = writeln!(out, "  left out {}: {}", pose_text(&e.pose), e.reason);
    }
    for (label, model) in [("calibrated", &m.calibrated), ("nominal", &m.nominal)] {
        let worst = |w: &Option<crate::propagation::map::Worst>, k: f64, unit: &str| {
            w.as_ref().map_or("-".into(), |w| format!("{:.1} {unit} at {}", w.value * k, pose_text(&w.pose)))
        };
        let _ = writeln!(
            out,
            "  {label:<10} position: largest {}, RMS {:.1} µm\n             orientation: largest {}, RMS {:.1} µrad",
            worst(&model.worst_p95_mm, 1e3, "µm"),
            model.rms_p95_mm * 1e3,
            worst(&model.worst_p95_rad, 1e6, "µrad"),
            model.rms_p95_rad * 1e6
        );
        for (pose, n) in &model.not_run {
            let _ = writeln!(out, "    pose {pose} could not be commanded in {n} trials (outside the stroke)");
        }
    }
    let _ = writeln!(
        out,
        "  numerical standard uncertainty of a p95 (GUM S1 §7.9.4, {} blocks): at most {:.1} µm",
        m.blocks,
        m.calibrated.largest_p95_numerical_u_mm.max(m.nominal.largest_p95_numerical_u_mm) * 1e3
    );
    out
}
