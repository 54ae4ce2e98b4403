//! `hexcal calibrate --method sequential`: the paper's sequential calibration of a measured
//! machine, the judgement of its measurement, and the Monte Carlo around it, judged first
//! ([`judged`]) and written after ([`write_judged`]), so that `--method both` judges both
//! methods before it writes either.

use std::path::PathBuf;

use super::{Args, CalibrateError, command_line, outputs, render};
use crate::cli::CliError;
use crate::config::MachineConfig;
use crate::machine::Machine;
use crate::operations::calibrate::{Calibrated, calibrate_and_judge, parameter_rows};
use crate::operations::certificate::CertificateInputs;
use crate::operations::limits;
use crate::operations::simulate::run_options;
use crate::output::block::machine_block;
use crate::output::calibration::{CalibrationResult, ParameterResult, write};
use crate::output::rundir::{self, RunState};
use crate::program::Method;
use crate::propagation::summary::RunSummary;

/// The Monte Carlo around the measured machine: its summary, with each row's uncertainty set.
fn monte_carlo(args: &Args, c: &Calibrated, rows: &mut [ParameterResult]) -> Result<RunSummary, CalibrateError> {
    let dir = args.out.join("montecarlo");
    let opts = super::monte_carlo_options(args);
    outln!("Monte Carlo around the measured machine ({} trials, outputs in {}):", args.trials, dir.display());
    if let Some(warning) = limits::interval_warning(args.trials) {
        eprintln!("{warning}");
    }
    let mc = run_options(&c.measured, &opts, &crate::cli::Terminal::new())
        .map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?
        .ok_or_else(|| CalibrateError::Usage("the Monte Carlo gave no summary".into()))?;
    out!("{}", crate::output::terminal::render_run(&mc));
    if let Some(warning) = limits::failures(&mc).map_err(|e| CalibrateError::MonteCarlo(Box::new(e.into())))? {
        eprintln!("{warning}");
    }
    for (row, p) in rows.iter_mut().zip(&mc.parameters) {
        row.set_uncertainty(&p.monte_carlo);
    }
    Ok(mc)
}

/// Writes the calibration's files and the controller's block (as `machine.blk.flagged` when
/// a check failed: the block's fixed layout has no field to carry the mark).
fn write_outputs(args: &Args, c: &Calibrated, result: &CalibrationResult) -> Result<(), CalibrateError> {
    write(&args.out, result, &c.calibrated, &c.measured)?;
    let (block, rounding) = machine_block(&c.calibrated).map_err(CalibrateError::Block)?;
    let name = if c.checks.passed() { "machine.blk" } else { "machine.blk.flagged" };
    rundir::write_atomic(&args.out.join(name), &block.encode())?;
    outln!("controller parameter block: {name} (f32; rounding changed a parameter by at most {rounding:.1e} mm)");
    // With --method both the directory is complete once the comparison is written.
    if args.method != Method::Both {
        rundir::set_state(&args.out, RunState::Complete)?;
    }
    Ok(())
}

/// The sequential calibration of the measurements into `args.out`, its report opening with
/// `certificate`'s page when one is given.
pub(super) fn run(
    args: &Args,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
) -> Result<CalibrationResult, CliError> {
    write_judged(args, config, certificate, judged(args, config)?)
}

/// A judged calibration, not yet written: the calibration, its parameter rows and its
/// result (without the parameters and the Monte Carlo).
pub(super) struct Judged {
    c: Calibrated,
    rows: Vec<ParameterResult>,
    result: CalibrationResult,
}

