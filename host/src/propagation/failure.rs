//! Why a trial failed, kept typed for counting by step and cause, and as a record for the
//! outputs and for merging shards.

use hexcal_core::calibration::{CalibrationError, Step};
use hexcal_core::fit::FitError;
use serde::{Deserialize, Serialize};

/// Why one trial failed; the core's error is the source.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrialError {
    /// The calibration of the trial's corrupted data failed. (An acceptance test that cannot
    /// run does not fail the trial: it is counted per test, `Analysis::figures_not_run`.)
    #[error("{0}")]
    Calibration(#[from] CalibrationError<f64>),
    /// The simultaneous identification of the trial's pose set failed.
    #[error("{0}")]
    Identification(IdentificationFailure),
}

/// A failed simultaneous identification, in brief (the core's error carries the unobservable
/// directions, too large to keep per failed trial).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("simultaneous identification: {}{kind} ({value:e})", strut.map_or(String::new(), |s| format!("strut {s}: ")))]
pub struct IdentificationFailure {
    /// What failed: `unobservable`, `did not converge`, `too few poses`, `non-finite reading`.
    pub kind: &'static str,
    /// The strut, where one failed.
    pub strut: Option<usize>,
    /// The singular-value ratio, the RMS residual (mm) or the pose count, as `kind` says.
    pub value: f64,
}

impl From<hexcal_core::identification::IdentificationError<f64>> for IdentificationFailure {
    fn from(e: hexcal_core::identification::IdentificationError<f64>) -> Self {
        use hexcal_core::identification::IdentificationError as E;
        match e {
            E::TooFewPoses { poses, .. } => Self { kind: "too few poses", strut: None, value: poses as f64 },
            E::NonFinite => Self { kind: "non-finite reading", strut: None, value: f64::NAN },
            E::Unobservable { strut, ratio, .. } => Self { kind: "unobservable", strut: Some(strut), value: ratio },
            E::NotConverged { strut, rms_mm } => Self { kind: "did not converge", strut: Some(strut), value: rms_mm },
            _ => Self { kind: "failed", strut: None, value: f64::NAN },
        }
    }
}

impl From<hexcal_core::calibration::SimultaneousError<f64>> for TrialError {
    fn from(e: hexcal_core::calibration::SimultaneousError<f64>) -> Self {
        match e {
            hexcal_core::calibration::SimultaneousError::Calibration(c) => Self::Calibration(c),
            hexcal_core::calibration::SimultaneousError::Identification(i) => Self::Identification(i.into()),
        }
    }
}

/// A failed trial as the outputs record it (`failures.json`, `summary.json`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Failure {
    /// The trial's index.
    pub trial: u64,
    /// The step and kind of failure it is counted under, e.g.
    /// `calibration: base joint of strut 3: fit did not converge`.
    pub cause: String,
    /// The full message.
    pub reason: String,
}

/// What the statistics need of a failed trial: its cause and its message. Implemented by the
/// typed [`TrialError`] of a fresh run and by the [`Failure`] records read back from shards.
pub trait TrialFailure {
    /// The step and kind of failure (see [`Failure::cause`]).
    fn cause(&self) -> String;
    /// The full message.
    fn reason(&self) -> String;
}

impl TrialFailure for TrialError {
    fn cause(&self) -> String {
        match self {
            Self::Calibration(e) => format!("calibration: {}", calibration_cause(e)),
            Self::Identification(e) => match e.strut {
                Some(strut) => format!("simultaneous identification: strut {strut}: {}", e.kind),
                None => format!("simultaneous identification: {}", e.kind),
            },
        }
    }

    fn reason(&self) -> String {
        self.to_string()
    }
}

impl TrialFailure for Failure {
    fn cause(&self) -> String {
        self.cause.clone()
    }

    fn reason(&self) -> String {
        self.reason.clone()
    }
}

fn calibration_cause(e: &CalibrationError<f64>) -> String {
    let (step, kind): (Option<Step>, &str) = match e {
        CalibrationError::MissingStep(s) => (Some(*s), "missing measurements"),
        CalibrationError::UnknownStation { step, .. } => (Some(*step), "unknown station"),
        CalibrationError::Frame { step, .. } => (Some(*step), "degenerate frame"),
        CalibrationError::Fit { step, error } => (Some(*step), fit_cause(error)),
        CalibrationError::Parameters(_) => (None, "invalid recovered parameters"),
        CalibrationError::CapacityExceeded { step, .. } => (Some(*step), "capacity exceeded"),
        _ => (None, "other"),
    };
    match step {
        Some(s) => format!("{s}: {kind}"),
        None => kind.to_owned(),
    }
}

fn fit_cause(e: &FitError<f64>) -> &'static str {
    match e {
        FitError::TooFewPoints { .. } => "too few points",
        FitError::NonFinite { .. } => "non-finite point",
        FitError::OutOfRange { .. } => "coordinate out of range",
        FitError::Degenerate { .. } => "degenerate geometry",
        FitError::NotConverged { .. } => "fit did not converge",
        _ => "fit failed",
    }
}

/// The failed trials of `results` (trial `first_index` first) as records.
#[must_use]
pub fn failures<T, E: TrialFailure>(results: &[Result<T, E>], first_index: u64) -> Vec<Failure> {
    results
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            r.as_ref().err().map(|e| Failure { trial: first_index + i as u64, cause: e.cause(), reason: e.reason() })
        })
        .collect()
}

/// How many failures each cause has, in the order of the causes' names.
#[must_use]
pub fn count_by_cause(failures: &[Failure]) -> std::collections::BTreeMap<String, usize> {
    let mut counts = std::collections::BTreeMap::new();
    for f in failures {
        *counts.entry(f.cause.clone()).or_insert(0) += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_calibration_is_counted_by_step_and_cause() {
        let fit = CalibrationError::Fit {
            step: Step::BaseJoint(3),
            error: FitError::NotConverged { iterations: 60, residual_mm: 0.1 },
        };
        let missing = CalibrationError::MissingStep(Step::Spindle);
        let results: Vec<Result<(), TrialError>> = vec![Ok(()), Err(fit.into()), Err(missing.into()), Err(fit.into())];
        let records = failures(&results, 100);
        assert_eq!(records.iter().map(|f| f.trial).collect::<Vec<_>>(), vec![101, 102, 103]);
        assert_eq!(records[0].reason, fit.to_string());
        let counts = count_by_cause(&records);
        assert_eq!(counts.get("calibration: base joint of strut 3: fit did not converge"), Some(&2));
        assert_eq!(counts.get("calibration: spindle circle: missing measurements"), Some(&1));
        // Read back from a shard, a record counts the same.
        let back: Vec<Result<(), Failure>> = records.iter().cloned().map(Err).collect();
        assert_eq!(failures(&back, 101), records);
    }
}
