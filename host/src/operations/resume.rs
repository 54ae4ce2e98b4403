//! The `resume` operation: an interrupted run continued from its last complete trial, with
//! the options and the machine file its directory records; the outputs are those of an
//! uninterrupted run. Two compared runs (`--method both`, `--error-model both`) are resumed
//! as one, from the first run's directory: each run continued (or the second started), then
//! the comparison written.

use std::path::Path;

use super::Progress;
use super::simulate::{
    Compared, SimulateError, execute, methods_compared, models_compared, run_options, second_config, second_options,
};
use crate::config::MachineConfig;
use crate::output::rundir::{self, RunRecord, RunState};
use crate::procedure::budget::Effects;
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::run::{Comparison, Options};
use crate::propagation::summary::RunSummary;

/// What to resume: the directory of the interrupted run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResumeRequest<'a> {
    /// The run's output directory.
    pub dir: &'a Path,
}

/// What a resumed run gave.
#[derive(Clone, Debug)]
pub struct Resumed {
    /// The run's summary, the first run's of two compared runs (`None` for a shard).
    pub summary: Option<RunSummary>,
    /// Of two compared runs: the second run and the comparison.
    pub compared: Option<Compared>,
}

/// Continues the interrupted run in the request's directory from its last complete trial:
/// the options and the machine from the directory, the trials already streamed read back (a
/// failed one run again for its error), the rest run and appended. The directory of the first
/// of two compared runs is resumed whole: the first run continued, the second continued in
/// its subdirectory (or started, when it had not started its trials), the comparison
/// written, and only then the directory marked `complete`.
///
/// # Errors
/// [`SimulateError::Resume`] when the directory holds no interrupted run that can be
/// continued, and every error of a simulation.
pub fn run(request: ResumeRequest<'_>, progress: &dyn Progress) -> Result<Resumed, SimulateError> {
    let dir = request.dir;
    let (config, opts, state) = recorded(dir, progress)?;
    if opts.comparison == Some(Comparison::Second) {
        return Err(refusal(dir, "it is the second of two compared runs: resume the directory above it"));
    }
    if state == RunState::Complete {
        return Err(refusal(dir, "its run is complete: nothing to resume"));
    }
    let data = PerfectDataset::build(&config)?;
    let summary = execute(&config, &opts, &data, true, progress)?;
    let (Some(first), Some(second_opts), Some(comparison)) = (&summary, second_options(&opts), opts.comparison) else {
        return Ok(Resumed { summary, compared: None });
    };
    let second = second_run(&config, &second_opts, comparison, progress)?;
    let compared = match comparison {
        Comparison::Models => Compared::Models(models_compared(Some(dir), first, second)?),
        Comparison::Methods | Comparison::Second => {
            Compared::Methods(methods_compared(&config, Some(dir), first, second)?)
        }
    };
    Ok(Resumed { summary, compared: Some(compared) })
}

fn refusal(dir: &Path, reason: &'static str) -> SimulateError {
    SimulateError::Resume { dir: dir.to_path_buf(), reason }
}

/// The machine, the options and the state `dir` records, verified against their checksums.
fn recorded(dir: &Path, progress: &dyn Progress) -> Result<(MachineConfig, Options, RunState), SimulateError> {
    if rundir::record(dir).is_none() {
        return Err(refusal(dir, "it has no readable run-state.json"));
    }
    let record = rundir::verified_record(dir)?;
    let run = record.run.ok_or(refusal(dir, "its run state records no options (an adaptive run or a merge)"))?;
    let config = MachineConfig::from_file(&dir.join("machine.toml"))
        .map_err(|_| refusal(dir, "its machine.toml is missing or unusable"))?;
    let opts = Options {
        trials: run.trials,
        seed: run.seed,
        shard: run.shard,
        contributions: run.contributions,
        acceptance: run.acceptance,
        linear: run.linear,
        simultaneous: run.simultaneous,
        digits: run.digits,
        effects: Effects { drift_mm_per_s: run.drift_mm_per_s, station_scale: run.station_scale },
        comparison: run.comparison,
        out: Some(dir.to_path_buf()),
        progress: progress.visible(),
        ..Options::default()
    };
    Ok((config, opts, record.state))
}

/// The second of two compared runs, the first run's machine `config` and the second's options
/// `second`: continued when its directory records its machine file (its trials had started),
/// started afresh otherwise (whatever of it is there replaced). Its recorded options and
/// machine must be those the first run implies.
fn second_run(
    config: &MachineConfig,
    second: &Options,
    comparison: Comparison,
    progress: &dyn Progress,
) -> Result<RunSummary, SimulateError> {
    let Some(dir) = second.out.as_deref() else { return Err(refusal(Path::new("."), "it has no output directory")) };
    let started = rundir::record(dir).is_some_and(|r| r.machine_crc32.is_some());
    let machine = second_config(config, comparison);
    let summary = if started {
        let (recorded_machine, opts, _) = recorded(dir, progress)?;
        if recorded_machine != machine || !RunRecord::of(&opts).differences(&RunRecord::of(second)).is_empty() {
            return Err(refusal(dir, "its machine file or options are not those of the first run"));
        }
        progress.note(&format!("resuming the second run in {}", dir.display()));
        execute(&machine, &opts, &PerfectDataset::build(&machine)?, true, progress)?
    } else {
        progress.note(&format!("starting the second run in {}", dir.display()));
        run_options(&machine, &Options { force: true, ..second.clone() }, progress)?
    };
    summary.ok_or(refusal(dir, "its second run gave no summary"))
}
