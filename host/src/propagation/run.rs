//! The propagation as one run: the options, the contribution runs, the nominal-model
//! comparison and the trace envelopes, and the [`RunSummary`] they make. No file is read or
//! written here; the `hexcal simulate` and `merge` commands (`crate::cli`) stream and write.

use std::path::PathBuf;

use hexcal_core::calibration::DefaultCalibrationInput;
use rayon::prelude::*;

use crate::acceptance::{Acceptance, figure_names};
use crate::config::MachineConfig;
use crate::procedure::budget::{ErrorModel, Sources};
use crate::propagation::failure::count_by_cause;
use crate::propagation::linear::{LinearError, propagate};
use crate::propagation::montecarlo::{Analysis, Job, analyse, nominal_trial, run_range, trial_with};
use crate::propagation::stats::{COVERAGE, quantile_nearest_rank, summarise};
use crate::propagation::summary::{AcceptanceReport, Contributions, Envelope, RunSummary, rows};

/// Trials whose circular traces make the polar plot's median and 95 % envelope.
pub const TRACE_TRIALS: u64 = 1000;
pub use crate::propagation::outcome::SIDE_TRIALS;
/// Trials of each contribution run (at most): 5,000 put each source's u within about 1 % (relative
/// standard uncertainty of a standard deviation from M trials ≈ 1/√(2M)).
pub const CONTRIBUTION_TRIALS: u64 = 5_000;

/// The part a run plays in two runs on the same trials, compared. The first run's directory
/// holds the second run's in a subdirectory and the comparison's files, and is `complete` only
/// once all of them are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Comparison {
    /// The sequential method's run of `--method both`: the simultaneous identification's run
    /// in `simultaneous/`, the comparison in `methods.csv` and `methods.svg`.
    Methods,
    /// The paper error model's run of `--error-model both`: the physical model's run in
    /// `physical/`, the comparison in `error_models.csv`.
    Models,
    /// The second run of either, in its subdirectory of the first run's directory.
    Second,
}

impl Comparison {
    /// The subdirectory of the second run, for a first run (`None` for [`Comparison::Second`]).
    #[must_use]
    pub fn second_dir(self) -> Option<&'static str> {
        match self {
            Self::Methods => Some("simultaneous"),
            Self::Models => Some("physical"),
            Self::Second => None,
        }
    }
}

/// How to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Trials (ignored with `adaptive`).
    pub trials: u64,
    /// Master seed.
    pub seed: u64,
    /// Run the GUM S1 §7.9 adaptive procedure instead of a fixed number of trials.
    pub adaptive: bool,
    /// Block cap of the adaptive procedure.
    pub max_blocks: usize,
    /// The adaptive procedure stabilises the parameters' interval ends to δ/5, as the GUM S1
    /// §8 validation needs ([`crate::propagation::adaptive::Criterion`]).
    pub validation: bool,
    /// Run only shard k of n (0-based k).
    pub shard: Option<(u64, u64)>,
    /// Output directory.
    pub out: Option<PathBuf>,
    /// Replace an earlier run's outputs in `out`.
    pub force: bool,
    /// Run the contribution runs (instrument only, machine only, each component alone).
    pub contributions: bool,
    /// Run the linearised propagation.
    pub linear: bool,
    /// Run the acceptance tests in every trial.
    pub acceptance: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Draw the plots into this directory when there is no output directory (for the
    /// report).
    pub plots_dir: Option<PathBuf>,
    /// Calibrate by simultaneous identification from the machine file's pose set
    /// (`[plan.simultaneous]`) instead of the sequential steps 2 and 4.
    pub simultaneous: bool,
    /// Systematic effects on the calibration measurement (the methods comparison).
    pub effects: crate::procedure::budget::Effects,
    /// The part the run plays in two runs on the same trials, compared (`--method both`,
    /// `--error-model both`); `None` for a run on its own.
    pub comparison: Option<Comparison>,
    /// Significant digits of u behind the numerical tolerances: the §8 validation's δ and
    /// the adaptive procedure's stopping rule (GUM S1 §7.9.2).
    pub digits: u32,
    /// The simultaneous identification's commanded poses when they are not the machine
    /// file's design: the poses a measurement kept (`hexcal calibrate`).
    pub pose_set: Option<Vec<hexcal_core::Pose<f64>>>,
}

impl Options {
    /// What the adaptive procedure must stabilise.
    #[must_use]
    pub fn criterion(&self) -> crate::propagation::adaptive::Criterion {
        crate::propagation::adaptive::Criterion { digits: self.digits, validation: self.validation }
    }
}

/// Block cap of the adaptive procedure when it runs for the §8 validation: 10⁷ trials, the
/// reach of one run.
pub const VALIDATION_MAX_BLOCKS: usize = 1000;

