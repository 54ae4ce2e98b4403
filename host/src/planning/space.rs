//! The search space of `hexcal plan optimise` (docs/PLANNING.md): a discrete grid over the
//! sweeps, the gauge fixture, the home repeats and the number of stations, screened whole
//! ([`grid`]); then, from each plan of that grid's Pareto front, a coordinate descent over the
//! frame and spindle points and the stations' placement ([`Dimension`]).

use serde::Serialize;

use crate::config::MachineConfig;
use crate::planning::PlanningError;

/// The least horizontal distance of a tracker station from the machine's axis beyond its
/// base-joint circle, mm: room for the machine's frame and a person. A placement closer than
/// this is not a candidate.
pub const STATION_CLEARANCE_MM: f64 = 500.0;

/// One candidate plan: the values it sets in `[plan]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// Poses per strut sweep.
    pub sweep_poses: usize,
    /// Largest lateral nose excursion of a sweep, mm (with the tilt, it sets the cap).
    pub sweep_reach_mm: f64,
    /// Largest tilt of a sweep, degrees.
    pub sweep_tilt_deg: f64,
    /// The strut gauge fixture's distance from the base joint, mm.
    pub gauge_fixture_mm: f64,
    /// Home repeats.
    pub home_repeats: usize,
    /// Tracker stations: 1, every sweep from station 0 and the others dropped (no station
    /// move); the machine file's count, its stations and their sweeps; or, for a file with one
    /// station, 2: a second station opposite the first across the machine's axis, struts 3–5
    /// swept from it ([`second_station`]).
    pub stations: usize,
    /// Worktable points per side of the square grid.
    pub table_grid: usize,
    /// X-axis points.
    pub x_axis_points: usize,
    /// Spindle stops of the spindle circle.
    pub spindle_points: usize,
    /// Every station's horizontal distance from the machine's axis, as a multiple of the
    /// machine file's.
    pub station_scale: f64,
    /// Every station turned about the machine's axis from the machine file's place (and its
    /// yaw with it, so that it faces the machine as before), degrees.
    pub station_turn_deg: f64,
}

/// The grid's values per choice.
pub const SWEEP_POSES: [usize; 3] = [12, 24, 32];
/// Sweep reach values, mm.
pub const SWEEP_REACH_MM: [f64; 5] = [150.0, 200.0, 250.0, 300.0, 350.0];
/// Sweep tilt values, degrees.
pub const SWEEP_TILT_DEG: [f64; 4] = [0.0, 5.0, 10.0, 15.0];
/// Gauge fixture distances, mm (the paper's 400 in the middle).
pub const GAUGE_FIXTURE_MM: [f64; 3] = [300.0, 400.0, 500.0];
/// Home repeats.
pub const HOME_REPEATS: [usize; 3] = [5, 10, 20];

/// The station counts the grid tries on `config`: one and the file's, or one and two when
/// the file has one.
#[must_use]
pub fn station_counts(config: &MachineConfig) -> [usize; 2] {
    [config.plan.stations.len().max(2), 1]
}

