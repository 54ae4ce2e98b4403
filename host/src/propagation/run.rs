//! `hexcal simulate` and `hexcal merge`: the whole uncertainty propagation as one call.

use std::error::Error;
use std::path::{Path, PathBuf};

use hexcal_core::calibration::DefaultCalibrationInput;
use hexcal_core::hexapod::PARAMETER_COUNT;
use rayon::prelude::*;

use crate::acceptance::{Acceptance, figure_names};
use crate::config::MachineConfig;
use crate::output::raw::{RawHeader, RawWriter, read_raw, read_rows, write_json};
use crate::output::report::{AcceptanceReport, Contributions, Envelope, RunSummary, rows};
use crate::procedure::budget::{ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::linear::propagate;
use crate::propagation::montecarlo::{
    Analysis, Job, Outcome, RESIDUALS, TrialResult, analyse, nominal_trial, run_adaptive, run_range, trial_with,
};
use crate::propagation::stats::{COVERAGE, correlation, quantile_nearest_rank, summarise};

/// Trials whose circular traces make the polar plot's median and 95 % envelope.
pub const TRACE_TRIALS: u64 = 1000;
/// Trials of the nominal-model comparison and of each contribution run (at most).
pub const SIDE_TRIALS: u64 = 10_000;
/// Trials of each contribution run (at most): 5,000 put each source's u within about 1 % (relative
/// standard uncertainty of a standard deviation from M trials ≈ 1/√(2M)).
pub const CONTRIBUTION_TRIALS: u64 = 5_000;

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
    /// Run only shard k of n (0-based k).
    pub shard: Option<(u64, u64)>,
    /// Output directory.
    pub out: Option<PathBuf>,
    /// Run the contribution runs (instrument only, machine only, each component alone).
    pub contributions: bool,
    /// Run the linearised propagation.
    pub linear: bool,
    /// Run the acceptance tests in every trial.
    pub acceptance: bool,
    /// Show a progress bar.
    pub progress: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            trials: 10_000,
            seed: 1,
            adaptive: false,
            max_blocks: 100,
            shard: None,
            out: None,
            contributions: true,
            linear: true,
            acceptance: true,
            progress: false,
        }
    }
}

type Result<T> = std::result::Result<T, Box<dyn Error>>;

