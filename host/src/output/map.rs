//! `map.csv`: the workspace map, one row per grid pose and model (docs/OUTPUT.md).

use crate::propagation::map::{MapReport, PoseStats};

/// The columns of `map.csv`; lengths in mm, angles of the pose in degrees, orientation errors
/// (small rotations about M's x, y, z) in rad.
pub const MAP_COLUMNS: [&str; 26] = [
    "model",
    "x_mm",
    "y_mm",
    "z_mm",
    "a_deg",
    "b_deg",
    "c_deg",
    "trials",
    "mean_x_mm",
    "mean_y_mm",
    "mean_z_mm",
    "u_x_mm",
    "u_y_mm",
    "u_z_mm",
    "norm_u_mm",
    "norm_p95_mm",
    "norm_p95_numerical_u_mm",
    "mean_rx_rad",
    "mean_ry_rad",
    "mean_rz_rad",
    "u_rx_rad",
    "u_ry_rad",
    "u_rz_rad",
    "angle_u_rad",
    "angle_p95_rad",
    "angle_p95_numerical_u_rad",
];

fn row(model: &str, p: &PoseStats) -> Vec<String> {
    let mut out = vec![model.to_string()];
    out.extend(p.pose.position_mm.iter().chain(&p.pose.orientation_deg).map(|v| format!("{v}")));
    out.push(p.trials.to_string());
    let mut values = Vec::with_capacity(18);
    values.extend(p.mean_mm.iter().chain(&p.u_mm));
    values.extend([p.norm_u_mm, p.norm_p95_mm, p.norm_p95_numerical_u_mm]);
    values.extend(p.mean_rad.iter().chain(&p.u_rad));
    values.extend([p.angle_u_rad, p.angle_p95_rad, p.angle_p95_numerical_u_rad]);
    out.extend(values.iter().map(|v| format!("{v:e}")));
    out
}

/// The records of `map.csv`, header first: the calibrated rows, then the nominal ones.
#[must_use]
pub fn map_records(map: &MapReport) -> Vec<Vec<String>> {
    let mut records = vec![MAP_COLUMNS.iter().map(|s| s.to_string()).collect()];
    for (label, m) in [("calibrated", &map.calibrated), ("nominal", &map.nominal)] {
        records.extend(m.poses.iter().map(|p| row(label, p)));
    }
    records
}
