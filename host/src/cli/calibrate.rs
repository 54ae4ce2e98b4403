//! `hexcal calibrate FILE`: the arguments of [`crate::operations::calibrate`] (the
//! calibration of a measured machine by the sequential method, the simultaneous
//! identification or both, the judgement of its measurement, the Monte Carlo around it, its
//! outputs and report; docs/MEASUREMENTS.md), parsed into the request, and the operation's
//! lines printed after the calibration's one-screen summary.

use std::path::PathBuf;

use crate::cli::deferred::Deferred;
use crate::cli::{CliError, load};
use crate::config::MachineConfig;
use crate::judge::DEFAULT_JUDGE_TRIALS;
use crate::operations::calibrate::{CalibrateRequest, Finished};
use crate::output::calibration::summary::{calibration_flags, render_calibration, render_conformity};
use crate::output::headline::{self, Ran, render_figures, render_flags, render_ran};
use crate::output::headline_compared::{compared_flags, render_compared_figures};
use crate::program::Method;
use crate::program::intake::Units;

pub use crate::operations::calibrate::CalibrateError;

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
            machine: self.machine.clone(),
            out: self.out.clone(),
            force: self.force,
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
            report: self.report.targets(),
            certificate: self.certificate.clone(),
            verification: self.verification.clone(),
            command: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }
}

impl From<CalibrateError> for CliError {
    fn from(e: CalibrateError) -> Self {
        Self::Calibrate(Box::new(e))
    }
}

/// Runs the command: the summary's lines of what is run, the calibration (its lines held),
/// then the summary's figures and flags, then the held lines.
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
    let request = args.request();
    request.prepare()?;
    let mut config = load(args.machine.as_ref())?;
    if let Some(m) = args.error_model {
        config.budget.error_model = m;
    }
    config.budget.require_characters()?;
    out!("{}", render_ran(&ran(args, &config)));
    let progress = Deferred::new();
    let finished = crate::operations::calibrate::run(&config, &request, &progress);
    if let Ok(f) = &finished {
        print_summary(f);
    }
    progress.release();
    finished.map(|_| ()).map_err(CliError::from)
}

/// What the calibration is, as the summary's first lines state it.
fn ran<'a>(args: &'a Args, config: &'a MachineConfig) -> Ran<'a> {
    let mut options = vec![format!("{} simulated trials judge the residuals", args.judge_trials)];
    if !args.exclude.is_empty() {
        options.push(format!("{} point(s) excluded (--exclude)", args.exclude.len()));
    }
    if args.no_acceptance {
        options.push("no acceptance tests (--no-acceptance)".into());
    }
    if let Some(c) = &args.certificate {
        options.push(format!("certificate {}", c.display()));
    }
    Ran {
        command: format!("calibrate {}", args.measurements.display()),
        config,
        machine_file: args.machine.as_deref(),
        method: args.method,
        error_model: config.budget.error_model.name().into(),
        trials: Some(if args.no_monte_carlo { 0 } else { args.trials }),
        seed: args.seed,
        out: Some(&args.out),
        options,
    }
}

/// The summary's figures and flags: per method, the calibration and its Monte Carlo's
/// headline figures (two methods: each labelled, both sides' figures on one line each); the
/// conformity its certificate states; every flag; then a blank line.
fn print_summary(finished: &Finished) {
    let label = |m: Method| if m == Method::Sequential { "sequential" } else { "simultaneous" };
    let own = |w: &crate::operations::calibrate::Written| {
        let mut own = calibration_flags(&w.result);
        own.extend(w.summary.iter().flat_map(headline::flags));
        own
    };
    let mut flags = Vec::new();
    if let [(m0, w0), (m1, w1)] = finished.written.as_slice() {
        for (m, w) in [(m0, w0), (m1, w1)] {
            let lines = render_calibration(&w.result);
            out!("{}", lines.lines().map(|l| format!("  {} {}\n", label(*m), l.trim_start())).collect::<String>());
        }
        if let (Some(s0), Some(s1)) = (&w0.summary, &w1.summary) {
            out!("{}", render_compared_figures([(label(*m0), s0), (label(*m1), s1)]));
        }
        flags = compared_flags([label(*m0), label(*m1)], [own(w0), own(w1)]);
    } else {
        for (_, w) in &finished.written {
            out!("{}", render_calibration(&w.result));
            if let Some(s) = &w.summary {
                out!("{}", render_figures(s));
            }
            flags.extend(own(w));
        }
    }
    if let Some((file, conformity)) = &finished.conformity {
        let (line, more) = render_conformity(file, conformity);
        out!("{line}");
        flags.extend(more);
    }
    out!("{}", render_flags(&flags));
    outln!("{}\n", headline::SUMMARY_END);
}
