//! Measurements in: tracker CSV files and hexcal datasets, matched by name to the measurement
//! program and assembled into the calibration input (docs/MEASUREMENTS.md).

mod build;
pub mod conditions;
pub mod csv_file;
pub mod dataset;
mod error;
pub mod poses;
pub mod read;
pub mod text;

pub use error::IntakeError;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;

use hexcal_core::calibration::DefaultCalibrationInput;
use nalgebra::Point3;

use super::{Program, Role};

/// Largest measurement file read, bytes: a full default program is about 50 KB; 64 MiB
/// allows any realistic repeat count and stops a wrong file being read without bound.
pub const MAX_MEASUREMENT_FILE_BYTES: u64 = 64 << 20;

/// Length units of a measurement file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Units {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
    /// Inches (25.4 mm exactly).
    In,
}

impl Units {
    /// `mm`, `m`, `in` (also `inch`), case-insensitive.
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        match text.to_ascii_lowercase().as_str() {
            "mm" => Some(Self::Mm),
            "m" => Some(Self::M),
            "in" | "inch" => Some(Self::In),
            _ => None,
        }
    }

    /// Millimetres per unit.
    #[must_use]
    pub fn mm(self) -> f64 {
        match self {
            Self::Mm => 1.0,
            Self::M => 1000.0,
            Self::In => 25.4,
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Mm => "mm",
            Self::M => "m",
            Self::In => "in",
        })
    }
}

/// One measured point as read, in mm, in the frame of the station that measured it.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    /// The point's name (after `--map`).
    pub name: String,
    /// Coordinates, mm.
    pub xyz_mm: [f64; 3],
    /// The station, when the file says it.
    pub station: Option<usize>,
    /// The point's standard uncertainty, mm, when the file gives it.
    pub u_mm: Option<f64>,
    /// Where it was read (`line 12`, `sweeps[2][5]`).
    pub at: String,
}

/// Reads at most [`MAX_MEASUREMENT_FILE_BYTES`] of `path` as text.
///
/// # Errors
/// [`IntakeError::Io`], [`IntakeError::TooLarge`], or [`IntakeError::Csv`] for invalid UTF-8.
pub fn read_bounded(path: &Path) -> Result<String, IntakeError> {
    use std::io::Read as _;
    let io = |source| IntakeError::Io { path: path.into(), source };
    let mut bytes = Vec::new();
    std::fs::File::open(path).map_err(io)?.take(MAX_MEASUREMENT_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_MEASUREMENT_FILE_BYTES {
        return Err(IntakeError::TooLarge { path: path.into() });
    }
    String::from_utf8(bytes).map_err(|e| IntakeError::Csv { path: path.into(), reason: format!("not UTF-8 text: {e}") })
}

/// A point measured more than once: the mean is used.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Repeated {
    /// The name.
    pub name: String,
    /// Times measured.
    pub count: usize,
    /// Largest distance of a measurement from their mean, mm.
    pub spread_mm: f64,
}

/// One point as the calibration uses it: the mean of its measurements.
#[derive(Clone, Debug, PartialEq)]
pub struct UsedPoint {
    /// The mean position in its station's frame, mm.
    pub point: Point3<f64>,
    /// The station.
    pub station: usize,
    /// The standard uncertainty of the mean from the file's per-point u, mm, when given.
    pub u_mm: Option<f64>,
}

/// The measurements matched to the program, ready to calibrate.
#[derive(Clone, Debug)]
pub struct Assembled {
    /// The calibration input.
    pub input: DefaultCalibrationInput<f64>,
    /// Every point kept, by role.
    pub points: BTreeMap<Role, UsedPoint>,
    /// The program's index of each worktable point, X-axis point and spindle stop kept,
    /// and of each strut's sweep poses and the home repeats, in the input's order.
    pub kept: Kept,
    /// Points measured more than once.
    pub repeated: Vec<Repeated>,
    /// What the program has and the calibration does not use: poses not measured, points
    /// and groups excluded (one line each).
    pub left_out: Vec<String>,
}

/// Program indices of the entries of each list of the calibration input.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kept {
    /// Worktable points.
    pub table: Vec<usize>,
    /// X-axis points.
    pub x_axis: Vec<usize>,
    /// Sweep poses of each strut.
    pub sweeps: [Vec<usize>; 6],
    /// Spindle stops.
    pub spindle: Vec<usize>,
    /// Home repeats.
    pub home: Vec<usize>,
}

