//! `hexcal bench`: the arguments of [`crate::operations::bench`], Monte Carlo throughput on
//! one thread and on every core, in one run, with the instructions per trial on request.

use std::path::PathBuf;

use crate::cli::{CliError, load};
use crate::config::Preset;
use crate::operations::bench::{BenchOperationError, BenchRequest, count_trials, instructions_per_trial, run as bench};
use crate::propagation::bench::{TrialKind, run_once};

/// Arguments of `hexcal bench`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Machine description (TOML).
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Trials per timed measurement (map trials: between 100 and 2,000 of them); each thread
    /// count first runs a tenth of them untimed as a warm-up.
    #[arg(long, default_value_t = 50_000)]
    pub trials: u64,
    /// Repetitions, one thread and every core alternating (the medians are reported, and the
    /// speed-up as the median of the repetitions' ratios).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Also count the instructions per trial of each kind: this program run under valgrind's
    /// callgrind (`valgrind` on the PATH) on one thread for two fixed trial counts, whatever
    /// --trials says (20 and 120; map trials 100 and 200), the difference of the totals over
    /// the difference of the counts. It takes about five minutes.
    #[arg(long)]
    pub instructions: bool,
    /// Run this many trials of one kind (`calibration`, `full`, `map`) untimed on one thread
    /// and stop: what `--instructions` counts.
    #[arg(long, hide = true, value_parser = parse_kind)]
    pub count_only: Option<TrialKind>,
    /// The error model of `--count-only` (`paper`, `physical`).
    #[arg(long, hide = true, default_value = "paper", value_parser = parse_preset)]
    pub count_model: Preset,
}

fn parse_kind(s: &str) -> Result<TrialKind, String> {
    TrialKind::from_name(s).ok_or_else(|| format!("{s:?} is not calibration, full or map"))
}

fn parse_preset(s: &str) -> Result<Preset, String> {
    [Preset::Paper, Preset::Physical]
        .into_iter()
        .find(|p| p.name() == s)
        .ok_or_else(|| format!("{s:?} is not paper or physical"))
}

/// Runs the benchmark and prints trials per second, the speed-up and, with
/// `--instructions`, the instructions per trial.
///
/// # Errors
/// [`CliError`] for refused counts, an unusable machine file, a benchmark that cannot run or
/// instructions that cannot be counted.
pub fn run(args: &Args) -> Result<(), CliError> {
    let request = BenchRequest { trials: args.trials, repeat: args.repeat };
    request.check()?;
    let config = load(args.machine.as_ref())?;
    if let Some(kind) = args.count_only {
        run_once(&config, kind, args.count_model, args.trials).map_err(BenchOperationError::from)?;
        return Ok(());
    }
    let rates = bench(&config, request)?;
    if !args.instructions {
        return Ok(());
    }
    let exe = std::env::current_exe().map_err(|e| BenchOperationError::Count(e.to_string()))?;
    outln!("instructions per trial (callgrind, 1 thread, the difference of two runs over their trial counts):");
    let mut calibration = [f64::NAN; 2];
    for r in &rates {
        let n = instructions_per_trial(&exe, args.machine.as_deref(), r.kind, r.preset)?;
        let (few, many) = count_trials(r.kind);
        let slot = usize::from(r.preset == Preset::Physical);
        if r.kind == TrialKind::Calibration {
            calibration[slot] = n;
        }
        let ratio = n / calibration[slot];
        outln!(
            "  {:<12} {:<9} {n:>12.0}  ({few} and {many} trials; {ratio:.2}× a calibration trial)",
            r.kind.name(),
            r.preset.name()
        );
    }
    Ok(())
}
