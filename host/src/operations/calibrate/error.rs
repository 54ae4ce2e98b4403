//! Why a calibration could not be made ([`CalibrateError`]).

use std::path::PathBuf;

use hexcal_core::calibration::CalibrationError;

use crate::judge::checks::Checks;
use crate::judge::residuals::ResidualError;
use crate::operations::simulate::SimulateError;
use crate::output::error::OutputError;
use crate::procedure::physical::ProcedureError;
use crate::program::intake::IntakeError;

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
    /// The report could not be written or printed (nothing of the calibration is then left).
    #[error(transparent)]
    Report(#[from] crate::output::html::deliver::ReportError),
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
