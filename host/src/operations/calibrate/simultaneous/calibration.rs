//! The simultaneous calibration of a measurement: the frames and the spindle as the
//! sequential method finds them, the joints and initial lengths identified at once from the
//! pose set's measured poses (docs/METHODS.md), and the residuals judged against the budget by
//! simulation of the measured machine.

use hexcal_core::calibration::SimultaneousCalibration;

use crate::config::MachineConfig;
use crate::judge::checks::Checks;
use crate::judge::checks::geometry::{self, Context};
use crate::judge::machine::{calibrated_config, gauge_points_pr_of, kinematics, measured_config};
use crate::judge::simultaneous::{calibrate_poses, expected_simultaneous, residuals_simultaneous};
use crate::judge::{Judgement, judge};
use crate::machine::Machine;
use crate::operations::calibrate::{CalibrateError, CalibrateRequest};
use crate::output::calibration::StrutIdentified;
use crate::procedure::budget::Sources;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::poseset::PoseSet;
use crate::program::intake::poses::{MeasuredPoses, check_displacements, for_program, measured_poses};
use crate::program::intake::{Assembled, assemble};
use crate::program::{Method, program_for, program_union};
use crate::propagation::setup::TrialSetup;

/// The calibration and what was found with it.
pub struct Calibrated {
    /// The calibration input assembled from the readings.
    pub assembled: Assembled,
    /// The measured poses of the pose set, and their commanded poses.
    pub poses: MeasuredPoses,
    /// The calibration.
    pub cal: SimultaneousCalibration<f64>,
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

/// The simultaneous calibration of the request's measurements against `config`, its
/// physical checks and the judgement of its residuals by simulation of the measured machine;
/// nothing is written.
///
/// # Errors
/// [`CalibrateError::Flagged`] (nothing written) when a check failed, and every error of
/// the calibration.
pub fn calibrate_and_judge(config: &MachineConfig, args: &CalibrateRequest) -> Result<Calibrated, CalibrateError> {
    let path = &args.measurements;
    let union = program_union(config)?;
    let program = program_for(config, Method::Simultaneous)?;
    let read = crate::program::intake::read::read(path, args.units, args.map.as_deref(), &union)?;
    let units = read.units;
    let (readings, aside) = for_program(path, &union, &program, read.readings)?;
    let names: std::collections::BTreeSet<&str> = program.points().map(|(_, p)| p.name.as_str()).collect();
    let (exclude, unused): (Vec<String>, Vec<String>) =
        args.exclude.iter().cloned().partition(|n| names.contains(n.as_str()) || !union_has(&union, n));
    let mut assembled = assemble(path, &program, &readings, &exclude, config.plan.fixture_offset_mm)?;
    if aside > 0 {
        assembled.left_out.push(format!("{aside} points of the sequential plan: not used by this method"));
    }
    assembled.left_out.extend(unused.iter().map(|n| format!("--exclude {n}: not used by this method")));
    let poses = measured_poses(path, &program, &mut assembled, &exclude)?;
    // A dataset's displacement readings must be this program's commanded ones.
    check_displacements(path, &poses, &read.pose_displacements_mm)?;
    // The same physical checks of the readings as the sequential flow (frames, gauge
    // distances, repeats), before the identification.
    let mut checks = Checks::default();
    geometry::check(&Context { config, assembled: &assembled, units }, &mut checks);
    let flagged = |checks: Checks| CalibrateError::Flagged {
        path: path.clone(),
        checks: Box::new(checks),
        calibration: None,
        hint: None,
        writable: false,
        written: None,
    };
    if !checks.passed() {
        return Err(flagged(checks));
    }
    let start = Machine::controller(config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    let cal = calibrate_poses(&assembled.input, &poses.poses, &start.hexapod)
        .map_err(|source| CalibrateError::Simultaneous { path: path.clone(), source })?;
    let measured_residuals =
        residuals_simultaneous(&assembled.input, &assembled.kept, &poses.poses, &poses.kept, &cal)?;
    let triangles = poses.poses.iter().map(|p| p.platform_points);
    let k = kinematics(&cal.calibration, gauge_points_pr_of(triangles, &assembled.input));
    let mut measured = measured_config(config, &k, &cal.calibration, &assembled.input);
    // Station 0 alone measures the pose set; the machine file's further stations stay where
    // it puts them (the simulation plans the sequential sweeps from them, which this
    // method's trials do not use).
    let measured_stations = measured.plan.stations.len();
    measured.plan.stations.extend(config.plan.stations.iter().skip(measured_stations).cloned());
    let data = PerfectDataset::build(&measured).map_err(|e| CalibrateError::Simulation(Box::new(e)))?;
    let set = PoseSet::build(&data.procedure, poses.commanded.clone())
        .map_err(|e| CalibrateError::Simulation(Box::new(e)))?;
    let acceptance = !args.no_monte_carlo && !args.no_acceptance;
    crate::operations::calibrate::cone_refusal(crate::operations::simulate::check_cones(&measured, acceptance, &data))?;
    let setup = TrialSetup::without_tests(&data, &measured.budget, Sources::All);
    let expected = expected_simultaneous(&data, &set, &setup.model, args.judge_trials, args.seed);
    let ctx = Context { config, assembled: &assembled, units };
    crate::judge::checks::result::check(&ctx, &cal.calibration, Some(&expected.parameter_rms), &mut checks);
    let judgement = judge(&measured_residuals, &expected);
    crate::judge::gross::check(&judgement, &mut checks);
    if !checks.passed() {
        return Err(flagged(checks));
    }
    let when = format!("from {} by simultaneous identification", path.display());
    let calibrated = calibrated_config(config, &k, &when);
    Ok(Calibrated { assembled, poses, cal, judgement, checks, calibrated, measured, conditions: read.conditions })
}

fn union_has(union: &crate::program::Program, name: &str) -> bool {
    union.points().any(|(_, p)| p.name == name)
}

/// Each strut's identification, as calibration.json records it.
pub fn identified(cal: &SimultaneousCalibration<f64>) -> Vec<StrutIdentified> {
    cal.identification
        .struts
        .iter()
        .enumerate()
        .map(|(strut, s)| StrutIdentified {
            strut,
            iterations: s.iterations,
            rms_mm: s.rms_mm,
            singular_values: s.singular_values,
        })
        .collect()
}
