//! `hexcal calibrate FILE`: the sequential calibration of a measured machine, the judgement
//! of its measurement, and the Monte Carlo around it (docs/MEASUREMENTS.md).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use hexcal_core::calibration::{Calibration, CalibrationError, calibrate};

use crate::cli::simulate::{SimulateError, check_failures, print_summary, simulate, start_threads};
use crate::cli::{CliError, load};
use crate::config::MachineConfig;
use crate::judge::machine::{calibrated_config, gauge_points_pr, kinematics, measured_config};
use crate::judge::residuals::{ResidualError, residuals};
use crate::judge::{DEFAULT_JUDGE_TRIALS, Judgement, expected, judge};
use crate::machine::Machine;
use crate::machine::params;
use crate::output::block::machine_block;
use crate::output::calibration::{CalibrationResult, ParameterResult, write};
use crate::output::error::OutputError;
use crate::output::rundir::{self, RunState};
use crate::procedure::budget::{ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::program::intake::{Assembled, IntakeError, Reading, Units, assemble, csv_file, dataset};
use crate::program::program;
use crate::propagation::run::Options;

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
    /// The error model of the judging simulation and the Monte Carlo around the measured
    /// machine (docs/ERROR_MODEL.md); default: the machine file's `budget.error_model`.
    #[arg(long, value_enum)]
    pub error_model: Option<crate::config::Preset>,
    /// The report.
    #[command(flatten)]
    pub report: crate::cli::report::ReportArgs,
}

