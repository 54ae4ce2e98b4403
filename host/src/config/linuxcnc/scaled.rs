//! The built-in machine's measurement plan and acceptance tests laid out for another
//! machine: lengths scaled by the machine's size, positions moved with its home pose, and
//! turned over (z mirrored about the home) when its base is below its platform.

use hexcal_core::{Hexapod, nominal};

use crate::config::MachineConfig;

/// The built-in machine's home nose position in M, mm.
const DEFAULT_HOME_MM: [f64; 3] = [0.0, 0.0, nominal::HOME_HEIGHT_MM];

/// Scales `config`'s plan and tests (the built-in machine's) by `scale` about the home
/// position `home_mm`; `base_above` tells whether the base joints are above the home (as on
/// the built-in machine) or below it (z offsets from the home mirrored). The worktable
/// items (R gauge points, table grid, X axis) stay on M's z = 0 plane, scaled.
pub(super) fn lay_out(config: &mut MachineConfig, scale: f64, home_mm: [f64; 3], base_above: bool, hex: &Hexapod<f64>) {
    let sign = if base_above { 1.0 } else { -1.0 };
    let about_home = |p: [f64; 3]| {
        [
            home_mm[0] + scale * (p[0] - DEFAULT_HOME_MM[0]),
            home_mm[1] + scale * (p[1] - DEFAULT_HOME_MM[1]),
            home_mm[2] + sign * scale * (p[2] - DEFAULT_HOME_MM[2]),
        ]
    };
    let plan = &mut config.plan;
    for s in &mut plan.stations {
        s.position_mm = about_home(s.position_mm);
    }
    plan.r_gauge_points_mm = plan.r_gauge_points_mm.map(|p| p.map(|v| v * scale));
    plan.table_half_size_mm *= scale;
    plan.x_axis_length_mm *= scale;
    plan.sweep_reach_mm *= scale;
    let shortest = hex.initial_lengths_mm().iter().fold(f64::INFINITY, |a, b| a.min(*b));
    plan.gauge_fixture_mm = (plan.gauge_fixture_mm * scale).min(0.5 * shortest);
    plan.strut_gauge_offset_mm *= scale;
    plan.spindle_radius_mm *= scale;
    plan.fixture_offset_mm *= scale;
    let tests = &mut config.tests;
    for b in &mut tests.ball_bar {
        b.centre_mm = about_home(b.centre_mm);
    }
    tests.ball_bar_radius_mm *= scale;
    tests.linear_half_travel_mm *= scale;
    tests.linear_half_travel_z_mm *= scale;
    if let Some(p) = &mut tests.pose_test {
        p.cube_centre_mm = about_home(p.cube_centre_mm);
        p.cube_side_mm *= scale;
    }
    if let Some(m) = &mut tests.map {
        m.x_mm = m.x_mm.iter().map(|x| home_mm[0] + scale * x).collect();
        m.y_mm = m.y_mm.iter().map(|y| home_mm[1] + scale * y).collect();
        let mut z: Vec<f64> = m.z_mm.iter().map(|z| about_home([0.0, 0.0, *z])[2]).collect();
        z.sort_by(f64::total_cmp);
        m.z_mm = z;
    }
}
