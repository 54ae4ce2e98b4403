//! The calibrated machine as machine files: the controller's new model, and the measured
//! configuration the Monte Carlo around this machine runs on.

use hexcal_core::calibration::{Calibration, DefaultCalibrationInput};
use hexcal_core::frame::frame_from_three_points;
use nalgebra::{Point3, Vector3};

use crate::config::{Kinematics, MachineConfig, Station};

/// The platform gauge points in PR, averaged over every triangle the input measured (each
/// sweep pose, the spindle circle, each home repeat): r1 = 0, r2 on +x, r3 in the xy plane.
#[must_use]
pub fn gauge_points_pr(input: &DefaultCalibrationInput<f64>) -> [[f64; 3]; 3] {
    gauge_points_pr_of(std::iter::empty(), input)
}

/// [`gauge_points_pr`] over `extra` triangles too (the pose set's), taken first.
#[must_use]
pub fn gauge_points_pr_of(
    extra: impl Iterator<Item = [Point3<f64>; 3]>,
    input: &DefaultCalibrationInput<f64>,
) -> [[f64; 3]; 3] {
    let triangles = extra
        .chain(input.sweeps.iter().flatten().map(|s| s.platform_points))
        .chain(input.spindle.iter().map(|s| s.platform_points))
        .chain(input.home.iter().map(|h| h.platform_points));
    let mut sum = [Vector3::zeros(); 3];
    let mut n = 0.0;
    for t in triangles {
        let [a, b, c] = t;
        let Ok(meas_t_pr) = frame_from_three_points(&a, &b, &c) else { continue };
        for (s, p) in sum.iter_mut().zip(&t) {
            *s += meas_t_pr.inverse_transform_point(p).coords;
        }
        n += 1.0;
    }
    let mean = sum.map(|s| s / n);
    // r1 is the origin, r2 lies on x and r3 in the xy plane by construction; write the zeros
    // exactly.
    [[0.0, 0.0, 0.0], [mean[1].x, 0.0, 0.0], [mean[2].x, mean[2].y, 0.0]]
}

fn xyz(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The recovered parameters as a `[kinematics]` table.
#[must_use]
pub fn kinematics(cal: &Calibration<f64>, gauge_pr: [[f64; 3]; 3]) -> Kinematics {
    let h = &cal.hexapod;
    Kinematics {
        base_joints_mm: h.base_joints_m().map(|p| xyz(&p)),
        platform_joints_mm: h.platform_joints_s().map(|p| xyz(&p)),
        initial_lengths_mm: *h.initial_lengths_mm(),
        spindle_nose_mm: xyz(&h.spindle_nose_pr()),
        spindle_axis: h.spindle_axis_pr().into_inner().into(),
        platform_gauge_points_mm: gauge_pr,
    }
}

/// The calibrated machine file: `original` with the recovered parameters as the controller's
/// model (`[kinematics]`); the rest (plan, budgets, tests, the true machine's tolerances) as
/// it was, so `simulate`, `plan export` and `export` run on it.
#[must_use]
pub fn calibrated_config(original: &MachineConfig, k: &Kinematics, when: &str) -> MachineConfig {
    MachineConfig {
        name: format!("{} — calibrated {when}", original.name),
        kinematics: Some(k.clone()),
        ..original.clone()
    }
}

/// The measured configuration: the controller's model as it was during the measurement, the
/// recovered machine as the truth (`[true_machine.kinematics]`, nothing drawn), and the
/// tracker stations and R gauge points where the measurement found them (each station's
/// position and its yaw about M's z; a tracker stands level, and its small residual tilt
/// is not modelled).
#[must_use]
pub fn measured_config(
    original: &MachineConfig,
    k: &Kinematics,
    cal: &Calibration<f64>,
    input: &DefaultCalibrationInput<f64>,
) -> MachineConfig {
    let mut config = original.clone();
    config.name = format!("{} — as measured", original.name);
    let t = &mut config.true_machine;
    t.kinematics = Some(k.clone());
    t.joint_tolerance_mm = 0.0;
    t.length_tolerance_mm = 0.0;
    t.platform_point_tolerance_mm = 0.0;
    t.spindle_tilt_tolerance_rad = 0.0;
    let mut stations = Vec::new();
    for (i, r) in input.stations.iter().enumerate() {
        let [a, b, c] = r;
        let Ok(meas_t_r) = frame_from_three_points(a, b, c) else { return config };
        let m_t_meas = cal.m_t_r * meas_t_r.inverse();
        let rot = m_t_meas.rotation.to_rotation_matrix().into_inner();
        let yaw_deg = rot[(1, 0)].atan2(rot[(0, 0)]).to_degrees();
        stations.push(Station { position_mm: xyz(&Point3::from(m_t_meas.translation.vector)), yaw_deg });
        if i == 0 {
            config.plan.r_gauge_points_mm = r.map(|p| xyz(&(m_t_meas * p)));
        }
    }
    config.plan.stations = stations;
    config
}
