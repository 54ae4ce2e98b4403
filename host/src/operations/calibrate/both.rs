//! `--method both`: the sequential calibration into the output directory, the simultaneous
//! one into its `simultaneous/`, and the two side by side (`methods.csv`, written last;
//! [`crate::output::agreement`]), then the report showing both. Both are judged before
//! either is written: a flagged half (exit status 3) leaves the directory as it was.

use super::{CalibrateError, CalibrateRequest, Written, outputs};
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::output::agreement::{
    AGREEMENT_FALSE_ALARM, DISAGREEMENT_CHECK, compare, disagreements, paired, records, render,
};
use crate::output::html::agreement::MethodsCompared;
use crate::output::rundir::{RunState, set_state, write_atomic};

/// Runs both calibrations and their comparison; the sequential and the simultaneous
/// calibration as written.
///
/// # Errors
/// Every error of either calibration, of the comparison and of the report;
/// [`CalibrateError::Flagged`] when either half is flagged or the two disagree grossly.
pub(super) fn run(
    request: &CalibrateRequest,
    config: &MachineConfig,
    progress: &dyn Progress,
) -> Result<(Written, Written), CalibrateError> {
    progress.note("== the sequential calibration ==\n");
    let seq = super::sequential::judged(request, config, progress)?;
    let sim_request = CalibrateRequest { out: request.out.join(outputs::SIMULTANEOUS), ..request.clone() };
    let sim = super::simultaneous::calibration::calibrate_and_judge(config, &sim_request).map_err(|mut e| {
        if let CalibrateError::Flagged { hint, .. } = &mut e {
            *hint = Some(
                "  (the simultaneous identification's half of --method both: the sequential calibration was not written either)"
                    .into(),
            );
        }
        e
    })?;
    let seq = super::sequential::write_judged(request, config, None, seq, progress)?;
    // A failure after the sequential half was written removes both halves.
    let finished = finish(request, config, &sim_request, &seq, sim, progress);
    outputs::discard_on_failure(&request.out, finished, progress).map(|sim| (seq, sim))
}

/// The simultaneous half written, the comparison and the report, after the sequential half
/// (`seq`); the simultaneous half as written.
fn finish(
    request: &CalibrateRequest,
    config: &MachineConfig,
    sim_request: &CalibrateRequest,
    seq: &Written,
    sim: super::simultaneous::Calibrated,
    progress: &dyn Progress,
) -> Result<Written, CalibrateError> {
    progress.note("\n== the simultaneous identification (outputs in simultaneous/) ==\n");
    let sim = super::simultaneous::write_judged(sim_request, config, sim, progress)?;
    let paired = if request.no_monte_carlo {
        None
    } else {
        Some(paired(&request.out.join("montecarlo"), &sim_request.out.join("montecarlo"))?)
    };
    let rows = compare(&seq.result, &sim.result, paired.as_deref());
    let threshold = crate::judge::threshold(rows.len(), AGREEMENT_FALSE_ALARM);
    progress.note(&format!("\n{}", render(&rows, threshold)));
    let gross = disagreements(&rows);
    if !gross.is_empty() {
        // Flagged: what this run wrote goes (--write-flagged is the sequential method's alone).
        outputs::discard(&sim_request.out)?;
        outputs::discard(&request.out)?;
        let mut checks = crate::judge::checks::Checks::default();
        checks.add(DISAGREEMENT_CHECK, gross);
        let hint = "  the two methods disagree beyond any chance of their Monte Carlo: the outputs this run wrote were removed";
        return Err(CalibrateError::Flagged {
            path: request.measurements.clone(),
            checks: Box::new(checks),
            calibration: None,
            hint: Some(hint.into()),
            writable: false,
            written: None,
        });
    }
    let methods = request.out.join(outputs::METHODS);
    write_atomic(&methods, records(&rows, threshold).as_bytes())?;
    // The directory is complete with the comparison: a run stopped before it is not.
    set_state(&request.out, RunState::Complete)?;
    progress.note(&format!("comparison written to {}", methods.display()));
    if request.report.wanted() {
        let compared = MethodsCompared { simultaneous: &sim.result, rows: &rows, threshold };
        super::report::deliver(request, config, seq, None, Some(&compared), progress)?;
    }
    Ok(sim)
}
