//! The workspace map's Monte Carlo (docs/ACCEPTANCE.md, "The workspace map"): the first
//! `trials` trials' recovered models, and the nominal model, executed at every grid pose on
//! the true machine; per pose the statistics of the tool's position and orientation error,
//! and over the workspace the largest and the RMS of them.
//!
//! A map trial re-runs trial i's calibration (the same model the main run recovered) and
//! draws the map's strut errors from a stream of its own, so the main run's numbers do not
//! change with the map. Trials run in parallel and are reduced in index order: the map is
//! bit-identical for any number of threads.

use hexcal_core::Hexapod;
use hexcal_core::calibration::DefaultCalibrationInput;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::acceptance::Acceptance;
use crate::acceptance::map::{ExcludedPose, GridPose, PoseError6, WorkspaceGrid};
use crate::procedure::budget::with_draw;
use crate::propagation::montecarlo::{Job, recovered_model, trial_rng};
use crate::propagation::stats::{mean_std, summarise};

/// Blocks of the numerical uncertainty of each p95 (GUM S1 §7.9.4).
pub const MAP_BLOCKS: usize = 10;
/// Stream salt of the map's strut errors with the recovered models.
const CALIBRATED_SALT: u64 = 0x6d61_705f_6361_6c00;
/// Stream salt of the map's strut errors with the nominal model.
const NOMINAL_SALT: u64 = 0x6d61_705f_6e6f_6d00;
/// Trials computed in parallel before their reduction.
const CHUNK: u64 = 128;

/// The statistics of one grid pose over the map's trials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseStats {
    /// The pose.
    pub pose: GridPose,
    /// Trials in which the model's command at this pose was within the stroke.
    pub trials: usize,
    /// Mean of the tool's position error (x, y, z in M), mm.
    pub mean_mm: [f64; 3],
    /// Standard uncertainty of each component of the position error, mm.
    pub u_mm: [f64; 3],
    /// Standard uncertainty of the position error's norm, mm.
    pub norm_u_mm: f64,
    /// 95th percentile of the position error's norm, mm.
    pub norm_p95_mm: f64,
    /// Numerical standard uncertainty of that p95 (GUM S1 §7.9.4, [`MAP_BLOCKS`] blocks), mm.
    pub norm_p95_numerical_u_mm: f64,
    /// Mean of the orientation error (small rotation about M's x, y, z), rad.
    pub mean_rad: [f64; 3],
    /// Standard uncertainty of each component of the orientation error, rad.
    pub u_rad: [f64; 3],
    /// Standard uncertainty of the orientation error's norm (its angle), rad.
    pub angle_u_rad: f64,
    /// 95th percentile of the orientation error's angle, rad.
    pub angle_p95_rad: f64,
    /// Numerical standard uncertainty of that p95, rad.
    pub angle_p95_numerical_u_rad: f64,
}

/// Where a workspace figure is largest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// The pose.
    pub pose: GridPose,
    /// The figure there (unit in the field's name that holds it).
    pub value: f64,
}

/// The map with one model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelMap {
    /// Per grid pose, in the grid's order.
    pub poses: Vec<PoseStats>,
    /// The largest p95 of the position error's norm, mm, and where.
    pub worst_p95_mm: Option<Worst>,
    /// RMS over the grid of the p95 of the position error's norm, mm.
    pub rms_p95_mm: f64,
    /// The largest standard uncertainty of the position error's norm, mm, and where.
    pub worst_u_mm: Option<Worst>,
    /// RMS over the grid of the standard uncertainty of the position error's norm, mm.
    pub rms_u_mm: f64,
    /// The largest p95 of the orientation error's angle, rad, and where.
    pub worst_p95_rad: Option<Worst>,
    /// RMS over the grid of the p95 of the orientation error's angle, rad.
    pub rms_p95_rad: f64,
    /// The largest numerical standard uncertainty of a position p95 (GUM S1 §7.9.4), mm;
    /// `None` (`null` in summary.json) when it cannot be estimated: too few trials for the
    /// map's blocks (fewer than 20 a block).
    pub largest_p95_numerical_u_mm: Option<f64>,
    /// Grid poses at which the command failed in some trial: (pose index, trials).
    pub not_run: Vec<(usize, usize)>,
}

