//! The Monte Carlo around the measured machine: the request's trials and seed, its outputs
//! in the output directory's `montecarlo/`, by the calibration's own method (the
//! simultaneous identification from the kept poses' commanded poses), each parameter row's
//! uncertainty set from it.

use hexcal_core::Pose;

use super::{CalibrateError, CalibrateRequest, note_lines};
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::operations::limits;
use crate::operations::simulate::run_options;
use crate::output::calibration::ParameterResult;
use crate::propagation::run::Options;
use crate::propagation::summary::RunSummary;

/// The Monte Carlo options every method's run around the measured machine shares: the
/// request's trials and seed, its outputs in `montecarlo/`, the acceptance tests unless
/// `no_acceptance`, the propagation's own bar when the progress is shown.
fn options(request: &CalibrateRequest, progress: &dyn Progress) -> Options {
    Options {
        trials: request.trials,
        seed: request.seed,
        out: Some(request.out.join("montecarlo")),
        force: request.force,
        acceptance: !request.no_acceptance,
        progress: progress.visible(),
        ..Options::default()
    }
}

/// Runs the Monte Carlo around `measured` (by simultaneous identification from `pose_set`'s
/// commanded poses when given, else by the sequential method), prints its tables and sets
/// each row's uncertainty; its summary.
///
/// # Errors
/// [`CalibrateError::MonteCarlo`].
pub(super) fn run(
    request: &CalibrateRequest,
    measured: &MachineConfig,
    pose_set: Option<&[Pose<f64>]>,
    rows: &mut [ParameterResult],
    progress: &dyn Progress,
) -> Result<RunSummary, CalibrateError> {
    let dir = request.out.join("montecarlo");
    let opts = match pose_set {
        Some(poses) => {
            Options { simultaneous: true, linear: false, pose_set: Some(poses.to_vec()), ..options(request, progress) }
        }
        None => options(request, progress),
    };
    progress.note(&format!(
        "Monte Carlo around the measured machine ({} trials, outputs in {}):",
        request.trials,
        dir.display()
    ));
    // The sequential run warns of too few trials for its interval ends, as `simulate` does.
    if let (None, Some(warning)) = (pose_set, limits::interval_warning(request.trials)) {
        progress.warn(&warning);
    }
    let mc = run_options(measured, &opts, progress)
        .map_err(|e| CalibrateError::MonteCarlo(Box::new(e)))?
        .ok_or_else(|| CalibrateError::Usage("the Monte Carlo gave no summary".into()))?;
    note_lines(progress, &crate::output::terminal::render_run(&mc));
    if let Some(warning) = limits::failures(&mc).map_err(|e| CalibrateError::MonteCarlo(Box::new(e.into())))? {
        progress.warn(&warning.to_string());
    }
    for (row, p) in rows.iter_mut().zip(&mc.parameters) {
        row.set_uncertainty(&p.monte_carlo);
    }
    Ok(mc)
}
