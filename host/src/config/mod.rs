//! The machine description: a TOML file, or the built-in default.
//!
//! Every table and key is documented on its field. A machine file gives every key: unknown
//! and missing keys and values of the wrong type are errors naming the key and line, and
//! [`MachineConfig::validate`] refuses impossible values with the key's name. Nothing is
//! filled in silently: `hexcal machine` prints the complete default as TOML to start from.

use std::fmt;

use hexcal_core::nominal;
use serde::{Deserialize, Serialize};

/// A whole machine description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineConfig {
    /// Free-text name shown in reports.
    pub name: String,
    /// The nominal geometry the controller starts from.
    pub geometry: Geometry,
    /// How the simulated physical machine departs from nominal.
    pub true_machine: TrueMachine,
    /// The measurement plan.
    pub plan: Plan,
    /// The error budgets (paper steps 1–3).
    pub budget: Budget,
    /// The acceptance tests simulated with every trial's recovered parameters (steps 7–8).
    pub tests: Tests,
}

/// A plane of the circular test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CirclePlane {
    /// The XY plane (about Z).
    XY,
    /// The YZ plane (about X).
    YZ,
    /// The ZX plane (about Y).
    ZX,
}

/// One circular (ball-bar) test in the manner of ISO 230-4.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallBar {
    /// The plane of the circle.
    pub plane: CirclePlane,
    /// Circle centre (the centre pivot) in M, mm.
    pub centre_mm: [f64; 3],
}

/// The acceptance tests.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tests {
    /// The circular tests; each runs clockwise and counter-clockwise.
    pub ball_bar: Vec<BallBar>,
    /// Ball-bar length (circle radius), mm.
    pub ball_bar_radius_mm: f64,
    /// Readings per direction (one per 360/n degrees).
    pub ball_bar_points: usize,
    /// ± bound of one ball-bar reading's error, mm (uniform; an assumption, docs/ACCEPTANCE.md).
    pub ball_bar_reading_mm: f64,
    /// Half-length of the X and Y positioning tests about the home position, mm.
    pub linear_half_travel_mm: f64,
    /// Half-length of the Z positioning test about the home height, mm.
    pub linear_half_travel_z_mm: f64,
    /// Targets per axis (ISO 230-2: at least five per metre, and at least five).
    pub linear_targets: usize,
    /// Bidirectional runs (ISO 230-2: five).
    pub linear_runs: usize,
    /// Laser interferometer: constant term of its ± (a + b·L) error, mm.
    pub interferometer_a_mm: f64,
    /// Laser interferometer: term proportional to the measured distance, mm per metre.
    pub interferometer_b_mm_per_m: f64,
}

impl Default for Tests {
    fn default() -> Self {
        let home = nominal::HOME_HEIGHT_MM;
        Self {
            ball_bar: vec![
                BallBar { plane: CirclePlane::XY, centre_mm: [0.0, 0.0, home] },
                BallBar { plane: CirclePlane::YZ, centre_mm: [0.0, 0.0, home] },
                BallBar { plane: CirclePlane::ZX, centre_mm: [0.0, 0.0, home] },
            ],
            ball_bar_radius_mm: 150.0,
            ball_bar_points: 360,
            ball_bar_reading_mm: 0.0005,
            linear_half_travel_mm: 200.0,
            linear_half_travel_z_mm: 140.0,
            linear_targets: 11,
            linear_runs: 5,
            interferometer_a_mm: 0.0005,
            interferometer_b_mm_per_m: 0.0005,
        }
    }
}

/// Nominal geometry (mm, degrees), as in `hexcal_core::nominal`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Radius of the base-joint circle, mm.
    pub base_radius_mm: f64,
    /// Height of the base joints above the worktable, mm.
    pub base_height_mm: f64,
    /// Angles of the six base joints about M's z, degrees.
    pub base_angles_deg: [f64; 6],
    /// Radius of the platform-joint circle in S, mm.
    pub platform_radius_mm: f64,
    /// Height of the platform joints above the spindle nose, mm.
    pub platform_height_mm: f64,
    /// Angles of the six platform joints about S's z, degrees.
    pub platform_angles_deg: [f64; 6],
    /// Spindle-nose height above the worktable at home, mm.
    pub home_height_mm: f64,
    /// The three platform gauge points in S, mm.
    pub platform_gauge_points_mm: [[f64; 3]; 3],
    /// Lower stroke limit of every strut (displacement from home), mm.
    pub stroke_min_mm: f64,
    /// Upper stroke limit, mm.
    pub stroke_max_mm: f64,
    /// The side of the base joints the platform is built on: `platform-below-base` (the
    /// built-in machine, Tornado-class milling machines) or `platform-above-base`
    /// (genhexkins' samples, positioning hexapods). The one key a machine file may omit
    /// (files from before it existed): it then means `platform-below-base`. Building the
    /// machine checks it against the home pose.
    #[serde(default)]
    pub assembly: Assembly,
}

