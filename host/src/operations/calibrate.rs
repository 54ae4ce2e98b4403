//! The `calibrate` operation's sequential calibration: a measurement read, assembled into the
//! calibration input, checked physically, calibrated, and its residuals judged by simulation
//! of the measured machine (docs/MEASUREMENTS.md); `diagnose.rs` finds the point without
//! which a failed calibration succeeds. The run's trial counts and threads are checked by
//! [`crate::operations::limits`].

mod diagnose;

use std::path::PathBuf;

use hexcal_core::calibration::{Calibration, CalibrationError, calibrate_with};

use crate::config::MachineConfig;
use crate::judge::checks::geometry::{self, Context};
use crate::judge::checks::{Checks, result};
use crate::judge::machine::{calibrated_config, gauge_points_pr, kinematics, measured_config};
use crate::judge::residuals::{ResidualError, residuals};
use crate::judge::{Judgement, expected, judge};
use crate::machine::{Machine, params};
use crate::operations::limits;
use crate::operations::simulate::SimulateError;
use crate::output::calibration::ParameterResult;
use crate::output::error::OutputError;
use crate::procedure::budget::Sources;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::program::intake::poses::{unused_names, unused_note};
use crate::program::intake::{Assembled, IntakeError, Units, assemble, read};
use crate::program::{Method, program_for, program_union};
use crate::propagation::limits::{TrialUse, check_trials};
use crate::propagation::setup::TrialSetup;