/// Matches `readings` (from `path`) to `program`, averages repeated points, applies
/// `exclude`, and builds the calibration input.
///
/// # Errors
/// [`IntakeError`]: an unknown name, a wrong station, an incomplete group, a step with too
/// few points, an unusable exclusion.
pub fn assemble(
    path: &Path,
    program: &Program,
    readings: &[Reading],
    exclude: &[String],
    fixture_offset_mm: f64,
) -> Result<Assembled, IntakeError> {
    let planned: BTreeMap<&str, (Role, usize)> =
        program.points().map(|(stop, p)| (p.name.as_str(), (p.role, stop.station))).collect();
    let mut sums: BTreeMap<Role, Vec<&Reading>> = BTreeMap::new();
    for r in readings {
        let Some(&(role, station)) = planned.get(r.name.as_str()) else {
            return Err(IntakeError::UnknownName { path: path.into(), at: r.at.clone(), name: r.name.clone() });
        };
        if let Some(found) = r.station.filter(|s| *s != station) {
            return Err(IntakeError::StationMismatch {
                path: path.into(),
                at: r.at.clone(),
                name: r.name.clone(),
                expected: station,
                found,
            });
        }
        sums.entry(role).or_default().push(r);
    }
    let mut repeated = Vec::new();
    let mut points: BTreeMap<Role, UsedPoint> = BTreeMap::new();
    for (role, list) in &sums {
        let (mean, spread) = average(list);
        if list.len() > 1 {
            repeated.push(Repeated { name: role.name(), count: list.len(), spread_mm: spread });
        }
        let u_mm = list
            .iter()
            .map(|r| r.u_mm)
            .collect::<Option<Vec<f64>>>()
            .map(|u| (u.iter().map(|v| v * v).sum::<f64>()).sqrt() / u.len() as f64);
        points.insert(*role, UsedPoint { point: mean, station: planned[role.name().as_str()].1, u_mm });
    }
    let mut left_out = Vec::new();
    let excluded = exclusions(&planned, &points, exclude, &mut left_out)?;
    points.retain(|role, _| !excluded.contains(&role.group()) && !excluded.contains(role));
    let mut b = build::InputBuilder {
        path,
        program,
        points: &points,
        excluded: &excluded,
        input: DefaultCalibrationInput::new(),
        kept: Kept::default(),
        left_out,
    };
    b.build(fixture_offset_mm)?;
    Ok(Assembled { input: b.input, kept: b.kept, left_out: b.left_out, points, repeated })
}

/// The mean of a point's measurements and the largest distance of one from it.
fn average(list: &[&Reading]) -> (Point3<f64>, f64) {
    let n = list.len() as f64;
    let sum = list.iter().fold(nalgebra::Vector3::zeros(), |a, r| a + nalgebra::Vector3::from(r.xyz_mm));
    let mean = Point3::from(sum / n);
    let spread = list.iter().map(|r| (Point3::from(r.xyz_mm) - mean).norm()).fold(0.0, f64::max);
    (mean, spread)
}

/// The roles and groups `exclude` removes; a note for each in `left_out`.
fn exclusions(
    planned: &BTreeMap<&str, (Role, usize)>,
    points: &BTreeMap<Role, UsedPoint>,
    exclude: &[String],
    left_out: &mut Vec<String>,
) -> Result<BTreeSet<Role>, IntakeError> {
    let mut out = BTreeSet::new();
    for name in exclude {
        let bad = |reason: &str| IntakeError::Exclude { name: name.clone(), reason: reason.into() };
        let &(role, _) = planned.get(name.as_str()).ok_or_else(|| bad("not a point of the measurement program"))?;
        if !points.contains_key(&role) {
            return Err(bad("was not measured"));
        }
        match role {
            Role::RGauge { .. } | Role::Origin | Role::SpindlePlatform(_) => {
                return Err(bad("the calibration cannot do without it (measure it again instead)"));
            }
            Role::Table(_) | Role::XAxis(_) | Role::Spindle(_) => {
                left_out.push(format!("{name}: excluded (--exclude)"));
                out.insert(role);
            }
            Role::StrutGauge { strut, pose, .. } | Role::SweepPlatform { strut, pose, .. } => {
                left_out.push(format!("sweep of strut {strut}, pose {}: excluded with {name} (--exclude)", pose + 1));
                out.insert(role.group());
            }
            Role::Home { repeat, .. } => {
                left_out.push(format!("home repeat {}: excluded with {name} (--exclude)", repeat + 1));
                out.insert(role.group());
            }
            Role::PosePlatform { pose, .. } => {
                left_out.push(format!("pose {} of the pose set: excluded with {name} (--exclude)", pose + 1));
                out.insert(role.group());
            }
        }
    }
    Ok(out)
}