impl Default for Options {
    fn default() -> Self {
        Self {
            trials: 10_000,
            seed: 1,
            adaptive: false,
            max_blocks: 100,
            validation: false,
            shard: None,
            out: None,
            force: false,
            contributions: true,
            linear: true,
            acceptance: true,
            progress: false,
            plots_dir: None,
            simultaneous: false,
            effects: crate::procedure::budget::Effects::default(),
            comparison: None,
            digits: crate::propagation::validation::DEFAULT_DIGITS,
            pose_set: None,
        }
    }
}

/// A progress bar on standard error, or a hidden one when `show` is false.
#[must_use]
pub fn bar(total: u64, show: bool, label: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    let style = indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} trials, {per_sec}, {eta} left")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    pb.set_style(style);
    pb.set_message(label.to_string());
    pb
}

/// The slice of trial indices shard `k` of `n` runs.
#[must_use]
pub fn shard_range(trials: u64, k: u64, n: u64) -> std::ops::Range<u64> {
    (trials * k / n)..(trials * (k + 1) / n)
}

/// The contribution runs of `budget`, named as `summary.json`'s `contributions.sources`
/// names them: "instrument only", "machine only", then each component alone, the
/// instrument's ("tracker (and test instruments)", its sources [`Sources::InstrumentOnly`])
/// and each half-strut component's ("base half: NAME", "platform half: NAME", the budget's
/// component names; machine components whatever their character).
#[must_use]
pub fn contribution_sources(budget: &crate::config::Budget) -> Vec<(String, Sources)> {
    let mut sources = vec![
        ("instrument only".to_string(), Sources::InstrumentOnly),
        ("machine only".to_string(), Sources::MachineOnly),
    ];
    sources.push(("tracker (and test instruments)".into(), Sources::InstrumentOnly));
    for (i, c) in budget.base_half.iter().enumerate() {
        sources.push((format!("base half: {}", c.name), Sources::BaseComponent(i)));
    }
    for (i, c) in budget.platform_half.iter().enumerate() {
        sources.push((format!("platform half: {}", c.name), Sources::PlatformComponent(i)));
    }
    sources
}

/// The contribution runs: each source alone, parameters and acceptance figures.
fn contributions(config: &MachineConfig, job: &Job<'_>, opts: &Options) -> Contributions {
    let b = &config.budget;
    let sources = contribution_sources(b);
    let trials = opts.trials.min(CONTRIBUTION_TRIALS);
    let pb = bar(trials * sources.len() as u64, opts.progress, "contribution trials");
    let (mut u, mut figures_u): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    let mut figures_mean: Vec<Vec<f64>> = Vec::new();
    for (k, (_, s)) in sources.iter().enumerate() {
        // The tracker is the only instrument: its row repeats the instrument-only run.
        if let Some(same) = sources.iter().take(k).position(|(_, t)| t == s) {
            u.push(u[same].clone());
            figures_u.push(figures_u[same].clone());
            figures_mean.push(figures_mean[same].clone());
            continue;
        }
        let model = ErrorModel::new(b, *s);
        let one = Job { model: &model, ..*job };
        let results = run_range(&one, 0..trials, |d| pb.set_position(k as u64 * trials + d));
        let a = analyse(&results, 0);
        u.push(a.parameters.iter().map(|p| p.std).collect());
        figures_u.push(a.figures.iter().map(|p| p.std).collect());
        figures_mean.push(a.figures.iter().map(|p| p.mean).collect());
    }
    pb.finish_and_clear();
    let sources = sources.into_iter().map(|(n, _)| n).collect();
    Contributions { trials: trials as usize, sources, u, figures_u, figures_mean }
}

/// Per test and direction, the median and 2.5 % / 97.5 % quantiles of the radial deviation
/// at each commanded angle, over the first [`TRACE_TRIALS`] trials.
fn envelopes(job: &Job<'_>, trials: u64, names: Vec<String>) -> Vec<Envelope> {
    let n = trials.min(TRACE_TRIALS);
    let traces: Vec<Vec<Vec<f64>>> = (0..n)
        .into_par_iter()
        .map_init(DefaultCalibrationInput::new, |input, i| trial_with(job, i, input, true).ok().and_then(|(_, t)| t))
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect();
    // Each test's trace from the trials in which it ran (a test that could not run has an
    // empty trace, `Acceptance::run`).
    let points = |t: usize| traces.iter().filter_map(|tr| tr.get(t)).map(Vec::len).max().unwrap_or(0);
    let tests = traces.iter().map(Vec::len).max().unwrap_or(0);
    (0..tests)
        .map(|t| {
            let n_points = points(t);
            let ran: Vec<&Vec<f64>> =
                traces.iter().filter_map(|tr| tr.get(t)).filter(|v| v.len() == n_points).collect();
            let mut median = Vec::with_capacity(n_points);
            let mut low = Vec::with_capacity(n_points);
            let mut high = Vec::with_capacity(n_points);
            for k in 0..n_points {
                let mut v: Vec<f64> = ran.iter().filter_map(|tr| tr.get(k).copied()).collect();
                v.sort_by(f64::total_cmp);
                median.push(quantile_nearest_rank(&v, 0.5));
                low.push(quantile_nearest_rank(&v, 0.025));
                high.push(quantile_nearest_rank(&v, 0.975));
            }
            Envelope {
                name: names.get(t).cloned().unwrap_or_default(),
                trials: ran.len(),
                radius_mm: job.acceptance.map_or(f64::NAN, Acceptance::ball_bar_radius_mm),
                median_mm: median,
                low_mm: low,
                high_mm: high,
            }
        })
        .collect()
}

