//! The one-screen summary a run's terminal output leads with: what was run ([`render_ran`],
//! printed as the run starts), the headline figures ([`render_figures`]) and every flag
//! ([`flags`], [`render_flags`]), printed when it ends. The full tables follow it; the files
//! keep everything.

use std::fmt::Write as _;
use std::path::Path;

use hexcal_core::hexapod::layout::GROUPS;

use crate::config::MachineConfig;
use crate::output::report::group_rms;
use crate::output::rounding::stated;
use crate::program::Method;
use crate::propagation::limits::MIN_INTERVAL_TRIALS;
use crate::propagation::summary::RunSummary;
use crate::propagation::validation::Verdict;

/// The line that ends the summary.
pub const SUMMARY_END: &str = "  (the full tables follow; the output files keep every figure at full precision)";

/// What a run is, as the summary's first lines state it (all known before it starts).
#[derive(Clone, Debug)]
pub struct Ran<'a> {
    /// The command and what it reads, e.g. `simulate` or `calibrate docs/samples/measured.csv`.
    pub command: String,
    /// The machine (its name, plan and error model).
    pub config: &'a MachineConfig,
    /// The machine file, `None` for the built-in default machine.
    pub machine_file: Option<&'a Path>,
    /// The calibration method.
    pub method: Method,
    /// The error model as run (e.g. `paper`, or `paper, then physical (compared)`).
    pub error_model: String,
    /// The Monte Carlo trials, `None` when the adaptive procedure decides them, `Some(0)`
    /// for no Monte Carlo at all.
    pub trials: Option<u64>,
    /// The master seed.
    pub seed: u64,
    /// The output directory, when the run writes one.
    pub out: Option<&'a Path>,
    /// Further options that change the results (judging trials, skipped tests, systematic
    /// effects), each a short phrase.
    pub options: Vec<String>,
}

/// The calibration method in words.
#[must_use]
pub fn method_text(method: Method) -> &'static str {
    match method {
        Method::Sequential => "sequential (the paper's, strut by strut)",
        Method::Simultaneous => "simultaneous identification from measured platform poses",
        Method::Both => "sequential and simultaneous identification, compared on the same data",
    }
}

/// The measurement plan the method uses, in one line.
#[must_use]
pub fn plan_text(config: &MachineConfig, method: Method) -> String {
    let p = &config.plan;
    let sequential = format!(
        "6 strut sweeps of {} poses (reach {} mm, tilt {}°), {} tracker station{}, {}×{} worktable, {} X-axis and {} spindle points, {} home repeats",
        p.sweep_poses,
        p.sweep_reach_mm,
        p.sweep_tilt_deg,
        p.stations.len(),
        if p.stations.len() == 1 { "" } else { "s" },
        p.table_grid,
        p.table_grid,
        p.x_axis_points,
        p.spindle_points,
        p.home_repeats
    );
    let simultaneous =
        p.simultaneous.as_ref().map_or("no pose set".to_string(), |s| format!("{} platform poses", s.poses));
    match method {
        Method::Sequential => sequential,
        Method::Simultaneous => format!("pose set: {simultaneous}"),
        Method::Both => format!("{sequential}; pose set: {simultaneous}"),
    }
}

/// The summary's heading and what was run: command, trials and seed, output directory,
/// machine, plan, method and error model.
#[must_use]
pub fn render_ran(ran: &Ran<'_>) -> String {
    let trials = match ran.trials {
        None => "adaptive number of trials (GUM S1 §7.9)".to_string(),
        Some(0) => "no Monte Carlo".to_string(),
        Some(n) => format!("{n} Monte Carlo trials"),
    };
    let out = ran.out.map_or("no output directory (--out DIR writes the files)".to_string(), |d| {
        format!("outputs in {}", d.display())
    });
    let source = ran
        .machine_file
        .map_or("the built-in default machine".to_string(), |p| format!("machine file {}", p.display()));
    let mut text = String::from("Summary\n");
    let _ = writeln!(text, "  run:     {}, {trials}, seed {}; {out}", ran.command, ran.seed);
    let _ = writeln!(text, "  machine: {} — {source}", ran.config.name);
    let _ = writeln!(text, "  plan:    {}", plan_text(ran.config, ran.method));
    let _ = writeln!(text, "  method:  {}; error model: {}", method_text(ran.method), ran.error_model);
    if !ran.options.is_empty() {
        let _ = writeln!(text, "  options: {}", ran.options.join("; "));
    }
    text
}

/// The figures the summary leads with: every circular test's bidirectional G, every axis's
/// A, every pose's AP.
pub(crate) fn headline_figure(name: &str) -> bool {
    name.ends_with(".G_bidirectional") || name.ends_with(".A") || name.ends_with(".AP")
}