/// A calibration of a measurement: what to read, how to judge it, and the Monte Carlo around
/// the measured machine.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CalibrateRequest {
    /// The measurements: a tracker CSV or a hexcal dataset.
    pub measurements: PathBuf,
    /// Units of a CSV without a `# units:` line.
    pub units: Option<Units>,
    /// The lab's point names renamed to hexcal's by this CSV.
    pub map: Option<PathBuf>,
    /// Points left out.
    pub exclude: Vec<String>,
    /// Monte Carlo trials around the measured machine.
    pub trials: u64,
    /// Trials of the simulation that predicts the residuals.
    pub judge_trials: u64,
    /// Master seed of both simulations.
    pub seed: u64,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// Skip the Monte Carlo around the measured machine.
    pub no_monte_carlo: bool,
    /// Skip the simulated acceptance tests in the Monte Carlo.
    pub no_acceptance: bool,
    /// Calibrate (and write the outputs of) a measurement that failed a physical check.
    pub write_flagged: bool,
    /// The calibration method.
    pub method: Method,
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
    #[error("{}: calibration: {source}{diagnosis}", path.display())]
    Calibration {
        /// The measurement file.
        path: PathBuf,
        /// The core's error.
        source: CalibrationError<f64>,
        /// The point without which the calibration succeeds, when one is found
        /// (`; without SWEEP2.10.G1 …`), or empty.
        diagnosis: String,
    },
    /// The measurement failed a physical check (docs/MEASUREMENTS.md, exit status 3).
    #[error("{}: {}the calibration is flagged: {} physical check(s) failed:\n{}{}{}", path.display(), calibration.as_ref().map_or(String::new(), |c| format!("calibration: {c}; ")), checks.failed(), checks.render_failures(), hint.as_ref().map_or(String::new(), |h| format!("{h}\n")), flagged_outcome(written.as_deref(), *writable))]
    Flagged {
        /// The measurement file.
        path: PathBuf,
        /// The checks.
        checks: Box<Checks>,
        /// The calibration's own error, when it failed too.
        calibration: Option<String>,
        /// The judgement's largest outlier, when it names one (`; the largest normalised
        /// residual is …`), or which half of `--method both` was flagged, or `None`.
        hint: Option<String>,
        /// Whether `--write-flagged` could have written the outputs (the sequential method
        /// alone: with `--method simultaneous` or `both` a flagged measurement writes nothing).
        writable: bool,
        /// The output directory, when `--write-flagged` wrote the outputs.
        written: Option<PathBuf>,
    },
    /// The simultaneous calibration failed on these measurements.
    #[error("{}: simultaneous calibration: {source}", path.display())]
    Simultaneous {
        /// The measurement file.
        path: PathBuf,
        /// The core's error.
        source: Box<hexcal_core::calibration::SimultaneousError<f64>>,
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
    /// The certificate file is unusable.
    #[error(transparent)]
    Certificate(#[from] crate::config::certificate::CertificateError),
    /// The output directory holds what a calibration may not replace, `--force` or not.
    #[error("{} holds {holds}: {remedy}", path.display())]
    NotReplaced {
        /// The directory.
        path: PathBuf,
        /// What it holds.
        holds: String,
        /// What to do.
        remedy: &'static str,
    },
    /// The physical model cannot sample the measured machine's errors (a joint cone too
    /// narrow for its struts): refused before the judgement.
    #[error("the measured machine: {0}")]
    Cone(#[from] crate::procedure::budget::physical::ConeError),
    /// The Monte Carlo around the measured machine failed.
    #[error("Monte Carlo around the measured machine: {0}")]
    MonteCarlo(Box<SimulateError>),
}

/// The last line of a flagged calibration's message: what was written, and how the
/// outputs could be written when they were not.
fn flagged_outcome(written: Option<&std::path::Path>, writable: bool) -> String {
    match written {
        Some(d) => format!("the outputs in {} are marked as flagged: do not load them into a controller", d.display()),
        None if writable => "nothing was written (--write-flagged writes the outputs, marked as flagged)".to_owned(),
        None => "nothing was written".to_owned(),
    }
}

/// The parameter rows of `cal` against the controller's model `nominal`, without
/// uncertainties.
#[must_use]
pub fn parameter_rows(cal: &Calibration<f64>, nominal: &Machine) -> Vec<ParameterResult> {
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

/// A sequential calibration of a measurement, and what was found with it.
#[derive(Debug)]
pub struct Calibrated {
    /// The calibration input assembled from the readings.
    pub assembled: Assembled,
    /// The calibration.
    pub cal: Calibration<f64>,
    /// The judgement of its residuals.
    pub judgement: Judgement,
    /// The physical checks.
    pub checks: Checks,
    /// The calibrated machine file.
    pub calibrated: MachineConfig,
    /// The measured machine (the truth of the simulations around it).
    pub measured: MachineConfig,
    /// The conditions of the measurement the file's header lines state.
    pub conditions: crate::config::conditions::MeasurementConditions,
}

/// The sequential calibration of the request's measurements against `config` (the machine
/// file of the measurement program), its physical checks and the judgement of its residuals
/// by simulation of the measured machine.
///
/// # Errors
/// [`CalibrateError`]: unusable measurements, a failed calibration (with the point without
/// which it succeeds, when one is found), a failed physical check.
pub fn calibrate_and_judge(config: &MachineConfig, args: &CalibrateRequest) -> Result<Calibrated, CalibrateError> {
    let program = program_union(config)?;
    let read = read::read(&args.measurements, args.units, args.map.as_deref(), &program)?;
    let mut assembled =
        assemble(&args.measurements, &program, &read.readings, &args.exclude, config.plan.fixture_offset_mm)?;
    let unused = unused_names(&program_for(config, Method::Sequential)?, &read.readings);
    if !unused.is_empty() {
        let why = "not used by the sequential method (--method simultaneous or both uses them)";
        assembled.left_out.push(unused_note(&unused, "the pose set", why));
    }
    let ctx = Context { config, assembled: &assembled, units: read.units };
    let mut checks = Checks::default();
    geometry::check(&ctx, &mut checks);
    let flagged = |checks: Checks, calibration: Option<String>| CalibrateError::Flagged {
        path: args.measurements.clone(),
        checks: Box::new(checks),
        calibration,
        hint: None,
        writable: args.method == Method::Sequential,
        written: None,
    };
    // A measurement that fails a check of its readings is not calibrated: what follows would
    // only repeat the failure (unless --write-flagged asks for the outputs).
    if !checks.passed() && !args.write_flagged {
        return Err(flagged(checks, None));
    }
    let nominal = Machine::controller(config).map_err(ProcedureError::from)?;
    let options = crate::procedure::dataset::calibration_options(config, &nominal.hexapod)?;
    let cal = match calibrate_with(&assembled.input, &options) {
        Ok(cal) => cal,
        Err(source) if !checks.passed() => return Err(flagged(checks, Some(source.to_string()))),
        Err(source) => {
            let diagnosis =
                diagnose::without_one(&args.measurements, &program, &read.readings, &args.exclude, config, &options);
            return Err(CalibrateError::Calibration { path: args.measurements.clone(), source, diagnosis });
        }
    };
    let measured_residuals = residuals(&assembled.input, &assembled.kept, &cal)?;
    let k = kinematics(&cal, gauge_points_pr(&assembled.input));
    let measured = measured_config(config, &k, &cal, &assembled.input);
    let data = PerfectDataset::build(&measured);
    if let Ok(data) = &data {
        // Before the judgement, which would sample form surfaces outside a narrow cone.
        let acceptance = !args.no_monte_carlo && !args.no_acceptance;
        cone_refusal(crate::operations::simulate::check_cones(&measured, acceptance, data))?;
    }
    let expected = data.map(|data| {
        let setup = TrialSetup::without_tests(&data, &measured.budget, Sources::All);
        expected(&data, &setup.model, args.judge_trials, args.seed)
    });
    result::check(&ctx, &cal, expected.as_ref().ok().map(|e| &e.parameter_rms), &mut checks);
    let expected = match expected {
        Ok(e) => e,
        // A machine that failed a check may be one no plan runs on: the checks say why.
        Err(_) if !checks.passed() => return Err(flagged(checks, None)),
        Err(e) => return Err(CalibrateError::Simulation(Box::new(e))),
    };
    let judgement = judge(&measured_residuals, &expected);
    crate::judge::gross::check(&judgement, &mut checks);
    let mut when = format!("from {}", args.measurements.display());
    if !checks.passed() {
        when += &format!(
            " — FLAGGED: {} physical check(s) failed, not for a controller (calibration.json lists them)",
            checks.failed()
        );
    }
    let calibrated = calibrated_config(config, &k, &when);
    Ok(Calibrated { assembled, cal, judgement, checks, calibrated, measured, conditions: read.conditions })
}

/// A cone refused by [`crate::operations::simulate::check_cones`] as calibrate's own error.
///
/// # Errors
/// [`CalibrateError::Cone`], or [`CalibrateError::MonteCarlo`] for another refusal.
pub fn cone_refusal(checked: Result<(), SimulateError>) -> Result<(), CalibrateError> {
    match checked {
        Err(SimulateError::Cone(e)) => Err(CalibrateError::Cone(e)),
        Err(e) => Err(CalibrateError::MonteCarlo(Box::new(e))),
        Ok(()) => Ok(()),
    }
}

/// Fewest trials of the Monte Carlo around the measured machine: its intervals decide which
/// corrections are significant, and with fewer than this they are noise (simulate accepts 2,
/// a run whose figures are only explored, not marked on a calibration).
pub const MIN_CALIBRATE_TRIALS: u64 = 100;

/// Refuses a `--trials` count the Monte Carlo around the measured machine cannot use, with
/// calibrate's own advice (it has no `--shard`).
fn check_monte_carlo_trials(trials: u64) -> Result<(), CalibrateError> {
    use crate::propagation::limits::MAX_TRIALS;
    if trials > MAX_TRIALS {
        return Err(CalibrateError::Usage(format!(
            "--trials {trials} is more than the {MAX_TRIALS} one run holds: give at most {MAX_TRIALS}, or run the Monte Carlo around the measured machine (measured.toml in --out, written with --no-monte-carlo) with `hexcal simulate --machine DIR/measured.toml --shard k/n` and `hexcal merge`"
        )));
    }
    // Calibrate's own minimum first: the general bound (2 trials) would name a count that is
    // then refused.
    if trials < MIN_CALIBRATE_TRIALS {
        return Err(CalibrateError::Usage(format!(
            "--trials {trials} is too few for the calibration's uncertainties: at least {MIN_CALIBRATE_TRIALS} (the 95 % intervals decide which corrections are significant; 2,000 make their ends meaningful, GUM S1 §7.2.2)"
        )));
    }
    check_trials("--trials", trials, TrialUse::OnDisk).map_err(|e| CalibrateError::Usage(e.to_string()))?;
    Ok(())
}

impl CalibrateRequest {
    /// Refuses trial counts the runs cannot use and options that do nothing together, and
    /// starts the worker threads the request asks for.
    ///
    /// # Errors
    /// [`CalibrateError::Usage`], [`CalibrateError::MonteCarlo`] for threads that cannot start.
    pub fn prepare(&self) -> Result<(), CalibrateError> {
        let args = self;
        check_trials("--judge-trials", args.judge_trials, TrialUse::Judge)
            .map_err(|e| CalibrateError::Usage(e.to_string()))?;
        if !args.no_monte_carlo {
            check_monte_carlo_trials(args.trials)?;
        }
        if args.no_monte_carlo && args.no_acceptance {
            return Err(CalibrateError::Usage("--no-acceptance does nothing with --no-monte-carlo".into()));
        }
        if let Some(t) = args.threads {
            limits::start_threads(Some(t)).map_err(|e| CalibrateError::MonteCarlo(Box::new(e.into())))?;
        }
        Ok(())
    }
}
