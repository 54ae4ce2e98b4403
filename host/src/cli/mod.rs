//! The `hexcal` command line: one file per subcommand, each with its arguments (clap) and a
//! `run` function that builds the request of its operation (`crate::operations`), calls it
//! and prints what it returns; `src/main.rs` parses and dispatches. Errors reach the user as
//! one line, `hexcal: <message>`, the message naming the file or key at fault. No command
//! uses another: what they share is here ([`CliError`], [`load`], [`Terminal`]), in `paths`,
//! `report`, `shard`, `deferred` (the terminal that holds an operation's lines until the
//! summary is printed) and `summary` (the summary's figures and flags).

pub mod bench;
pub mod budget;
pub mod calibrate;
pub mod deferred;
pub mod export;
pub mod fit;
pub mod import;
pub mod machine;
pub mod merge;
pub mod paths;
pub mod plan;
pub mod report;
pub mod shard;
pub mod simulate;
pub mod summary;
pub mod verify;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::config::{ConfigError, MachineConfig};

/// Calibration uncertainty of hexapod machine tools (Jokiel, Ziegert & Bieg 2001; GUM S1).
#[derive(Parser)]
#[command(name = "hexcal", version, about)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Monte Carlo propagation of the instrument's and the machine's uncertainty through the
    /// sequential calibration.
    Simulate(simulate::Args),
    /// Print the built-in default machine (or FILE, validated) as TOML.
    Machine(machine::Args),
    /// Print the error budgets (paper Tables 1 and 2, the tracker) and per-point uncertainty.
    Budget(budget::Args),
    /// Measure Monte Carlo throughput (calibration, full and map trials) on 1 thread and on
    /// every core, in one run, and print trials per second, the speed-up and, with
    /// `--instructions`, the instructions per trial.
    Bench(bench::Args),
    /// Combine shard outputs into the result of one run.
    Merge(merge::Args),
    /// Export to a controller: the firmware parameter block.
    Export(export::Args),
    /// Calibrate a measured machine: the sequential calibration of a tracker measurement,
    /// its judgement against the budgets, and the Monte Carlo around the measured machine.
    Calibrate(calibrate::Args),
    /// The measurement program of a machine file (CSV, LinuxCNC G-code), or a simulated
    /// tracker export of it.
    Plan(plan::Args),
    /// Fit one feature (plane, line, sphere, circle) to a CSV of points with the
    /// calibration's own fits.
    Fit(fit::Args),
    /// A machine file from another tool's configuration: a LinuxCNC genhexkins HAL and INI.
    Import(import::Args),
    /// Hold measured acceptance tests against a run's prediction, decide conformity with
    /// specification limits (ISO 14253-1); `verify generate` simulates measured test files.
    Verify(verify::Args),
}

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// The machine file is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The options are out of range.
    #[error("{0}")]
    Usage(String),
    /// The machine cannot be printed as TOML.
    #[error("printing the machine file: {0}")]
    Toml(toml::ser::Error),
    /// `hexcal simulate` failed (boxed: the core's errors make it large).
    #[error(transparent)]
    Simulate(Box<crate::operations::simulate::SimulateError>),
    /// `hexcal merge` failed.
    #[error(transparent)]
    Merge(Box<crate::output::merge::MergeError>),
    /// `hexcal bench` failed.
    #[error(transparent)]
    Bench(Box<crate::operations::bench::BenchOperationError>),
    /// `hexcal export` failed.
    #[error(transparent)]
    Export(Box<export::ExportCommandError>),
    /// `hexcal calibrate` failed.
    #[error(transparent)]
    Calibrate(Box<calibrate::CalibrateError>),
    /// `hexcal plan` failed.
    #[error(transparent)]
    Plan(Box<plan::PlanCommandError>),
    /// `hexcal fit` failed.
    #[error(transparent)]
    Fit(Box<fit::FitCommandError>),
    /// An output would overwrite an input or another output, or cannot be written.
    #[error(transparent)]
    Paths(Box<crate::output::paths::PathError>),
    /// `hexcal verify` failed.
    #[error(transparent)]
    Verify(Box<crate::verify::VerifyError>),
    /// The report could not be written or printed.
    #[error(transparent)]
    Report(Box<report::ReportError>),
    /// The command ran and wrote all its outputs, and found what a script gating on it must
    /// see (`hexcal verify`: a non-conforming figure …): its exit status and the finding.
    #[error("{message}")]
    Finding {
        /// The exit status (`verify::status`).
        status: u8,
        /// The finding, in words.
        message: String,
    },
}

