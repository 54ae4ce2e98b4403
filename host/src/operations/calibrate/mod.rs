//! The `calibrate` operation: a measurement calibrated by the sequential method, the
//! simultaneous identification or both, judged against the budget by simulation of the
//! measured machine, the Monte Carlo around that machine by the same method, and the
//! outputs and the report delivered all or nothing (docs/MEASUREMENTS.md, docs/METHODS.md).
//!
//! - [`request`](CalibrateRequest): what to calibrate, and its checks before anything is
//!   read or written; the run's trial counts and threads by [`crate::operations::limits`];
//! - `sequential/`, `simultaneous/`: each method's calibration and judgement, then its
//!   outputs; `both`: the two judged before either is written, and compared;
//! - `montecarlo`: the Monte Carlo around the measured machine; `report`: the report;
//! - [`outputs`]: the files a calibration owns in its directory, and their all-or-nothing
//!   delivery; `diagnose`: the point without which a failed calibration succeeds.
//!
//! The terminal lines go to the caller's [`Progress`] as notes (standard output) and
//! warnings (standard error), in the order the run makes them.

mod both;
pub mod certificate;
mod diagnose;
mod error;
mod montecarlo;
pub mod outputs;
mod report;
mod request;
mod sequential;
mod simultaneous;

use hexcal_core::calibration::Calibration;

use crate::config::MachineConfig;
use crate::machine::{Machine, params};
use crate::operations::Progress;
use crate::operations::simulate::SimulateError;
use crate::output::calibration::ParameterResult;
use crate::program::Method;

pub use error::CalibrateError;
pub use request::{CalibrateRequest, MIN_CALIBRATE_TRIALS};
pub use sequential::calibration::{Calibrated, calibrate_and_judge};

/// Calibrates the request's measurements against `config` (the machine file of the
/// measurement program, with the request's error model set) by the request's method, and
/// writes the outputs and the report into the request's directory; what it wrote, for the
/// caller's summary. [`CalibrateRequest::prepare`] checks the request first.
///
/// # Errors
/// [`CalibrateError`]; [`CalibrateError::Flagged`] (exit status 3) when a physical check
/// failed (the outputs then written, marked as flagged, only with `write_flagged`). A failure
/// after the first output was written removes what the run wrote.
pub fn run(
    config: &MachineConfig,
    request: &CalibrateRequest,
    progress: &dyn Progress,
) -> Result<Finished, CalibrateError> {
    let certificate = request
        .certificate
        .as_deref()
        .map(|path| {
            certificate::prepare(&certificate::CertificateRequest {
                certificate: path,
                measurements: &request.measurements,
                machine: request.machine.as_deref(),
                verification: request.verification.as_deref(),
                out: &request.out,
                trials: request.trials,
                seed: request.seed,
            })
        })
        .transpose()?;
    let written = match request.method {
        Method::Sequential => {
            vec![(Method::Sequential, sequential::run(request, config, certificate.as_ref(), progress)?)]
        }
        Method::Simultaneous => vec![(Method::Simultaneous, simultaneous::run(request, config, progress)?)],
        Method::Both => {
            let (seq, sim) = both::run(request, config, progress)?;
            vec![(Method::Sequential, seq), (Method::Simultaneous, sim)]
        }
    };
    let conformity =
        certificate.and_then(|c| c.verification.zip(c.verification_file)).map(|(v, file)| (file, v.conformity));
    Ok(Finished { written, conformity })
}

/// A finished calibration, for its caller's summary: each method's calibration as written
/// (the sequential one first), and the conformity statements its certificate carries.
#[derive(Debug)]
pub struct Finished {
    /// Each method's calibration, as written into its directory.
    pub written: Vec<(Method, Written)>,
    /// The verification file the certificate took and its conformity statements.
    pub conformity: Option<(std::path::PathBuf, Vec<crate::verify::conformity::SpecResult>)>,
}

/// A calibration written into its directory: its record, the Monte Carlo's summary when it
/// ran, and the measured machine (the report's machine file).
#[derive(Debug)]
pub struct Written {
    /// The record written as calibration.json.
    pub result: crate::output::calibration::CalibrationResult,
    /// The Monte Carlo around the measured machine, when it ran.
    pub summary: Option<crate::propagation::summary::RunSummary>,
    /// The measured machine.
    pub measured: MachineConfig,
}

/// Notes `text`, whose lines each end in a newline, as the terminal prints it.
fn note_lines(progress: &dyn Progress, text: &str) {
    match text.strip_suffix('\n') {
        Some(lines) => progress.note(lines),
        None if text.is_empty() => {}
        None => progress.note(text),
    }
}

/// Warns of the flagged residuals and steps of `judgement`, if any.
fn warn_flagged_residuals(judgement: &crate::judge::Judgement, progress: &dyn Progress) {
    let flagged = judgement.flagged().count() + judgement.steps.iter().filter(|s| s.flagged).count();
    if flagged > 0 {
        progress.warn(&format!(
            "warning: {flagged} flagged residual(s) or step(s) (see above and residuals.csv); exclude a bad point with --exclude NAME only if the measurement of it was faulty"
        ));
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
