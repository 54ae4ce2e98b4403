//! `--method simultaneous`: the simultaneous calibration of a measurement ([`calibration`]),
//! judged, then the Monte Carlo around the measured machine by the same method, the outputs
//! and the report.

pub mod calibration;

use super::{CalibrateError, CalibrateRequest, Written, outputs, parameter_rows};
use crate::config::MachineConfig;
use crate::machine::Machine;
use crate::operations::Progress;
use crate::output::block::machine_block;
use crate::output::calibration::terminal::{render_identification, render_intake, render_judgement};
use crate::output::calibration::{render_parameters, write};
use crate::output::rundir::{self, RunState};
use crate::program::Method;

pub use calibration::Calibrated;

/// Runs the simultaneous calibration of the measurements into the request's directory.
///
/// # Errors
/// Every error of the calibration, the Monte Carlo, the outputs and the report.
pub(super) fn run(
    request: &CalibrateRequest,
    config: &MachineConfig,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    write_judged(request, config, calibration::calibrate_and_judge(config, request)?, progress)
}

/// Writes the judged calibration `c` into the request's directory: the Monte Carlo around
/// the measured machine, the outputs, the report (all or nothing).
///
/// # Errors
/// Every error of the Monte Carlo, the outputs and the report.
pub(super) fn write_judged(
    request: &CalibrateRequest,
    config: &MachineConfig,
    c: Calibrated,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    let nominal = Machine::controller(config).map_err(|e| CalibrateError::Procedure(e.into()))?;
    outputs::prepare(&request.out, request.force)?;
    outputs::discard_on_closed_stdout(&request.out);
    let written = write_prepared(request, config, c, &nominal, progress);
    outputs::discard_on_failure(&request.out, written, progress)
}

/// [`write_judged`] after the directory is prepared.
fn write_prepared(
    request: &CalibrateRequest,
    config: &MachineConfig,
    c: Calibrated,
    nominal: &Machine,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    let mut rows = parameter_rows(&c.cal.calibration, nominal);
    let struts = calibration::identified(&c.cal);
    let assembly = c.cal.calibration.hexapod.assembly().to_string();
    let mut result =
        super::sequential::record(request, config, assembly, (&c.checks, &c.judgement, &c.assembled, &c.conditions));
    result.method = Some("simultaneous".into());
    result.identification = Some(struts.clone());
    progress.note(&render_intake(&result));
    progress.note(&render_identification(c.poses.poses.len(), &struts));
    progress.note(&render_judgement(&c.judgement));
    let mut summary = None;
    if !request.no_monte_carlo {
        let mc = super::montecarlo::run(request, &c.measured, Some(&c.poses.commanded), &mut rows, progress)?;
        result.monte_carlo = Some(request.out.join("montecarlo").display().to_string());
        summary = Some(mc);
    }
    progress.note("Calibrated parameters (deviation from the controller's model before calibration):");
    progress.note(&render_parameters(&rows));
    result.parameters = rows;
    write(&request.out, &result, &c.calibrated, &c.measured)?;
    let (block, rounding) = machine_block(&c.calibrated).map_err(CalibrateError::Block)?;
    rundir::write_atomic(&request.out.join(outputs::BLOCK), &block.encode())?;
    progress.note(&format!(
        "controller parameter block: machine.blk (f32; rounding changed a parameter by at most {rounding:.1e} mm)"
    ));
    rundir::set_state(&request.out, RunState::Complete)?;
    super::warn_flagged_residuals(&c.judgement, progress);
    progress.note(&format!(
        "calibration written to {} (the calibrated machine file: calibrated.toml)",
        request.out.display()
    ));
    let written = Written { result, summary, measured: c.measured };
    if request.report.wanted() && request.method != Method::Both {
        super::report::deliver(request, config, &written, None, None, progress)?;
    }
    Ok(written)
}
