//! The paper's sequential calibration of a measured machine ([`calibration`]), the
//! judgement of its measurement, and the Monte Carlo around it, judged first ([`judged`])
//! and written after ([`write_judged`]), so that `--method both` judges both methods before
//! it writes either.

pub mod calibration;

use std::path::PathBuf;

use super::{CalibrateError, CalibrateRequest, Written, outputs, parameter_rows};
use crate::config::MachineConfig;
use crate::machine::Machine;
use crate::operations::Progress;
use crate::operations::calibrate::Calibrated;
use crate::operations::calibrate::certificate::CertificateInputs;
use crate::output::block::machine_block;
use crate::output::calibration::terminal::{render_intake, render_judgement};
use crate::output::calibration::{CalibrationResult, ParameterResult, write};
use crate::output::rundir::{self, RunState};
use crate::program::Method;
use crate::propagation::summary::RunSummary;

/// Writes the calibration's files and the controller's block (as `machine.blk.flagged` when
/// a check failed: the block's fixed layout has no field to carry the mark).
fn write_outputs(
    request: &CalibrateRequest,
    c: &Calibrated,
    result: &CalibrationResult,
    progress: &dyn Progress,
) -> Result<(), CalibrateError> {
    write(&request.out, result, &c.calibrated, &c.measured)?;
    let (block, rounding) = machine_block(&c.calibrated).map_err(CalibrateError::Block)?;
    let name = if c.checks.passed() { outputs::BLOCK } else { outputs::FLAGGED_BLOCK };
    rundir::write_atomic(&request.out.join(name), &block.encode())?;
    progress.note(&format!(
        "controller parameter block: {name} (f32; rounding changed a parameter by at most {rounding:.1e} mm)"
    ));
    // With --method both the directory is complete once the comparison is written.
    if request.method != Method::Both {
        rundir::set_state(&request.out, RunState::Complete)?;
    }
    Ok(())
}

/// The sequential calibration of the measurements into the request's directory, its report
/// opening with `certificate`'s page when one is given.
pub(super) fn run(
    request: &CalibrateRequest,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    let j = judged(request, config, progress)?;
    write_judged(request, config, certificate, j, progress)
}

/// A judged calibration, not yet written: the calibration, its parameter rows and its
/// result (without the parameters and the Monte Carlo).
pub(super) struct Judged {
    c: Calibrated,
    rows: Vec<ParameterResult>,
    result: CalibrationResult,
}

/// What a calibration found that its record states: the physical checks, the judgement, the
/// assembled readings and the conditions the measurement file states.
pub(super) type Found<'a> = (
    &'a crate::judge::checks::Checks,
    &'a crate::judge::Judgement,
    &'a crate::program::intake::Assembled,
    &'a crate::config::conditions::MeasurementConditions,
);

/// The record of a calibration in calibration.json before its parameters and Monte Carlo:
/// the request, the error model of its simulations, and what was found with it.
pub(super) fn record(
    request: &CalibrateRequest,
    config: &MachineConfig,
    assembly: String,
    found: Found<'_>,
) -> CalibrationResult {
    let (checks, judgement, assembled, conditions) = found;
    CalibrationResult {
        schema: "hexcal-calibration/1",
        program: format!("hexcal {}", env!("CARGO_PKG_VERSION")),
        command: request.command.clone(),
        measurements: request.measurements.display().to_string(),
        machine: request.machine_label(),
        error_model: config.budget.error_model,
        assembly,
        flagged: !checks.passed(),
        checks: checks.clone(),
        parameters: Vec::new(),
        judgement: judgement.clone(),
        repeated: assembled.repeated.clone(),
        left_out: assembled.left_out.clone(),
        excluded: request.exclude.clone(),
        monte_carlo: None,
        conditions: conditions.clone(),
        method: None,
        identification: None,
    }
}