impl From<crate::output::paths::PathError> for CliError {
    fn from(e: crate::output::paths::PathError) -> Self {
        Self::Paths(Box::new(e))
    }
}

/// Exit status of a calibration that failed a physical check (docs/MEASUREMENTS.md): the
/// measurement cannot be of the machine; nothing for a controller was written.
pub const EXIT_FLAGGED: u8 = 3;

impl CliError {
    /// The process's exit status for this error: [`EXIT_FLAGGED`] for a flagged calibration,
    /// a finding's own status ([`CliError::Finding`]), 128 + the signal's number for a run
    /// stopped by SIGINT or SIGTERM (as a shell reports it), 1 for every other failure.
    #[must_use]
    pub fn exit_status(&self) -> u8 {
        match self {
            Self::Calibrate(e) if matches!(**e, calibrate::CalibrateError::Flagged { .. }) => EXIT_FLAGGED,
            Self::Finding { status, .. } => *status,
            Self::Report(e) => e.interrupted_by().map_or(1, |signal| 128 + signal.clamp(0, 127) as u8),
            _ => 1,
        }
    }
}

impl From<report::ReportError> for CliError {
    fn from(e: report::ReportError) -> Self {
        Self::Report(Box::new(e))
    }
}

impl From<export::ExportCommandError> for CliError {
    fn from(e: export::ExportCommandError) -> Self {
        Self::Export(Box::new(e))
    }
}

impl From<crate::operations::simulate::SimulateError> for CliError {
    fn from(e: crate::operations::simulate::SimulateError) -> Self {
        Self::Simulate(Box::new(e))
    }
}

impl From<crate::output::merge::MergeError> for CliError {
    fn from(e: crate::output::merge::MergeError) -> Self {
        Self::Merge(Box::new(e))
    }
}

impl From<crate::operations::bench::BenchOperationError> for CliError {
    fn from(e: crate::operations::bench::BenchOperationError) -> Self {
        Self::Bench(Box::new(e))
    }
}

/// The progress of an operation on the terminal: its stages of trials as a bar on standard
/// error (when standard error is a terminal), its notes on standard output, its warnings on
/// standard error.
#[derive(Debug)]
pub struct Terminal {
    show: bool,
    bar: std::sync::Mutex<indicatif::ProgressBar>,
}

impl Terminal {
    /// The terminal's progress, the bars shown when standard error is a terminal.
    #[must_use]
    pub fn new() -> Self {
        Self {
            show: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            bar: std::sync::Mutex::new(indicatif::ProgressBar::hidden()),
        }
    }

    fn with_bar(&self, f: impl FnOnce(&mut indicatif::ProgressBar)) {
        if let Ok(mut bar) = self.bar.lock() {
            f(&mut bar);
        }
    }
}

impl Default for Terminal {
    fn default() -> Self {
        Self::new()
    }
}

impl crate::operations::Progress for Terminal {
    fn start(&self, label: &str, total: u64) {
        let show = self.show;
        self.with_bar(|bar| *bar = crate::propagation::run::bar(total, show, label));
    }

    fn advance(&self, done: u64, total: u64) {
        self.with_bar(|bar| {
            let length = if total == 0 { done.max(bar.length().unwrap_or(0)) } else { total };
            bar.set_length(length);
            bar.set_position(done);
        });
    }

    fn finish(&self) {
        self.with_bar(|bar| bar.finish_and_clear());
    }

    fn note(&self, line: &str) {
        outln!("{line}");
    }

    fn warn(&self, line: &str) {
        eprintln!("{line}");
    }

    fn visible(&self) -> bool {
        self.show
    }
}

/// The machine file at `path`, or the built-in default machine.
///
/// # Errors
/// [`CliError::Config`] naming the file.
pub fn load(path: Option<&PathBuf>) -> Result<MachineConfig, CliError> {
    Ok(match path {
        Some(p) => MachineConfig::from_file(p)?,
        None => MachineConfig::default(),
    })
}

/// Runs the parsed command line.
///
/// # Errors
/// [`CliError`] from the subcommand.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Machine(args) => machine::run(&args),
        Command::Budget(args) => budget::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Fit(args) => fit::run(&args),
        Command::Import(args) => import::run(&args),
        Command::Verify(args) => verify::run(&args),
    }
}
