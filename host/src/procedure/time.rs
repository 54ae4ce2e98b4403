//! How long a measurement plan keeps the machine (docs/METHODS.md, docs/PLANNING.md): a count
//! of pose moves, tracker readings and station moves, each at the time of the machine file's
//! `[plan.time]` (defaults: [`crate::config::TimeModel`]).

use crate::config::{MachineConfig, TimeModel};

/// Seconds per pose move of the default time model (the clock of the systematic effects).
pub const SECONDS_PER_MOVE: f64 = crate::config::DEFAULT_SECONDS_PER_MOVE;
/// Seconds per tracker reading of the default time model.
pub const SECONDS_PER_POINT: f64 = crate::config::DEFAULT_SECONDS_PER_POINT;

/// A plan's count of the work.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Effort {
    /// Pose moves.
    pub moves: usize,
    /// Tracker readings.
    pub points: usize,
    /// Tracker stations.
    pub stations: usize,
}

impl Effort {
    /// The time at `model`'s rates (the first station costs no move), hours.
    #[must_use]
    pub fn hours(&self, model: &TimeModel) -> f64 {
        let s = self.moves as f64 * model.seconds_per_move
            + self.points as f64 * model.seconds_per_point
            + self.stations.saturating_sub(1) as f64 * model.seconds_per_station;
        s / 3600.0
    }
}

/// What both methods measure from `stations` stations: the R gauge points from each, the
/// worktable, the X axis, the origin and the spindle circle (with the platform gauge points,
/// at home).
fn shared(config: &MachineConfig, stations: usize) -> Effort {
    let p = &config.plan;
    Effort {
        moves: 1,
        points: 3 * stations + p.table_grid * p.table_grid + p.x_axis_points + 1 + p.spindle_points + 3,
        stations,
    }
}

/// The sequential plan: the shared measurements, each sweep pose (two strut and three
/// platform gauge points), and the home repeats (three platform gauge points each, from a
/// move away and back).
#[must_use]
pub fn sequential(config: &MachineConfig) -> Effort {
    let p = &config.plan;
    let s = shared(config, p.stations.len());
    Effort {
        moves: s.moves + 6 * p.sweep_poses + 2 * p.home_repeats,
        points: s.points + 6 * p.sweep_poses * 5 + 3 * p.home_repeats,
        stations: s.stations,
    }
}

/// The simultaneous plan of `poses` poses: the shared measurements and three platform gauge
/// points at each pose, all from station 0 (the other stations serve only the sequential
/// sweeps).
#[must_use]
pub fn simultaneous(config: &MachineConfig, poses: usize) -> Effort {
    let s = shared(config, 1);
    Effort { moves: s.moves + poses, points: s.points + 3 * poses, stations: s.stations }
}
