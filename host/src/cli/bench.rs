//! `hexcal bench`: Monte Carlo throughput on one thread and on every core, in one run.

use std::path::PathBuf;

use crate::cli::{CliError, load};

/// Arguments of `hexcal bench`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Machine description (TOML).
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Trials per measurement.
    #[arg(long, default_value_t = 50_000)]
    pub trials: u64,
    /// Repetitions (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
}

/// Runs the benchmark and prints trials per second and the speed-up.
///
/// # Errors
/// [`CliError`] for an unusable machine file or a benchmark that cannot run.
pub fn run(args: &Args) -> Result<(), CliError> {
    if args.trials == 0 || args.repeat == 0 {
        return Err(CliError::Usage("bench needs --trials and --repeat of at least 1".into()));
    }
    if args.trials > crate::cli::simulate::MAX_TRIALS {
        return Err(CliError::Usage(format!("--trials is at most {}", crate::cli::simulate::MAX_TRIALS)));
    }
    let config = load(args.machine.as_ref())?;
    crate::propagation::bench::run(&config, args.trials, args.repeat)?;
    Ok(())
}