/// Calibrates and judges the measurements and prints the intake, the checks and the
/// judgement; nothing is written.
///
/// # Errors
/// [`CalibrateError::Flagged`] (nothing written) when a check failed without
/// `write_flagged`, and every error of the calibration.
pub(super) fn judged(
    request: &CalibrateRequest,
    config: &MachineConfig,
    progress: &dyn Progress,
) -> Result<Judged, CalibrateError> {
    let nominal = Machine::controller(config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    let c = calibration::calibrate_and_judge(config, request)?;
    let rows = parameter_rows(&c.cal, &nominal);
    let result = record(
        request,
        config,
        c.cal.hexapod.assembly().to_string(),
        (&c.checks, &c.judgement, &c.assembled, &c.conditions),
    );
    progress.note(&render_intake(&result));
    super::note_lines(progress, &c.checks.render());
    progress.note(&render_judgement(&c.judgement));
    if !c.checks.passed() && !request.write_flagged {
        return Err(flagged(request, &c, None));
    }
    Ok(Judged { c, rows, result })
}

/// The flagged calibration `c` of the request's measurements, `written` into a directory or
/// not.
fn flagged(request: &CalibrateRequest, c: &Calibrated, written: Option<PathBuf>) -> CalibrateError {
    CalibrateError::Flagged {
        path: request.measurements.clone(),
        checks: Box::new(c.checks.clone()),
        calibration: None,
        hint: c.judgement.flagged().next().map(|p| {
            format!(
                "  the largest normalised residual is {} ({}, z = {:.1}): a gross error in that point?",
                p.name, p.fit, p.z
            )
        }),
        writable: request.method == Method::Sequential,
        written,
    }
}

/// Writes the judged calibration `j` into the request's directory: the Monte Carlo around
/// the measured machine, the outputs, the report (all or nothing: a failure removes what the
/// run wrote).
///
/// # Errors
/// A verification of another measured machine ([`super::certificate::check_measured`]),
/// before anything is removed; every error of the Monte Carlo, the outputs and the report;
/// [`CalibrateError::Flagged`]
/// (exit status 3) after `write_flagged` wrote a flagged calibration.
pub(super) fn write_judged(
    request: &CalibrateRequest,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    j: Judged,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    if let Some((v, file)) = certificate.and_then(|c| c.verification.as_ref().zip(c.verification_file.as_deref())) {
        crate::operations::calibrate::certificate::check_measured(v, file, &j.c.measured)?;
    }
    outputs::prepare(&request.out, request.force)?;
    outputs::discard_on_closed_stdout(&request.out);
    let written = write_prepared(request, config, certificate, j, progress);
    outputs::discard_on_failure(&request.out, written, progress)
}

/// [`write_judged`] after the directory is prepared.
fn write_prepared(
    request: &CalibrateRequest,
    config: &MachineConfig,
    certificate: Option<&CertificateInputs>,
    j: Judged,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    let Judged { c, mut rows, mut result } = j;
    let summary: Option<RunSummary> = if request.no_monte_carlo {
        None
    } else {
        Some(super::montecarlo::run(request, &c.measured, None, &mut rows, progress)?)
    };
    if summary.is_some() {
        result.monte_carlo = Some(request.out.join("montecarlo").display().to_string());
    }
    progress.note("Calibrated parameters (deviation from the controller's model before calibration):");
    progress.note(&crate::output::calibration::render_parameters(&rows));
    result.parameters = rows;
    write_outputs(request, &c, &result, progress)?;
    super::warn_flagged_residuals(&c.judgement, progress);
    progress.note(&format!(
        "calibration written to {} (the calibrated machine file: calibrated.toml)",
        request.out.display()
    ));
    let written = Written { result, summary, measured: c.measured.clone() };
    // With --method both the report shows both calibrations, once the comparison is made.
    if request.report.wanted() && request.method != Method::Both {
        super::report::deliver(request, config, &written, certificate, None, progress)?;
    }
    if !c.checks.passed() {
        return Err(flagged(request, &c, Some(request.out.clone())));
    }
    Ok(written)
}