/// The workspace map of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapReport {
    /// Trials the map comes from.
    pub trials: usize,
    /// Of those, trials whose calibration failed (left out of the calibrated map).
    pub failed_calibrations: usize,
    /// Blocks of the numerical uncertainty of each p95.
    pub blocks: usize,
    /// Grid poses left out at planning, and why.
    pub excluded: Vec<ExcludedPose>,
    /// With each trial's recovered model.
    pub calibrated: ModelMap,
    /// With the nominal (uncalibrated) model.
    pub nominal: ModelMap,
}

/// Per pose, the trials' errors in index order (`None` where the command failed).
struct Accumulator {
    errors: Vec<Vec<[f64; 6]>>,
    not_run: Vec<usize>,
}

impl Accumulator {
    /// Room for `trials` at each of `poses`, reserved at once (growing by doubling would
    /// take up to twice the memory the configuration's check allows).
    fn new(poses: usize, trials: usize) -> Self {
        Self { errors: (0..poses).map(|_| Vec::with_capacity(trials)).collect(), not_run: vec![0; poses] }
    }

    fn add(&mut self, trial: &[PoseError6]) {
        for ((list, miss), e) in self.errors.iter_mut().zip(&mut self.not_run).zip(trial) {
            match e {
                Some(v) => list.push(*v),
                None => *miss += 1,
            }
        }
    }
}

/// The p95 of `values` (in trial order) and its numerical standard uncertainty from
/// [`MAP_BLOCKS`] consecutive blocks, with the standard deviation of the values.
fn p95_with_u(values: &[f64]) -> (f64, f64, f64) {
    let n = values.len() / MAP_BLOCKS;
    let blocks: Vec<f64> = if n >= 20 {
        values.chunks_exact(n).take(MAP_BLOCKS).map(|b| summarise(&mut b.to_vec()).p95).collect()
    } else {
        Vec::new()
    };
    let numerical =
        if blocks.len() == MAP_BLOCKS { mean_std(&blocks).1 / (MAP_BLOCKS as f64).sqrt() } else { f64::NAN };
    let all = summarise(&mut values.to_vec());
    (all.p95, numerical, all.std)
}

fn component_stats(errors: &[[f64; 6]], offset: usize) -> ([f64; 3], [f64; 3]) {
    let mut mean = [0.0; 3];
    let mut u = [0.0; 3];
    for k in 0..3 {
        let v: Vec<f64> = errors.iter().map(|e| e[offset + k]).collect();
        (mean[k], u[k]) = mean_std(&v);
    }
    (mean, u)
}

fn pose_stats(pose: GridPose, errors: &[[f64; 6]]) -> PoseStats {
    let norm = |e: &[f64; 6], o: usize| (e[o] * e[o] + e[o + 1] * e[o + 1] + e[o + 2] * e[o + 2]).sqrt();
    let (mean_mm, u_mm) = component_stats(errors, 0);
    let (mean_rad, u_rad) = component_stats(errors, 3);
    let positions: Vec<f64> = errors.iter().map(|e| norm(e, 0)).collect();
    let angles: Vec<f64> = errors.iter().map(|e| norm(e, 3)).collect();
    let (norm_p95_mm, norm_p95_numerical_u_mm, norm_u_mm) = p95_with_u(&positions);
    let (angle_p95_rad, angle_p95_numerical_u_rad, angle_u_rad) = p95_with_u(&angles);
    PoseStats {
        pose,
        trials: errors.len(),
        mean_mm,
        u_mm,
        norm_u_mm,
        norm_p95_mm,
        norm_p95_numerical_u_mm,
        mean_rad,
        u_rad,
        angle_u_rad,
        angle_p95_rad,
        angle_p95_numerical_u_rad,
    }
}

