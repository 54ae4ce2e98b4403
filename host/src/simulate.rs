//! `hexcal simulate` and `hexcal merge`: the whole uncertainty propagation as one call.

use std::error::Error;
use std::path::{Path, PathBuf};

use hexcal_core::hexapod::PARAMETER_COUNT;

use crate::budget::{ErrorModel, Sources};
use crate::config::MachineConfig;
use crate::dataset::PerfectDataset;
use crate::linear::propagate;
use crate::montecarlo::{Analysis, TrialResult, analyse, run_adaptive, run_range};
use crate::output::{RawHeader, RawWriter, read_raw, write_json};
use crate::report::{Contributions, RunSummary, rows};
use crate::stats::{COVERAGE, correlation};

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

/// Runs trials `range`, streaming them to `out/trials.bin` chunk by chunk when `out` is set.
fn run_streaming(
    data: &PerfectDataset,
    model: &ErrorModel,
    opts: &Options,
    range: std::ops::Range<u64>,
) -> Result<Vec<TrialResult>> {
    let mut writer = match &opts.out {
        Some(dir) => Some(RawWriter::create(
            &dir.join("trials.bin"),
            RawHeader {
                seed: opts.seed,
                first_index: range.start,
                total_trials: opts.trials,
                values: PARAMETER_COUNT as u32,
            },
        )?),
        None => None,
    };
    let pb = bar(range.end - range.start, opts.progress, "calibration trials");
    const CHUNK: u64 = 16_384;
    let mut all = Vec::new();
    let mut start = range.start;
    while start < range.end {
        let end = (start + CHUNK).min(range.end);
        let chunk = run_range(data, model, opts.seed, start..end, |_| {});
        if let Some(w) = writer.as_mut() {
            w.append(&chunk)?;
        }
        all.extend(chunk);
        pb.set_position(end - range.start);
        start = end;
    }
    pb.finish_and_clear();
    Ok(all)
}

/// The contribution runs.
fn contributions(config: &MachineConfig, data: &PerfectDataset, opts: &Options) -> Contributions {
    let b = &config.budget;
    let mut sources = vec![
        ("instrument only".to_string(), Sources::InstrumentOnly),
        ("machine only".to_string(), Sources::MachineOnly),
    ];
    sources.push(("tracker".into(), Sources::InstrumentOnly));
    for (i, c) in b.base_half.iter().enumerate() {
        sources.push((format!("base half: {}", c.name), Sources::BaseComponent(i)));
    }
    for (i, c) in b.platform_half.iter().enumerate() {
        sources.push((format!("platform half: {}", c.name), Sources::PlatformComponent(i)));
    }
    let trials = opts.trials.min(10_000);
    let pb = bar(trials * sources.len() as u64, opts.progress, "contribution trials");
    let mut u = Vec::new();
    for (k, (_, s)) in sources.iter().enumerate() {
        let model = ErrorModel::new(b, *s);
        let results = run_range(data, &model, opts.seed, 0..trials, |d| pb.set_position(k as u64 * trials + d));
        u.push(analyse(&results, 0).parameters.iter().map(|p| p.std).collect());
    }
    pb.finish_and_clear();
    Contributions { trials: trials as usize, sources: sources.into_iter().map(|(n, _)| n).collect(), u }
}

fn summarise_run(
    config: &MachineConfig,
    data: &PerfectDataset,
    analysis: &Analysis,
    opts: &Options,
) -> Result<RunSummary> {
    let model = ErrorModel::new(&config.budget, Sources::All);
    let linear = if opts.linear { Some(propagate(data, &model)?) } else { None };
    let contributions = opts.contributions.then(|| contributions(config, data, opts));
    Ok(RunSummary {
        machine: config.name.clone(),
        seed: opts.seed,
        trials: analysis.trials,
        failures: analysis.failures.clone(),
        coverage_probability: COVERAGE,
        cap_half_angle_deg: data.cap_half_angle_deg,
        adaptive: None,
        linear_inputs: linear.as_ref().map(|l| l.inputs),
        parameters: rows(analysis, &data.truth.hexapod.to_parameters(), linear.as_ref()),
        contributions,
    })
}

