//! `hexcal calibrate --method simultaneous`: the frames and the spindle as the sequential
//! method finds them, the joints and initial lengths identified at once from the pose set's
//! measured poses (docs/METHODS.md), the residuals judged against the budget by simulation
//! of the measured machine, and the Monte Carlo around it by the same method.

use std::fmt::Write as _;

use hexcal_core::Pose;
use hexcal_core::calibration::SimultaneousCalibration;

use super::outputs::prepare;
use super::render::{print_intake, render_judgement};
use super::{Args, command_line};
use crate::cli::CliError;
use crate::config::MachineConfig;
use crate::judge::checks::Checks;
use crate::judge::checks::geometry::{self, Context};
use crate::judge::machine::{calibrated_config, gauge_points_pr_of, kinematics, measured_config};
use crate::judge::simultaneous::{calibrate_poses, expected_simultaneous, residuals_simultaneous};
use crate::judge::{Judgement, judge};
use crate::machine::Machine;
use crate::operations::calibrate::{CalibrateError, parameter_rows};
use crate::operations::limits;
use crate::operations::simulate::run_options;
use crate::output::block::machine_block;
use crate::output::calibration::render_parameters;
use crate::output::calibration::{CalibrationResult, StrutIdentified, write};
use crate::output::rundir::{self, RunState};
use crate::procedure::budget::Sources;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::poseset::PoseSet;
use crate::program::intake::poses::{MeasuredPoses, for_program, measured_poses};
use crate::program::intake::{Assembled, assemble};
use crate::program::{Method, program_for, program_union};
use crate::propagation::run::Options;
use crate::propagation::setup::TrialSetup;

/// The calibration and what was found with it.
pub(super) struct Calibrated {
    assembled: Assembled,
    poses: MeasuredPoses,
    cal: SimultaneousCalibration<f64>,
    judgement: Judgement,
    checks: Checks,
    calibrated: MachineConfig,
    measured: MachineConfig,
    conditions: crate::config::conditions::MeasurementConditions,
}

fn calibrate_and_judge(config: &MachineConfig, args: &Args) -> Result<Calibrated, CalibrateError> {
    let path = &args.measurements;
    let union = program_union(config)?;
    let program = program_for(config, Method::Simultaneous)?;
    let read = crate::program::intake::read::read(path, args.units, args.map.as_deref(), &union)?;
    let (units, conditions) = (read.units, read.conditions);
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
    Ok(Calibrated { assembled, poses, cal, judgement, checks, calibrated, measured, conditions })
}

fn union_has(union: &crate::program::Program, name: &str) -> bool {
    union.points().any(|(_, p)| p.name == name)
}

