//! The host's operations, one file per command that runs one: each takes a typed request
//! (no command-line types) and a [`Progress`] to report to, and returns a typed result or a
//! typed error. The commands (`crate::cli`) parse their arguments into the request, call the
//! operation and print what it returns.
//!
//! - [`simulate`]: the Monte Carlo propagation of a machine file, streamed to its output
//!   directory, and the comparisons of two methods or two error models on the same trials;
//! - [`resume`]: an interrupted run continued from its last complete trial;
//! - [`merge`]: the shards of one run combined into that run's result;
//! - [`bench`](mod@bench): the Monte Carlo's throughput;
//! - [`calibrate`]: a measurement calibrated, checked and judged;
//! - [`calibrate::certificate`]: the calibration certificate's inputs, gathered and checked before it runs;
//! - [`machine`]: a machine file checked as every run checks it before its first trial;
//! - [`plan`]: the measurement program's files, and a simulated tracker export of it;
//! - [`limits`]: the limits and checks every operation that runs trials applies (trial
//!   counts, worker threads, the share of failed trials).

pub mod bench;
pub mod calibrate;
pub mod limits;
pub mod machine;
pub mod merge;
pub mod plan;
pub mod resume;
pub mod simulate;

/// What an operation reports while it runs, for its caller to show: the progress of its
/// stages of trials, and the lines it has for the user on the way (the pose set it chose,
/// where a resumed run continues).
pub trait Progress: Sync {
    /// A stage of `total` trials starts (`total` 0 when it is not known in advance).
    fn start(&self, label: &str, total: u64);
    /// `done` trials of the stage are complete, of `total` as now known (0: not known).
    fn advance(&self, done: u64, total: u64);
    /// The stage is over.
    fn finish(&self);
    /// A line for the user.
    fn note(&self, line: &str);
    /// A warning for the user (a terminal shows it on standard error); ignored unless the
    /// caller shows it.
    fn warn(&self, line: &str) {
        let _ = line;
    }
    /// Whether the progress is shown at all (the propagation's own stages draw their bars
    /// only then).
    fn visible(&self) -> bool {
        false
    }
}

/// A [`Progress`] that shows nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _label: &str, _total: u64) {}
    fn advance(&self, _done: u64, _total: u64) {}
    fn finish(&self) {}
    fn note(&self, _line: &str) {}
}