/// Writes the summary, the per-parameter CSV, the correlation matrix and the failures.
fn write_outputs(dir: &Path, summary: &RunSummary, results: &[TrialResult]) -> Result<()> {
    write_json(&dir.join("summary.json"), summary)?;
    let mut csv = csv::Writer::from_path(dir.join("parameters.csv"))?;
    csv.write_record([
        "parameter",
        "unit",
        "true_value",
        "trials",
        "mean",
        "u",
        "symmetric_low",
        "symmetric_high",
        "shortest_low",
        "shortest_high",
        "max_abs",
        "linear_u",
        "validated",
    ])?;
    for r in &summary.parameters {
        let m = &r.monte_carlo;
        csv.write_record([
            r.name.clone(),
            r.unit.clone(),
            format!("{}", r.true_value),
            format!("{}", m.trials),
            format!("{:e}", m.mean),
            format!("{:e}", m.std),
            format!("{:e}", m.symmetric_low),
            format!("{:e}", m.symmetric_high),
            format!("{:e}", m.shortest_low),
            format!("{:e}", m.shortest_high),
            format!("{:e}", m.max_abs),
            r.linear_u.map_or(String::new(), |u| format!("{u:e}")),
            r.validation.map_or(String::new(), |v| v.validated.to_string()),
        ])?;
    }
    csv.flush()?;
    let corr = correlation(results.iter().filter_map(|r| r.as_ref().ok()));
    let mut csv = csv::Writer::from_path(dir.join("correlation.csv"))?;
    let mut head = vec![String::from("parameter")];
    head.extend(crate::params::names());
    csv.write_record(&head)?;
    for (k, row) in corr.iter().enumerate() {
        let mut rec = vec![crate::params::name(k)];
        rec.extend(row.iter().map(|c| format!("{c:.6}")));
        csv.write_record(&rec)?;
    }
    csv.flush()?;
    write_json(&dir.join("failures.json"), &summary.failures)?;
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
    if let Some((k, n)) = opts.shard {
        let range = shard_range(opts.trials, k, n);
        let results = run_streaming(&data, &model, opts, range.clone())?;
        if let Some(dir) = &opts.out {
            write_json(&dir.join("failures.json"), &crate::montecarlo::failures(&results, range.start))?;
        }
        return Ok(None);
    }
    let (results, adaptive) = if opts.adaptive {
        let pb = bar(0, opts.progress, "adaptive trials");
        let (r, a) = run_adaptive(&data, &model, opts.seed, 2, opts.max_blocks, |d| {
            pb.set_length(d.max(pb.length().unwrap_or(0)));
            pb.set_position(d);
        });
        pb.finish_and_clear();
        if let Some(dir) = &opts.out {
            let mut w = RawWriter::create(
                &dir.join("trials.bin"),
                RawHeader {
                    seed: opts.seed,
                    first_index: 0,
                    total_trials: r.len() as u64,
                    values: PARAMETER_COUNT as u32,
                },
            )?;
            w.append(&r)?;
        }
        (r, Some(a))
    } else {
        (run_streaming(&data, &model, opts, 0..opts.trials)?, None)
    };
    let analysis = analyse(&results, 0);
    let mut summary = summarise_run(config, &data, &analysis, opts)?;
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
        let failures: Vec<(u64, String)> = serde_json::from_str(&std::fs::read_to_string(dir.join("failures.json"))?)?;
        parts.push((h, rows, failures));
    }
    parts.sort_by_key(|(h, _, _)| h.first_index);
    let seed = parts[0].0.seed;
    let total = parts[0].0.total_trials;
    let mut next = 0;
    let mut results: Vec<TrialResult> = Vec::new();
    for (h, rows, failures) in &parts {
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
                None => results.push(Ok(*r)),
            }
        }
        next += rows.len() as u64;
    }
    if next != total {
        return Err(format!("shards hold {next} of the run's {total} trials").into());
    }
    let data = PerfectDataset::build(&config)?;
    let opts = Options {
        trials: total,
        seed,
        contributions: false,
        linear,
        out: out.map(Path::to_path_buf),
        ..Options::default()
    };
    let analysis = analyse(&results, 0);
    let summary = summarise_run(&config, &data, &analysis, &opts)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)?;
        let mut w = RawWriter::create(
            &dir.join("trials.bin"),
            RawHeader { seed, first_index: 0, total_trials: total, values: PARAMETER_COUNT as u32 },
        )?;
        w.append(&results)?;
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
