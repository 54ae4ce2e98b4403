//! The `bench` operation: the Monte Carlo's throughput on one thread and on every core
//! (`crate::propagation::bench`), for each error model in the same run, and, on request, the
//! instructions per trial, counted by running this program under valgrind's callgrind.

use std::path::Path;
use std::process::Command;

use super::limits::{self, LimitError};
use crate::config::{MachineConfig, Preset};
use crate::propagation::bench::{BenchError, Rates, TrialKind, trials_of};
use crate::propagation::limits::TrialUse;

/// How long to measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BenchRequest {
    /// Trials per measurement.
    pub trials: u64,
    /// Repetitions (the median is reported).
    pub repeat: usize,
}

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchOperationError {
    /// No repetition.
    #[error("bench needs --repeat of at least 1")]
    NoRepeat,
    /// A trial count the run's limits refuse.
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// The benchmark failed.
    #[error(transparent)]
    Bench(#[from] BenchError),
    /// The instruction count cannot be taken.
    #[error("counting instructions: {0}")]
    Count(String),
}

impl BenchRequest {
    /// Refuses a repetition count of 0 and a trial count the run's limits refuse (a single
    /// trial is a valid measurement of throughput).
    ///
    /// # Errors
    /// [`BenchOperationError::NoRepeat`], [`BenchOperationError::Limit`].
    pub fn check(&self) -> Result<(), BenchOperationError> {
        limits::trials("--trials", self.trials, TrialUse::Shard)?;
        if self.repeat == 0 {
            return Err(BenchOperationError::NoRepeat);
        }
        Ok(())
    }
}

/// Runs the benchmark on `config` and prints its figures; returns the rates.
///
/// # Errors
/// [`BenchOperationError`]: refused counts, a dataset that cannot be built or a thread pool
/// that cannot start.
pub fn run(config: &MachineConfig, request: BenchRequest) -> Result<Vec<Rates>, BenchOperationError> {
    request.check()?;
    Ok(crate::propagation::bench::measure(config, request.trials, request.repeat)?)
}

/// The trial counts of the two runs whose difference gives the instructions per trial: the
/// fixed part of a run (the dataset, the planning) cancels.
#[must_use]
pub fn count_trials(kind: TrialKind) -> (u64, u64) {
    match kind {
        TrialKind::Map => (trials_of(kind, 100), trials_of(kind, 200)),
        _ => (20, 120),
    }
}

/// Instructions per trial of `kind` under `preset`: this program (`exe`, with the machine
/// file `machine` if any) run under `valgrind --tool=callgrind` for each of
/// [`count_trials`]'s counts on one thread, the difference of the two totals over the
/// difference of the counts.
///
/// # Errors
/// [`BenchOperationError::Count`] when valgrind cannot run or its report has no total.
pub fn instructions_per_trial(
    exe: &Path,
    machine: Option<&Path>,
    kind: TrialKind,
    preset: Preset,
) -> Result<f64, BenchOperationError> {
    let (few, many) = count_trials(kind);
    let total = |trials: u64| -> Result<f64, BenchOperationError> {
        let mut command = Command::new("valgrind");
        command.args(["--tool=callgrind", "--callgrind-out-file=/dev/null"]).arg(exe).arg("bench");
        if let Some(m) = machine {
            command.arg("--machine").arg(m);
        }
        command.args(["--count-only", kind.name(), "--count-model", preset.name(), "--trials"]);
        let out = command.arg(trials.to_string()).output().map_err(|e| BenchOperationError::Count(e.to_string()))?;
        let report = String::from_utf8_lossy(&out.stderr);
        collected(&report).ok_or_else(|| BenchOperationError::Count(format!("no callgrind total in: {report}")))
    };
    Ok((total(many)? - total(few)?) / (many - few) as f64)
}

/// The total of callgrind's `Collected : N` line.
fn collected(report: &str) -> Option<f64> {
    report.lines().find_map(|l| l.split_once("Collected :").and_then(|(_, n)| n.trim().parse::<f64>().ok()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_callgrind_total_is_read_and_a_report_without_one_refused() {
        let report = "==1== Callgrind\n==1== Events    : Ir\n==1== Collected : 4496249573\n==1==\n";
        assert_eq!(collected(report), Some(4_496_249_573.0));
        assert_eq!(collected("==1== Events    : Ir\n"), None);
    }
}
