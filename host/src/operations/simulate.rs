//! The `simulate` operation: the Monte Carlo propagation of a machine file's calibration, its
//! trials streamed to the output directory chunk by chunk (or held in memory without one),
//! the statistics computed from what was streamed, and the run's files written. `simulate/`
//! holds the streaming of the trials, the pose set of the simultaneous identification and the
//! comparisons of two methods or two error models on the same trials.

mod compare;
mod poses;
mod stream;

use std::path::PathBuf;

pub use compare::{
    Compared, MethodsComparison, ModelsComparison, compare_methods, compare_models, methods_compared, models_compared,
    physical_config, second_config, second_options,
};
pub use poses::pose_set;

use super::Progress;
use super::limits::{self, LimitError};
use crate::acceptance::AcceptanceError;
use crate::config::MachineConfig;
use crate::output::columns::DiskColumns;
use crate::output::error::OutputError;
use crate::output::export::{ExportError, write_dataset};
use crate::output::files::write_outputs;
use crate::output::merge::write_machine_file;
use crate::output::rundir::{self, RunRecord, RunState};
use crate::procedure::budget::{Effects, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::program::Method;
use crate::propagation::columns::analyse_columns;
use crate::propagation::limits::TrialUse;
use crate::propagation::linear::LinearError;
use crate::propagation::montecarlo::analyse;
use crate::propagation::run::{Comparison, Options, summarise_run};
use crate::propagation::setup::TrialSetup;
use crate::propagation::summary::RunSummary;

/// A simulation: what to run, on which trials, and where its outputs go.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateRequest {
    /// Trials (not with `adaptive`, which decides the count as it runs).
    pub trials: u64,
    /// Master seed.
    pub seed: u64,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// The GUM S1 §7.9 adaptive procedure instead of a fixed number of trials.
    pub adaptive: bool,
    /// Significant digits of u behind the numerical tolerance δ.
    pub digits: u32,
    /// With `adaptive`: stabilise the interval ends for the GUM S1 §8 validation too.
    pub validate: bool,
    /// The output directory (`{k}` in it is replaced by a shard's index).
    pub out: Option<PathBuf>,
    /// Replace an earlier run's outputs in `out`.
    pub force: bool,
    /// Only shard k of n of the trial indices.
    pub shard: Option<(u64, u64)>,
    /// Run the contribution runs.
    pub contributions: bool,
    /// Run the acceptance tests in every trial.
    pub acceptance: bool,
    /// Write the perfect dataset here instead of running trials.
    pub export_dataset: Option<PathBuf>,
    /// The calibration method of the trials (both: the two on identical trials, compared).
    pub method: Method,
    /// Run the same trials under the physical error model too, and compare the two.
    pub compare_models: bool,
    /// Systematic strut growth during the calibration measurement, µm per hour.
    pub drift_um_per_h: f64,
    /// Systematic scale error of tracker station 1, parts per million.
    pub station_bias_ppm: f64,
    /// A report of the run is asked for (it needs a whole run).
    pub report: bool,
    /// Where to draw the plots when there is no output directory (for the report).
    pub plots_dir: Option<PathBuf>,
}

/// Options of a simulation that contradict each other or are out of range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RequestError {
    /// A shard without an output directory.
    #[error("--shard writes its trials for `hexcal merge`: give --out DIR")]
    ShardWithoutOut,
    /// A shard of an adaptive run.
    #[error("--shard and --adaptive cannot be combined: the adaptive procedure decides the trial count as it runs")]
    ShardAdaptive,
    /// The dataset export with options of a run.
    #[error("--export-dataset writes only the dataset: --out, --shard and --adaptive do nothing with it")]
    ExportWithRun,
    /// The simultaneous method in a shard or an adaptive run.
    #[error("--method simultaneous and both run fixed whole runs: not with --shard, --adaptive")]
    MethodNotWhole,
    /// Both error models in a run that cannot hold the comparison.
    #[error(
        "--error-model both runs two fixed whole runs by the sequential method: not with --method, --shard, --adaptive or --export-dataset"
    )]
    ModelsNotWhole,
    /// A systematic effect out of range.
    #[error("--drift-um-per-h and --station-bias-ppm must be finite and within ±10000")]
    EffectOutOfRange,
    /// A report of a shard or of the dataset export.
    #[error("--report and --pdf need a whole run: not with --shard or --export-dataset")]
    ReportNeedsWholeRun,
    /// The simultaneous method without a pose set in the machine file.
    #[error(
        "--method simultaneous needs the pose set: a [plan.simultaneous] table in the machine file (hexcal machine prints the default)"
    )]
    NoPoseSet,
    /// A pose set that leaves a strut's unknowns unobservable.
    #[error(
        "the pose set leaves strut {strut}'s unknowns unobservable (singular value ratio {ratio:.1e} below {limit:.1e}); choose more poses or the optimal design"
    )]
    Unobservable {
        /// The strut.
        strut: usize,
        /// Its smallest over its largest singular value.
        ratio: f64,
        /// The least ratio the identification accepts.
        limit: f64,
    },
}

