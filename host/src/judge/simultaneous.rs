//! Judging a measurement calibrated by simultaneous identification: the residuals of the
//! steps it shares with the sequential method (worktable plane, X-axis line, spindle circle)
//! and, per pose of the pose set and strut, the identification's inverse-kinematic residual;
//! their σ and step RMS by simulation of the measured configuration, as [`super::expected`]
//! does for the sequential method.

use hexcal_core::calibration::{
    DEFAULT_CAPACITY, DefaultCalibrationInput, MeasuredPose, SimultaneousCalibration, SimultaneousError,
    calibrate_simultaneous,
};
use hexcal_core::identification::IdentifyOptions;
use nalgebra::Isometry3;
use rayon::prelude::*;

use super::residuals::{Kind, Residual, ResidualError, full, residuals, three_point_frame};
use super::{Expected, aggregate};
use crate::config::MAX_SIMULTANEOUS_POSES;
use crate::procedure::budget::{ErrorModel, Sampler};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::poseset::PoseSet;
use crate::program::Role;
use crate::program::intake::Kept;
use crate::propagation::montecarlo::trial_rng;

/// The simultaneous calibration of `input`'s frames and spindle and `poses`, identified from
/// `start` (the controller's model) with the default options.
///
/// # Errors
/// The core's [`SimultaneousError`], boxed (it is large).
pub fn calibrate_poses(
    input: &DefaultCalibrationInput<f64>,
    poses: &[MeasuredPose<f64>],
    start: &hexcal_core::hexapod::Hexapod<f64>,
) -> Result<SimultaneousCalibration<f64>, Box<SimultaneousError<f64>>> {
    calibrate_simultaneous::<f64, DEFAULT_CAPACITY, MAX_SIMULTANEOUS_POSES>(
        input,
        poses,
        start,
        &IdentifyOptions::default(),
    )
    .map_err(Box::new)
}

/// Every residual of a simultaneous calibration `cal`: the shared steps of `input` (its
/// sweeps and home repeats, which the method does not use, left out) and, for each of
/// `poses` (the program's pose `kept[j]`) and strut i, |M·T·PR·pᵢ − bᵢ| − L0ᵢ − dᵢⱼ.
///
/// # Errors
/// [`ResidualError`] when a frame or fit cannot be rebuilt.
pub fn residuals_simultaneous(
    input: &DefaultCalibrationInput<f64>,
    kept: &Kept,
    poses: &[MeasuredPose<f64>],
    kept_poses: &[usize],
    cal: &SimultaneousCalibration<f64>,
) -> Result<Vec<Residual>, ResidualError> {
    let mut shared = input.clone();
    for s in &mut shared.sweeps {
        s.clear();
    }
    shared.home.clear();
    let kept = Kept { sweeps: Default::default(), home: Vec::new(), ..kept.clone() };
    let cal = &cal.calibration;
    let mut out = residuals(&shared, &kept, cal)?;
    let m_t_meas: Vec<Isometry3<f64>> = input
        .stations
        .iter()
        .map(|r| three_point_frame(r).map(|meas_t_r| cal.m_t_r * meas_t_r.inverse()))
        .collect::<Result<_, _>>()?;
    let hex = &cal.hexapod;
    let pr_t_s = hex.spindle_in_pr();
    for (p, &pose) in poses.iter().zip(kept_poses) {
        let m_t_station = m_t_meas.get(usize::from(p.station)).ok_or(ResidualError::UnknownStation(p.station))?;
        let m_t_pr = m_t_station * three_point_frame(&p.platform_points)?;
        for strut in 0..6 {
            let joint = m_t_pr * (pr_t_s * hex.platform_joints_s()[strut]);
            let length = (joint - hex.base_joints_m()[strut]).norm();
            let value_mm = length - hex.initial_lengths_mm()[strut] - p.displacements_mm[strut];
            out.push(Residual { role: Role::PosePlatform { pose, point: 0 }, kind: Kind::PoseLength(strut), value_mm });
        }
    }
    Ok(out)
}

/// Simulates `trials` simultaneous calibrations of `data`'s frames and spindle and `set`
/// under `model` (trial i from stream i of `seed`: the sequential measurement's draws first,
/// then the pose set's, as in a Monte Carlo trial) and records every residual.
#[must_use]
pub fn expected_simultaneous(
    data: &PerfectDataset,
    set: &PoseSet,
    model: &ErrorModel,
    trials: u64,
    seed: u64,
) -> Expected {
    let start = &data.procedure.nominal.hexapod;
    let kept_poses: Vec<usize> = (0..set.len()).collect();
    let per_trial: Vec<super::TrialResiduals> = (0..trials)
        .into_par_iter()
        .map_init(
            || (DefaultCalibrationInput::new(), Vec::new()),
            |(input, poses), i| {
                let mut rng = trial_rng(seed, i);
                let mut draw = Sampler { model, rng: &mut rng };
                data.measurements.fill(input, &mut draw);
                set.fill(poses, &mut draw);
                let cal = calibrate_poses(input, poses, start).ok()?;
                let list = residuals_simultaneous(input, &full(input), poses, &kept_poses, &cal).ok()?;
                Some((list, cal.calibration.hexapod.to_parameters()))
            },
        )
        .collect();
    aggregate(&per_trial, &data.procedure.truth.hexapod.to_parameters(), trials)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::{NoErrors, Sources};

    #[test]
    fn perfect_pose_residuals_vanish_and_simulated_ones_match_the_budget_scale() {
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let commanded = crate::program::poses::pose_set_commanded(&config).unwrap();
        let set = PoseSet::build(&data.procedure, commanded).unwrap();
        let input = data.input(&mut NoErrors);
        let mut poses = Vec::new();
        set.fill(&mut poses, &mut NoErrors);
        let cal = calibrate_poses(&input, &poses, &data.procedure.nominal.hexapod).unwrap();
        let kept: Vec<usize> = (0..poses.len()).collect();
        let r = residuals_simultaneous(&input, &full(&input), &poses, &kept, &cal).unwrap();
        let pose_residuals: Vec<&Residual> = r.iter().filter(|r| matches!(r.kind, Kind::PoseLength(_))).collect();
        assert_eq!(pose_residuals.len(), 6 * 60);
        assert!(r.iter().all(|r| !matches!(r.kind, Kind::BaseSphere(_) | Kind::HomeLength(_))));
        let worst = pose_residuals.iter().map(|r| r.value_mm.abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst:e}");
        let model = ErrorModel::new(&config.budget, Sources::All);
        let e = expected_simultaneous(&data, &set, &model, 50, 1);
        assert_eq!((e.trials, e.failed), (50, 0));
        let sigma = e.sigma[&(Role::PosePlatform { pose: 0, point: 0 }, Kind::PoseLength(0))];
        // Tracker and strut errors of tens of µm give residuals of that order.
        assert!(sigma > 1e-3 && sigma < 0.2, "{sigma}");
    }
}
