//! `hexcal simulate`: the Monte Carlo propagation on a machine, streamed to disk and printed.

use std::path::PathBuf;
use std::time::Instant;

use crate::acceptance::{Acceptance, AcceptanceError};
use crate::cli::{CliError, load};
use crate::config::MachineConfig;
use crate::output::error::OutputError;
use crate::output::export::{ExportError, write_dataset};
use crate::output::files::{Writers, write_outputs};
use crate::output::merge::write_machine_file;
use crate::output::raw::write_json;
use crate::output::report::{render_acceptance, render_contributions, render_parameters, render_residuals};
use crate::procedure::budget::{ErrorModel, Sources, render};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::propagation::failure::failures;
use crate::propagation::linear::LinearError;
use crate::propagation::montecarlo::{Job, TrialResult, analyse, run_adaptive, run_range};
use crate::propagation::run::{Options, bar, shard_range, summarise_run};
use crate::propagation::summary::RunSummary;

/// Arguments of `hexcal simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Number of trials.
    #[arg(long, default_value_t = 10_000)]
    pub trials: u64,
    /// Master seed: the same seed gives the same numbers on any number of threads.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// GUM S1 §7.9 adaptive procedure (blocks of 10⁴ trials until two significant
    /// digits of every u are stable) instead of a fixed number of trials.
    #[arg(long)]
    pub adaptive: bool,
    /// Output directory for summary.json, parameters.csv, correlation.csv, trials.bin.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard k/n of the trial indices (k from 0), for `hexcal merge`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(u64, u64)>,
    /// Skip the contribution runs.
    #[arg(long)]
    pub no_contributions: bool,
    /// Skip the simulated acceptance tests (ball bar, laser interferometer).
    #[arg(long)]
    pub no_acceptance: bool,
    /// Write the perfect dataset, the true parameters and the budget as JSON, then stop.
    #[arg(long)]
    pub export_dataset: Option<PathBuf>,
}

/// Why a simulation could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimulateError {
    /// The options contradict each other or are out of range.
    #[error("{0}")]
    Usage(&'static str),
    /// The worker threads cannot start.
    #[error("starting {threads} worker threads: {source}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// rayon's error.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
    /// The perfect dataset cannot be built.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The acceptance tests cannot be planned.
    #[error(transparent)]
    Acceptance(#[from] AcceptanceError),
    /// The linearised propagation failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The dataset export failed.
    #[error(transparent)]
    Export(#[from] ExportError),
}

/// Parses `k/n` with 0 ≤ k < n.
///
/// # Errors
/// A message naming what is wrong.
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("shard is k/n, e.g. 0/4")?;
    let k: u64 = k.parse().map_err(|_| format!("shard index `{k}` is not a number"))?;
    let n: u64 = n.parse().map_err(|_| format!("shard count `{n}` is not a number"))?;
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: need 0 ≤ k < n"));
    }
    Ok((k, n))
}

/// Runs the command: checks the options, runs the propagation and prints its tables.
///
/// # Errors
/// [`CliError`] from the machine file or the run.
pub fn run(args: Args) -> Result<(), CliError> {
    if args.trials == 0 && !args.adaptive {
        return Err(SimulateError::Usage("--trials must be at least 1").into());
    }
    if args.shard.is_some() && args.out.is_none() {
        return Err(SimulateError::Usage("--shard writes its trials for `hexcal merge`: give --out DIR").into());
    }
    if let Some(threads) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|source| SimulateError::Threads { threads, source })?;
    }
    let config = load(args.machine.as_ref())?;
    if let Some(path) = args.export_dataset {
        write_dataset(&config, &path).map_err(SimulateError::from)?;
        println!("perfect dataset written to {}", path.display());
        return Ok(());
    }
    let opts = Options {
        trials: args.trials,
        seed: args.seed,
        adaptive: args.adaptive,
        shard: args.shard,
        out: args.out.clone(),
        contributions: !args.no_contributions && args.shard.is_none(),
        acceptance: !args.no_acceptance,
        progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        ..Options::default()
    };
    println!("{}\n", config.name);
    print!("{}", render(&config.budget));
    let started = Instant::now();
    match simulate(&config, &opts)? {
        None => println!("\nshard written to {}", args.out.map(|p| p.display().to_string()).unwrap_or_default()),
        Some(summary) => {
            print_summary(&summary);
            println!("{} trials in {:.1} s", summary.trials, started.elapsed().as_secs_f64());
            if let Some(dir) = args.out {
                println!("results written to {}", dir.display());
            }
        }
    }
    Ok(())
}

fn print_summary(summary: &RunSummary) {
    let caps: Vec<String> = summary.cap_half_angle_deg.iter().map(|c| format!("{c:.1}°")).collect();
    println!("\nSweep caps (half-angle about the base joint): {}", caps.join(", "));
    if let Some(a) = &summary.adaptive {
        println!("Adaptive: {} blocks of {} trials, converged: {}", a.blocks, a.block_size, a.converged);
    }
    println!("\n{}", render_parameters(summary));
    println!("{}", render_residuals(summary));
    if let Some(c) = &summary.contributions {
        println!("{}", render_contributions(c));
    }
    if let Some(a) = &summary.acceptance {
        println!("{}", render_acceptance(a, summary.contributions.as_ref()));
    }
}

/// Runs trials `range`, streaming them to `out/trials.bin` (and `acceptance.bin`) chunk by
/// chunk when `out` is set, so an interrupted run keeps what it has written.
fn run_streaming(job: &Job<'_>, opts: &Options, range: std::ops::Range<u64>) -> Result<Vec<TrialResult>, OutputError> {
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

/// Runs the propagation `opts` asks for on `config`, writing the outputs when `opts.out` is
/// set. Returns `None` for a shard (its raw trials are written to the output directory for
/// `hexcal merge`).
///
/// # Errors
/// [`SimulateError`]: a dataset that cannot be built, an output that cannot be written, a
/// failed linearised propagation.
pub fn simulate(config: &MachineConfig, opts: &Options) -> Result<Option<RunSummary>, SimulateError> {
    let data = PerfectDataset::build(config)?;
    if let Some(dir) = &opts.out {
        std::fs::create_dir_all(dir).map_err(OutputError::io("creating the directory", dir))?;
        write_machine_file(dir, config)?;
    }
    let model = ErrorModel::new(&config.budget, Sources::All);
    let acceptance = if opts.acceptance { Some(Acceptance::new(&config.tests, &data.procedure.truth)?) } else { None };
    let job = Job { data: &data, model: &model, acceptance: acceptance.as_ref(), seed: opts.seed };
    if let Some((k, n)) = opts.shard {
        let range = shard_range(opts.trials, k, n);
        let results = run_streaming(&job, opts, range.clone())?;
        if let Some(dir) = &opts.out {
            write_json(&dir.join("failures.json"), &failures(&results, range.start))?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::merge::merge;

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