/// The assembly mode as machine files spell it (`hexcal_core::AssemblyMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Assembly {
    /// The platform hangs below its base joints.
    #[default]
    PlatformBelowBase,
    /// The platform stands above its base joints.
    PlatformAboveBase,
}

impl From<Assembly> for hexcal_core::AssemblyMode {
    fn from(a: Assembly) -> Self {
        match a {
            Assembly::PlatformBelowBase => Self::PlatformBelowBase,
            Assembly::PlatformAboveBase => Self::PlatformAboveBase,
        }
    }
}

/// Manufacturing deviations of the simulated physical machine from nominal, each drawn
/// uniformly within ± its tolerance from `seed` (or zero when the tolerance is 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrueMachine {
    /// Seed of the deviations (independent of the Monte Carlo seed).
    pub seed: u64,
    /// ± tolerance on each joint-centre coordinate, mm.
    pub joint_tolerance_mm: f64,
    /// ± tolerance on each initial strut length, mm.
    pub length_tolerance_mm: f64,
    /// ± tolerance on each platform gauge-point coordinate and the spindle nose, mm.
    pub platform_point_tolerance_mm: f64,
    /// ± tolerance on each tilt of the spindle axis, rad.
    pub spindle_tilt_tolerance_rad: f64,
}

/// A tracker station: where the laser tracker stands, in M.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Station {
    /// The tracker head's position in M, mm.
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
}

/// Probability distribution of an error component within its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform over ± bound (the paper's choice, step 5).
    Uniform,
    /// Normal with standard deviation = bound / 2 (bound read as a 95 % expanded uncertainty).
    Normal,
}

/// One error component of a budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Component {
    /// Name as printed in the table.
    pub name: String,
    /// Bound of the error, mm.
    pub bound_mm: f64,
    /// Its distribution within the bound.
    pub distribution: Distribution,
}

/// The laser tracker's maximum permissible errors, ± (a + b·L) with L the range in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracker {
    /// Constant term of the distance (along the beam) MPE, mm.
    pub distance_a_mm: f64,
    /// Range-proportional term of the distance MPE, mm per metre of range.
    pub distance_b_mm_per_m: f64,
    /// Constant term of the transverse (angle) MPE, mm.
    pub transverse_a_mm: f64,
    /// Range-proportional term of the transverse MPE, mm per metre of range.
    pub transverse_b_mm_per_m: f64,
    /// Distribution of each error within its MPE.
    pub distribution: Distribution,
}

/// The error budgets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Base-joint half strut (paper Table 1): joint to gauge fixture.
    pub base_half: Vec<Component>,
    /// Platform-joint half strut (paper Table 2): gauge fixture to platform joint.
    pub platform_half: Vec<Component>,
    /// The tracker.
    pub tracker: Tracker,
}

impl Default for MachineConfig {
    fn default() -> Self {
        Self {
            name: "hexcal nominal 1 m-class hexapod (representative of the Hexel Tornado 2000 class)".into(),
            geometry: Geometry::default(),
            true_machine: TrueMachine::default(),
            plan: Plan::default(),
            budget: Budget::default(),
            tests: Tests::default(),
        }
    }
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            base_radius_mm: nominal::BASE_RADIUS_MM,
            base_height_mm: nominal::BASE_HEIGHT_MM,
            base_angles_deg: nominal::BASE_ANGLES_DEG,
            platform_radius_mm: nominal::PLATFORM_RADIUS_MM,
            platform_height_mm: nominal::PLATFORM_HEIGHT_MM,
            platform_angles_deg: nominal::PLATFORM_ANGLES_DEG,
            home_height_mm: nominal::HOME_HEIGHT_MM,
            platform_gauge_points_mm: nominal::PLATFORM_GAUGE_POINTS_S,
            stroke_min_mm: nominal::STROKE_MIN_MM,
            stroke_max_mm: nominal::STROKE_MAX_MM,
            assembly: Assembly::PlatformBelowBase,
        }
    }
}

