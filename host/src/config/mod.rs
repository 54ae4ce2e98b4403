//! The machine description: a TOML file, or the built-in default.
//!
//! Every table and key is documented on its field; one file per section. A machine file
//! gives every key but `geometry.assembly` (which older files lack; it then means the
//! platform hangs below the base): unknown and missing keys and values of the wrong type are
//! errors naming the key and line, and [`MachineConfig::validate`] refuses impossible values
//! with the key's name, section by section. Nothing else is filled in silently: `hexcal
//! machine` prints the complete default as TOML to start from.

mod acceptance;
mod budget;
pub mod certificate;
mod characters;
pub mod conditions;
pub mod date;
mod exact;
mod geometry;
mod kinematics;
pub mod linuxcnc;
mod map;
mod plan;
mod simultaneous;
mod time;

use std::fmt;

use serde::{Deserialize, Serialize};

pub use acceptance::{BallBar, CirclePlane, PoseTest, TargetSpacing, Tests};
pub use budget::{Budget, Character, Component, Distribution, PhysicalModel, Preset, Tracker};
pub use geometry::{Assembly, Geometry, MAX_LENGTH_TOLERANCE_MM, MAX_TILT_TOLERANCE_RAD, TrueMachine};
pub use kinematics::{GAUGE_FRAME_TOLERANCE_MM, Kinematics};
pub use map::{MIN_MAP_TRIALS, MapGrid};
pub use plan::{Plan, Station};
pub use simultaneous::{MAX_SIMULTANEOUS_POSES, PoseDesign, SimultaneousPlan};
pub use time::{DEFAULT_SECONDS_PER_MOVE, DEFAULT_SECONDS_PER_POINT, DEFAULT_SECONDS_PER_STATION, TimeModel};

/// A whole machine description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineConfig {
    /// Free-text name shown in reports.
    pub name: String,
    /// The nominal geometry the controller starts from.
    pub geometry: Geometry,
    /// The nominal machine by its 47 kinematic parameters (a calibrated machine): when
    /// present it is the controller's model, and of `[geometry]` only the home height (the
    /// start of the home pose's forward kinematics), the stroke and the assembly mode are used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematics: Option<Kinematics>,
    /// How the simulated physical machine departs from nominal.
    pub true_machine: TrueMachine,
    /// The measurement plan.
    pub plan: Plan,
    /// The error budgets (paper steps 1–3).
    pub budget: Budget,
    /// The acceptance tests simulated with every trial's recovered parameters (steps 7–8).
    pub tests: Tests,
}

impl Default for MachineConfig {
    fn default() -> Self {
        Self {
            name: "hexcal nominal 1 m-class hexapod (representative of the Hexel Tornado 2000 class)".into(),
            geometry: Geometry::default(),
            kinematics: None,
            true_machine: TrueMachine::default(),
            plan: Plan::default(),
            budget: Budget::default(),
            tests: Tests::default(),
        }
    }
}

/// Largest machine file read, bytes: the default machine is about 4 KB; 1 MiB leaves room
/// for any hand-written file and stops a device or a wrong file being read without bound.
pub const MAX_MACHINE_FILE_BYTES: u64 = 1 << 20;

/// A machine description that cannot be used.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read.
    Io {
        /// The machine file.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key, or a value of the wrong type (the message
    /// names the key and line).
    Parse {
        /// The machine file, when the text came from one.
        path: Option<std::path::PathBuf>,
        /// The TOML parser's error (boxed: it is large).
        source: Box<toml::de::Error>,
    },
    /// The file is longer than [`MAX_MACHINE_FILE_BYTES`].
    TooLarge {
        /// The machine file.
        path: std::path::PathBuf,
        /// The limit, bytes.
        limit: u64,
    },
    /// A value is impossible: `key` names it.
    Invalid {
        /// Dotted key, e.g. `plan.sweep_poses`.
        key: &'static str,
        /// What is wrong with it.
        reason: String,
        /// The line (from 1) of the key in the machine file, when it is there.
        line: Option<usize>,
        /// For a key of an array of tables (`[[plan.stations]]`), which entry (from 0).
        table: Option<usize>,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, source } => write!(f, "cannot read machine file {}: {source}", path.display()),
            Self::Parse { path: Some(path), source } => write!(f, "machine file {}: {source}", path.display()),
            Self::Parse { path: None, source } => write!(f, "machine file: {source}"),
            Self::TooLarge { path, limit } => {
                write!(f, "machine file {} is longer than {limit} bytes: not a machine file", path.display())
            }
            Self::Invalid { key, reason, line: Some(line), .. } => {
                write!(f, "machine file: `{key}` {reason} (line {line})")
            }
            Self::Invalid { key, reason, line: None, .. } => write!(f, "machine file: `{key}` {reason}"),
        }
    }
}

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            Self::Parse { source, .. } => Some(source.as_ref()),
            Self::Invalid { .. } | Self::TooLarge { .. } => None,
        }
    }
}

fn invalid(key: &'static str, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { key, reason: reason.into(), line: None, table: None }
}

/// As [`invalid`] for `key` of entry `table` (from 0) of an array of tables.
fn invalid_in(key: &'static str, table: usize, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { key, reason: reason.into(), line: None, table: Some(table) }
}

/// Largest distance from M's origin accepted for a tracker station or a gauge point, mm
/// (100 m: beyond any tracker's range).
pub const MAX_DISTANCE_MM: f64 = 100_000.0;