/// The largest of `value` over `poses` (NaN values are skipped) and the RMS.
fn worst_and_rms(poses: &[PoseStats], value: impl Fn(&PoseStats) -> f64) -> (Option<Worst>, f64) {
    let finite: Vec<(&PoseStats, f64)> = poses.iter().map(|p| (p, value(p))).filter(|(_, v)| v.is_finite()).collect();
    let worst = finite.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map(|(p, v)| Worst { pose: p.pose, value: *v });
    let rms = (finite.iter().map(|(_, v)| v * v).sum::<f64>() / finite.len() as f64).sqrt();
    (worst, rms)
}

/// The map of one model from its accumulated errors.
fn model_map(grid: &WorkspaceGrid, acc: &Accumulator) -> ModelMap {
    let poses: Vec<(&GridPose, &Vec<[f64; 6]>)> = grid.poses().zip(&acc.errors).collect();
    let poses: Vec<PoseStats> = poses.into_par_iter().map(|(g, e)| pose_stats(*g, e)).collect();
    let (worst_p95_mm, rms_p95_mm) = worst_and_rms(&poses, |p| p.norm_p95_mm);
    let (worst_u_mm, rms_u_mm) = worst_and_rms(&poses, |p| p.norm_u_mm);
    let (worst_p95_rad, rms_p95_rad) = worst_and_rms(&poses, |p| p.angle_p95_rad);
    let largest_p95_numerical_u_mm =
        poses.iter().map(|p| p.norm_p95_numerical_u_mm).filter(|v| v.is_finite()).reduce(f64::max);
    let not_run = acc.not_run.iter().enumerate().filter(|(_, n)| **n > 0).map(|(i, n)| (i, *n)).collect();
    ModelMap {
        poses,
        worst_p95_mm,
        rms_p95_mm,
        worst_u_mm,
        rms_u_mm,
        worst_p95_rad,
        rms_p95_rad,
        largest_p95_numerical_u_mm,
        not_run,
    }
}

/// What the outputs say of a numerical u of a p95 that cannot be estimated.
pub const NUMERICAL_NOT_AVAILABLE: &str = "not available (too few trials for the blocks)";

impl MapReport {
    /// The larger of the two models' largest numerical u of a p95 (GUM S1 §7.9.4), mm;
    /// `None` when neither could be estimated (too few trials for the blocks).
    #[must_use]
    pub fn largest_p95_numerical_u_mm(&self) -> Option<f64> {
        match (self.calibrated.largest_p95_numerical_u_mm, self.nominal.largest_p95_numerical_u_mm) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }
}

/// Trial i's model, given a calibration input buffer; `None` when its calibration failed.
type ModelOf<'a> = dyn Fn(u64, &mut DefaultCalibrationInput<f64>) -> Option<Hexapod<f64>> + Sync + 'a;

/// Runs the map for trials `0..trials`, `model_of` giving each trial's model (or `None` when
/// its calibration failed) and `salt` the stream of its strut errors; returns the accumulated
/// errors and the trials without a model.
fn accumulate(
    job: &Job<'_>,
    acceptance: &Acceptance,
    grid: &WorkspaceGrid,
    trials: u64,
    salt: u64,
    model_of: &ModelOf<'_>,
) -> (Accumulator, usize) {
    let truth = &job.data.procedure.truth;
    let mut acc = Accumulator::new(grid.len(), usize::try_from(trials).unwrap_or(0));
    let mut failed = 0;
    let mut start = 0;
    while start < trials {
        let end = (start + CHUNK).min(trials);
        let chunk: Vec<Option<Vec<PoseError6>>> = (start..end)
            .into_par_iter()
            .map_init(DefaultCalibrationInput::new, |input, i| {
                let model = model_of(i, input)?;
                let mut rng = trial_rng(job.seed ^ salt, i);
                let end = job.data.measurements.duration_s();
                Some(with_draw!(job.model, &mut rng, (job.seed, i, end), |draw| {
                    grid.errors(truth, &model, acceptance.correction(), draw)
                }))
            })
            .collect();
        for trial in chunk {
            match trial {
                Some(t) => acc.add(&t),
                None => failed += 1,
            }
        }
        start = end;
    }
    (acc, failed)
}

