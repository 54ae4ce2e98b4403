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
    /// Home repeats (their moves and readings are in `moves` and `points`).
    pub home_repeats: usize,
}

/// Tracker readings at one sweep pose: the two strut gauge points and the three platform gauge
/// points.
pub const SWEEP_POSE_POINTS: usize = 5;
/// Tracker readings at one pose of the simultaneous pose set: the three platform gauge points.
pub const POSE_SET_POINTS: usize = 3;

/// Seconds of `moves` pose moves and `points` readings at the default rates: the clock of the
/// systematic effects' drift, which runs on the default time model.
#[must_use]
pub fn default_seconds(moves: usize, points: usize) -> f64 {
    moves as f64 * SECONDS_PER_MOVE + points as f64 * SECONDS_PER_POINT
}

/// Pose moves of one home repeat: away and back.
pub const HOME_REPEAT_MOVES: usize = 2;
/// Tracker readings of one home repeat: the three platform gauge points.
pub const HOME_REPEAT_POINTS: usize = 3;

impl Effort {
    /// The time at `model`'s rates (the first station costs no move; a home repeat its own
    /// time when the model gives one), hours.
    #[must_use]
    pub fn hours(&self, model: &TimeModel) -> f64 {
        let s = self.moves as f64 * model.seconds_per_move
            + self.points as f64 * model.seconds_per_point
            + self.stations.saturating_sub(1) as f64 * model.seconds_per_station;
        let counted =
            HOME_REPEAT_MOVES as f64 * model.seconds_per_move + HOME_REPEAT_POINTS as f64 * model.seconds_per_point;
        let home = model.seconds_per_home_repeat.map_or(0.0, |r| self.home_repeats as f64 * (r - counted));
        (s + home) / 3600.0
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
        home_repeats: 0,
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
        moves: s.moves + 6 * p.sweep_poses + HOME_REPEAT_MOVES * p.home_repeats,
        points: s.points + 6 * p.sweep_poses * SWEEP_POSE_POINTS + HOME_REPEAT_POINTS * p.home_repeats,
        stations: s.stations,
        home_repeats: p.home_repeats,
    }
}

/// The simultaneous plan of `poses` poses: the shared measurements and three platform gauge
/// points at each pose, all from station 0 (the other stations serve only the sequential
/// sweeps).
#[must_use]
pub fn simultaneous(config: &MachineConfig, poses: usize) -> Effort {
    let s = shared(config, 1);
    Effort { moves: s.moves + poses, points: s.points + POSE_SET_POINTS * poses, stations: s.stations, home_repeats: 0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_home_repeat_takes_its_own_time_when_the_model_gives_one() {
        let config = MachineConfig::default();
        let e = sequential(&config);
        let model = TimeModel::default();
        // The default plan: 165 moves, 793 readings, two stations: 1.73 h.
        assert_eq!((e.moves, e.points, e.stations, e.home_repeats), (165, 793, 2, 10));
        assert!((e.hours(&model) - (165.0 * 10.0 + 793.0 * 5.0 + 600.0) / 3600.0).abs() < 1e-12);
        // 60 s a repeat instead of 2 moves and 3 readings (35 s): 10 × 25 s more.
        let slow = TimeModel { seconds_per_home_repeat: Some(60.0), ..model };
        assert!((e.hours(&slow) - e.hours(&model) - 250.0 / 3600.0).abs() < 1e-12);
        assert_eq!(simultaneous(&config, 60).hours(&slow), simultaneous(&config, 60).hours(&model));
    }
}
