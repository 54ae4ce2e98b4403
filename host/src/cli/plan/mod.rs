//! `hexcal plan`: the measurement program of a machine file, and a simulated measurement
//! of it (docs/MEASUREMENTS.md).
//!
//! `hexcal plan export --out DIR` writes `stops.csv`, `points.csv` and `program.ngc`;
//! `hexcal plan simulate -o FILE.csv` writes what a tracker would export after running the
//! program on the machine file's true machine with the budget's errors; `plan optimise` and
//! `plan sensitivity` (`optimise.rs`, `sensitivity.rs`) search for the cheapest plan that
//! meets a target and analyse a target's sensitivity. Each runs its operation of
//! [`crate::operations::plan`]; `error.rs` is the error they share.

pub mod error;
pub mod optimise;
pub mod sensitivity;

use std::path::PathBuf;

use crate::cli::{CliError, load};
use crate::operations::plan::{ExportRequest, MeasurementRequest, export as export_program, simulate_measurement};
use crate::program::Method;
use crate::program::intake::Units;

/// Arguments of `hexcal plan`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub what: What,
}

/// The `hexcal plan` subcommands.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum What {
    /// Write the measurement program: stops.csv, points.csv and program.ngc (LinuxCNC).
    Export(ExportArgs),
    /// Write a simulated tracker export of the program run on the true machine.
    Simulate(SimulateArgs),
    /// Find the cheapest sequential plan that meets a target on an acceptance figure.
    Optimise(optimise::OptimiseArgs),
    /// What a figure of the machine file's plan owes to each group of error inputs.
    Sensitivity(sensitivity::SensitivityArgs),
}

pub use crate::operations::plan::MAX_FEED;

/// Arguments of `hexcal plan export`.
#[derive(Clone, Debug, clap::Args)]
pub struct ExportArgs {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an earlier program's files (stops.csv, points.csv, program.ngc) in --out.
    #[arg(long)]
    pub force: bool,
    /// Length units of the files and the G-code (G21 mm, G20 inch; `m` is refused: G-code has no metre mode).
    #[arg(long, value_enum, default_value_t = Units::Mm)]
    pub units: Units,
    /// Feed of the G-code moves, units per minute.
    #[arg(long, default_value_t = 1000.0)]
    pub feed: f64,
    /// The method the program serves: the sequential plan, the pose set of the simultaneous
    /// identification (`[plan.simultaneous]`), or both in one program with the frames and
    /// the spindle shared.
    #[arg(long, value_enum, default_value_t = Method::Sequential)]
    pub method: Method,
}

/// Arguments of `hexcal plan simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimulateArgs {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// The CSV to write.
    #[arg(short = 'o', long)]
    pub out: PathBuf,
    /// Length units of the file.
    #[arg(long, value_enum, default_value_t = Units::Mm)]
    pub units: Units,
    /// Seed of the measurement's errors (the Monte Carlo's trial 0 of this seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Perfect measurements (no tracker or machine errors).
    #[arg(long)]
    pub no_errors: bool,
    /// Shuffle the rows (as a tracker export in another order), from this seed.
    #[arg(long)]
    pub shuffle: Option<u64>,
    /// The program measured (as `plan export --method`): the pose set's errors are drawn
    /// after the sequential plan's, as in a Monte Carlo trial.
    #[arg(long, value_enum, default_value_t = Method::Sequential)]
    pub method: Method,
}

pub use error::PlanCommandError;

/// Runs the command.
///
/// # Errors
/// [`CliError`] from the machine file, the program or the files.
pub fn run(args: &Args) -> Result<(), CliError> {
    match &args.what {
        What::Export(a) => export(a),
        What::Simulate(a) => simulate(a),
        What::Optimise(a) => optimise::run(a),
        What::Sensitivity(a) => sensitivity::run(a),
    }
}

fn export(a: &ExportArgs) -> Result<(), CliError> {
    let request = ExportRequest { method: a.method, units: a.units, feed: a.feed, out: a.out.clone(), force: a.force };
    request.check()?;
    crate::cli::paths::plan_export(a.machine.as_deref(), &a.out)?;
    request.refuse_earlier_program()?;
    let config = load(a.machine.as_ref())?;
    let written = export_program(&config, &request)?;
    outln!(
        "{} stops, {} points; written to {} (stops.csv, points.csv, program.ngc)",
        written.stops,
        written.points,
        a.out.display()
    );
    Ok(())
}

fn simulate(a: &SimulateArgs) -> Result<(), CliError> {
    let request = MeasurementRequest {
        method: a.method,
        seed: a.seed,
        no_errors: a.no_errors,
        shuffle: a.shuffle,
        units: a.units,
        out: a.out.clone(),
    };
    request.check()?;
    crate::cli::paths::machine_to_file(a.machine.as_deref(), Some(&a.out))?;
    let config = load(a.machine.as_ref())?;
    let rows = simulate_measurement(&config, &request)?;
    outln!("{rows} measured points written to {}", a.out.display());
    Ok(())
}
