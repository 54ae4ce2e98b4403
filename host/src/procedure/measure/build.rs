//! Building the measurement geometry once per run (`Measurements::new`): every pause and the
//! home measurement in its station's frame, and the plan's lists checked against the
//! calibration input's capacity.

use hexcal_core::calibration::{DEFAULT_CAPACITY, MAX_STATIONS};
use nalgebra::{Point3, Vector3};

use super::{Home, Pause, Station, strut_points};
use crate::procedure::budget::Beam;
use crate::procedure::physical::{PhysicalProcedure, ProcedureError, SweepSample};
use crate::procedure::strut_state::JointAxes;

fn point_motion(pose: &hexcal_core::Pose<f64>, p_s: &Point3<f64>, per_mm: &nalgebra::Vector6<f64>) -> Vector3<f64> {
    let rp = pose.rotation_matrix() * p_s.coords;
    Vector3::new(per_mm[0], per_mm[1], per_mm[2]) + Vector3::new(per_mm[3], per_mm[4], per_mm[5]).cross(&rp)
}

/// Every list of `data` within the calibration input's capacity, and every station named
/// present.
pub(super) fn check_capacities(data: &PhysicalProcedure) -> Result<(), ProcedureError> {
    let capacity = |what: &'static str, count: usize, capacity: usize| {
        if count <= capacity { Ok(()) } else { Err(ProcedureError::Capacity { what, count, capacity }) }
    };
    capacity("tracker stations", data.stations.len(), MAX_STATIONS)?;
    if data.stations.is_empty() {
        return Err(ProcedureError::Capacity {
            what: "tracker stations (none given)",
            count: 0,
            capacity: MAX_STATIONS,
        });
    }
    if data.sweep_station.iter().any(|s| *s >= data.stations.len()) {
        return Err(ProcedureError::Capacity {
            what: "tracker stations named by plan.sweep_station",
            count: data.sweep_station.iter().max().map_or(0, |s| s + 1),
            capacity: data.stations.len(),
        });
    }
    capacity("worktable points", data.table_m.len(), DEFAULT_CAPACITY)?;
    capacity("X-axis points", data.x_axis_m.len(), DEFAULT_CAPACITY)?;
    for sweep in &data.sweeps {
        capacity("sweep poses", sweep.len(), DEFAULT_CAPACITY)?;
    }
    capacity("spindle stops", data.spindle_s.len(), DEFAULT_CAPACITY)?;
    capacity("home repeats", data.home_repeats, DEFAULT_CAPACITY)
}

/// Sweep pause `sample` of strut `strut`, measured from `station`.
pub(super) fn pause(
    data: &PhysicalProcedure,
    axes: &JointAxes,
    station: &Station,
    strut: usize,
    sample: &SweepSample,
) -> Pause {
    let hex = &data.truth.hexapod;
    let (pose, per_length) = (&sample.pose, &sample.pose_per_length);
    let base_m = hex.base_joints_m()[strut];
    let joint_s = hex.platform_joints_s()[strut];
    let joint_m = pose.transform_point(&joint_s);
    let gauge = data.truth.platform_gauge_s.map(|g| station.to_meas(&pose.transform_point(&g)));
    Pause {
        base: station.to_meas(&base_m),
        strut: station.rotate(&(joint_m - base_m)),
        strut_per_mm: station.rotate(&point_motion(pose, &joint_s, per_length)),
        gauge,
        gauge_per_mm: data.truth.platform_gauge_s.map(|g| station.rotate(&point_motion(pose, &g, per_length))),
        strut_beams: strut_points(base_m, joint_m, data.gauge_fixture_mm, data.strut_gauge_offset_mm)
            .map(|g| Beam::to(&station.to_meas(&g))),
        gauge_beams: gauge.map(|g| Beam::to(&g)),
        at: axes.at(hex, pose, strut, -per_length[2]),
    }
}

/// The home measurement from station `s0`.
pub(super) fn home(data: &PhysicalProcedure, axes: &JointAxes, s0: &Station) -> Home {
    let gauge_s = data.truth.platform_gauge_s;
    let gauge = gauge_s.map(|g| s0.to_meas(&data.home.transform_point(&g)));
    Home {
        gauge,
        gauge_per_mm: gauge_s.map(|g| {
            core::array::from_fn(|i| {
                s0.rotate(&point_motion(&data.home, &g, &data.home_pose_per_length.column(i).into_owned()))
            })
        }),
        beams: gauge.map(|g| Beam::to(&g)),
        struts: core::array::from_fn(|i| {
            axes.at(&data.truth.hexapod, &data.home, i, -data.home_pose_per_length[(2, i)])
        }),
    }
}
