//! The run summary as the terminal tables `hexcal simulate` prints.

use std::fmt::Write as _;

use hexcal_core::hexapod::layout::{GROUPS, ParameterGroup};

use crate::machine::params;
use crate::propagation::summary::{AcceptanceReport, Contributions, RunSummary};

/// The parameter table, errors in µm (µrad for the axis), rounded as GUM 7.2.6 asks: u(MC)
/// to two significant digits and every value of the row to its decimal place; the §8
/// quantities to one decimal beyond δ's digit. The files keep full precision.
#[must_use]
pub fn render_parameters(summary: &RunSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Parameter errors (recovered − true) over {} trials, {} failed: mean, standard uncertainty u(MC), the probabilistically symmetric and the shortest 95 % coverage intervals (GUM S1 §7.7), the largest error, and the linearised u(lin) with its §8 validation",
        summary.trials,
        summary.failures.len()
    );
    let _ = writeln!(
        out,
        "{:<13} {:>5} {:>7} {:>6} {:>17} {:>17} {:>7} {:>6} {:>6} {:>6} {:>6}  §8",
        "parameter",
        "unit",
        "mean",
        "u(MC)",
        "symmetric 95 %",
        "shortest 95 %",
        "max|e|",
        "u(lin)",
        "δ",
        "d_low",
        "d_high"
    );
    for (k, r) in summary.parameters.iter().enumerate() {
        let _ = writeln!(out, "{}", parameter_line(k, r));
    }
    let _ = writeln!(out, "GUM S1 §8: {}", validation_counts(summary));
    out
}

/// One row of [`render_parameters`].
fn parameter_line(k: usize, r: &crate::propagation::summary::ParameterRow) -> String {
    use crate::output::rounding::{U_DIGITS, decimals, fixed, interval, stated};
    let m = &r.monte_carlo;
    let q = params::quantity(k);
    let (mean, unit) = (m.mean * q.display_scale(), q.display_symbol());
    let f = |v: f64| v * q.display_scale();
    let s = stated(mean, f(m.std), 2);
    let d = s.decimals;
    let lin = r.linear_u.map_or("-".into(), |u| {
        let u = f(u);
        fixed(u, decimals(u, U_DIGITS).unwrap_or(2))
    });
    let (delta, d_low, d_high) = r.validation.map_or(("-".into(), "-".into(), "-".into()), |v| {
        let k = decimals(f(v.tolerance), 1).map_or(2, |k| k + 1);
        (fixed(f(v.tolerance), k), fixed(f(v.d_low), k), fixed(f(v.d_high), k))
    });
    format!(
        "{:<13} {:>5} {:>7} {:>6} {:>17} {:>17} {:>7} {:>6} {:>6} {:>6} {:>6}  {}",
        r.name,
        unit,
        s.value,
        s.u,
        interval(f(m.symmetric_low), f(m.symmetric_high), d),
        interval(f(m.shortest_low), f(m.shortest_high), d),
        fixed(f(m.max_abs), d),
        lin,
        delta,
        d_low,
        d_high,
        r.validation.map_or("-", |v| v.verdict.text())
    )
}

/// The §8 validation in one line: how many parameters were validated, differ or could not be
/// assessed, and the rule behind δ.
#[must_use]
pub fn validation_counts(summary: &RunSummary) -> String {
    use crate::propagation::validation::{TOLERANCE_RATIO, Verdict};
    let checks: Vec<_> = summary.parameters.iter().filter_map(|p| p.validation).collect();
    let Some(first) = checks.first() else { return "not run (no linearised propagation)".into() };
    let count = |v: Verdict| checks.iter().filter(|c| c.verdict == v).count();
    format!(
        "{} validated, {} differ, {} not assessed of {} parameters; δ from {} significant digits of the linearised u, \
         assessed only where the Monte Carlo's numerical tolerance of the interval ends is within δ/{TOLERANCE_RATIO}",
        count(Verdict::Validated),
        count(Verdict::Differs),
        count(Verdict::NotAssessed),
        checks.len(),
        first.digits
    )
}

/// RMS of the standard uncertainties `u` (one per parameter) over the parameter group `g`.
#[must_use]
pub fn group_rms(u: &[f64], g: &ParameterGroup) -> f64 {
    let group = u.get(g.range()).unwrap_or(&[]);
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
    for g in &GROUPS {
        let _ = write!(out, " {:>17}", g.title);
    }
    let _ = writeln!(out);
    // Shares are relative to the sum over the single-component sources (all but the first two).
    let totals: Vec<f64> = GROUPS.iter().map(|g| c.u.iter().skip(2).map(|u| group_rms(u, g).powi(2)).sum()).collect();
    for (name, u) in c.sources.iter().zip(&c.u) {
        let _ = write!(out, "{name:<42}");
        for (g, total) in GROUPS.iter().zip(&totals) {
            let v = group_rms(u, g);
            let scale = g.quantity().display_scale();
            let share = if *total > 0.0 { 100.0 * v * v / total } else { 0.0 };
            let _ = write!(out, " {:>8.2} ({:>5.1}%)", v * scale, share);
        }
        let _ = writeln!(out);
    }
    out
}