/// The headline figures of a finished run: its trials, the parameter groups' RMS u, the
/// tool point's p95 over the workspace map, and the headline acceptance figures' p95
/// (calibrated beside nominal), each rounded as GUM 7.2.6 asks.
#[must_use]
pub fn render_figures(summary: &RunSummary) -> String {
    let mut out = String::new();
    let adaptive = summary.adaptive.as_ref().map_or(String::new(), |a| {
        format!(
            " (adaptive: {} blocks of {}, converged: {})",
            a.blocks,
            a.block_size,
            if a.converged { "yes" } else { "no" }
        )
    });
    let _ = writeln!(out, "  trials:  {} run, {} failed{adaptive}", summary.trials, summary.failures.len());
    let _ = writeln!(out, "  calibrated parameters, RMS standard uncertainty: {}", group_uncertainties(summary));
    out += &map_line(summary);
    out += &acceptance_lines(summary);
    out
}

/// The parameter groups' RMS standard uncertainty, u to two significant digits.
pub(crate) fn group_uncertainties(summary: &RunSummary) -> String {
    let u: Vec<f64> = summary.parameters.iter().map(|p| p.monte_carlo.std).collect();
    let groups: Vec<String> = GROUPS
        .iter()
        .map(|g| {
            let q = g.quantity();
            let rms = stated(0.0, group_rms(&u, g) * q.display_scale(), 1).u;
            format!("{} {rms} {}", g.title, q.display_symbol())
        })
        .collect();
    groups.join(", ")
}

/// The tool point's position error over the workspace map (largest and RMS p95, both
/// models), rounded to two significant digits of the largest numerical u of a p95 (GUM S1
/// §7.9.4); empty without a map.
fn map_line(summary: &RunSummary) -> String {
    let Some((poses, models, numerical)) = map_figures(summary) else { return String::new() };
    format!(
        "  tool point over the workspace ({poses} poses), p95 of the position error: {models} (numerical u of a p95 {numerical})\n"
    )
}

/// The workspace map's figures of `summary`: its poses, both models' largest and RMS p95
/// (µm), and the numerical u of a p95 as stated (`≤ … µm`, or not available when the map's
/// trials are too few for its blocks); `None` without a map.
pub(crate) fn map_figures(summary: &RunSummary) -> Option<(usize, String, String)> {
    let m = summary.map.as_ref()?;
    let numerical = m.largest_p95_numerical_u_mm().map(|u| u * 1e3);
    let shown = |v: f64| match numerical {
        Some(u) => stated(v * 1e3, u, 1).value,
        None => stated(v * 1e3, v * 1e3, 1).value,
    };
    let model = |map: &crate::propagation::map::ModelMap| {
        let largest = map.worst_p95_mm.as_ref().map_or("-".to_string(), |w| shown(w.value));
        format!("largest {largest} µm, RMS {} µm", shown(map.rms_p95_mm))
    };
    let numerical = numerical.map_or("not available: too few trials for the blocks".to_string(), |u| {
        format!("≤ {} µm", stated(0.0, u, 1).u)
    });
    Some((
        m.calibrated.poses.len(),
        format!("calibrated model {}; nominal model {}", model(&m.calibrated), model(&m.nominal)),
        numerical,
    ))
}

/// The headline acceptance figures' p95 across calibrations, calibrated beside nominal,
/// each at the decimal place of two significant digits of its spread; empty without tests.
fn acceptance_lines(summary: &RunSummary) -> String {
    let Some(a) = &summary.acceptance else { return String::new() };
    let mut out = String::from(
        "  acceptance figures, p95 of the predicted distribution across calibrations (calibrated model / nominal model):\n",
    );
    for (k, name) in a.names.iter().enumerate().filter(|(_, n)| headline_figure(n)) {
        let (Some(c), Some(n)) = (a.calibrated.get(k), a.nominal.get(k)) else { continue };
        let q = crate::acceptance::figure_quantity(name);
        let (scale, unit) = (q.display_scale(), q.display_symbol());
        let c = stated(c.p95 * scale, c.std * scale, 1);
        let n = stated(n.p95 * scale, n.std * scale, 1);
        let _ = writeln!(out, "    {name:<28} {:>7} {unit} / {:>7} {unit}{}", c.value, n.value, worse_mark(a, k));
    }
    out
}

/// The mark of the figure `k` on its summary line when calibration makes it worse in more
/// than [`crate::propagation::worse::FLAG_SHARE`] of the trial pairs, else empty.
fn worse_mark(a: &crate::propagation::summary::AcceptanceReport, k: usize) -> String {
    worse_share(a, k).map_or(String::new(), |s| format!("  {WORSE_MARK} worse in {} of trial pairs", percent(s)))
}

/// A share as a percentage: whole per cent, one decimal below 10 % (so that a share just above
/// the 5 % flag's share does not read as 5 %).
#[must_use]
pub fn percent(share: f64) -> String {
    let p = 100.0 * share;
    if p < 9.95 { format!("{p:.1} %") } else { format!("{p:.0} %") }
}

/// The mark of a headline figure worse after calibration.
pub const WORSE_MARK: &str = "!";

/// The share of trial pairs in which the figure `k` is worse after calibration, when it is
/// above the flag's share.
pub(crate) fn worse_share(a: &crate::propagation::summary::AcceptanceReport, k: usize) -> Option<f64> {
    a.worse_than_nominal.get(k).filter(|w| w.flagged()).and_then(|w| w.share)
}

