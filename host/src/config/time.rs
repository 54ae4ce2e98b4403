//! The `[plan.time]` table: how long each kind of work on the machine takes, for the plans'
//! measurement time (docs/PLANNING.md).

use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// Seconds per kind of work; the defaults are assumptions of the order of a laser-tracker
/// session on a machine tool.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeModel {
    /// A pose move, with the machine and the air settling before a reading, s.
    pub seconds_per_move: f64,
    /// A tracker reading: placing the reflector in its nest and reading it, s.
    pub seconds_per_point: f64,
    /// Each tracker station after the first: moving the tracker and re-tying it to R, s.
    pub seconds_per_station: f64,
    /// Each home repeat, s, when it is not its two moves (away and back) and three readings at
    /// the rates above (absent: it is).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds_per_home_repeat: Option<f64>,
}

/// The default seconds per pose move (also the clock of the methods comparison's drift).
pub const DEFAULT_SECONDS_PER_MOVE: f64 = 10.0;
/// The default seconds per tracker reading (also the clock of the drift).
pub const DEFAULT_SECONDS_PER_POINT: f64 = 5.0;
/// The default seconds per tracker station after the first.
pub const DEFAULT_SECONDS_PER_STATION: f64 = 600.0;

impl Default for TimeModel {
    /// 10 s a move, 5 s a reading, 600 s a station move.
    fn default() -> Self {
        Self {
            seconds_per_move: DEFAULT_SECONDS_PER_MOVE,
            seconds_per_point: DEFAULT_SECONDS_PER_POINT,
            seconds_per_station: DEFAULT_SECONDS_PER_STATION,
            seconds_per_home_repeat: None,
        }
    }
}

impl TimeModel {
    /// Checks the table's values.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (key, v) in [
            ("plan.time.seconds_per_move", self.seconds_per_move),
            ("plan.time.seconds_per_point", self.seconds_per_point),
            ("plan.time.seconds_per_station", self.seconds_per_station),
            ("plan.time.seconds_per_home_repeat", self.seconds_per_home_repeat.unwrap_or(0.0)),
        ] {
            if !(v.is_finite() && (0.0..=86_400.0).contains(&v)) {
                return Err(invalid(key, "must be between 0 and 86400 seconds"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_out_of_range_are_refused_with_their_key() {
        TimeModel::default().validate().unwrap();
        for (edit, key) in [
            (TimeModel { seconds_per_move: -1.0, ..TimeModel::default() }, "plan.time.seconds_per_move"),
            (TimeModel { seconds_per_point: f64::NAN, ..TimeModel::default() }, "plan.time.seconds_per_point"),
            (TimeModel { seconds_per_station: 1e9, ..TimeModel::default() }, "plan.time.seconds_per_station"),
            (
                TimeModel { seconds_per_home_repeat: Some(-5.0), ..TimeModel::default() },
                "plan.time.seconds_per_home_repeat",
            ),
        ] {
            match edit.validate() {
                Err(ConfigError::Invalid { key: k, .. }) => assert_eq!(k, key),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn a_home_repeat_time_is_read_when_given_and_not_written_when_absent() {
        let base = "seconds_per_move = 10.0\nseconds_per_point = 5.0\nseconds_per_station = 600.0\n";
        let t: TimeModel = toml::from_str(&format!("{base}seconds_per_home_repeat = 60.0\n")).unwrap();
        assert_eq!(t.seconds_per_home_repeat, Some(60.0));
        let t: TimeModel = toml::from_str(base).unwrap();
        assert_eq!(t, TimeModel::default());
        assert!(!toml::to_string(&t).unwrap().contains("home_repeat"));
    }
}