/// Why a simulation could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimulateError {
    /// The options contradict each other or are out of range.
    #[error(transparent)]
    Request(#[from] RequestError),
    /// The run's limits refuse it (trial count, threads, failed share).
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// The perfect dataset cannot be built.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The acceptance tests cannot be planned.
    #[error(transparent)]
    Acceptance(#[from] AcceptanceError),
    /// The linearised propagation failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The dataset export failed.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// A run directory's recorded inputs changed after the run started.
    #[error(transparent)]
    Record(#[from] rundir::RecordError),
    /// The physical error model's working cone does not cover the machine's joints.
    #[error(transparent)]
    Cone(#[from] crate::procedure::budget::physical::ConeError),
    /// `resume` found nothing it can continue.
    #[error("cannot resume {}: {reason}", dir.display())]
    Resume {
        /// The directory.
        dir: PathBuf,
        /// Why not.
        reason: &'static str,
    },
}

impl SimulateRequest {
    /// Refuses options that are out of range or that do nothing in their combination.
    ///
    /// # Errors
    /// [`SimulateError::Request`] or [`SimulateError::Limit`] naming the option.
    pub fn check(&self) -> Result<(), SimulateError> {
        if !self.adaptive {
            let kind = match (self.shard, &self.out, &self.export_dataset) {
                (Some(_), ..) => TrialUse::Shard,
                (None, None, None) => TrialUse::InMemory { out_option: Some("--out") },
                _ => TrialUse::OnDisk,
            };
            limits::trials("--trials", self.trials, kind)?;
        } else if self.trials > limits::MAX_TRIALS {
            limits::trials("--trials", self.trials, TrialUse::OnDisk)?;
        }
        self.check_combination()?;
        let bounded = |v: f64| v.is_finite() && v.abs() <= 10_000.0;
        if !bounded(self.drift_um_per_h) || !bounded(self.station_bias_ppm) {
            return Err(RequestError::EffectOutOfRange.into());
        }
        if self.report && (self.shard.is_some() || self.export_dataset.is_some()) {
            return Err(RequestError::ReportNeedsWholeRun.into());
        }
        Ok(limits::threads(self.threads)?)
    }

    fn check_combination(&self) -> Result<(), RequestError> {
        let whole = self.shard.is_none() && !self.adaptive;
        if self.shard.is_some() && self.out.is_none() {
            return Err(RequestError::ShardWithoutOut);
        }
        if self.shard.is_some() && self.adaptive {
            return Err(RequestError::ShardAdaptive);
        }
        if self.export_dataset.is_some() && (self.out.is_some() || self.shard.is_some() || self.adaptive) {
            return Err(RequestError::ExportWithRun);
        }
        if self.method != Method::Sequential && !whole {
            return Err(RequestError::MethodNotWhole);
        }
        if self.compare_models && (self.method != Method::Sequential || !whole || self.export_dataset.is_some()) {
            return Err(RequestError::ModelsNotWhole);
        }
        Ok(())
    }

    /// The output directory, `{k}` replaced by the shard's index for a shard.
    #[must_use]
    pub fn out_dir(&self) -> Option<PathBuf> {
        match (&self.out, self.shard) {
            (Some(dir), Some((k, _))) => Some(PathBuf::from(dir.to_string_lossy().replace("{k}", &k.to_string()))),
            (out, _) => out.clone(),
        }
    }

    /// The warning of a whole fixed run with too few trials for its interval ends, if any.
    #[must_use]
    pub fn interval_warning(&self) -> Option<String> {
        let whole = !self.adaptive && self.shard.is_none() && self.export_dataset.is_none();
        whole.then(|| limits::interval_warning(self.trials)).flatten()
    }

    /// The propagation's options of this request, the progress bars shown when `progress`.
    #[must_use]
    pub fn options(&self, progress: bool) -> Options {
        let mut effects = Effects { drift_mm_per_s: self.drift_um_per_h * 1e-3 / 3600.0, ..Default::default() };
        effects.station_scale[1] = self.station_bias_ppm * 1e-6;
        Options {
            effects,
            simultaneous: self.method == Method::Simultaneous,
            linear: self.method == Method::Sequential || self.method == Method::Both,
            plots_dir: self.plots_dir.clone(),
            trials: self.trials,
            seed: self.seed,
            adaptive: self.adaptive,
            digits: self.digits,
            validation: self.validate,
            max_blocks: if self.validate {
                crate::propagation::run::VALIDATION_MAX_BLOCKS
            } else {
                Options::default().max_blocks
            },
            shard: self.shard,
            out: self.out_dir(),
            force: self.force,
            contributions: self.contributions && self.shard.is_none(),
            acceptance: self.acceptance,
            comparison: if self.method == Method::Both {
                Some(Comparison::Methods)
            } else {
                self.compare_models.then_some(Comparison::Models)
            },
            progress,
            ..Options::default()
        }
    }
}

/// Writes the perfect dataset of `config` to the request's `export_dataset` path.
///
/// # Errors
/// [`RequestError::NoPoseSet`] for the simultaneous method without a pose set, and
/// [`SimulateError::Export`].
pub fn export_dataset(config: &MachineConfig, request: &SimulateRequest) -> Result<(), SimulateError> {
    let Some(path) = &request.export_dataset else { return Ok(()) };
    if request.method.simultaneous() && config.plan.simultaneous.is_none() {
        return Err(RequestError::NoPoseSet.into());
    }
    Ok(write_dataset(config, path)?)
}

/// Runs the simulation `request` asks for on `config` (the machine with the error model the
/// run uses), writing the outputs when it has an output directory. Returns `None` for a shard
/// (its raw trials are written to the output directory for `hexcal merge`).
///
/// # Errors
/// [`SimulateError`]: refused options, a dataset that cannot be built, an output that cannot
/// be written, a failed linearised propagation.
pub fn run(
    config: &MachineConfig,
    request: &SimulateRequest,
    progress: &dyn Progress,
) -> Result<Option<RunSummary>, SimulateError> {
    request.check()?;
    run_options(config, &request.options(progress.visible()), progress)
}

/// Runs the propagation `opts` asks for on `config` ([`run`] with the propagation's options
/// given directly: the Monte Carlo around a measured machine).
///
/// # Errors
/// As [`run`].
pub fn run_options(
    config: &MachineConfig,
    opts: &Options,
    progress: &dyn Progress,
) -> Result<Option<RunSummary>, SimulateError> {
    let data = PerfectDataset::build(config)?;
    // Refused before the directory is prepared: a refusal leaves nothing behind.
    check_cones(config, opts.acceptance, &data)?;
    if let Some(dir) = &opts.out {
        let record = (!opts.adaptive).then(|| RunRecord::of(opts));
        rundir::prepare(dir, opts.force, record)?;
        write_machine_file(dir, config)?;
    }
    execute(config, opts, &data, false, progress)
}

/// Refuses a physical model whose joint cone does not hold every strut direction the run
/// evaluates: the calibration's, and the acceptance tests' when `acceptance`.
///
/// # Errors
/// [`SimulateError::Cone`] naming the strut and its angle.
pub fn check_cones(config: &MachineConfig, acceptance: bool, data: &PerfectDataset) -> Result<(), SimulateError> {
    let model = crate::procedure::budget::ErrorModel::new(&config.budget, Sources::All);
    if let Some(c) = model.characters() {
        c.check_cone(data.measurements.strut_states(), "the calibration")?;
        if acceptance {
            c.check_cone(
                crate::acceptance::Acceptance::new(&config.tests, &data.procedure.truth)?.strut_states(),
                "the acceptance tests and the map",
            )?;
        }
    }
    Ok(())
}

/// The run after its directory is prepared: trials (fresh, or continuing an interrupted run
/// when `resume`), then the summary and the outputs.
pub(super) fn execute(
    config: &MachineConfig,
    opts: &Options,
    data: &PerfectDataset,
    resume: bool,
    progress: &dyn Progress,
) -> Result<Option<RunSummary>, SimulateError> {
    let tests = opts.acceptance.then_some(&config.tests);
    let setup = TrialSetup::new(data, &config.budget, Sources::All, tests)?.with_effects(opts.effects);
    let pose_set =
        if opts.simultaneous { Some(pose_set(config, data, opts.pose_set.as_deref(), progress)?) } else { None };
    let setup = setup.with_pose_set(pose_set);
    setup.check_cone()?;
    let job = setup.job(opts.seed);
    let Some((streamed, adaptive)) = stream::trials(&job, opts, setup.figure_count(), resume, progress)? else {
        return Ok(None);
    };
    let summary = match &opts.out {
        Some(dir) => {
            // The statistics from the files, one column at a time.
            let columns = DiskColumns::build(dir, setup.figure_count())?;
            let analysis = analyse_columns(&columns, streamed.failures)?;
            let opts = Options { trials: analysis.trials as u64, ..opts.clone() };
            let mut summary = summarise_run(config, &job, &analysis, &opts)?;
            summary.adaptive = adaptive;
            write_outputs(dir, &summary, &columns)?;
            drop(columns);
            // The first of two compared runs is complete with the second and the comparison.
            if opts.comparison.is_none_or(|c| c == Comparison::Second) {
                rundir::set_state(dir, RunState::Complete)?;
            }
            summary
        }
        None => {
            let analysis = analyse(&streamed.results, 0);
            let opts = Options { trials: streamed.results.len() as u64, ..opts.clone() };
            let mut summary = summarise_run(config, &job, &analysis, &opts)?;
            summary.adaptive = adaptive;
            if let Some(dir) = &opts.plots_dir {
                crate::output::plots::write_all(dir, &summary, &streamed.results[..])?;
            }
            summary
        }
    };
    Ok(Some(summary))
}

#[cfg(test)]
mod tests;