/// Every candidate of the grid (3 · 5 · 4 · 3 · 3 · 2 = 1,080), in a fixed order, with the
/// frame and spindle points and the stations' placement of `config`.
#[must_use]
pub fn grid(config: &MachineConfig) -> Vec<Candidate> {
    let file = Candidate::of(config);
    let mut out = Vec::with_capacity(1_080);
    for sweep_poses in SWEEP_POSES {
        for sweep_reach_mm in SWEEP_REACH_MM {
            for sweep_tilt_deg in SWEEP_TILT_DEG {
                for gauge_fixture_mm in GAUGE_FIXTURE_MM {
                    for home_repeats in HOME_REPEATS {
                        for stations in station_counts(config) {
                            out.push(Candidate {
                                sweep_poses,
                                sweep_reach_mm,
                                sweep_tilt_deg,
                                gauge_fixture_mm,
                                home_repeats,
                                stations,
                                ..file
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

/// Worktable grids of the descent (points per side; 4 to 25 points).
pub const TABLE_GRID: [usize; 4] = [2, 3, 4, 5];
/// X-axis point counts of the descent.
pub const X_AXIS_POINTS: [usize; 4] = [2, 3, 5, 8];
/// Spindle stops of the descent.
pub const SPINDLE_POINTS: [usize; 3] = [6, 12, 24];
/// Station distance multiples of the descent.
pub const STATION_SCALE: [f64; 4] = [0.6, 0.8, 1.0, 1.25];
/// Station turns of the descent, degrees.
pub const STATION_TURN_DEG: [f64; 3] = [-45.0, 0.0, 45.0];

/// A choice the coordinate descent varies, one at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    /// [`TABLE_GRID`].
    TableGrid,
    /// [`X_AXIS_POINTS`].
    XAxisPoints,
    /// [`SPINDLE_POINTS`].
    SpindlePoints,
    /// [`STATION_SCALE`].
    StationScale,
    /// [`STATION_TURN_DEG`].
    StationTurn,
}

impl Dimension {
    /// Every dimension, in the descent's order.
    pub const ALL: [Self; 5] =
        [Self::TableGrid, Self::XAxisPoints, Self::SpindlePoints, Self::StationScale, Self::StationTurn];

    /// `c` with this dimension at each of its values.
    #[must_use]
    pub fn variants(self, c: &Candidate) -> Vec<Candidate> {
        match self {
            Self::TableGrid => TABLE_GRID.iter().map(|&table_grid| Candidate { table_grid, ..*c }).collect(),
            Self::XAxisPoints => X_AXIS_POINTS.iter().map(|&x_axis_points| Candidate { x_axis_points, ..*c }).collect(),
            Self::SpindlePoints => {
                SPINDLE_POINTS.iter().map(|&spindle_points| Candidate { spindle_points, ..*c }).collect()
            }
            Self::StationScale => {
                STATION_SCALE.iter().map(|&station_scale| Candidate { station_scale, ..*c }).collect()
            }
            Self::StationTurn => {
                STATION_TURN_DEG.iter().map(|&station_turn_deg| Candidate { station_turn_deg, ..*c }).collect()
            }
        }
    }
}

/// The station opposite `first` across the machine's axis, at its height, facing the machine
/// (its yaw turned by 180°).
#[must_use]
pub fn second_station(first: &crate::config::Station) -> crate::config::Station {
    let [x, y, z] = first.position_mm;
    crate::config::Station { position_mm: [-x, -y, z], yaw_deg: first.yaw_deg + 180.0 }
}

impl Candidate {
    /// `config` with this candidate's plan values.
    #[must_use]
    pub fn apply(&self, config: &MachineConfig) -> MachineConfig {
        let mut c = config.clone();
        c.plan.sweep_poses = self.sweep_poses;
        c.plan.sweep_reach_mm = self.sweep_reach_mm;
        c.plan.sweep_tilt_deg = self.sweep_tilt_deg;
        c.plan.gauge_fixture_mm = self.gauge_fixture_mm;
        c.plan.home_repeats = self.home_repeats;
        if self.stations == 1 {
            c.plan.stations.truncate(1);
            c.plan.sweep_station = [0; 6];
        } else if self.stations == 2 && c.plan.stations.len() == 1 {
            let second = second_station(&c.plan.stations[0]);
            c.plan.stations.push(second);
            c.plan.sweep_station = [0, 0, 0, 1, 1, 1];
        }
        c.plan.table_grid = self.table_grid;
        c.plan.x_axis_points = self.x_axis_points;
        c.plan.spindle_points = self.spindle_points;
        let (sin, cos) = self.station_turn_deg.to_radians().sin_cos();
        for s in &mut c.plan.stations {
            let [x, y, z] = s.position_mm;
            let (x, y) = (self.station_scale * x, self.station_scale * y);
            s.position_mm = [cos * x - sin * y, sin * x + cos * y, z];
            s.yaw_deg += self.station_turn_deg;
        }
        c
    }

    /// Why this candidate cannot be placed on `config`'s machine: a station inside
    /// [`STATION_CLEARANCE_MM`] of the base-joint circle.
    ///
    /// # Errors
    /// [`PlanningError::StationTooClose`] with the station and its distances, or the
    /// machine's error.
    pub fn check(&self, config: &MachineConfig) -> Result<(), PlanningError> {
        let machine = crate::machine::Machine::controller(config)?;
        let base_mm = machine.hexapod.base_joints_m().iter().map(|b| b.x.hypot(b.y)).fold(0.0, f64::max);
        for (k, s) in self.apply(config).plan.stations.iter().enumerate() {
            let d = s.position_mm[0].hypot(s.position_mm[1]);
            if d < base_mm + STATION_CLEARANCE_MM {
                return Err(PlanningError::StationTooClose {
                    station: k,
                    distance_mm: d,
                    clearance_mm: STATION_CLEARANCE_MM,
                    base_mm,
                });
            }
        }
        Ok(())
    }

    /// The candidate of `config`'s own plan.
    #[must_use]
    pub fn of(config: &MachineConfig) -> Self {
        let p = &config.plan;
        Self {
            sweep_poses: p.sweep_poses,
            sweep_reach_mm: p.sweep_reach_mm,
            sweep_tilt_deg: p.sweep_tilt_deg,
            gauge_fixture_mm: p.gauge_fixture_mm,
            home_repeats: p.home_repeats,
            stations: p.stations.len(),
            table_grid: p.table_grid,
            x_axis_points: p.x_axis_points,
            spindle_points: p.spindle_points,
            station_scale: 1.0,
            station_turn_deg: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_candidate_sets_the_points_and_places_the_stations() {
        let config = MachineConfig::default();
        let file = Candidate::of(&config);
        assert_eq!(file.apply(&config), config, "the file's own candidate changes nothing");
        let c = Candidate {
            table_grid: 3,
            x_axis_points: 8,
            spindle_points: 24,
            station_scale: 0.8,
            station_turn_deg: 90.0,
            ..file
        };
        let plan = c.apply(&config).plan;
        assert_eq!((plan.table_grid, plan.x_axis_points, plan.spindle_points), (3, 8, 24));
        let (was, now) = (&config.plan.stations[0], &plan.stations[0]);
        // Turned 90° about z: (x, y) → (−y, x), at 0.8 of the distance, facing the machine as before.
        assert!((now.position_mm[0] + 0.8 * was.position_mm[1]).abs() < 1e-9);
        assert!((now.position_mm[1] - 0.8 * was.position_mm[0]).abs() < 1e-9);
        assert_eq!(now.position_mm[2], was.position_mm[2]);
        assert_eq!(now.yaw_deg, was.yaw_deg + 90.0);
        assert!(c.check(&config).is_ok());
        let close = Candidate { station_scale: 0.2, ..file };
        let e = close.check(&config).unwrap_err().to_string();
        assert!(e.contains("station 0 would stand") && e.contains("of its base joints"), "{e}");
    }

    #[test]
    fn a_one_station_file_is_offered_a_second_station_opposite() {
        let mut config = MachineConfig::default();
        config.plan.stations.truncate(1);
        config.plan.sweep_station = [0; 6];
        assert_eq!(station_counts(&config), [2, 1]);
        let two = Candidate { stations: 2, ..Candidate::of(&config) }.apply(&config).plan;
        let (a, b) = (&two.stations[0], &two.stations[1]);
        assert_eq!(b.position_mm, [-a.position_mm[0], -a.position_mm[1], a.position_mm[2]]);
        assert_eq!((b.yaw_deg, two.sweep_station), (a.yaw_deg + 180.0, [0, 0, 0, 1, 1, 1]));
        // The default file's two stations are its own.
        let config = MachineConfig::default();
        assert_eq!(station_counts(&config), [2, 1]);
        assert_eq!(Candidate { stations: 2, ..Candidate::of(&config) }.apply(&config), config);
    }

    #[test]
    fn each_dimension_varies_its_own_choice_only() {
        let file = Candidate::of(&MachineConfig::default());
        let mut total = 0;
        for dim in Dimension::ALL {
            let variants = dim.variants(&file);
            total += variants.len();
            assert!(variants.contains(&file), "{dim:?}: the file's value is one of the descent's");
            for v in &variants {
                let same = Candidate { table_grid: file.table_grid, ..*v };
                let same = Candidate { x_axis_points: file.x_axis_points, ..same };
                let same = Candidate { spindle_points: file.spindle_points, ..same };
                let same = Candidate { station_scale: 1.0, station_turn_deg: 0.0, ..same };
                assert_eq!(same, file, "{dim:?}");
            }
        }
        assert_eq!(total, 18);
    }
}
