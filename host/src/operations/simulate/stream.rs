//! A run's trials streamed to its output directory: a fixed run chunk by chunk (so an
//! interrupted run keeps what it has written, and continues from it), an adaptive run block by
//! block; the trials held in memory only without an output directory.

use std::ops::Range;
use std::path::Path;

use super::SimulateError;
use crate::operations::Progress;
use crate::output::columns::{failed_rows, partial_rows};
use crate::output::error::OutputError;
use crate::output::files::Writers;
use crate::output::raw::{RawHeader, verify_stream, write_json};
use crate::output::rundir::{self, RunState};
use crate::propagation::adaptive::{Adaptive, run_adaptive};
use crate::propagation::failure::{Failure, failures};
use crate::propagation::montecarlo::{Job, RESIDUALS, TrialResult, run_range, trial_with};
use crate::propagation::run::{Options, shard_range};
use hexcal_core::hexapod::PARAMETER_COUNT;

/// What a run's trials gave: the trials themselves when kept in memory (a run without an
/// output directory), and always the failed ones with their causes.
pub(super) struct Streamed {
    /// The trials, when kept in memory.
    pub(super) results: Vec<TrialResult>,
    /// The failed trials.
    pub(super) failures: Vec<Failure>,
}

/// Trials per chunk of a fixed run's stream.
const CHUNK: u64 = 16_384;

/// Runs the trials of `opts` (continuing an interrupted run in the output directory when
/// `resume`), streamed to the output directory. `None` for a shard, whose failures and state
/// are then written.
pub(super) fn trials(
    job: &Job<'_>,
    opts: &Options,
    figures: usize,
    resume: bool,
    progress: &dyn Progress,
) -> Result<Option<(Streamed, Option<Adaptive>)>, SimulateError> {
    let keep = opts.out.is_none();
    if opts.adaptive {
        let (streamed, adaptive) = adaptive(job, opts, figures, progress)?;
        return Ok(Some((streamed, Some(adaptive))));
    }
    let range = opts.shard.map_or(0..opts.trials, |(k, n)| shard_range(opts.trials, k, n));
    let (writers, kept, kept_failures) = match &opts.out {
        Some(dir) if resume => resume_streams(dir, job, opts, range.clone(), figures, progress)?,
        Some(dir) => (Some(Writers::create(dir, opts.seed, range.start, opts.trials, figures)?), 0, Vec::new()),
        None => (None, 0, Vec::new()),
    };
    let start = range.start + kept as u64;
    let mut streamed = fixed(job, start..range.end, writers, keep, progress)?;
    streamed.failures.splice(0..0, kept_failures);
    if opts.shard.is_some() {
        if let Some(dir) = &opts.out {
            write_json(&dir.join("failures.json"), &streamed.failures)?;
            rundir::set_state(dir, RunState::Complete)?;
        }
        return Ok(None);
    }
    Ok(Some((streamed, None)))
}

/// The adaptive procedure's trials, streamed block by block like a fixed run; the run's trial
/// count, unknown until it stops, is written into the headers when the streams are completed.
fn adaptive(
    job: &Job<'_>,
    opts: &Options,
    figures: usize,
    progress: &dyn Progress,
) -> Result<(Streamed, Adaptive), SimulateError> {
    progress.start("adaptive trials", 0);
    let mut writers = match &opts.out {
        Some(dir) => Some(Writers::create(dir, opts.seed, 0, 0, figures)?),
        None => None,
    };
    let mut failed = Vec::new();
    let mut done = 0u64;
    let (results, summary) = run_adaptive(
        job,
        opts.criterion(),
        opts.max_blocks,
        opts.out.is_none(),
        |d| progress.advance(d, 0),
        |block| {
            failed.extend(failures(block, done));
            done += block.len() as u64;
            writers.as_mut().map_or(Ok(()), |w| w.append(block))
        },
    )?;
    progress.finish();
    if let Some(mut w) = writers {
        w.set_total(done)?;
        w.finish()?;
    }
    Ok((Streamed { results, failures: failed }, summary))
}

/// Runs trials `range`, streaming them through `writers` chunk by chunk (so an interrupted run
/// keeps what it has written); completes the streams. The trials are kept in memory only when
/// `keep` (without an output directory): with one, the statistics are computed from the
/// files afterwards, and memory does not grow with the trial count. The streams are written
/// on a thread of their own, a chunk at a time while the next one is computed (at most one
/// chunk waits for it), so the workers never wait for the disk.
fn fixed(
    job: &Job<'_>,
    range: Range<u64>,
    writers: Option<Writers>,
    keep: bool,
    progress: &dyn Progress,
) -> Result<Streamed, OutputError> {
    let total = range.end - range.start;
    progress.start("calibration trials", total);
    let mut out = Streamed { results: Vec::new(), failures: Vec::new() };
    std::thread::scope(|scope| {
        let (send, receive) = std::sync::mpsc::sync_channel::<Vec<TrialResult>>(1);
        let writer = writers.map(|w| scope.spawn(move || write_chunks(w, &receive)));
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK).min(range.end);
            let chunk = run_range(job, start..end, |_| {});
            out.failures.extend(failures(&chunk, start));
            if writer.is_some() {
                // A refused chunk means the writer stopped on an error, which its join gives.
                if send.send(chunk).is_err() {
                    break;
                }
            } else if keep {
                out.results.extend(chunk);
            }
            progress.advance(end - range.start, total);
            start = end;
        }
        drop(send);
        writer.map_or(Ok(()), |w| w.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    })?;
    progress.finish();
    Ok(out)
}

