//! The `[plan]` section: the measurement plan (paper §3).

use hexcal_core::calibration::{DEFAULT_CAPACITY, MAX_STATIONS};
use hexcal_core::nominal;
use serde::{Deserialize, Serialize};

use super::geometry::positive_mm;
use super::{ConfigError, invalid};

/// A tracker station: where the laser tracker stands, in M.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Station {
    /// The tracker head's position in M, mm.
    #[serde(deserialize_with = "super::exact::array")]
    pub position_mm: [f64; 3],
    /// Rotation of the tracker's own frame about M's z, degrees.
    pub yaw_deg: f64,
}

/// The measurement plan (paper §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Tracker stations; station 0 measures step 1, the spindle and home.
    pub stations: Vec<Station>,
    /// The three R gauge points on the worktable, in M, mm (R's z must point up).
    #[serde(deserialize_with = "super::exact::rows")]
    pub r_gauge_points_mm: [[f64; 3]; 3],
    /// Worktable points measured for the plane: a square grid of this many per side.
    pub table_grid: usize,
    /// Half-size of the worktable grid, mm.
    pub table_half_size_mm: f64,
    /// Points measured along the X axis.
    pub x_axis_points: usize,
    /// Length of the measured X-axis line, mm.
    pub x_axis_length_mm: f64,
    /// Poses per strut sweep.
    pub sweep_poses: usize,
    /// Station that measures each strut's sweep.
    #[serde(deserialize_with = "super::exact::array")]
    pub sweep_station: [usize; 6],
    /// Largest lateral nose excursion during a sweep, mm.
    pub sweep_reach_mm: f64,
    /// Largest tilt during a sweep, degrees.
    pub sweep_tilt_deg: f64,
    /// Distance of the strut gauge fixture from the base joint, mm (paper §4.1: 400).
    pub gauge_fixture_mm: f64,
    /// Offset of each of the two strut gauge points from the strut axis, mm.
    pub strut_gauge_offset_mm: f64,
    /// Stops of the spindle gauge point.
    pub spindle_points: usize,
    /// Radius of the spindle gauge point's circle, mm.
    pub spindle_radius_mm: f64,
    /// Distance from the gauge point's plane to the spindle nose, mm.
    pub fixture_offset_mm: f64,
    /// Home measurements repeated.
    pub home_repeats: usize,
    /// The pose set of the simultaneous identification (`hexcal simulate --method`); a
    /// machine file without the table cannot run that method.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simultaneous: Option<super::simultaneous::SimultaneousPlan>,
    /// Where two joints of the nominal machine share a centre (3-6, 6-3 and 3-3 layouts:
    /// `hexcal_core::hexapod::shared_centres`), fit that one centre to both struts' sweeps
    /// instead of each strut's joint to its own sweep (docs/ACCURACY.md). Optional, false
    /// when absent; true on a machine with no shared centre is refused.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub shared_joint_centres: bool,
    /// How long each kind of work takes (the plans' measurement time); the defaults when
    /// absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<super::time::TimeModel>,
}

impl Default for Plan {
    fn default() -> Self {
        Self {
            stations: vec![
                Station { position_mm: [2200.0, -1400.0, 900.0], yaw_deg: 140.0 },
                Station { position_mm: [-2000.0, 1500.0, 900.0], yaw_deg: -40.0 },
            ],
            r_gauge_points_mm: [[-300.0, -300.0, 20.0], [300.0, -300.0, 20.0], [0.0, 300.0, 20.0]],
            table_grid: 4,
            table_half_size_mm: 400.0,
            x_axis_points: 5,
            x_axis_length_mm: 600.0,
            sweep_poses: 24,
            sweep_station: [0, 0, 0, 1, 1, 1],
            sweep_reach_mm: 200.0,
            sweep_tilt_deg: 10.0,
            gauge_fixture_mm: nominal::GAUGE_FIXTURE_MM,
            strut_gauge_offset_mm: 40.0,
            spindle_points: 12,
            spindle_radius_mm: 50.0,
            fixture_offset_mm: 100.0,
            home_repeats: 10,
            shared_joint_centres: false,
            simultaneous: Some(super::simultaneous::SimultaneousPlan::default()),
            time: Some(super::time::TimeModel::default()),
        }
    }
}

