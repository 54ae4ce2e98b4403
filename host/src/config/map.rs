//! The `[tests.map]` table: the grid of the tool-tip error map over the workspace
//! (docs/ACCEPTANCE.md, "The workspace map").

use hexcal_core::nominal::WORKSPACE;
use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// The grid of the workspace map: every position of the lattice `x_mm` × `y_mm` × `z_mm` at
/// zero orientation, at the tilt limits (A = ±`tilt_deg`, B = ±`tilt_deg`) and at each yaw of
/// `yaw_deg`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapGrid {
    /// X of the lattice's positions in M, mm.
    pub x_mm: Vec<f64>,
    /// Y of the lattice's positions in M, mm.
    pub y_mm: Vec<f64>,
    /// Z of the lattice's positions in M, mm: each is one horizontal slice of the heat maps.
    pub z_mm: Vec<f64>,
    /// The tilt limit, degrees: every position is also mapped at A = ±tilt and at B = ±tilt
    /// (0: no tilted slices).
    pub tilt_deg: f64,
    /// The yaw sweep, degrees: every position is also mapped at C = each of these.
    pub yaw_deg: Vec<f64>,
    /// Trials the map comes from: the first of the run (docs/ACCEPTANCE.md says why fewer
    /// than the parameter statistics).
    pub trials: usize,
}

/// Most values per lattice axis and per yaw list.
pub const MAX_MAP_AXIS: usize = 50;
/// Most poses in the grid: each one costs every map trial an inverse kinematics, six strut
/// draws and a tool position, for the calibrated and the nominal model.
pub const MAX_MAP_POSES: usize = 20_000;
/// Fewest map trials: ten blocks of ten for the numerical uncertainty of the p95 (GUM S1
/// §7.9.4), and a p95 needs at least twenty values.
pub const MIN_MAP_TRIALS: usize = 100;
/// Most map trials.
pub const MAX_MAP_TRIALS: usize = 100_000;
/// Bytes the map holds per pose and trial: the six error components as f64 (each pose's
/// p95 needs all of its trials' values).
pub const MAP_BYTES_PER_POSE_TRIAL: usize = 48;
/// Most memory the map's pose errors may take, bytes (2 GiB): poses × trials × 48 bytes.
pub const MAX_MAP_BYTES: usize = 1 << 31;

