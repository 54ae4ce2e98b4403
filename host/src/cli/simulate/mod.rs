//! `hexcal simulate`: the arguments of the Monte Carlo propagation on a machine, made into
//! the request of [`crate::operations::simulate`] (or of [`crate::operations::resume`] with
//! `--resume`), and the run printed: its summary first (what was run, the headline figures,
//! every flag), then the full tables.

mod compared;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::deferred::Deferred;
use crate::cli::{CliError, load};
use crate::config::{MachineConfig, Preset};
use crate::operations::limits::{self, start_threads};
use crate::operations::resume::ResumeRequest;
use crate::operations::simulate::{self, Compared, SimulateError, SimulateRequest};
use crate::output::error::OutputError;
use crate::output::headline::{Ran, render_ran};
use crate::output::terminal::render_run;
use crate::procedure::budget::render;
use crate::propagation::summary::RunSummary;
use compared::{heading, print_methods, print_models, print_second, run_second, sides};

/// Arguments of `hexcal simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Number of trials (not with --adaptive, which decides it as it runs).
    #[arg(long, default_value_t = 10_000, conflicts_with = "adaptive")]
    pub trials: u64,
    /// Master seed: the same seed gives the same numbers on any number of threads.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// GUM S1 §7.9 adaptive procedure (blocks of 10⁴ trials until --digits significant
    /// digits of every u, mean and interval end, and of every acceptance figure's p95, are
    /// stable) instead of a fixed number of trials.
    #[arg(long)]
    pub adaptive: bool,
    /// Significant digits of u behind the numerical tolerance δ (GUM S1 §7.9.2): the §8
    /// validation's δ and the adaptive procedure's stopping rule (1 to 4).
    #[arg(long, default_value_t = crate::propagation::validation::DEFAULT_DIGITS,
          value_parser = clap::value_parser!(u32).range(1..=4))]
    pub digits: u32,
    /// With --adaptive: run until the parameters' interval ends are stable to δ/5 as well, so
    /// that the GUM S1 §8 validation can be assessed (up to 1,000 blocks, 10⁷ trials).
    #[arg(long, requires = "adaptive")]
    pub validate: bool,
    /// Output directory for summary.json, parameters.csv, correlation.csv, trials.bin.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the outputs of an earlier run in the --out directory (without it, a directory
    /// holding another run's outputs is refused).
    #[arg(long)]
    pub force: bool,
    /// Run only shard k/n of the trial indices (k from 0), for `hexcal merge`; `slurm` takes
    /// k and n from a SLURM array job, `k8s` from a Kubernetes Indexed Job (docs/CLUSTER.md).
    /// `{k}` in --out is replaced by the shard's index.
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
    /// Continue the interrupted run in DIR from its last complete trial, with the options and
    /// machine it was started with; the outputs are those of an uninterrupted run (two
    /// compared runs, `--method both` or `--error-model both`: from the first run's DIR).
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["machine", "trials", "seed", "adaptive", "out", "shard", "no_contributions", "no_acceptance", "export_dataset", "force", "method", "drift_um_per_h", "station_bias_ppm", "digits", "validate", "error_model"]
    )]
    pub resume: Option<PathBuf>,
    /// The calibration method of the trials: the paper's sequential method, the simultaneous
    /// identification from the machine file's pose set ([plan.simultaneous]), or both on
    /// identical trials, compared (docs/METHODS.md; the simultaneous run's outputs go to
    /// `simultaneous/` in --out).
    #[arg(long, value_enum, default_value_t = Method::Sequential)]
    pub method: Method,
    /// The error model of the trials: the paper's (every component drawn afresh at every
    /// reading), the physical one (each component by its character in `[budget]`, one
    /// machine realisation per trial), or both on the same trials, compared (the physical
    /// run's outputs go to `physical/` in --out); default: the machine file's
    /// `budget.error_model` (docs/ERROR_MODEL.md).
    #[arg(long, value_enum)]
    pub error_model: Option<ErrorModelChoice>,
    /// Systematic effect: every strut grows at this rate during the calibration measurement
    /// (thermal drift), µm per hour (docs/METHODS.md); negative values as
    /// `--drift-um-per-h -50` or `--drift-um-per-h=-50`.
    #[arg(long, value_name = "UM_PER_H", default_value_t = 0.0, allow_negative_numbers = true)]
    pub drift_um_per_h: f64,
    /// Systematic effect: tracker station 1 (used by the sequential sweeps of struts 3–5)
    /// reads distances too long by this, parts per million (negative: too short).
    #[arg(long, value_name = "PPM", default_value_t = 0.0, allow_negative_numbers = true)]
    pub station_bias_ppm: f64,
    /// The report.
    #[command(flatten)]
    pub report: crate::cli::report::ReportArgs,
}

