//! The Monte Carlo propagation (paper steps 5–6; GUM Supplement 1 §7).
//!
//! Trial i draws every error from its own generator, `Pcg64::new(seed, i)` (stream i of the
//! master seed), corrupts the perfect dataset, re-runs the core calibration and records the
//! 47 parameter errors (recovered − true). Trials run in parallel with rayon in chunks, are
//! collected in index order and reduced sequentially, so the numbers are bit-identical for
//! any number of threads, and a shard `k/n` computes exactly the trials a single run would.

use std::ops::Range;

use hexcal_core::calibration::{DefaultCalibrationInput, calibrate_simultaneous, calibrate_with};
use hexcal_core::hexapod::PARAMETER_COUNT;
use rand_pcg::Pcg64;
use rayon::prelude::*;

use crate::acceptance::{Acceptance, Traces};
use crate::procedure::budget::{Draw, ErrorModel, with_draw};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::failure::{TrialError, TrialFailure, failures};
pub use crate::propagation::outcome::{Analysis, Outcome, RESIDUAL_NAMES, RESIDUALS};

fn residuals(d: &hexcal_core::calibration::Diagnostics<f64>) -> [f64; RESIDUALS] {
    let mean = |s: &[hexcal_core::fit::FitStats<f64>]| s.iter().map(|f| f.rms_mm).sum::<f64>() / s.len() as f64;
    [
        d.table_plane.rms_mm,
        d.x_axis.rms_mm,
        mean(&d.base_joints),
        mean(&d.platform_joints),
        d.spindle.in_plane.rms_mm,
        d.home_std_mm.iter().fold(0.0, |a, b| a.max(*b)),
    ]
}

/// One trial's outcome, or why its calibration (or a test command) failed.
pub type TrialResult = Result<Outcome, TrialError>;

/// What a trial runs: the error model, and the acceptance tests if any.
#[derive(Clone, Copy)]
pub struct Job<'a> {
    /// The perfect dataset.
    pub data: &'a PerfectDataset,
    /// The error sources.
    pub model: &'a ErrorModel,
    /// The acceptance tests run with each recovered model.
    pub acceptance: Option<&'a Acceptance>,
    /// When set, the trials calibrate by simultaneous identification from this pose set
    /// (docs/METHODS.md) instead of the sequential steps 2 and 4; the frames and the spindle
    /// come from the same measurements, with the same errors, either way.
    pub simultaneous: Option<&'a crate::procedure::poseset::PoseSet>,
    /// Master seed.
    pub seed: u64,
}

/// The generator of trial `index` under `seed`.
#[must_use]
pub fn trial_rng(seed: u64, index: u64) -> Pcg64 {
    Pcg64::new(u128::from(seed), u128::from(index))
}

/// One trial: corrupt, calibrate, compare with the truth, run the acceptance tests.
pub fn trial(job: &Job<'_>, index: u64) -> TrialResult {
    trial_with(job, index, &mut DefaultCalibrationInput::new(), false).map(|(o, _)| o)
}

/// [`trial`] with the caller's input buffer (one per worker thread: the input is large, and
/// refilling it costs less than building it anew), optionally keeping the circular traces.
/// The same random stream serves the calibration data and then the tests, so a trial is
/// reproduced exactly from (seed, index).
pub fn trial_with(
    job: &Job<'_>,
    index: u64,
    input: &mut DefaultCalibrationInput<f64>,
    traces: bool,
) -> Result<(Outcome, Option<Traces>), TrialError> {
    let mut rng = trial_rng(job.seed, index);
    let end = job.data.measurements.duration_s();
    with_draw!(job.model, &mut rng, (job.seed, index, end), |draw| trial_body(job, input, draw, traces))
}

/// [`trial_with`] with the trial's draws: the same machine (one realisation under the physical
/// model) is calibrated and then tested.
fn trial_body(
    job: &Job<'_>,
    input: &mut DefaultCalibrationInput<f64>,
    draw: &mut impl Draw,
    traces: bool,
) -> Result<(Outcome, Option<Traces>), TrialError> {
    let cal = calibrate_trial(job, input, draw)?;
    let got = cal.hexapod.to_parameters();
    let want = job.data.procedure.truth.hexapod.to_parameters();
    let mut params = [0.0; PARAMETER_COUNT];
    for ((o, g), w) in params.iter_mut().zip(&got).zip(&want) {
        *o = g - w;
    }
    let (figures, traces) = match job.acceptance {
        Some(a) => a.run(&job.data.procedure.truth, &cal.hexapod, draw, traces),
        None => (Vec::new(), None),
    };
    Ok((Outcome { params, figures, residuals: residuals(&cal.diagnostics) }, traces))
}

/// The model trial `index` recovers (its calibration alone, as [`trial_with`] runs it), or why
/// its calibration failed.
///
/// # Errors
/// The trial's calibration error.
pub fn recovered_model(
    job: &Job<'_>,
    index: u64,
    input: &mut DefaultCalibrationInput<f64>,
) -> Result<hexcal_core::Hexapod<f64>, TrialError> {
    let mut rng = trial_rng(job.seed, index);
    let end = job.data.measurements.duration_s();
    Ok(with_draw!(job.model, &mut rng, (job.seed, index, end), |draw| calibrate_trial(job, input, draw))?.hexapod)
}