fn bar(total: u64, show: bool, label: &str) -> indicatif::ProgressBar {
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

struct Writers {
    params: RawWriter,
    residuals: RawWriter,
    figures: Option<RawWriter>,
}

impl Writers {
    fn create(dir: &Path, seed: u64, first_index: u64, total: u64, figures: usize) -> Result<Self> {
        let header = |values: usize| RawHeader { seed, first_index, total_trials: total, values: values as u32 };
        Ok(Self {
            params: RawWriter::create(&dir.join("trials.bin"), header(PARAMETER_COUNT))?,
            residuals: RawWriter::create(&dir.join("residuals.bin"), header(RESIDUALS))?,
            figures: if figures > 0 {
                Some(RawWriter::create(&dir.join("acceptance.bin"), header(figures))?)
            } else {
                None
            },
        })
    }

    fn append(&mut self, rows: &[TrialResult]) -> Result<()> {
        self.params.append(rows)?;
        self.residuals.append_residuals(rows)?;
        if let Some(f) = self.figures.as_mut() {
            f.append_figures(rows)?;
        }
        Ok(())
    }
}

/// Runs trials `range`, streaming them to `out/trials.bin` (and `acceptance.bin`) chunk by
/// chunk when `out` is set, so an interrupted run keeps what it has written.
fn run_streaming(job: &Job<'_>, opts: &Options, range: std::ops::Range<u64>) -> Result<Vec<TrialResult>> {
    let figures = job.acceptance.map_or(0, Acceptance::figure_count);
    let mut writers = match &opts.out {
        Some(dir) => Some(Writers::create(dir, opts.seed, range.start, opts.trials, figures)?),
        None => None,
    };
    let pb = bar(range.end - range.start, opts.progress, "calibration trials");
    const CHUNK: u64 = 16_384;
    let mut all = Vec::new();
    let mut start = range.start;
    while start < range.end {
        let end = (start + CHUNK).min(range.end);
        let chunk = run_range(job, start..end, |_| {});
        if let Some(w) = writers.as_mut() {
            w.append(&chunk)?;
        }
        all.extend(chunk);
        pb.set_position(end - range.start);
        start = end;
    }
    pb.finish_and_clear();
    Ok(all)
}

/// The contribution runs: each source alone, parameters and acceptance figures.
fn contributions(config: &MachineConfig, job: &Job<'_>, opts: &Options) -> Contributions {
    let b = &config.budget;
    let mut sources = vec![
        ("instrument only".to_string(), Sources::InstrumentOnly),
        ("machine only".to_string(), Sources::MachineOnly),
    ];
    sources.push(("tracker (and test instruments)".into(), Sources::InstrumentOnly));
    for (i, c) in b.base_half.iter().enumerate() {
        sources.push((format!("base half: {}", c.name), Sources::BaseComponent(i)));
    }
    for (i, c) in b.platform_half.iter().enumerate() {
        sources.push((format!("platform half: {}", c.name), Sources::PlatformComponent(i)));
    }
    let trials = opts.trials.min(CONTRIBUTION_TRIALS);
    let pb = bar(trials * sources.len() as u64, opts.progress, "contribution trials");
    let (mut u, mut figures_u): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    for (k, (_, s)) in sources.iter().enumerate() {
        // The tracker is the only instrument: its row repeats the instrument-only run.
        if let Some(same) = sources.iter().take(k).position(|(_, t)| t == s) {
            u.push(u[same].clone());
            figures_u.push(figures_u[same].clone());
            continue;
        }
        let model = ErrorModel::new(b, *s);
        let one = Job { model: &model, ..*job };
        let results = run_range(&one, 0..trials, |d| pb.set_position(k as u64 * trials + d));
        let a = analyse(&results, 0);
        u.push(a.parameters.iter().map(|p| p.std).collect());
        figures_u.push(a.figures.iter().map(|p| p.std).collect());
    }
    pb.finish_and_clear();
    Contributions { trials: trials as usize, sources: sources.into_iter().map(|(n, _)| n).collect(), u, figures_u }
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
    let Some(first) = traces.first() else { return Vec::new() };
    (0..first.len())
        .map(|t| {
            let points = first[t].len();
            let mut median = Vec::with_capacity(points);
            let mut low = Vec::with_capacity(points);
            let mut high = Vec::with_capacity(points);
            for k in 0..points {
                let mut v: Vec<f64> = traces.iter().map(|tr| tr[t][k]).collect();
                v.sort_by(f64::total_cmp);
                median.push(quantile_nearest_rank(&v, 0.5));
                low.push(quantile_nearest_rank(&v, 0.025));
                high.push(quantile_nearest_rank(&v, 0.975));
            }
            Envelope {
                name: names.get(t).cloned().unwrap_or_default(),
                trials: traces.len(),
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
    let nominal: Vec<std::result::Result<Vec<f64>, String>> =
        (0..n).into_par_iter().map(|i| nominal_trial(job, acceptance, i)).collect();
    let ok: Vec<&Vec<f64>> = nominal.iter().filter_map(|r| r.as_ref().ok()).collect();
    let count = acceptance.figure_count();
    let nominal_summaries =
        (0..count).map(|k| summarise(&mut ok.iter().filter_map(|f| f.get(k).copied()).collect::<Vec<_>>())).collect();
    AcceptanceReport {
        names: figure_names(&config.tests),
        calibrated: analysis.figures.clone(),
        nominal_trials: ok.len(),
        nominal_failures: nominal.len() - ok.len(),
        nominal: nominal_summaries,
        envelopes: envelopes(job, trials, trace_names(config)),
    }
}

fn summarise_run(config: &MachineConfig, job: &Job<'_>, analysis: &Analysis, opts: &Options) -> Result<RunSummary> {
    let linear = if opts.linear { Some(propagate(job.data, job.model)?) } else { None };
    let contributions = opts.contributions.then(|| contributions(config, job, opts));
    let acceptance = job.acceptance.map(|a| acceptance_report(config, job, a, analysis, opts.trials));
    Ok(RunSummary {
        machine: config.name.clone(),
        seed: opts.seed,
        trials: analysis.trials,
        failures: analysis.failures.clone(),
        coverage_probability: COVERAGE,
        cap_half_angle_deg: job.data.procedure.cap_half_angle_deg,
        adaptive: None,
        linear_inputs: linear.as_ref().map(|l| l.inputs),
        parameters: rows(analysis, &job.data.procedure.truth.hexapod.to_parameters(), linear.as_ref()),
        fit_residuals: crate::propagation::montecarlo::RESIDUAL_NAMES
            .iter()
            .map(|n| n.to_string())
            .zip(analysis.residuals.iter().copied())
            .collect(),
        contributions,
        acceptance,
    })
}

fn summary_csv_row(name: &str, unit: &str, m: &crate::propagation::stats::Summary) -> Vec<String> {
    vec![
        name.to_string(),
        unit.to_string(),
        format!("{}", m.trials),
        format!("{:e}", m.mean),
        format!("{:e}", m.std),
        format!("{:e}", m.symmetric_low),
        format!("{:e}", m.symmetric_high),
        format!("{:e}", m.shortest_low),
        format!("{:e}", m.shortest_high),
        format!("{:e}", m.max_abs),
        format!("{:e}", m.p95),
    ]
}

const SUMMARY_COLUMNS: [&str; 11] = [
    "name",
    "unit",
    "trials",
    "mean",
    "u",
    "symmetric_low",
    "symmetric_high",
    "shortest_low",
    "shortest_high",
    "max_abs",
    "p95",
];

/// Writes the summary, the per-parameter and acceptance CSVs, the correlation matrix, the
/// failures and the plots.
fn write_outputs(dir: &Path, summary: &RunSummary, results: &[TrialResult]) -> Result<()> {
    write_json(&dir.join("summary.json"), summary)?;
    let mut csv = csv::Writer::from_path(dir.join("parameters.csv"))?;
    let mut head: Vec<String> = SUMMARY_COLUMNS.iter().map(|s| s.to_string()).collect();
    head.extend(["true_value".into(), "linear_u".into(), "validated".into()]);
    csv.write_record(&head)?;
    for r in &summary.parameters {
        let mut row = summary_csv_row(&r.name, &r.unit, &r.monte_carlo);
        row.push(format!("{}", r.true_value));
        row.push(r.linear_u.map_or(String::new(), |u| format!("{u:e}")));
        row.push(r.validation.map_or(String::new(), |v| v.validated.to_string()));
        csv.write_record(&row)?;
    }
    csv.flush()?;
    if let Some(a) = &summary.acceptance {
        let mut csv = csv::Writer::from_path(dir.join("acceptance.csv"))?;
        let mut head = vec!["model".to_string()];
        head.extend(SUMMARY_COLUMNS.iter().map(|s| s.to_string()));
        csv.write_record(&head)?;
        for (label, list) in [("calibrated", &a.calibrated), ("nominal", &a.nominal)] {
            for (name, m) in a.names.iter().zip(list) {
                let mut row = vec![label.to_string()];
                row.extend(summary_csv_row(name, "mm", m));
                csv.write_record(&row)?;
            }
        }
        csv.flush()?;
    }
    let corr = correlation(results.iter().filter_map(|r| r.as_ref().ok().map(|o| &o.params)));
    let mut csv = csv::Writer::from_path(dir.join("correlation.csv"))?;
    let mut head = vec![String::from("parameter")];
    head.extend(crate::output::params::names());
    csv.write_record(&head)?;
    for (k, row) in corr.iter().enumerate() {
        let mut rec = vec![crate::output::params::name(k)];
        rec.extend(row.iter().map(|c| format!("{c:.6}")));
        csv.write_record(&rec)?;
    }
    csv.flush()?;
    write_json(&dir.join("failures.json"), &summary.failures)?;
    crate::output::plots::write_all(dir, summary, results)?;
    Ok(())
}

/// Runs `hexcal simulate`. Returns `None` for a shard (its raw trials are written to the
/// output directory for `merge`).
///
/// # Errors
/// A dataset that cannot be built, I/O errors, a failed linearised propagation.
pub fn simulate(config: &MachineConfig, opts: &Options) -> Result<Option<RunSummary>> {
    let data = PerfectDataset::build(config)?;
    if let Some(dir) = &opts.out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("machine.toml"), config.to_toml()?)?;
    }
    let model = ErrorModel::new(&config.budget, Sources::All);
    let acceptance = if opts.acceptance { Some(Acceptance::new(&config.tests, &data.procedure.truth)?) } else { None };
    let job = Job { data: &data, model: &model, acceptance: acceptance.as_ref(), seed: opts.seed };
    if let Some((k, n)) = opts.shard {
        let range = shard_range(opts.trials, k, n);
        let results = run_streaming(&job, opts, range.clone())?;
        if let Some(dir) = &opts.out {
            write_json(&dir.join("failures.json"), &crate::propagation::montecarlo::failures(&results, range.start))?;
        }
        return Ok(None);
    }
    let (results, adaptive) = if opts.adaptive {
        let pb = bar(0, opts.progress, "adaptive trials");
        let (r, a) = run_adaptive(&job, 2, opts.max_blocks, |d| {
            pb.set_length(d.max(pb.length().unwrap_or(0)));
            pb.set_position(d);
        });
        pb.finish_and_clear();
        if let Some(dir) = &opts.out {
            let figures = acceptance.as_ref().map_or(0, Acceptance::figure_count);
            Writers::create(dir, opts.seed, 0, r.len() as u64, figures)?.append(&r)?;
        }
        (r, Some(a))
    } else {
        (run_streaming(&job, opts, 0..opts.trials)?, None)
    };
    let analysis = analyse(&results, 0);
    let opts = Options { trials: results.len() as u64, ..opts.clone() };
    let mut summary = summarise_run(config, &job, &analysis, &opts)?;
    summary.adaptive = adaptive;
    if let Some(dir) = &opts.out {
        write_outputs(dir, &summary, &results)?;
    }
    Ok(Some(summary))
}

/// Runs `hexcal merge`: reads the shards' raw trials, checks that they are one run's
/// contiguous slices, and produces exactly the summary of that run (without contributions).
///
/// # Errors
/// Unreadable or inconsistent shards (different seeds, gaps, overlaps).
pub fn merge(shards: &[PathBuf], out: Option<&Path>, linear: bool) -> Result<RunSummary> {
    let first = shards.first().ok_or("merge needs at least one shard directory")?;
    let config = MachineConfig::from_file(&first.join("machine.toml"))?;
    let mut parts = Vec::new();
    for dir in shards {
        let (h, rows) = read_raw(&dir.join("trials.bin"))?;
        let figures = match read_rows(&dir.join("acceptance.bin"), None) {
            Ok((_, f)) => Some(f),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e.into()),
        };
        let (_, residuals) = read_rows(&dir.join("residuals.bin"), Some(RESIDUALS))?;
        let failures: Vec<(u64, String)> = serde_json::from_str(&std::fs::read_to_string(dir.join("failures.json"))?)?;
        parts.push((h, rows, figures, residuals, failures));
    }
    parts.sort_by_key(|(h, ..)| h.first_index);
    let seed = parts[0].0.seed;
    let total = parts[0].0.total_trials;
    let with_tests = parts.iter().all(|p| p.2.is_some());
    let mut next = 0;
    let mut results: Vec<TrialResult> = Vec::new();
    for (h, rows, figures, residuals, failures) in &parts {
        if h.seed != seed || h.total_trials != total {
            return Err("shards come from different runs (seed or trial count differ)".into());
        }
        if h.first_index != next {
            return Err(format!("shards leave a gap or overlap at trial {next}").into());
        }
        for (i, r) in rows.iter().enumerate() {
            let index = h.first_index + i as u64;
            match failures.iter().find(|(k, _)| *k == index) {
                Some((_, why)) => results.push(Err(why.clone())),
                None => {
                    let f = figures.as_ref().and_then(|f| f.get(i).cloned()).unwrap_or_default();
                    results.push(Ok(Outcome {
                        params: *r,
                        figures: f,
                        residuals: residuals
                            .get(i)
                            .and_then(|r| r.as_slice().try_into().ok())
                            .unwrap_or([f64::NAN; RESIDUALS]),
                    }));
                }
            }
        }
        next += rows.len() as u64;
    }
    if next != total {
        return Err(format!("shards hold {next} of the run's {total} trials").into());
    }
    let data = PerfectDataset::build(&config)?;
    let model = ErrorModel::new(&config.budget, Sources::All);
    let acceptance = if with_tests { Some(Acceptance::new(&config.tests, &data.procedure.truth)?) } else { None };
    let job = Job { data: &data, model: &model, acceptance: acceptance.as_ref(), seed };
    let opts = Options {
        trials: total,
        seed,
        contributions: false,
        linear,
        acceptance: with_tests,
        out: out.map(Path::to_path_buf),
        ..Options::default()
    };
    let analysis = analyse(&results, 0);
    let summary = summarise_run(&config, &job, &analysis, &opts)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)?;
        let figures = acceptance.as_ref().map_or(0, Acceptance::figure_count);
        Writers::create(dir, seed, 0, total, figures)?.append(&results)?;
        std::fs::write(dir.join("machine.toml"), config.to_toml()?)?;
        write_outputs(dir, &summary, &results)?;
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_shards_equal_one_run() {
        let base = std::env::temp_dir().join(format!("hexcal-merge-{}", std::process::id()));
        let config = MachineConfig::default();
        let opts = |out: PathBuf, shard| Options {
            trials: 300,
            seed: 4,
            shard,
            out: Some(out),
            contributions: false,
            linear: false,
            ..Options::default()
        };
        let whole = simulate(&config, &opts(base.join("whole"), None)).unwrap().unwrap();
        for k in 0..3 {
            assert!(simulate(&config, &opts(base.join(format!("s{k}")), Some((k, 3)))).unwrap().is_none());
        }
        let dirs: Vec<PathBuf> = [2, 0, 1].iter().map(|k| base.join(format!("s{k}"))).collect();
        let merged = merge(&dirs, Some(&base.join("merged")), false).unwrap();
        assert_eq!(merged, whole);
        assert!(merged.acceptance.is_some());
        for plot in [
            "ballbar_XY.svg",
            "ballbar_YZ.svg",
            "ballbar_ZX.svg",
            "histogram_circular_deviation.svg",
            "histogram_parameters.svg",
        ] {
            let text = std::fs::read_to_string(base.join("whole").join(plot)).unwrap();
            assert!(text.starts_with("<svg") && text.contains("µm"), "{plot}");
        }
        let err = merge(&dirs[..2], None, false).unwrap_err().to_string();
        assert!(err.contains("gap") || err.contains("of the run"), "{err}");
    }

    #[test]
    fn shard_ranges_tile_the_run() {
        let ranges: Vec<_> = (0..7).map(|k| shard_range(1000, k, 7)).collect();
        assert_eq!(ranges[0].start, 0);
        assert_eq!(ranges[6].end, 1000);
        for w in ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
    }
}