fn identified(cal: &SimultaneousCalibration<f64>) -> Vec<StrutIdentified> {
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

/// The terminal lines of the identification at the measured poses.
fn render_identification(poses: usize, struts: &[StrutIdentified]) -> String {
    let mut out = format!(
        "Simultaneous identification from {poses} measured poses (singular values of the column-scaled Jacobian at the identified model and the measured poses):\n"
    );
    out += "strut  iterations  RMS residual µm  smallest σ  largest σ\n";
    for s in struts {
        let _ = writeln!(
            out,
            "{:>5} {:>11} {:>16.2} {:>11.4} {:>10.3}",
            s.strut,
            s.iterations,
            s.rms_mm * 1e3,
            s.singular_values[0],
            s.singular_values[6]
        );
    }
    out
}

/// The Monte Carlo around the measured machine by simultaneous identification from the
/// kept poses; fills the rows' uncertainties.
fn monte_carlo(
    args: &Args,
    measured: &MachineConfig,
    commanded: &[Pose<f64>],
    rows: &mut [crate::output::calibration::ParameterResult],
) -> Result<(String, crate::propagation::summary::RunSummary), CliError> {
    let dir = args.out.join("montecarlo");
    let opts = Options {
        simultaneous: true,
        linear: false,
        pose_set: Some(commanded.to_vec()),
        ..super::monte_carlo_options(args)
    };
    outln!("Monte Carlo around the measured machine ({} trials, outputs in {}):", args.trials, dir.display());
    let mc = run_options(measured, &opts, &crate::cli::Terminal::new())
        .map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?
        .ok_or_else(|| CalibrateError::Usage("the Monte Carlo gave no summary".into()))?;
    out!("{}", crate::output::terminal::render_run(&mc));
    if let Some(warning) = limits::failures(&mc).map_err(|e| CalibrateError::MonteCarlo(Box::new(e.into())))? {
        eprintln!("{warning}");
    }
    for (row, p) in rows.iter_mut().zip(&mc.parameters) {
        row.set_uncertainty(&p.monte_carlo);
    }
    Ok((dir.display().to_string(), mc))
}

/// Runs the simultaneous calibration of the measurements into `args.out`.
pub(super) fn run(args: &Args, config: &MachineConfig) -> Result<CalibrationResult, CliError> {
    write_judged(args, config, judged(config, args)?)
}

/// The simultaneous calibration of the measurements, checked and judged; nothing is written.
///
/// # Errors
/// [`CalibrateError::Flagged`] (nothing written) when a check failed, and every error of
/// the calibration.
pub(super) fn judged(config: &MachineConfig, args: &Args) -> Result<Calibrated, CalibrateError> {
    calibrate_and_judge(config, args)
}

/// Writes the judged calibration `c` into `args.out`: the Monte Carlo around the measured
/// machine, the outputs, the report.
///
/// # Errors
/// Every error of the Monte Carlo, the outputs and the report.
pub(super) fn write_judged(args: &Args, config: &MachineConfig, c: Calibrated) -> Result<CalibrationResult, CliError> {
    let nominal = Machine::controller(config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    prepare(&args.out, args.force)?;
    super::outputs::discard_on_closed_stdout(&args.out);
    super::outputs::discard_on_failure(&args.out, write_prepared(args, c, &nominal))
}

/// [`write_judged`] after the directory is prepared.
fn write_prepared(args: &Args, c: Calibrated, nominal: &Machine) -> Result<CalibrationResult, CliError> {
    let mut rows = parameter_rows(&c.cal.calibration, nominal);
    let struts = identified(&c.cal);
    let mut result = CalibrationResult {
        schema: "hexcal-calibration/1",
        program: format!("hexcal {}", env!("CARGO_PKG_VERSION")),
        command: command_line(),
        measurements: args.measurements.display().to_string(),
        machine: args.machine.as_ref().map_or("built-in default".into(), |p| p.display().to_string()),
        assembly: c.cal.calibration.hexapod.assembly().to_string(),
        flagged: false,
        checks: c.checks.clone(),
        parameters: Vec::new(),
        judgement: c.judgement.clone(),
        repeated: c.assembled.repeated.clone(),
        left_out: c.assembled.left_out.clone(),
        excluded: args.exclude.clone(),
        monte_carlo: None,
        conditions: c.conditions.clone(),
        method: Some("simultaneous".into()),
        identification: Some(struts.clone()),
    };
    print_intake(&result);
    outln!("{}", render_identification(c.poses.poses.len(), &struts));
    outln!("{}", render_judgement(&c.judgement));
    let mut summary = None;
    if !args.no_monte_carlo {
        let (dir, mc) = monte_carlo(args, &c.measured, &c.poses.commanded, &mut rows)?;
        result.monte_carlo = Some(dir);
        summary = Some(mc);
    }
    outln!("Calibrated parameters (deviation from the controller's model before calibration):");
    outln!("{}", render_parameters(&rows));
    result.parameters = rows;
    write(&args.out, &result, &c.calibrated, &c.measured).map_err(CalibrateError::from)?;
    let (block, rounding) = machine_block(&c.calibrated).map_err(CalibrateError::Block)?;
    rundir::write_atomic(&args.out.join("machine.blk"), &block.encode()).map_err(CalibrateError::from)?;
    outln!("controller parameter block: machine.blk (f32; rounding changed a parameter by at most {rounding:.1e} mm)");
    rundir::set_state(&args.out, RunState::Complete).map_err(CalibrateError::from)?;
    let flagged = c.judgement.flagged().count() + c.judgement.steps.iter().filter(|s| s.flagged).count();
    if flagged > 0 {
        eprintln!(
            "warning: {flagged} flagged residual(s) or step(s) (see above and residuals.csv); exclude a bad point with --exclude NAME only if the measurement of it was faulty"
        );
    }
    outln!("calibration written to {} (the calibrated machine file: calibrated.toml)", args.out.display());
    if args.report.wanted() {
        let plots = args.out.join("montecarlo");
        let report = crate::output::html::Report {
            certificate: None,
            verification: None,
            config: &c.measured,
            summary: summary.as_ref(),
            calibration: Some(&result),
            plots_dir: Some(&plots),
            command: &result.command,
        };
        // All or nothing: a PDF that cannot be printed leaves no report of a calibration that is
        // then removed, and an earlier file at --report as it was.
        for line in crate::cli::report::deliver_all_or_nothing(&args.report, &report)? {
            outln!("{line}");
        }
    }
    Ok(result)
}