/// The trial's measurements drawn from `draw` and calibrated by the job's method: the
/// sequential input first (its frames and spindle serve both methods), then, for the
/// simultaneous method, the pose set's readings, identified from the nominal model.
fn calibrate_trial(
    job: &Job<'_>,
    input: &mut DefaultCalibrationInput<f64>,
    draw: &mut impl Draw,
) -> Result<hexcal_core::calibration::Calibration<f64>, TrialError> {
    job.data.measurements.fill(input, draw);
    let Some(set) = job.simultaneous else { return Ok(calibrate_with(input, &job.data.calibration)?) };
    let mut poses = Vec::with_capacity(set.len());
    set.fill(&mut poses, draw);
    let start = &job.data.procedure.nominal.hexapod;
    let options = hexcal_core::identification::IdentifyOptions::default();
    Ok(calibrate_simultaneous::<
        f64,
        { hexcal_core::calibration::DEFAULT_CAPACITY },
        { crate::config::MAX_SIMULTANEOUS_POSES },
    >(input, &poses, start, &options)?
    .calibration)
}

/// The acceptance tests with the nominal (uncalibrated) model, trial `index`'s errors: what
/// the calibration buys. A test that cannot run has its figures NaN ([`Acceptance::run`]).
#[must_use]
pub fn nominal_trial(job: &Job<'_>, acceptance: &Acceptance, index: u64) -> Vec<f64> {
    let mut rng = trial_rng(job.seed ^ 0x6e6f_6d69_6e61_6c00, index);
    let end = job.data.measurements.duration_s();
    // The same machine realisation as trial `index`'s (its own stream of the job's seed).
    with_draw!(job.model, &mut rng, (job.seed, index, end), |draw| {
        acceptance.run(&job.data.procedure.truth, &job.data.procedure.nominal.hexapod, draw, false).0
    })
}

/// Trials `range` in parallel, in index order; `progress` is called after each chunk with
/// the number of trials done so far.
pub fn run_range(job: &Job<'_>, range: Range<u64>, mut progress: impl FnMut(u64)) -> Vec<TrialResult> {
    const CHUNK: u64 = 4096;
    let mut out = Vec::with_capacity(usize::try_from(range.end - range.start).unwrap_or(0));
    let mut start = range.start;
    while start < range.end {
        let end = (start + CHUNK).min(range.end);
        let chunk: Vec<TrialResult> = (start..end)
            .into_par_iter()
            .map_init(DefaultCalibrationInput::new, |input, i| trial_with(job, i, input, false).map(|(o, _)| o))
            .collect();
        out.extend(chunk);
        progress(end - range.start);
        start = end;
    }
    out
}

/// Summarises trial results (sequentially, in index order, one column at a time:
/// [`crate::propagation::columns::analyse_columns`]).
#[must_use]
pub fn analyse<E: TrialFailure>(results: &[Result<Outcome, E>], first_index: u64) -> Analysis {
    match crate::propagation::columns::analyse_columns(results, failures(results, first_index)) {
        Ok(a) => a,
        Err(never) => match never {},
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::Sources;

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let model = ErrorModel::new(&config.budget, Sources::All);
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let job = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 42 };
            pool.install(|| run_range(&job, 0..600, |_| {}))
        };
        let one = run(1);
        let three = run(3);
        assert_eq!(one.len(), 600);
        for (a, b) in one.iter().zip(&three) {
            let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
            assert!(a.params.iter().zip(&b.params).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }

    #[test]
    fn a_shard_is_the_same_trials_as_the_whole_run() {
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let model = ErrorModel::new(&config.budget, Sources::All);
        let acceptance = crate::acceptance::Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
        let job = Job { data: &data, model: &model, acceptance: Some(&acceptance), simultaneous: None, seed: 9 };
        let whole = run_range(&job, 0..100, |_| {});
        let tail = run_range(&job, 60..100, |_| {});
        assert_eq!(&whole[60..], &tail[..]);
    }

    #[test]
    fn random_characters_and_zero_tracker_terms_calibrate_as_the_paper_model_bit_for_bit() {
        let paper = MachineConfig::default();
        let mut physical = paper.clone();
        physical.budget.error_model = crate::config::Preset::Physical;
        for c in physical.budget.base_half.iter_mut().chain(physical.budget.platform_half.iter_mut()) {
            c.character = crate::config::Character::Random;
        }
        let t = &mut physical.budget.tracker;
        (t.smr_centring_mm, t.nest_reseat_mm, t.refraction_ppm, t.drift_mm, t.encoder_systematic_urad) =
            (0.0, 0.0, 0.0, 0.0, 0.0);
        let data = PerfectDataset::build(&paper).unwrap();
        let run = |config: &MachineConfig| {
            let model = ErrorModel::new(&config.budget, Sources::All);
            let job = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 8 };
            run_range(&job, 0..40, |_| {})
        };
        let (a, b) = (run(&paper), run(&physical));
        for (x, y) in a.iter().zip(&b) {
            let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
            assert!(x.params.iter().zip(&y.params).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        // With the tracker's terms at their defaults the readings move.
        let mut with_terms = physical.clone();
        with_terms.budget.tracker = crate::config::Budget::default().tracker;
        let c = run(&with_terms);
        assert_ne!(a[0].as_ref().unwrap().params, c[0].as_ref().unwrap().params);
    }
}