/// The calibration method of `hexcal simulate` (and of `plan` and `calibrate`).
pub use crate::program::Method;

/// The error model of `hexcal simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ErrorModelChoice {
    /// The paper's model.
    Paper,
    /// The physical model.
    Physical,
    /// Both, compared.
    Both,
}

pub use crate::cli::shard::parse_shard;

impl Args {
    /// The paths the arguments name besides the output directory.
    #[must_use]
    pub fn paths(&self) -> crate::cli::paths::RunPaths<'_> {
        crate::cli::paths::RunPaths {
            machine: self.machine.as_deref(),
            resume: self.resume.as_deref(),
            export_dataset: self.export_dataset.as_deref(),
            report: &self.report,
        }
    }

    /// The request of the run these arguments ask for (`--error-model both`: the paper's run
    /// first, compared with the physical model's after it).
    #[must_use]
    pub fn request(&self) -> SimulateRequest {
        SimulateRequest {
            trials: self.trials,
            seed: self.seed,
            threads: self.threads,
            adaptive: self.adaptive,
            digits: self.digits,
            validate: self.validate,
            out: self.out.clone(),
            force: self.force,
            shard: self.shard,
            contributions: !self.no_contributions,
            acceptance: !self.no_acceptance,
            export_dataset: self.export_dataset.clone(),
            method: self.method,
            compare_models: self.error_model == Some(ErrorModelChoice::Both),
            drift_um_per_h: self.drift_um_per_h,
            station_bias_ppm: self.station_bias_ppm,
            report: self.report.wanted(),
            plots_dir: None,
        }
    }
}

/// Runs the command: builds the request, runs the propagation and prints its tables.
///
/// # Errors
/// [`CliError`] from the machine file or the run.
pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(dir) = &args.resume {
        return resume(&args, dir);
    }
    let mut request = args.request();
    request.check()?;
    let out = request.out_dir();
    crate::cli::paths::simulate(&args.paths(), out.as_deref())?;
    start_threads(args.threads).map_err(SimulateError::from)?;
    let config = configured(&args)?;
    if let Some(warning) = request.interval_warning() {
        eprintln!("{warning}");
    }
    if let Some(path) = &request.export_dataset {
        simulate::export_dataset(&config, &request)?;
        outln!("perfect dataset written to {}", path.display());
        return Ok(());
    }
    // Without an output directory, the report's plots are drawn into a scratch directory.
    let scratch = (args.report.wanted() && out.is_none())
        .then(|| std::env::temp_dir().join(format!("hexcal-report-plots-{}", std::process::id())));
    if let Some(d) = &scratch {
        std::fs::create_dir_all(d)
            .map_err(OutputError::io("creating the directory", d))
            .map_err(SimulateError::from)?;
    }
    request.plots_dir = scratch.clone();
    out!("{}", render_ran(&ran(&args, &config, out.as_deref())));
    // The operation's notes wait until the summary is printed: it comes first.
    let progress = Deferred::new();
    let started = Instant::now();
    let summary = match simulate::run(&config, &request, &progress) {
        Ok(Some(summary)) => summary,
        Ok(None) => {
            progress.release();
            outln!("\nshard written to {}", out.map(|p| p.display().to_string()).unwrap_or_default());
            return Ok(());
        }
        Err(e) => {
            progress.release();
            return Err(e.into());
        }
    };
    let first_seconds = started.elapsed().as_secs_f64();
    // Two compared runs: the second before the summary, which states both sides' figures.
    let second = match run_second(&config, &request, &summary, &progress) {
        Ok(s) => s,
        Err(e) => {
            progress.release();
            return Err(e);
        }
    };
    match &second {
        Some(c) => crate::cli::summary::print_compared(sides(&summary, &c.compared)),
        None => crate::cli::summary::print_run(&summary, &[]),
    }
    progress.release();
    out!("{}", render(&config.budget));
    out!("{}", render_run(&summary));
    outln!("{} trials in {:.1} s", summary.trials, first_seconds);
    if let Some(dir) = &out {
        outln!("results written to {}", dir.display());
    }
    if let Some(plots) = out.as_ref().or(scratch.as_ref()) {
        let delivered =
            if args.report.wanted() { deliver_report(&args.report, &config, &summary, plots) } else { Ok(()) };
        if let Some(d) = &scratch {
            let _ = std::fs::remove_dir_all(d);
        }
        delivered?;
    }
    // The second's section and the comparison before the first's failures are judged, so
    // that the directory is complete (as a single run's) whatever the judgement.
    if let Some(c) = &second {
        print_second(&config, c)?;
    }
    check_failures(&summary)
}