impl Default for MapGrid {
    /// The documented workspace ([`WORKSPACE`]): a 5 × 5 × 4 lattice over ±200 mm in X and
    /// Y and 250–550 mm in Z, the ±15° tilt limits, a yaw sweep of −30°, −15°, 15°, 30°;
    /// 1,000 trials.
    fn default() -> Self {
        let w = WORKSPACE;
        let spread = |lo: f64, hi: f64, n: usize| (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect();
        Self {
            x_mm: spread(-w.half_x_mm, w.half_x_mm, 5),
            y_mm: spread(-w.half_y_mm, w.half_y_mm, 5),
            z_mm: spread(w.z_min_mm, w.z_max_mm, 4),
            tilt_deg: w.tilt_deg,
            yaw_deg: vec![-w.yaw_deg, -w.yaw_deg / 2.0, w.yaw_deg / 2.0, w.yaw_deg],
            trials: 1_000,
        }
    }
}

impl MapGrid {
    /// The grid's orientations, (A, B, C) in degrees: zero, the tilt limits (when
    /// `tilt_deg` > 0), then the yaw sweep.
    #[must_use]
    pub fn orientations_deg(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]];
        let t = self.tilt_deg;
        if t > 0.0 {
            out.extend([[t, 0.0, 0.0], [-t, 0.0, 0.0], [0.0, t, 0.0], [0.0, -t, 0.0]]);
        }
        out.extend(self.yaw_deg.iter().map(|c| [0.0, 0.0, *c]));
        out
    }

    /// Number of poses in the grid.
    #[must_use]
    pub fn pose_count(&self) -> usize {
        self.x_mm.len() * self.y_mm.len() * self.z_mm.len() * self.orientations_deg().len()
    }

    /// Checks the table's values.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let lists = [
            ("tests.map.x_mm", &self.x_mm),
            ("tests.map.y_mm", &self.y_mm),
            ("tests.map.z_mm", &self.z_mm),
            ("tests.map.yaw_deg", &self.yaw_deg),
        ];
        for (key, list) in lists {
            if list.len() > MAX_MAP_AXIS {
                return Err(invalid(key, format!("has {} values; at most {MAX_MAP_AXIS}", list.len())));
            }
            if !list.iter().all(|v| v.is_finite()) {
                return Err(invalid(key, "must be finite"));
            }
            if list.windows(2).any(|w| w[0] >= w[1]) {
                return Err(invalid(key, "must be strictly increasing"));
            }
        }
        for (key, list) in &lists[..3] {
            if list.is_empty() {
                return Err(invalid(key, "needs at least one value"));
            }
        }
        if !(self.tilt_deg.is_finite() && (0.0..90.0).contains(&self.tilt_deg)) {
            return Err(invalid("tests.map.tilt_deg", "must be ≥ 0 and below 90 degrees"));
        }
        if self.yaw_deg.iter().any(|c| c.abs() >= 180.0 || *c == 0.0) {
            return Err(invalid("tests.map.yaw_deg", "each yaw must be non-zero and within ±180 degrees"));
        }
        if self.pose_count() > MAX_MAP_POSES {
            return Err(invalid("tests.map", format!("has {} poses; at most {MAX_MAP_POSES}", self.pose_count())));
        }
        if !(MIN_MAP_TRIALS..=MAX_MAP_TRIALS).contains(&self.trials) {
            return Err(invalid(
                "tests.map.trials",
                format!("is {}; between {MIN_MAP_TRIALS} and {MAX_MAP_TRIALS}", self.trials),
            ));
        }
        let bytes = self.pose_count() * self.trials * MAP_BYTES_PER_POSE_TRIAL;
        if bytes > MAX_MAP_BYTES {
            return Err(invalid(
                "tests.map.trials",
                format!(
                    "is {} at {} grid poses: the map would hold {:.1} GB of pose errors ({MAP_BYTES_PER_POSE_TRIAL} bytes a pose and trial), more than {:.1} GB; give fewer trials or poses",
                    self.trials,
                    self.pose_count(),
                    bytes as f64 / 1e9,
                    MAX_MAP_BYTES as f64 / 1e9
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(edit: impl Fn(&mut MapGrid)) -> String {
        let mut g = MapGrid::default();
        edit(&mut g);
        match g.validate() {
            Err(ConfigError::Invalid { key, .. }) => key.to_string(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_default_grid_is_the_documented_workspace() {
        let g = MapGrid::default();
        g.validate().unwrap();
        assert_eq!(g.pose_count(), 900);
        assert_eq!(g.orientations_deg().len(), 9);
        assert_eq!((g.x_mm[0], g.z_mm[3]), (-200.0, 550.0));
    }

    #[test]
    fn bad_grids_are_refused_with_their_key() {
        assert_eq!(refused(|g| g.x_mm.clear()), "tests.map.x_mm");
        assert_eq!(refused(|g| g.y_mm[1] = f64::NAN), "tests.map.y_mm");
        assert_eq!(refused(|g| g.z_mm = vec![400.0, 300.0]), "tests.map.z_mm");
        assert_eq!(refused(|g| g.tilt_deg = -1.0), "tests.map.tilt_deg");
        assert_eq!(refused(|g| g.yaw_deg = vec![0.0]), "tests.map.yaw_deg");
        assert_eq!(refused(|g| g.trials = 10), "tests.map.trials");
        assert_eq!(refused(|g| g.x_mm = (0..51).map(f64::from).collect()), "tests.map.x_mm");
        assert_eq!(
            refused(|g| {
                g.x_mm = (0..50).map(f64::from).collect();
                g.y_mm = (0..50).map(f64::from).collect();
            }),
            "tests.map"
        );
    }
}