/// Calibrates and judges the measurements and prints the intake, the checks and the
/// judgement; nothing is written.
///
/// # Errors
/// [`CalibrateError::Flagged`] (nothing written) when a check failed without
/// `--write-flagged`, and every error of the calibration.
pub(super) fn judged(args: &Args, config: &MachineConfig) -> Result<Judged, CliError> {
    let nominal = Machine::controller(config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    let c = calibrate_and_judge(config, &args.request())?;
    let rows = parameter_rows(&c.cal, &nominal);
    let result = CalibrationResult {
        schema: "hexcal-calibration/1",
        program: format!("hexcal {}", env!("CARGO_PKG_VERSION")),
        command: command_line(),
        measurements: args.measurements.display().to_string(),
        machine: args.machine.as_ref().map_or("built-in default".into(), |p| p.display().to_string()),
        assembly: c.cal.hexapod.assembly().to_string(),
        flagged: !c.checks.passed(),
        checks: c.checks.clone(),
        parameters: Vec::new(),
        judgement: c.judgement.clone(),
        repeated: c.assembled.repeated.clone(),
        left_out: c.assembled.left_out.clone(),
        excluded: args.exclude.clone(),
        monte_carlo: None,
        conditions: c.conditions.clone(),
        method: None,
        identification: None,
    };
    render::print_intake(&result);
    out!("{}", c.checks.render());
    outln!("{}", render::render_judgement(&c.judgement));
    if !c.checks.passed() && !args.write_flagged {
        return Err(flagged(args, &c, None));
    }
    Ok(Judged { c, rows, result })
}

/// The flagged calibration `c` of `args`' measurements, `written` into a directory or not.
fn flagged(args: &Args, c: &Calibrated, written: Option<PathBuf>) -> CliError {
    CalibrateError::Flagged {
        path: args.measurements.clone(),
        checks: Box::new(c.checks.clone()),
        calibration: None,
        hint: c.judgement.flagged().next().map(|p| {
            format!(
                "  the largest normalised residual is {} ({}, z = {:.1}): a gross error in that point?",
                p.name, p.fit, p.z
            )
        }),
        writable: args.method == Method::Sequential,
        written,
    }
    .into()
}

/// Writes the judged calibration `j` into `args.out`: the Monte Carlo around the measured
/// machine, the outputs, the report.
///
/// # Errors
/// Every error of the Monte Carlo, the outputs and the report; [`CalibrateError::Flagged`]
/// (exit status 3) after `--write-flagged` wrote a flagged calibration.
pub(super) fn write_judged(
    args: &Args,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    j: Judged,
) -> Result<CalibrationResult, CliError> {
    outputs::prepare(&args.out, args.force)?;
    outputs::discard_on_closed_stdout(&args.out);
    outputs::discard_on_failure(&args.out, write_prepared(args, config, certificate, j))
}

/// [`write_judged`] after the directory is prepared.
fn write_prepared(
    args: &Args,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    j: Judged,
) -> Result<CalibrationResult, CliError> {
    let Judged { c, mut rows, mut result } = j;
    let summary = if args.no_monte_carlo { None } else { Some(monte_carlo(args, &c, &mut rows)?) };
    if summary.is_some() {
        result.monte_carlo = Some(args.out.join("montecarlo").display().to_string());
    }
    outln!("Calibrated parameters (deviation from the controller's model before calibration):");
    outln!("{}", crate::output::calibration::render_parameters(&rows));
    result.parameters = rows;
    write_outputs(args, &c, &result)?;
    let outliers = c.judgement.flagged().count() + c.judgement.steps.iter().filter(|s| s.flagged).count();
    if outliers > 0 {
        eprintln!(
            "warning: {outliers} flagged residual(s) or step(s) (see above and residuals.csv); exclude a bad point with --exclude NAME only if the measurement of it was faulty"
        );
    }
    outln!("calibration written to {} (the calibrated machine file: calibrated.toml)", args.out.display());
    if args.report.wanted() {
        report(args, config, certificate, &c, &result, summary.as_ref())?;
    }
    if !c.checks.passed() {
        return Err(flagged(args, &c, Some(args.out.clone())));
    }
    Ok(result)
}

/// The report of the written calibration `c` (`result`), opening with `certificate`'s page
/// when one is given.
fn report(
    args: &Args,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    c: &Calibrated,
    result: &CalibrationResult,
    summary: Option<&RunSummary>,
) -> Result<(), CliError> {
    let plots = args.out.join("montecarlo");
    let correlations = match summary {
        Some(_) if certificate.is_some() => {
            crate::output::html::certificate::largest_correlations(&plots.join("correlation.csv"), 5)
                .map_err(CalibrateError::from)?
        }
        _ => Vec::new(),
    };
    if let Some(inputs) = certificate {
        let cert = &inputs.certificate;
        let missing = cert.missing(&cert.environment);
        if !missing.is_empty() {
            eprintln!(
                "warning: the certificate lacks {} field(s) ISO/IEC 17025 §7.8 requires (listed on its page): {}",
                missing.len(),
                missing.join(", ")
            );
        }
        for expired in cert.expired() {
            eprintln!("warning: {expired} (stated on the certificate page)");
        }
        if let (Some(v), Some(s)) = (&inputs.verification, summary) {
            crate::operations::certificate::check_prediction(v, s)?;
        }
    }
    let page = certificate.map(|inputs| crate::output::html::certificate::CertificatePage {
        certificate: &inputs.certificate,
        environment: &inputs.certificate.environment,
        from: &inputs.from,
        verification: inputs.verification.as_ref().zip(inputs.verification_file.as_deref()),
        calibration: result,
        summary,
        correlations: &correlations,
        machine_name: &config.name,
    });
    let report = crate::output::html::Report {
        certificate: page.as_ref(),
        config: &c.measured,
        summary,
        calibration: Some(result),
        plots_dir: Some(&plots),
        command: &result.command,
        verification: None,
    };
    // All or nothing: a PDF that cannot be printed leaves no report of a calibration that is
    // then removed, and an earlier file at --report as it was.
    for line in crate::cli::report::deliver_all_or_nothing(&args.report, &report)? {
        outln!("{line}");
    }
    Ok(())
}