impl Default for TrueMachine {
    fn default() -> Self {
        Self {
            seed: 1,
            joint_tolerance_mm: 0.5,
            length_tolerance_mm: 0.5,
            platform_point_tolerance_mm: 0.2,
            spindle_tilt_tolerance_rad: 2e-4,
        }
    }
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
        }
    }
}

impl Component {
    fn new(name: &str, bound_mm: f64) -> Self {
        Self { name: name.into(), bound_mm, distribution: Distribution::Uniform }
    }
}

impl Default for Budget {
    /// The paper's Tables 1 and 2, and a tracker of the paper's era (an assumption: see
    /// docs/BUDGET.md).
    fn default() -> Self {
        Self {
            base_half: vec![
                Component::new("Base joint sphericity", 0.013),
                Component::new("Strut flexibility", 0.003),
                Component::new("Thermal effects", 0.007),
                Component::new("Command mismatch", 0.005),
                Component::new("Least count motion", 0.001),
            ],
            platform_half: vec![
                Component::new("Platform joint sphericity", 0.013),
                Component::new("Strut flexibility", 0.003),
                Component::new("Thermal effects", 0.007),
            ],
            tracker: Tracker {
                distance_a_mm: 0.005,
                distance_b_mm_per_m: 0.0005,
                transverse_a_mm: 0.010,
                transverse_b_mm_per_m: 0.010,
                distribution: Distribution::Uniform,
            },
        }
    }
}

/// A machine description that cannot be used.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read.
    Io(std::io::Error),
    /// The TOML is malformed, has an unknown key, or a value of the wrong type (the message
    /// names the key and line).
    Parse(String),
    /// A value is impossible: `key` names it.
    Invalid {
        /// Dotted key, e.g. `plan.sweep_poses`.
        key: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cannot read machine file: {e}"),
            Self::Parse(e) => write!(f, "machine file: {e}"),
            Self::Invalid { key, reason } => write!(f, "machine file: `{key}` {reason}"),
        }
    }
}

impl std::error::Error for ConfigError {}

fn invalid(key: &'static str, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { key, reason: reason.into() }
}