/// Why a calibration could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// The options are out of range.
    #[error("{0}")]
    Usage(String),
    /// The measurement file (or the name map) is unusable.
    #[error(transparent)]
    Intake(#[from] IntakeError),
    /// The measurement program cannot be made from the machine file.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The calibration failed on these measurements.
    #[error("{}: calibration: {source}", path.display())]
    Calibration {
        /// The measurement file.
        path: PathBuf,
        /// The core's error.
        source: CalibrationError<f64>,
    },
    /// The residuals could not be recomputed.
    #[error(transparent)]
    Residuals(#[from] ResidualError),
    /// The measured machine cannot be simulated (to judge the residuals).
    #[error("simulating the measured machine: {0}")]
    Simulation(Box<ProcedureError>),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The calibrated machine's parameter block cannot be built.
    #[error("parameter block of the calibrated machine: {0}")]
    Block(crate::output::block::BlockExportError),
    /// The Monte Carlo around the measured machine failed.
    #[error("Monte Carlo around the measured machine: {0}")]
    MonteCarlo(Box<SimulateError>),
}

impl From<CalibrateError> for CliError {
    fn from(e: CalibrateError) -> Self {
        Self::Calibrate(Box::new(e))
    }
}

/// The readings of `path`: a dataset when it is JSON, else a tracker CSV; names mapped.
fn read(path: &Path, units: Option<Units>, map: Option<&PathBuf>) -> Result<Vec<Reading>, IntakeError> {
    let head = crate::program::intake::read_bounded(path)?;
    let mut readings = if dataset::is_dataset(&head) {
        if units.is_some() {
            return Err(IntakeError::Units {
                path: path.into(),
                reason: "a dataset is in mm; --units applies to CSV files".into(),
            });
        }
        dataset::read(path)?
    } else {
        csv_file::read(path, units)?
    };
    if let Some(map_path) = map {
        let map = csv_file::read_map(map_path)?;
        for r in &mut readings {
            if let Some(to) = map.get(&r.name) {
                r.name.clone_from(to);
            }
        }
    }
    Ok(readings)
}

fn parameter_rows(cal: &Calibration<f64>, nominal: &Machine) -> Vec<ParameterResult> {
    let got = cal.hexapod.to_parameters();
    let was = nominal.hexapod.to_parameters();
    (0..got.len())
        .map(|i| ParameterResult {
            name: params::name(i),
            unit: params::unit(i).into(),
            calibrated: got[i],
            nominal: was[i],
            deviation: got[i] - was[i],
            u: None,
            low95: None,
            high95: None,
        })
        .collect()
}

/// The terminal table of the parameters.
fn render_parameters(rows: &[ParameterResult]) -> String {
    let mut out = String::from(
        "parameter      unit       calibrated     deviation µm    u µm   95 % interval of the true value\n",
    );
    for r in rows {
        let scale = if r.unit == "rad" { 1e6 } else { 1e3 };
        let u = r.u.map_or("-".to_owned(), |u| format!("{:.2}", u * scale));
        let interval = match (r.low95, r.high95) {
            (Some(a), Some(b)) => format!("[{a:.6}, {b:.6}]"),
            _ => "-".into(),
        };
        let unit = if r.unit == "rad" { "rad (µrad)" } else { "mm (µm)" };
        let _ = writeln!(
            out,
            "{:<14} {:<10} {:>13.6} {:>12.2} {:>8} {interval}",
            r.name,
            unit,
            r.calibrated,
            r.deviation * scale,
            u
        );
    }
    out
}

/// The terminal table of the judgement.
fn render_judgement(j: &Judgement) -> String {
    let mut out = format!(
        "Fit residuals against the budget (simulated: {} trials of the measured machine; a step is flagged above the 99.5th percentile of its RMS)\n",
        j.trials
    );
    out += "step                       points   RMS µm   max µm  expected µm  limit µm\n";
    for s in &j.steps {
        let flag = if s.flagged { "  FLAGGED" } else { "" };
        let _ = writeln!(
            out,
            "{:<26} {:>6} {:>8.2} {:>8.2} {:>12.2} {:>9.2}{flag}",
            s.step,
            s.points,
            s.rms_mm * 1e3,
            s.max_mm * 1e3,
            s.expected_rms_mm * 1e3,
            s.limit_mm * 1e3
        );
    }
    let _ = writeln!(
        out,
        "\nLargest normalised residuals (|z| > {:.2} is an outlier at a {} % false-alarm rate over the whole measurement):",
        j.threshold,
        j.false_alarm * 100.0
    );
    for p in j.points.iter().take(5) {
        let flag = if p.flagged { "  OUTLIER" } else { "" };
        let _ = writeln!(
            out,
            "  {:<18} {:<24} residual {:>9.2} µm  σ {:>7.2} µm  z {:>7.2}{flag}",
            p.name,
            p.fit,
            p.residual_mm * 1e3,
            p.sigma_mm * 1e3,
            p.z
        );
    }
    out
}

fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// Prepares the output directory: refuses one holding another calibration unless `force`.
fn prepare(dir: &Path, force: bool) -> Result<(), OutputError> {
    const OURS: [&str; 6] =
        ["calibrated.toml", "measured.toml", "calibration.json", "parameters.csv", "residuals.csv", "machine.blk"];
    std::fs::create_dir_all(dir).map_err(OutputError::io("creating the directory", dir))?;
    let used: Vec<PathBuf> = OURS.iter().map(|n| dir.join(n)).filter(|p| p.exists()).collect();
    if !used.is_empty() {
        if !force {
            return Err(OutputError::DirectoryInUse { path: dir.to_path_buf(), holds: "another calibration".into() });
        }
        for p in &used {
            std::fs::remove_file(p).map_err(OutputError::io("removing the earlier calibration's", p))?;
        }
    }
    rundir::prepare(dir, force, None)
}

struct Calibrated {
    assembled: Assembled,
    cal: Calibration<f64>,
    judgement: Judgement,
    calibrated: MachineConfig,
    measured: MachineConfig,
}

fn calibrate_and_judge(config: &MachineConfig, args: &Args) -> Result<Calibrated, CalibrateError> {
    let program = program(config)?;
    let readings = read(&args.measurements, args.units, args.map.as_ref())?;
    let assembled = assemble(&args.measurements, &program, &readings, &args.exclude, config.plan.fixture_offset_mm)?;
    let cal = calibrate(&assembled.input)
        .map_err(|source| CalibrateError::Calibration { path: args.measurements.clone(), source })?;
    let measured_residuals = residuals(&assembled.input, &assembled.kept, &cal)?;
    let k = kinematics(&cal, gauge_points_pr(&assembled.input));
    let measured = measured_config(config, &k, &cal, &assembled.input);
    let data = PerfectDataset::build(&measured).map_err(|e| CalibrateError::Simulation(Box::new(e)))?;
    let model = ErrorModel::new(&measured.budget, Sources::All);
    let judgement = judge(&measured_residuals, &expected(&data, &model, args.judge_trials, args.seed));
    let when = format!("from {}", args.measurements.display());
    let calibrated = calibrated_config(config, &k, &when);
    Ok(Calibrated { assembled, cal, judgement, calibrated, measured })
}

/// Runs the command.
///
/// # Errors
/// [`CliError`] from the machine file, the measurements, the calibration or the outputs.
pub fn run(args: &Args) -> Result<(), CliError> {
    if args.judge_trials < 100 || args.judge_trials > 1_000_000 {
        return Err(CalibrateError::Usage("--judge-trials must be between 100 and 1000000".into()).into());
    }
    if args.no_monte_carlo && args.no_acceptance {
        return Err(CalibrateError::Usage("--no-acceptance does nothing with --no-monte-carlo".into()).into());
    }
    if let Some(t) = args.threads {
        start_threads(t).map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?;
    }
    let mut config = load(args.machine.as_ref())?;
    if let Some(m) = args.error_model {
        config.budget.error_model = m;
    }
    let nominal = Machine::controller(&config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    let c = calibrate_and_judge(&config, args)?;
    prepare(&args.out, args.force).map_err(CalibrateError::from)?;
    let mut rows = parameter_rows(&c.cal, &nominal);
    let mut summary = None;
    let mut result = CalibrationResult {
        schema: "hexcal-calibration/1",
        program: format!("hexcal {}", env!("CARGO_PKG_VERSION")),
        command: command_line(),
        measurements: args.measurements.display().to_string(),
        machine: args.machine.as_ref().map_or("built-in default".into(), |p| p.display().to_string()),
        assembly: c.cal.hexapod.assembly().to_string(),
        parameters: Vec::new(),
        judgement: c.judgement.clone(),
        repeated: c.assembled.repeated.clone(),
        left_out: c.assembled.left_out.clone(),
        excluded: args.exclude.clone(),
        monte_carlo: None,
    };
    print_intake(&result);
    println!("{}", render_judgement(&c.judgement));
    if !args.no_monte_carlo {
        let dir = args.out.join("montecarlo");
        let opts = Options {
            trials: args.trials,
            seed: args.seed,
            out: Some(dir.clone()),
            force: args.force,
            acceptance: !args.no_acceptance,
            progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            ..Options::default()
        };
        println!("Monte Carlo around the measured machine ({} trials, outputs in {}):", args.trials, dir.display());
        let mc = simulate(&c.measured, &opts)
            .map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?
            .ok_or_else(|| CalibrateError::Usage("the Monte Carlo gave no summary".into()))?;
        print_summary(&mc);
        check_failures(&mc).map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?;
        for (row, p) in rows.iter_mut().zip(&mc.parameters) {
            row.set_uncertainty(&p.monte_carlo);
        }
        result.monte_carlo = Some(dir.display().to_string());
        summary = Some(mc);
    }
    println!("Calibrated parameters (deviation from the controller's model before calibration):");
    println!("{}", render_parameters(&rows));
    result.parameters = rows;
    write(&args.out, &result, &c.calibrated, &c.measured).map_err(CalibrateError::from)?;
    let (block, rounding) = machine_block(&c.calibrated).map_err(CalibrateError::Block)?;
    rundir::write_atomic(&args.out.join("machine.blk"), &block.encode()).map_err(CalibrateError::from)?;
    println!(
        "controller parameter block: machine.blk (f32; rounding changed a parameter by at most {rounding:.1e} mm)"
    );
    rundir::set_state(&args.out, RunState::Complete).map_err(CalibrateError::from)?;
    let flagged = c.judgement.flagged().count() + c.judgement.steps.iter().filter(|s| s.flagged).count();
    if flagged > 0 {
        eprintln!(
            "warning: {flagged} flagged residual(s) or step(s) (see above and residuals.csv); exclude a bad point with --exclude NAME only if the measurement of it was faulty"
        );
    }
    println!("calibration written to {} (the calibrated machine file: calibrated.toml)", args.out.display());
    if args.report.wanted() {
        let plots = args.out.join("montecarlo");
        let report = crate::output::html::Report {
            config: &c.measured,
            summary: summary.as_ref(),
            calibration: Some(&result),
            plots_dir: Some(&plots),
            command: &result.command,
        };
        crate::cli::report::deliver(&args.report, &report)?;
    }
    Ok(())
}

fn print_intake(r: &CalibrationResult) {
    println!("Calibrating {} (machine file: {})", r.measurements, r.machine);
    println!("assembly mode at home: {}", r.assembly);
    if !r.repeated.is_empty() {
        let worst = r.repeated.iter().map(|p| p.spread_mm).fold(0.0, f64::max);
        println!(
            "{} points measured more than once (means used; largest spread {:.2} µm)",
            r.repeated.len(),
            worst * 1e3
        );
    }
    for l in &r.left_out {
        println!("left out: {l}");
    }
    println!();
}