fn trace_names(config: &MachineConfig) -> Vec<String> {
    config
        .tests
        .ball_bar
        .iter()
        .flat_map(|b| {
            ["clockwise", "counter-clockwise"].map(|d| format!("{} {d}", crate::acceptance::plane_name(b.plane)))
        })
        .collect()
}

/// The acceptance report: calibrated figures, the nominal comparison and the envelopes.
fn acceptance_report(
    config: &MachineConfig,
    job: &Job<'_>,
    acceptance: &Acceptance,
    analysis: &Analysis,
    trials: u64,
) -> AcceptanceReport {
    let n = trials.min(SIDE_TRIALS);
    let nominal: Vec<Vec<f64>> = (0..n).into_par_iter().map(|i| nominal_trial(job, acceptance, i)).collect();
    let complete = nominal.iter().filter(|f| !f.iter().any(|v| v.is_nan())).count();
    let count = acceptance.figure_count();
    let nominal_summaries = (0..count)
        .map(|k| {
            summarise(&mut nominal.iter().filter_map(|f| f.get(k).copied()).filter(|v| !v.is_nan()).collect::<Vec<_>>())
        })
        .collect();
    let tests = &config.tests;
    let not_run_of = |per_figure: &[usize]| -> std::collections::BTreeMap<String, usize> {
        crate::acceptance::test_starts(tests)
            .into_iter()
            .filter_map(|(name, at)| per_figure.get(at).filter(|n| **n > 0).map(|n| (name, *n)))
            .collect()
    };
    AcceptanceReport {
        names: figure_names(&config.tests),
        calibrated: analysis.figures.clone(),
        nominal_trials: complete,
        nominal_failures: nominal.len() - complete,
        not_run: not_run_of(&analysis.figures_not_run),
        nominal_not_run: crate::acceptance::not_run(tests, nominal.iter().map(Vec::as_slice)),
        worse_than_nominal: crate::propagation::worse::worse_than_nominal(&analysis.first_figures, &nominal, count),
        nominal: nominal_summaries,
        envelopes: envelopes(job, trials, trace_names(config)),
        conditions: crate::acceptance::conditions(tests),
    }
}

/// The summary of a run whose trials `analysis` describes: the per-parameter rows with the
/// linearised propagation beside them, the contribution runs and the acceptance report, as
/// `opts` asks.
///
/// # Errors
/// [`LinearError`] when a perturbed calibration of the linearised propagation fails.
pub fn summarise_run(
    config: &MachineConfig,
    job: &Job<'_>,
    analysis: &Analysis,
    opts: &Options,
) -> Result<RunSummary, LinearError> {
    // The linearised propagation's inputs are independent readings: the paper's model only.
    let paper = job.model.preset() == crate::config::Preset::Paper;
    let linear = if opts.linear && paper { Some(propagate(job.data, job.model)?) } else { None };
    let contributions = opts.contributions.then(|| contributions(config, job, opts));
    let acceptance = job.acceptance.map(|a| acceptance_report(config, job, a, analysis, opts.trials));
    let map = job.acceptance.and_then(|a| crate::propagation::map::workspace_map(job, a, analysis.trials as u64));
    Ok(RunSummary {
        machine: config.name.clone(),
        seed: opts.seed,
        trials: analysis.trials,
        failures: analysis.failures.clone(),
        failure_counts: count_by_cause(&analysis.failures),
        coverage_probability: COVERAGE,
        cap_half_angle_deg: job.data.procedure.cap_half_angle_deg,
        adaptive: None,
        linear_inputs: linear.as_ref().map(|l| l.inputs),
        parameters: rows(analysis, &job.data.procedure.truth.hexapod.to_parameters(), linear.as_ref(), opts.digits),
        fit_residuals: crate::propagation::montecarlo::RESIDUAL_NAMES
            .iter()
            .map(|n| n.to_string())
            .zip(analysis.residuals.iter().copied())
            .collect(),
        contributions,
        acceptance,
        map,
        error_model: crate::propagation::summary::ErrorModelRecord::of(&config.budget, job.model.preset()),
    })
}
