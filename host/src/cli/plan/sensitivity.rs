//! `hexcal plan sensitivity --target FIGURE.STAT<=VALUE`: the arguments made into the request
//! of [`crate::operations::plan::sensitivity`] (what the target figure of the machine file's
//! plan owes to each group of error inputs, docs/PLANNING.md), and its table printed. `hexcal
//! plan optimise` prints the same for the plan it chooses.

use std::path::PathBuf;

use super::error::PlanCommandError;
use crate::cli::{CliError, Terminal, load};
use crate::operations::plan::sensitivity::{self, SensitivityRequest};
use crate::output::sensitivity::render;
use crate::planning::target::Target;

pub use crate::planning::sensitivity::DEFAULT_SAMPLES;

/// Arguments of `hexcal plan sensitivity`.
#[derive(Clone, Debug, clap::Args)]
pub struct SensitivityArgs {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// The figure, as for `plan optimise` (FIGURE.STATISTIC<=VALUE UNIT or u.GROUP<=VALUE
    /// UNIT; the limit is printed beside the figure).
    #[arg(long)]
    pub target: String,
    /// Samples of the linear surrogate for an acceptance figure.
    #[arg(long, default_value_t = DEFAULT_SAMPLES)]
    pub samples: usize,
    /// Seed of the surrogate's draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the table to this CSV.
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
}

/// Runs the command: builds the request, runs the analysis and prints its table.
///
/// # Errors
/// [`CliError`] from the machine file, the target, the analysis or the file.
pub fn run(a: &SensitivityArgs) -> Result<(), CliError> {
    let target: Target = a.target.parse().map_err(PlanCommandError::from)?;
    let request = SensitivityRequest { target, samples: a.samples, seed: a.seed, out: a.out.clone() };
    request.check()?;
    crate::cli::paths::machine_to_file(a.machine.as_deref(), a.out.as_deref())?;
    let config = load(a.machine.as_ref())?;
    let s = sensitivity::run(&config, &request, &Terminal::new())?;
    out!("{}", render(&s, &request.target));
    Ok(())
}