/// The machine file (or the built-in machine) with the error model `--error-model` asks
/// for, its budget checked for the characters the physical model needs.
fn configured(args: &Args) -> Result<MachineConfig, CliError> {
    let mut config = load(args.machine.as_ref())?;
    match args.error_model {
        Some(ErrorModelChoice::Paper | ErrorModelChoice::Both) => config.budget.error_model = Preset::Paper,
        Some(ErrorModelChoice::Physical) => config.budget.error_model = Preset::Physical,
        None => {}
    }
    let mut physical = config.budget.clone();
    physical.error_model =
        if args.error_model == Some(ErrorModelChoice::Both) { Preset::Physical } else { physical.error_model };
    physical.require_characters()?;
    Ok(config)
}

/// What the run is, as the summary's first lines state it.
fn ran<'a>(args: &'a Args, config: &'a MachineConfig, out: Option<&'a Path>) -> Ran<'a> {
    let mut options = Vec::new();
    let mut option = |on: bool, text: String| {
        if on {
            options.push(text);
        }
    };
    option(args.no_acceptance, "no acceptance tests (--no-acceptance)".into());
    option(args.no_contributions, "no contribution runs (--no-contributions)".into());
    option(args.validate, format!("run until the §8 validation can be assessed ({} digits)", args.digits));
    option(args.drift_um_per_h != 0.0, format!("strut drift {} µm/h during the measurement", args.drift_um_per_h));
    option(args.station_bias_ppm != 0.0, format!("station 1 reads {} ppm long", args.station_bias_ppm));
    if let Some((k, n)) = args.shard {
        options.push(format!("shard {k} of {n} (hexcal merge combines the shards)"));
    }
    let error_model = if args.error_model == Some(ErrorModelChoice::Both) {
        "paper, then physical on the same trials (compared below)".to_string()
    } else {
        config.budget.error_model.name().to_string()
    };
    Ran {
        command: "simulate".into(),
        config,
        machine_file: args.machine.as_deref(),
        method: args.method,
        error_model,
        trials: (!args.adaptive).then_some(args.trials),
        seed: args.seed,
        out,
        options,
    }
}

/// `--resume DIR`: the interrupted run continued, its summary and tables printed.
fn resume(args: &Args, dir: &std::path::Path) -> Result<(), CliError> {
    crate::cli::paths::simulate(&args.paths(), None)?;
    start_threads(args.threads).map_err(SimulateError::from)?;
    outln!(
        "Summary\n  run:     simulate --resume {}: the interrupted run continued with the machine and options it was started with",
        dir.display()
    );
    let progress = Deferred::new();
    let started = Instant::now();
    let resumed = crate::operations::resume::run(ResumeRequest { dir }, &progress);
    let resumed = match resumed {
        Ok(r) => r,
        Err(e) => {
            progress.release();
            return Err(e.into());
        }
    };
    let Some(summary) = resumed.summary else {
        progress.release();
        outln!("shard resumed and written to {}", dir.display());
        return Ok(());
    };
    match &resumed.compared {
        Some(c) => crate::cli::summary::print_compared(sides(&summary, c)),
        None => crate::cli::summary::print_run(&summary, &[]),
    }
    progress.release();
    out!("{}", render_run(&summary));
    outln!("{} trials in {:.1} s (resumed)", summary.trials, started.elapsed().as_secs_f64());
    outln!("results written to {}", dir.display());
    if args.report.wanted() {
        let config = MachineConfig::from_file(&dir.join("machine.toml"))?;
        deliver_report(&args.report, &config, &summary, dir)?;
    }
    if let Some(c) = &resumed.compared {
        outln!("{}", heading(c));
        match c {
            Compared::Methods(c) => print_methods(c)?,
            Compared::Models(c) => print_models(c)?,
        }
    }
    check_failures(&summary)
}

/// Prints the warning about a run's failed trials, or fails it above the limit.
fn check_failures(summary: &RunSummary) -> Result<(), CliError> {
    if let Some(warning) = limits::failures(summary).map_err(SimulateError::from)? {
        eprintln!("{warning}");
    }
    Ok(())
}

/// Writes the report of a finished run whose plots are in `plots`.
///
/// # Errors
/// [`CliError::Report`].
fn deliver_report(
    args: &crate::cli::report::ReportArgs,
    config: &MachineConfig,
    summary: &RunSummary,
    plots: &std::path::Path,
) -> Result<(), CliError> {
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let report = crate::output::html::Report {
        certificate: None,
        config,
        summary: Some(summary),
        calibration: None,
        plots_dir: Some(plots),
        command: &command,
        verification: None,
        methods: None,
    };
    Ok(crate::cli::report::deliver(args, &report)?)
}