/// Appends every chunk `chunks` brings to `writers`, in order, then completes the streams
/// (an error leaves them partial, as an interrupted run's).
fn write_chunks(mut writers: Writers, chunks: &std::sync::mpsc::Receiver<Vec<TrialResult>>) -> Result<(), OutputError> {
    for chunk in chunks {
        writers.append(&chunk)?;
    }
    writers.finish()
}

/// The streams an interrupted run reopened, the trials already on disk, and the failures
/// among them.
type Reopened = (Option<Writers>, usize, Vec<Failure>);

/// How many trials an interrupted run in `dir` streamed for `range` (the rows complete and
/// verified in every stream; none when a stream had not been created), its streams reopened
/// to append after them (none when the trials had all been written: the run stopped in its
/// statistics or plots), and the failed ones
/// among them: a trial whose parameter row is NaN failed and is run again for its error
/// (trials are reproduced exactly from the seed and index). The streams are scanned, not
/// loaded.
fn resume_streams(
    dir: &Path,
    job: &Job<'_>,
    opts: &Options,
    range: Range<u64>,
    figures: usize,
    progress: &dyn Progress,
) -> Result<Reopened, SimulateError> {
    let span = usize::try_from(range.end - range.start).unwrap_or(usize::MAX);
    let trials = dir.join("trials.bin");
    let mut streams = vec![trials.clone(), dir.join("residuals.bin")];
    if figures > 0 {
        streams.push(dir.join("acceptance.bin"));
    }
    if !trials.exists() && streams.iter().any(|p| !rundir::partial(p).exists()) {
        // Stopped before its streams were all created: no trial is on disk.
        progress.note("resuming from the first trial: none is on disk");
        return Ok((Some(Writers::create(dir, opts.seed, range.start, opts.trials, figures)?), 0, Vec::new()));
    }
    let (writers, keep, scan) = if trials.exists() {
        complete_streams(dir, opts, range.start, span, figures)?;
        progress.note(&format!("resuming after the trials: all {span} are on disk"));
        (None, span, trials)
    } else {
        let params = partial_rows(&rundir::partial(&trials), PARAMETER_COUNT)?;
        let residual_rows = partial_rows(&rundir::partial(&dir.join("residuals.bin")), RESIDUALS)?;
        let figure_rows = if figures > 0 {
            partial_rows(&rundir::partial(&dir.join("acceptance.bin")), figures)?
        } else {
            usize::MAX
        };
        let keep = params.min(residual_rows).min(figure_rows).min(span);
        let writers = Writers::resume(dir, opts.seed, range.start, opts.trials, figures, keep)?;
        progress.note(&format!("resuming after the {keep} trials already on disk"));
        (Some(writers), keep, rundir::partial(&trials))
    };
    let mut input = hexcal_core::calibration::DefaultCalibrationInput::new();
    let mut kept_failures = Vec::new();
    for i in failed_rows(&scan, PARAMETER_COUNT, keep)? {
        let index = range.start + i as u64;
        let rerun = [trial_with(job, index, &mut input, false).map(|(o, _)| o)];
        kept_failures.extend(failures(&rerun, index));
    }
    Ok((writers, keep, kept_failures))
}

/// Checks that every stream of a run whose trials were all written is this run's and
/// complete; the streams are renamed one by one after the last row of every stream is
/// written, so each is complete under its own name or still partial (and is then committed).
fn complete_streams(dir: &Path, opts: &Options, first: u64, span: usize, figures: usize) -> Result<(), SimulateError> {
    let header = |values: usize| RawHeader {
        seed: opts.seed,
        first_index: first,
        total_trials: opts.trials,
        values: values as u32,
    };
    let mut streams = vec![("trials.bin", PARAMETER_COUNT), ("residuals.bin", RESIDUALS)];
    if figures > 0 {
        streams.push(("acceptance.bin", figures));
    }
    for (name, width) in streams {
        let path = dir.join(name);
        let file = if path.exists() { path.clone() } else { rundir::partial(&path) };
        let (found, _) = verify_stream(&file, width, false, 0)?;
        if found != header(width) || partial_rows(&file, width)? != span {
            return Err(OutputError::Format { path: file, reason: "it is not this run's complete stream" }.into());
        }
        if file != path {
            rundir::commit(&path)?;
        }
    }
    Ok(())
}