/// The flag naming every headline figure whose share of trial pairs worse after calibration
/// is above the flag's share, with its share; `None` when there is none.
fn worse_headline_flag(a: &crate::propagation::summary::AcceptanceReport) -> Option<String> {
    let named: Vec<String> = a
        .names
        .iter()
        .enumerate()
        .filter(|(_, n)| headline_figure(n))
        .filter_map(|(k, n)| worse_share(a, k).map(|s| format!("{n} ({})", percent(s))))
        .collect();
    (!named.is_empty()).then(|| {
        format!(
            "headline figures worse after calibration in more than {:.0} % of the trial pairs (marked {WORSE_MARK}): {}",
            100.0 * crate::propagation::worse::FLAG_SHARE,
            named.join(", ")
        )
    })
}

/// The flags under the heading `flags:`, one a line, or `flags:   none`.
#[must_use]
pub fn render_flags(flags: &[String]) -> String {
    if flags.is_empty() {
        return "  flags:   none\n".into();
    }
    let mut out = String::from("  flags:\n");
    for flag in flags {
        let _ = writeln!(out, "    - {flag}");
    }
    out
}

/// Everything a reader must not miss: too few trials, failed trials, an adaptive run that
/// did not converge, the §8 validation's outcome (or why it was not run), tests that could
/// not run, the headline figures calibration makes worse (by name) and how many figures the
/// calibrated model does worse on than the nominal one.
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
    if let Some(a) = summary.adaptive.as_ref().filter(|a| !a.converged) {
        flags.push(format!(
            "the adaptive procedure stopped before its tolerance was met (worst 2·s/δ {:.3}, {})",
            a.worst_ratio, a.worst
        ));
    }
    flags.extend(validation_flags(summary));
    if let Some(a) = &summary.acceptance {
        for (test, n) in a.not_run.iter().chain(&a.nominal_not_run) {
            flags.push(format!("{test} could not run in {n} trials"));
        }
        flags.extend(worse_headline_flag(a));
        flags.extend(worse_flag(a));
    }
    flags
}

/// The §8 validation's flags: parameters whose linearised intervals differ, and those it
/// could not assess.
fn validation_flags(summary: &RunSummary) -> Vec<String> {
    let checks: Vec<_> = summary.parameters.iter().filter_map(|p| p.validation).collect();
    if checks.is_empty() && summary.trials > 0 {
        return vec![not_validated(summary)];
    }
    let differ = checks.iter().filter(|v| v.verdict == Verdict::Differs).count();
    let open = checks.iter().filter(|v| v.verdict == Verdict::NotAssessed).count();
    let mut flags = Vec::new();
    if differ > 0 {
        flags.push(format!(
            "the linearised propagation differs from the Monte Carlo for {differ} of {} parameters (GUM S1 §8): quote the Monte Carlo's intervals",
            summary.parameters.len()
        ));
    }
    if open > 0 {
        flags.push(format!(
            "the §8 validation could not be assessed for {open} of {} parameters at this number of trials (simulate --adaptive --validate)",
            summary.parameters.len()
        ));
    }
    flags
}

/// The flag of a run without the §8 validation, with the reason.
fn not_validated(summary: &RunSummary) -> String {
    let reason = if summary.error_model.preset == crate::config::Preset::Physical {
        "the linearised propagation it compares with treats every reading's errors as independent, which the physical error model's are not (docs/ERROR_MODEL.md)"
    } else {
        "the run has no linearised propagation to compare with (the simultaneous identification is run without one)"
    };
    format!("the GUM S1 §8 validation was not run: {reason}; only the Monte Carlo's intervals are stated")
}

/// The worse-after-calibration flag: how many figures the calibrated model does worse on
/// than the nominal one in more than the flag's share of the trial pairs, by kind.
fn worse_flag(a: &crate::propagation::summary::AcceptanceReport) -> Option<String> {
    use crate::propagation::worse::{FLAG_SHARE, is_random_only};
    let flagged: Vec<&String> =
        a.names.iter().zip(&a.worse_than_nominal).filter(|(_, w)| w.flagged()).map(|(n, _)| n).collect();
    let random = flagged.iter().filter(|n| is_random_only(n)).count();
    let kinematic = flagged.len() - random;
    (!flagged.is_empty()).then(|| {
        format!(
            "worse after calibration: {} of {} figures in more than {:.0} % of the trial pairs ({kinematic} below what the plan resolves, {random} repeatability figures no calibration changes; listed under \"Worse after calibration\")",
            flagged.len(),
            a.names.len(),
            100.0 * FLAG_SHARE
        )
    })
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

    #[test]
    fn no_flag_reads_none_and_each_flag_is_a_line() {
        assert_eq!(render_flags(&[]), "  flags:   none\n");
        assert_eq!(render_flags(&["a".into(), "b".into()]), "  flags:\n    - a\n    - b\n");
    }
}