/// The line (from 1) of dotted `key` (`section.name`) in the TOML `text`: the first line that
/// sets `name` after the `[section]` header and before the next header. `None` for a key
/// that names a whole section or is not written out.
fn line_of(text: &str, key: &str, table: Option<usize>) -> Option<usize> {
    let Some((section, name)) = key.rsplit_once('.') else {
        // A top-level key: before the first header.
        return text
            .lines()
            .take_while(|l| !is_header(l.trim()))
            .position(|l| l.trim().strip_prefix(key).is_some_and(|rest| rest.trim_start().starts_with('=')))
            .map(|i| i + 1);
    };
    let header = format!("[{section}]");
    let entry = format!("[[{section}]]");
    let (mut in_section, mut seen) = (false, 0);
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if is_header(t) {
            in_section = match table {
                None => t == header,
                Some(k) if t == entry => {
                    seen += 1;
                    seen == k + 1
                }
                Some(_) => false,
            };
        } else if in_section && t.strip_prefix(name).is_some_and(|rest| rest.trim_start().starts_with('=')) {
            return Some(i + 1);
        }
    }
    None
}

/// Whether a trimmed line is a table header (`[section]`, `[a.b]`), not a row of a
/// multi-line array (`[`, `[1.0, 2.0],`).
fn is_header(t: &str) -> bool {
    let Some(inner) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) else { return false };
    let inner = inner.trim_start_matches('[').trim_end_matches(']');
    inner.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && inner.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
}

impl MachineConfig {
    /// Parses a TOML machine description and validates it.
    ///
    /// # Errors
    /// [`ConfigError::Parse`] or [`ConfigError::Invalid`].
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let mut config: Self =
            toml::from_str(text).map_err(|source| ConfigError::Parse { path: None, source: Box::new(source) })?;
        config.validate().map_err(|e| match e {
            ConfigError::Invalid { key, reason, table, .. } => {
                ConfigError::Invalid { key, reason, line: line_of(text, key, table), table }
            }
            other => other,
        })?;
        config.budget.note_unstated_characters(text);
        config.budget.require_characters()?;
        Ok(config)
    }

    /// Reads and validates a machine file.
    ///
    /// # Errors
    /// [`ConfigError`].
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        use std::io::Read as _;
        let io = |source| ConfigError::Io { path: path.to_path_buf(), source };
        let mut text = String::new();
        let file = std::fs::File::open(path).map_err(io)?;
        // One byte past the limit tells a file that is too long from one that just fits.
        file.take(MAX_MACHINE_FILE_BYTES + 1).read_to_string(&mut text).map_err(io)?;
        if text.len() as u64 > MAX_MACHINE_FILE_BYTES {
            return Err(ConfigError::TooLarge { path: path.to_path_buf(), limit: MAX_MACHINE_FILE_BYTES });
        }
        Self::from_toml(&text).map_err(|e| match e {
            ConfigError::Parse { source, .. } => ConfigError::Parse { path: Some(path.to_path_buf()), source },
            other => other,
        })
    }

    /// The description as TOML.
    ///
    /// # Errors
    /// Only if serialisation fails, which the types here do not allow.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }

    /// Checks that every value is possible, section by section.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.name.chars().any(char::is_control) {
            return Err(invalid("name", "holds control characters (a terminal would act on them): give a plain name"));
        }
        self.geometry.validate()?;
        if let Some(k) = &self.kinematics {
            k.validate(&kinematics::NOMINAL_KEYS)?;
        }
        self.true_machine.validate()?;
        self.plan.validate()?;
        self.budget.validate()?;
        self.tests.validate()?;
        let shortest = self.shortest_home_length_mm();
        if self.plan.gauge_fixture_mm >= shortest {
            return Err(invalid(
                "plan.gauge_fixture_mm",
                format!(
                    "is {} mm, not less than the shortest strut at home ({shortest:.1} mm): the fixture must be on the strut",
                    self.plan.gauge_fixture_mm
                ),
            ));
        }
        if -self.geometry.stroke_min_mm >= shortest {
            return Err(invalid(
                "geometry.stroke_min_mm",
                format!(
                    "is {} mm: the shortest strut at home is {shortest:.1} mm, and a strut cannot shorten to nothing",
                    self.geometry.stroke_min_mm
                ),
            ));
        }
        Ok(())
    }

    /// The shortest strut at home, mm: the `[kinematics]` initial lengths, or the distance
    /// of each base joint from its platform joint at the home pose of the nominal geometry
    /// (the platform level, its nose at `home_height_mm` above M's origin).
    #[must_use]
    pub fn shortest_home_length_mm(&self) -> f64 {
        if let Some(k) = &self.kinematics {
            return k.initial_lengths_mm.iter().copied().fold(f64::INFINITY, f64::min);
        }
        let g = &self.geometry;
        let at = |r: f64, deg: f64, z: f64| [r * deg.to_radians().cos(), r * deg.to_radians().sin(), z];
        (0..6)
            .map(|i| {
                let b = at(g.base_radius_mm, g.base_angles_deg[i], g.base_height_mm);
                let p = at(g.platform_radius_mm, g.platform_angles_deg[i], g.home_height_mm + g.platform_height_mm);
                ((b[0] - p[0]).powi(2) + (b[1] - p[1]).powi(2) + (b[2] - p[2]).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests;