/// The acceptance figures (without the per-target errors): the predicted distribution of each
/// figure across simulated calibrations — its mean, standard deviation and p95 (for a signed
/// figure the symmetric 95 % interval instead) — beside the nominal model's, in µm (µrad for
/// `_rad`), each rounded to two significant digits of its standard deviation, and the
/// instrument's and the machine's shares of that spread.
#[must_use]
pub fn render_acceptance(a: &AcceptanceReport, contributions: Option<&Contributions>) -> String {
    let mut out = String::new();
    // Each test's figures are over the trials in which it ran: the header counts the trials,
    // a test that could not run in some is reported on its own line.
    let calibrated = a.calibrated.iter().map(|s| s.trials).max().unwrap_or(0);
    let nominal = a.nominal_trials + a.nominal_failures;
    let _ = writeln!(
        out,
        "Acceptance tests (ISO 230-4 circular, ISO 230-2 linear, ISO 9283 pose), µm (µrad for _rad): the predicted distribution of each figure across calibrations ({calibrated} calibrated trials, {nominal} with the nominal model). sd is the figure's spread between calibrations, not the uncertainty of a measurement of it; a signed figure shows its symmetric 95 % interval in place of p95. instr % and mach %: shares of the spread's variance in the instrument-only and machine-only runs"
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
    for note in [a.conditions.circle_note(), a.conditions.pose_note()] {
        if !note.is_empty() {
            let _ = writeln!(out, "  {note}");
        }
    }
    let _ = writeln!(
        out,
        "{:<32} {:>8} {:>7} {:>18}   {:>8} {:>7} {:>18}   {:>7} {:>7}",
        "figure", "cal mean", "cal sd", "cal p95 / 95 %", "nom mean", "nom sd", "nom p95 / 95 %", "instr %", "mach %"
    );
    for (k, name) in a.names.iter().enumerate() {
        if name.contains("mean_error_") {
            continue;
        }
        let (Some(c), Some(n)) = (a.calibrated.get(k), a.nominal.get(k)) else { continue };
        let (si, sm) = shares(contributions, k)
            .map_or(("-".to_string(), "-".to_string()), |(i, m)| (format!("{i:.0}"), format!("{m:.0}")));
        let scale = crate::acceptance::figure_quantity(name).display_scale();
        let signed = crate::acceptance::figure_is_signed(name);
        let (cm, cs, cp) = distribution(c, scale, signed);
        let (nm, ns, np) = distribution(n, scale, signed);
        let _ = writeln!(out, "{name:<32} {cm:>8} {cs:>7} {cp:>18}   {nm:>8} {ns:>7} {np:>18}   {si:>7} {sm:>7}");
    }
    out
}

/// The instrument-only and machine-only runs' shares (%) of figure `k`'s variance.
fn shares(contributions: Option<&Contributions>, k: usize) -> Option<(f64, f64)> {
    let c = contributions?;
    let inst = c.figures_u.first()?.get(k)?.powi(2);
    let mach = c.figures_u.get(1)?.get(k)?.powi(2);
    let total = inst + mach;
    (total > 0.0).then(|| (100.0 * inst / total, 100.0 * mach / total))
}

/// Mean, standard deviation and p95 (or, `signed`, the symmetric 95 % interval) of a figure's
/// distribution, scaled by `scale` and rounded to two significant digits of the deviation.
fn distribution(s: &crate::propagation::stats::Summary, scale: f64, signed: bool) -> (String, String, String) {
    use crate::output::rounding::{fixed, interval, stated};
    let st = stated(s.mean * scale, s.std * scale, 2);
    let tail = if signed {
        interval(s.symmetric_low * scale, s.symmetric_high * scale, st.decimals)
    } else {
        fixed(s.p95 * scale, st.decimals)
    };
    (st.value, st.u, tail)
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
        "  numerical standard uncertainty of a p95 (GUM S1 §7.9.4, {} blocks): {}",
        m.blocks,
        m.largest_p95_numerical_u_mm().map_or(
            crate::propagation::map::NUMERICAL_NOT_AVAILABLE.to_string(),
            |u| format!("at most {:.1} µm", u * 1e3)
        )
    );
    out
}