impl MachineConfig {
    /// Parses a TOML machine description and validates it.
    ///
    /// # Errors
    /// [`ConfigError::Parse`] or [`ConfigError::Invalid`].
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and validates a machine file.
    ///
    /// # Errors
    /// [`ConfigError`].
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        Self::from_toml(&std::fs::read_to_string(path).map_err(ConfigError::Io)?)
    }

    /// The description as TOML.
    ///
    /// # Errors
    /// Only if serialisation fails, which the types here do not allow.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }

    /// Checks that every value is possible.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.geometry;
        let positive = [
            ("geometry.base_radius_mm", g.base_radius_mm),
            ("geometry.platform_radius_mm", g.platform_radius_mm),
            ("plan.gauge_fixture_mm", self.plan.gauge_fixture_mm),
            ("plan.spindle_radius_mm", self.plan.spindle_radius_mm),
            ("plan.table_half_size_mm", self.plan.table_half_size_mm),
            ("plan.x_axis_length_mm", self.plan.x_axis_length_mm),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(key, format!("must be a positive length in mm, got {v}")));
            }
        }
        if !(g.stroke_min_mm < 0.0 && g.stroke_max_mm > 0.0) {
            return Err(invalid("geometry.stroke_min_mm", "and stroke_max_mm must bracket 0 (home)"));
        }
        let p = &self.plan;
        if p.stations.is_empty() || p.stations.len() > hexcal_core::calibration::MAX_STATIONS {
            return Err(invalid(
                "plan.stations",
                format!("must list 1 to {} stations", hexcal_core::calibration::MAX_STATIONS),
            ));
        }
        if let Some(s) = p.sweep_station.iter().find(|s| **s >= p.stations.len()) {
            return Err(invalid(
                "plan.sweep_station",
                format!("names station {s}, but only {} are listed", p.stations.len()),
            ));
        }
        let cap = hexcal_core::calibration::DEFAULT_CAPACITY;
        let counts = [
            ("plan.sweep_poses", p.sweep_poses, 4),
            ("plan.spindle_points", p.spindle_points, 3),
            ("plan.home_repeats", p.home_repeats, 1),
            ("plan.x_axis_points", p.x_axis_points, 2),
            ("plan.table_grid", p.table_grid * p.table_grid, 3),
        ];
        for (key, n, min) in counts {
            if n < min || n > cap {
                return Err(invalid(key, format!("gives {n} measurements; between {min} and {cap} are possible")));
            }
        }
        let b = &self.budget;
        for (key, list) in [("budget.base_half", &b.base_half), ("budget.platform_half", &b.platform_half)] {
            if let Some(c) = list.iter().find(|c| !(c.bound_mm.is_finite() && c.bound_mm >= 0.0)) {
                return Err(invalid(
                    key,
                    format!("component `{}` has bound {} mm; bounds are ≥ 0", c.name, c.bound_mm),
                ));
            }
        }
        let tests = &self.tests;
        if !(tests.ball_bar_radius_mm.is_finite() && tests.ball_bar_radius_mm > 0.0) {
            return Err(invalid("tests.ball_bar_radius_mm", "must be a positive length in mm"));
        }
        if tests.ball_bar_points < 8 || tests.linear_targets < 2 || tests.linear_runs < 1 {
            return Err(invalid("tests", "need ≥ 8 ball-bar points, ≥ 2 linear targets and ≥ 1 run"));
        }
        let bounds = [
            tests.ball_bar_reading_mm,
            tests.interferometer_a_mm,
            tests.interferometer_b_mm_per_m,
            tests.linear_half_travel_mm,
            tests.linear_half_travel_z_mm,
        ];
        if !bounds.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(invalid("tests", "instrument bounds and travels must be finite and ≥ 0"));
        }
        let t = &b.tracker;
        if ![t.distance_a_mm, t.distance_b_mm_per_m, t.transverse_a_mm, t.transverse_b_mm_per_m]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
        {
            return Err(invalid("budget.tracker", "terms must be finite and ≥ 0"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_toml() -> String {
        MachineConfig::default().to_toml().unwrap()
    }

    #[test]
    fn default_round_trips_through_toml() {
        let c = MachineConfig::default();
        assert_eq!(MachineConfig::from_toml(&default_toml()).unwrap(), c);
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let text = default_toml().replace("sweep_poses = 24", "sweep_posez = 24");
        let line = text.lines().position(|l| l.starts_with("sweep_posez")).unwrap() + 1;
        let err = MachineConfig::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains("sweep_posez") && err.contains(&format!("line {line}")), "{err}");
    }

    #[test]
    fn missing_key_is_named() {
        let text: String =
            default_toml().lines().filter(|l| !l.starts_with("home_repeats")).map(|l| format!("{l}\n")).collect();
        let err = MachineConfig::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains("missing field `home_repeats`"), "{err}");
        let err = MachineConfig::from_toml("name = \"partial\"\n").unwrap_err().to_string();
        assert!(err.contains("missing field"), "{err}");
    }

    #[test]
    fn wrong_type_is_named() {
        let err = MachineConfig::from_toml(&default_toml().replace("sweep_poses = 24", "sweep_poses = \"many\""))
            .unwrap_err()
            .to_string();
        assert!(err.contains("sweep_poses"), "{err}");
    }

    #[test]
    fn impossible_values_are_named() {
        let err = MachineConfig::from_toml(&default_toml().replace("sweep_poses = 24", "sweep_poses = 2"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("plan.sweep_poses"), "{err}");
        let err = MachineConfig::from_toml(&default_toml().replace("base_radius_mm = 700.0", "base_radius_mm = -5.0"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("geometry.base_radius_mm"), "{err}");
        let err = MachineConfig::from_toml(&default_toml().replace(
            "sweep_station = [\n    0,\n    0,\n    0,\n    1,",
            "sweep_station = [\n    0,\n    0,\n    0,\n    5,",
        ))
        .unwrap_err()
        .to_string();
        assert!(err.contains("plan.sweep_station"), "{err}");
    }
}
