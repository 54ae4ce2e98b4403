//! The one-screen summary a run's terminal output leads with: what was run, the headline
//! figures and every flag. The full tables follow it; the files keep everything.

use std::fmt::Write as _;

use hexcal_core::hexapod::layout::GROUPS;

use crate::output::report::group_rms;
use crate::output::rounding::stated;
use crate::propagation::limits::MIN_INTERVAL_TRIALS;
use crate::propagation::summary::RunSummary;
use crate::propagation::validation::Verdict;

/// The figures the summary leads with: every circular test's bidirectional G, every axis's
/// A, every pose's AP.
fn headline_figure(name: &str) -> bool {
    name.ends_with(".G_bidirectional") || name.ends_with(".A") || name.ends_with(".AP")
}

/// The summary: the run, the parameter groups' u, the headline acceptance figures and the
/// flags.
#[must_use]
pub fn render_headline(summary: &RunSummary) -> String {
    let mut out = String::from("Summary\n");
    let _ = writeln!(
        out,
        "  ran: {}, {} Monte Carlo trials (seed {}){}",
        summary.machine,
        summary.trials,
        summary.seed,
        summary.adaptive.as_ref().map_or(String::new(), |a| format!(", adaptive: {} blocks", a.blocks))
    );
    let u: Vec<f64> = summary.parameters.iter().map(|p| p.monte_carlo.std).collect();
    let groups: Vec<String> = GROUPS
        .iter()
        .map(|g| {
            let q = g.quantity();
            let rms = stated(0.0, group_rms(&u, g) * q.display_scale(), 1).u;
            format!("{} {rms} {}", g.title, q.display_symbol())
        })
        .collect();
    let _ = writeln!(out, "  RMS standard uncertainty of the calibrated parameters: {}", groups.join(", "));
    if let Some(a) = &summary.acceptance {
        let _ = writeln!(out, "  acceptance figures, p95 across calibrations (calibrated model / nominal model):");
        for (k, name) in a.names.iter().enumerate().filter(|(_, n)| headline_figure(n)) {
            let (Some(c), Some(n)) = (a.calibrated.get(k), a.nominal.get(k)) else { continue };
            let q = crate::acceptance::figure_quantity(name);
            let (scale, unit) = (q.display_scale(), q.display_symbol());
            let c = stated(c.p95 * scale, c.std * scale, 1);
            let n = stated(n.p95 * scale, n.std * scale, 1);
            let _ = writeln!(out, "    {name:<28} {:>7} {unit} / {:>7} {unit}", c.value, n.value);
        }
    }
    for flag in flags(summary) {
        let _ = writeln!(out, "  flag: {flag}");
    }
    out += "  (the full tables follow; the output files keep every figure at full precision)\n";
    out
}

/// Everything a reader must not miss: too few trials, failed trials, the §8 validation's
/// outcome, tests that could not run.
#[must_use]
pub fn flags(summary: &RunSummary) -> Vec<String> {
    let mut flags = Vec::new();
    if (summary.trials as u64) < MIN_INTERVAL_TRIALS {
        flags.push(format!(
            "{} trials: the 95 % interval ends need at least {MIN_INTERVAL_TRIALS} (GUM S1 §7.2.2); they are indicative only",
            summary.trials
        ));
    }
    if !summary.failures.is_empty() {
        flags.push(format!("{} trials failed (failures.json gives each cause)", summary.failures.len()));
    }
    let checks: Vec<_> = summary.parameters.iter().filter_map(|p| p.validation).collect();
    let differ = checks.iter().filter(|v| v.verdict == Verdict::Differs).count();
    let open = checks.iter().filter(|v| v.verdict == Verdict::NotAssessed).count();
    if differ > 0 {
        flags.push(format!(
            "the linearised propagation differs from the Monte Carlo for {differ} parameters (GUM S1 §8): quote the Monte Carlo's intervals"
        ));
    }
    if open > 0 {
        flags.push(format!(
            "the §8 validation could not be assessed for {open} parameters at this number of trials (simulate --adaptive --validate)"
        ));
    }
    if let Some(a) = &summary.acceptance {
        for (test, n) in a.not_run.iter().chain(&a.nominal_not_run) {
            flags.push(format!("{test} could not run in {n} trials"));
        }
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_headline_figures_are_g_a_and_ap() {
        assert!(headline_figure("circle_XY.G_bidirectional"));
        assert!(headline_figure("axis_Z.A"));
        assert!(headline_figure("pose_P3.AP"));
        assert!(!headline_figure("pose_P3.AP_a_rad"));
        assert!(!headline_figure("circle_XY.G_cw"));
    }
}
