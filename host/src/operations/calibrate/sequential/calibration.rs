//! The sequential calibration of a measurement: read, assembled into the calibration input,
//! checked physically, calibrated, and its residuals judged by simulation of the measured
//! machine (docs/MEASUREMENTS.md).

use hexcal_core::calibration::{Calibration, calibrate_with};

use crate::config::MachineConfig;
use crate::judge::checks::geometry::{self, Context};
use crate::judge::checks::{Checks, result};
use crate::judge::machine::{calibrated_config, gauge_points_pr, kinematics, measured_config};
use crate::judge::residuals::residuals;
use crate::judge::{Judgement, expected, judge};
use crate::machine::Machine;
use crate::operations::calibrate::{CalibrateError, CalibrateRequest};
use crate::procedure::budget::Sources;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::program::intake::poses::{unused_names, unused_note};
use crate::program::intake::{Assembled, assemble, read};
use crate::program::{Method, program_for, program_union};
use crate::propagation::setup::TrialSetup;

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
            let diagnosis = crate::operations::calibrate::diagnose::without_one(
                &args.measurements,
                &program,
                &read.readings,
                &args.exclude,
                config,
                &options,
            );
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
        crate::operations::calibrate::cone_refusal(crate::operations::simulate::check_cones(
            &measured, acceptance, data,
        ))?;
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
