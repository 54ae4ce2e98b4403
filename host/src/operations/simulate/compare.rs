//! Two runs on the same trials side by side: the sequential and the simultaneous method
//! (`--method both`, the second run's outputs in `simultaneous/`), or the paper's and the
//! physical error model (`--error-model both`, in `physical/`); each comparison written as CSV
//! (and the methods' as a plot) into the first run's output directory, which is marked
//! `complete` only then.

use std::path::{Path, PathBuf};

use super::{SimulateError, SimulateRequest, run_options};
use crate::config::{MachineConfig, Preset};
use crate::operations::Progress;
use crate::output::error::OutputError;
use crate::output::files::write_csv;
use crate::output::rundir::{self, RunState};
use crate::output::{methods, models};
use crate::propagation::run::{Comparison, Options};
use crate::propagation::summary::RunSummary;

/// The sequential and the simultaneous method on the same trials.
#[derive(Clone, Debug)]
pub struct MethodsComparison {
    /// The simultaneous run's summary.
    pub simultaneous: RunSummary,
    /// The comparison's rows.
    pub rows: Vec<methods::Row>,
    /// The comparison's CSV, when the run has an output directory (the plot `methods.svg`
    /// beside it).
    pub written: Option<PathBuf>,
}

/// The paper's and the physical error model on the same trials.
#[derive(Clone, Debug)]
pub struct ModelsComparison {
    /// The physical model's run's summary.
    pub physical: RunSummary,
    /// The comparison's rows.
    pub rows: Vec<models::Row>,
    /// The comparison's CSV, when the run has an output directory.
    pub written: Option<PathBuf>,
}

/// Either comparison, as the first run's [`Comparison`] names it.
#[derive(Clone, Debug)]
pub enum Compared {
    /// `--method both`.
    Methods(MethodsComparison),
    /// `--error-model both`.
    Models(ModelsComparison),
}

/// The options of the second of two compared runs, from the first run's `first`: its
/// directory the first's `simultaneous/` (with the simultaneous identification, without the
/// linearised propagation) or `physical/`, no plots outside it. `None` when `first` is not the
/// first of two compared runs.
#[must_use]
pub fn second_options(first: &Options) -> Option<Options> {
    let comparison = first.comparison?;
    let sub = comparison.second_dir()?;
    let mut second = Options {
        out: first.out.as_ref().map(|d| d.join(sub)),
        plots_dir: None,
        comparison: Some(Comparison::Second),
        ..first.clone()
    };
    if comparison == Comparison::Methods {
        second.simultaneous = true;
        second.linear = false;
    }
    Some(second)
}

/// The machine of the second of two compared runs, from the first run's `config`: the same
/// machine for the methods, under the physical error model for the models.
#[must_use]
pub fn second_config(config: &MachineConfig, comparison: Comparison) -> MachineConfig {
    match comparison {
        Comparison::Models => physical_config(config),
        Comparison::Methods | Comparison::Second => config.clone(),
    }
}

/// `--method both`'s second half: the simultaneous run on the trials of `sequential`
/// (outputs in `simultaneous/` of the output directory), then the two compared. `None` when
/// the simultaneous run gives no summary (a shard).
///
/// # Errors
/// [`SimulateError`] from the simultaneous run or the comparison's files.
pub fn compare_methods(
    config: &MachineConfig,
    request: &SimulateRequest,
    sequential: &RunSummary,
    progress: &dyn Progress,
) -> Result<Option<MethodsComparison>, SimulateError> {
    let opts = request.options(progress.visible());
    let Some(second) = second_options(&opts) else { return Ok(None) };
    let Some(simultaneous) = run_options(config, &second, progress)? else { return Ok(None) };
    methods_compared(config, opts.out.as_deref(), sequential, simultaneous).map(Some)
}

/// `--error-model both`'s second half: the physical model's run on the trials of `paper`
/// (outputs in `physical/` of the output directory), then the two compared. `None` when the
/// physical run gives no summary (a shard).
///
/// # Errors
/// [`SimulateError`] from the physical run or the comparison's file.
pub fn compare_models(
    config: &MachineConfig,
    request: &SimulateRequest,
    paper: &RunSummary,
    progress: &dyn Progress,
) -> Result<Option<ModelsComparison>, SimulateError> {
    let opts = request.options(progress.visible());
    let Some(second) = second_options(&opts) else { return Ok(None) };
    let Some(physical) = run_options(&physical_config(config), &second, progress)? else { return Ok(None) };
    models_compared(opts.out.as_deref(), paper, physical).map(Some)
}

/// The methods' comparison of `sequential` with `simultaneous` (the second run's summary),
/// written into the first run's directory `dir`, which is then `complete`.
///
/// # Errors
/// [`SimulateError::Output`] naming the file.
pub fn methods_compared(
    config: &MachineConfig,
    dir: Option<&Path>,
    sequential: &RunSummary,
    simultaneous: RunSummary,
) -> Result<MethodsComparison, SimulateError> {
    let poses = config.plan.simultaneous.as_ref().map_or(0, |p| p.poses);
    let efforts = (crate::procedure::time::sequential(config), crate::procedure::time::simultaneous(config, poses));
    let time = config.plan.time.unwrap_or_default();
    let rows = methods::rows(sequential, &simultaneous, (&efforts.0, &efforts.1), &time);
    let mut written = None;
    if let Some(dir) = dir {
        let csv = dir.join("methods.csv");
        write_csv(&csv, &methods::records(&rows))?;
        let svg = dir.join("methods.svg");
        let partial = rundir::partial(&svg);
        methods::plot(&partial, &rows)
            .map_err(|source| OutputError::Plot { path: svg.clone(), source })
            .and_then(|()| rundir::commit(&svg))?;
        rundir::set_state(dir, RunState::Complete)?;
        written = Some(csv);
    }
    Ok(MethodsComparison { simultaneous, rows, written })
}

/// The error models' comparison of `paper` with `physical` (the second run's summary), written
/// into the first run's directory `dir`, which is then `complete`.
///
/// # Errors
/// [`SimulateError::Output`] naming the file.
pub fn models_compared(
    dir: Option<&Path>,
    paper: &RunSummary,
    physical: RunSummary,
) -> Result<ModelsComparison, SimulateError> {
    let rows = models::rows(paper, &physical);
    let mut written = None;
    if let Some(dir) = dir {
        let path = dir.join("error_models.csv");
        write_csv(&path, &models::records(&rows))?;
        rundir::set_state(dir, RunState::Complete)?;
        written = Some(path);
    }
    Ok(ModelsComparison { physical, rows, written })
}

/// The machine of `config` under the physical error model.
#[must_use]
pub fn physical_config(config: &MachineConfig) -> MachineConfig {
    let mut physical = config.clone();
    physical.budget.error_model = Preset::Physical;
    physical
}