impl Plan {
    /// Checks the section's values.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive_mm(&[
            ("plan.gauge_fixture_mm", self.gauge_fixture_mm),
            ("plan.spindle_radius_mm", self.spindle_radius_mm),
            ("plan.table_half_size_mm", self.table_half_size_mm),
            ("plan.x_axis_length_mm", self.x_axis_length_mm),
        ])?;
        if !(self.sweep_reach_mm.is_finite() && self.sweep_reach_mm >= 0.0) {
            return Err(invalid(
                "plan.sweep_reach_mm",
                format!("must be a length ≥ 0 in mm, got {}", self.sweep_reach_mm),
            ));
        }
        if !(self.sweep_tilt_deg.is_finite() && (0.0..90.0).contains(&self.sweep_tilt_deg)) {
            return Err(invalid(
                "plan.sweep_tilt_deg",
                format!("must be 0 to 90 degrees, got {}", self.sweep_tilt_deg),
            ));
        }
        if !(self.strut_gauge_offset_mm.is_finite() && self.strut_gauge_offset_mm >= 0.0) {
            return Err(invalid("plan.strut_gauge_offset_mm", "must be a finite length ≥ 0 in mm"));
        }
        if !self.fixture_offset_mm.is_finite() {
            return Err(invalid("plan.fixture_offset_mm", "must be finite"));
        }
        if self.stations.is_empty() || self.stations.len() > MAX_STATIONS {
            return Err(invalid("plan.stations", format!("must list 1 to {MAX_STATIONS} stations")));
        }
        for (i, s) in self.stations.iter().enumerate() {
            if !s.position_mm.iter().all(|v| v.is_finite() && v.abs() <= super::MAX_DISTANCE_MM) {
                return Err(super::invalid_in(
                    "plan.stations.position_mm",
                    i,
                    format!(
                        "of station {i} is {:?}; within ±{} mm of M's origin",
                        s.position_mm,
                        super::MAX_DISTANCE_MM
                    ),
                ));
            }
            if !(s.yaw_deg.is_finite() && s.yaw_deg.abs() <= 360.0) {
                return Err(super::invalid_in(
                    "plan.stations.yaw_deg",
                    i,
                    format!("of station {i} is {}; a finite angle within ±360 degrees", s.yaw_deg),
                ));
            }
        }
        r_triangle(&self.r_gauge_points_mm)?;
        if let Some(s) = self.sweep_station.iter().find(|s| **s >= self.stations.len()) {
            return Err(invalid(
                "plan.sweep_station",
                format!("names station {s}, but only {} are listed", self.stations.len()),
            ));
        }
        let counts = [
            ("plan.sweep_poses", self.sweep_poses, 4),
            ("plan.spindle_points", self.spindle_points, 3),
            ("plan.home_repeats", self.home_repeats, 1),
            ("plan.x_axis_points", self.x_axis_points, 2),
            ("plan.table_grid", self.table_grid * self.table_grid, 3),
        ];
        for (key, n, min) in counts {
            if n < min || n > DEFAULT_CAPACITY {
                return Err(invalid(
                    key,
                    format!("gives {n} measurements; between {min} and {DEFAULT_CAPACITY} are possible"),
                ));
            }
        }
        self.time.as_ref().map_or(Ok(()), super::time::TimeModel::validate)?;
        self.simultaneous.as_ref().map_or(Ok(()), super::simultaneous::SimultaneousPlan::validate)
    }
}

/// Shortest side, and shortest height, of the R gauge triangle accepted, mm: three points
/// closer than this do not define a frame to the micrometre.
pub const MIN_R_TRIANGLE_MM: f64 = 1.0;

/// Refuses R gauge points that are not finite, far away, coincident or collinear.
fn r_triangle(r: &[[f64; 3]; 3]) -> Result<(), ConfigError> {
    let key = "plan.r_gauge_points_mm";
    if !r.iter().flatten().all(|v| v.is_finite() && v.abs() <= super::MAX_DISTANCE_MM) {
        return Err(invalid(key, format!("must be finite and within ±{} mm", super::MAX_DISTANCE_MM)));
    }
    let d = |a: [f64; 3], b: [f64; 3]| [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (u, v) = (d(r[0], r[1]), d(r[0], r[2]));
    let sides = [norm(u), norm(v), norm(d(r[1], r[2]))];
    let cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let longest = sides.iter().copied().fold(0.0, f64::max);
    let shortest = sides.iter().copied().fold(f64::INFINITY, f64::min);
    if shortest < MIN_R_TRIANGLE_MM {
        return Err(invalid(
            key,
            format!(
                "has two points {shortest:.3} mm apart: the three must be distinct (at least {MIN_R_TRIANGLE_MM} mm apart)"
            ),
        ));
    }
    let height = norm(cross) / longest;
    if height < MIN_R_TRIANGLE_MM {
        return Err(invalid(key, format!("are collinear to {height:.3} mm: they must span a triangle")));
    }
    Ok(())
}
