//! `hexcal calibrate FILE`: the arguments of [`crate::operations::calibrate`] (the sequential
//! calibration of a measured machine and the judgement of its measurement), the Monte Carlo
//! around it, the outputs and the tables printed (docs/MEASUREMENTS.md); `calibrate/` the
//! sequential method's flow, the simultaneous identification's and the comparison of both.

mod both;
mod sequential;
mod simultaneous;

use std::path::PathBuf;

use crate::cli::{CliError, load};
use crate::judge::DEFAULT_JUDGE_TRIALS;
use crate::operations::calibrate::CalibrateRequest;
use crate::program::Method;
use crate::program::intake::Units;

pub use crate::operations::calibrate::CalibrateError;

mod outputs;
mod render;

/// Arguments of `hexcal calibrate`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// The measurements: a tracker CSV (docs/MEASUREMENTS.md) or a hexcal dataset (JSON).
    pub measurements: PathBuf,
    /// The machine file the measurement program came from (the controller's model during
    /// the measurement); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Output directory: calibrated.toml, measured.toml, calibration.json, parameters.csv,
    /// residuals.csv, machine.blk (the controller's parameter block), and the Monte Carlo's
    /// outputs in montecarlo/.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an earlier calibration's outputs in --out.
    #[arg(long)]
    pub force: bool,
    /// Units of a CSV without a `# units:` line.
    #[arg(long, value_enum)]
    pub units: Option<Units>,
    /// Rename the lab's point names to hexcal's: a CSV `lab,hexcal`.
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// Leave out a point (a sweep pose or home repeat goes with it); repeat for more.
    #[arg(long, value_name = "NAME")]
    pub exclude: Vec<String>,
    /// Monte Carlo trials around the measured machine.
    #[arg(long, default_value_t = 10_000)]
    pub trials: u64,
    /// Trials of the simulation that predicts the residuals.
    #[arg(long, default_value_t = DEFAULT_JUDGE_TRIALS)]
    pub judge_trials: u64,
    /// Master seed of both simulations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the Monte Carlo around the measured machine (no uncertainties).
    #[arg(long)]
    pub no_monte_carlo: bool,
    /// Skip the simulated acceptance tests in the Monte Carlo.
    #[arg(long)]
    pub no_acceptance: bool,
    /// Write the outputs of a calibration that failed a physical check, marked as flagged
    /// (the machine's name and a header in calibrated.toml, the block as
    /// machine.blk.flagged, calibration.json); the exit status is still 3.
    #[arg(long)]
    pub write_flagged: bool,
    /// The error model of the judging simulation and the Monte Carlo around the measured
    /// machine (docs/ERROR_MODEL.md); default: the machine file's `budget.error_model`.
    #[arg(long, value_enum)]
    pub error_model: Option<crate::config::Preset>,
    /// The report.
    #[command(flatten)]
    pub report: crate::cli::report::ReportArgs,
    /// The calibration certificate's fields (ISO/IEC 17025 §7.8; docs/CERTIFICATE.md): the
    /// report (--report or --pdf) then opens with the certificate page.
    #[arg(long, value_name = "FILE.toml")]
    pub certificate: Option<PathBuf>,
    /// The verification of this calibration's prediction (the verification.json of `hexcal
    /// verify … --prediction OUT/montecarlo --spec … --out DIR`): the certificate then states
    /// conformity with its limits, with the decision rule (ISO/IEC 17025 §7.8.6).
    #[arg(long, value_name = "FILE.json", requires = "certificate")]
    pub verification: Option<PathBuf>,
    /// The calibration method: the paper's sequential method, the simultaneous
    /// identification from the pose set's measured poses, or both, compared (the
    /// simultaneous calibration's outputs then go to `simultaneous/` in --out).
    #[arg(long, value_enum, default_value_t = Method::Sequential)]
    pub method: Method,
}

impl Args {
    /// The calibration these arguments ask for.
    #[must_use]
    pub fn request(&self) -> CalibrateRequest {
        CalibrateRequest {
            measurements: self.measurements.clone(),
            units: self.units,
            map: self.map.clone(),
            exclude: self.exclude.clone(),
            trials: self.trials,
            judge_trials: self.judge_trials,
            seed: self.seed,
            threads: self.threads,
            no_monte_carlo: self.no_monte_carlo,
            no_acceptance: self.no_acceptance,
            write_flagged: self.write_flagged,
            method: self.method,
        }
    }
}