/// The workspace map of the run `job` describes, over its first `trials` trials at most (the
/// grid's own count otherwise), or `None` when the machine file asks for no map.
#[must_use]
pub fn workspace_map(job: &Job<'_>, acceptance: &Acceptance, trials: u64) -> Option<MapReport> {
    let grid = acceptance.map()?;
    let n = trials.min(grid.trials as u64);
    let recovered = |i, input: &mut DefaultCalibrationInput<f64>| recovered_model(job, i, input).ok();
    let (calibrated, failed_calibrations) = accumulate(job, acceptance, grid, n, CALIBRATED_SALT, &recovered);
    let calibrated = model_map(grid, &calibrated);
    let nominal_model = &job.data.procedure.nominal.hexapod;
    let nominal = |_, _: &mut DefaultCalibrationInput<f64>| Some(*nominal_model);
    let (nominal, _) = accumulate(job, acceptance, grid, n, NOMINAL_SALT, &nominal);
    let nominal = model_map(grid, &nominal);
    Some(MapReport {
        trials: n as usize,
        failed_calibrations,
        blocks: MAP_BLOCKS,
        excluded: grid.excluded.clone(),
        calibrated,
        nominal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::{ErrorModel, Sources};
    use crate::procedure::dataset::PerfectDataset;

    fn small_map(threads: usize) -> MapReport {
        let mut config = MachineConfig::default();
        if let Some(g) = config.tests.map.as_mut() {
            g.x_mm = vec![-200.0, 200.0];
            g.y_mm = vec![0.0];
            g.z_mm = vec![300.0, 500.0];
            g.yaw_deg = vec![30.0];
            g.trials = 200;
        }
        let data = PerfectDataset::build(&config).unwrap();
        let model = ErrorModel::new(&config.budget, Sources::All);
        let acceptance = Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
        let job = Job { data: &data, model: &model, acceptance: Some(&acceptance), simultaneous: None, seed: 5 };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| workspace_map(&job, &acceptance, 10_000)).unwrap()
    }

    #[test]
    fn the_map_does_not_depend_on_thread_count() {
        let (one, three) = (small_map(1), small_map(3));
        assert_eq!(one, three);
        assert_eq!(one.trials, 200);
        assert_eq!(one.calibrated.poses.len(), 2 * 2 * 6);
        let worst = one.calibrated.worst_p95_mm.unwrap();
        assert!(one.calibrated.poses.iter().all(|p| p.norm_p95_mm <= worst.value));
        assert!(one.calibrated.poses.iter().all(|p| p.norm_p95_numerical_u_mm.is_finite()));
    }

    #[test]
    fn p95_and_its_numerical_uncertainty_of_a_known_sample() {
        // 1..=1000 in order: p95 = y(950) = 950; and every block of 100 consecutive
        // values of a sequence 1..=1000 has p95 at its 95th value.
        let values: Vec<f64> = (1..=1000).map(f64::from).collect();
        let (p95, numerical, _) = p95_with_u(&values);
        assert_eq!(p95, 950.0);
        // Block k holds 100k+1 … 100k+100: p95 = 100k + 95, standard deviation of those over
        // √10.
        let blocks: Vec<f64> = (0..10).map(|k| f64::from(100 * k + 95)).collect();
        assert!((numerical - mean_std(&blocks).1 / 10f64.sqrt()).abs() < 1e-12);
    }
}