impl From<CalibrateError> for CliError {
    fn from(e: CalibrateError) -> Self {
        Self::Calibrate(Box::new(e))
    }
}

/// The Monte Carlo options every method's run around the measured machine shares: the
/// request's trials and seed, its outputs in `--out`'s `montecarlo/`, the acceptance tests
/// unless `--no-acceptance`, a progress bar on a terminal.
pub(super) fn monte_carlo_options(args: &Args) -> crate::propagation::run::Options {
    crate::propagation::run::Options {
        trials: args.trials,
        seed: args.seed,
        out: Some(args.out.join("montecarlo")),
        force: args.force,
        acceptance: !args.no_acceptance,
        progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        ..crate::propagation::run::Options::default()
    }
}

fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// Refuses a `--report` or `--pdf` whose directory does not exist (calibrate creates --out,
/// nothing inside it), before the first trial.
fn check_report_dirs(args: &Args) -> Result<(), CalibrateError> {
    use std::path::{Component, Path};
    let plain = |p: &Path| p.components().filter(|c| *c != Component::CurDir).collect::<std::path::PathBuf>();
    for (option, path) in [("--report", args.report.report.as_deref()), ("--pdf", args.report.pdf.as_deref())] {
        let Some(path) = path else { continue };
        let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) else { continue };
        if !parent.is_dir() && plain(parent) != plain(&args.out) {
            return Err(CalibrateError::Usage(format!(
                "{option} {}: its directory {} does not exist (calibrate creates --out, nothing inside it): create it first, or give another path",
                path.display(),
                parent.display()
            )));
        }
    }
    Ok(())
}

/// Runs the command.
///
/// # Errors
/// [`CliError`] from the machine file, the measurements, the calibration or the outputs;
/// [`CalibrateError::Flagged`] (exit status 3) when a physical check failed.
pub fn run(args: &Args) -> Result<(), CliError> {
    crate::cli::paths::calibrate(&crate::cli::paths::CalibrationPaths {
        measurements: &args.measurements,
        machine: args.machine.as_deref(),
        map: args.map.as_deref(),
        out: &args.out,
        report: &args.report,
    })?;
    args.request().prepare()?;
    check_report_dirs(args)?;
    // Before the judgement's trials; prepared again when the outputs are written.
    outputs::refuse_foreign(&args.out, args.force)?;
    if args.certificate.is_some() && !args.report.wanted() {
        return Err(CalibrateError::Usage(
            "--certificate is a page of the report: give --report FILE.html or --pdf FILE.pdf".into(),
        )
        .into());
    }
    if args.verification.is_some() && args.no_monte_carlo {
        return Err(CalibrateError::Usage(
            "--verification states conformity on this calibration's prediction: --no-monte-carlo makes none".into(),
        )
        .into());
    }
    let certificate = args
        .certificate
        .as_deref()
        .map(|path| {
            crate::operations::certificate::prepare(&crate::operations::certificate::CertificateRequest {
                certificate: path,
                measurements: &args.measurements,
                verification: args.verification.as_deref(),
                out: &args.out,
                trials: args.trials,
            })
        })
        .transpose()?;
    let mut config = load(args.machine.as_ref())?;
    if let Some(m) = args.error_model {
        config.budget.error_model = m;
    }
    config.budget.require_characters()?;
    if args.method != Method::Sequential && args.write_flagged {
        return Err(CalibrateError::Usage(
            "--write-flagged writes a flagged sequential calibration: with --method simultaneous or both a flagged measurement writes nothing".into(),
        )
        .into());
    }
    if args.method != Method::Sequential && args.certificate.is_some() {
        return Err(CalibrateError::Usage(
            "--certificate is a page of the sequential calibration's report: give it with --method sequential".into(),
        )
        .into());
    }
    match args.method {
        Method::Sequential => sequential::run(args, &config, certificate.as_ref()).map(|_| ()),
        Method::Simultaneous => simultaneous::run(args, &config).map(|_| ()),
        Method::Both => both::run(args, &config),
    }
}
