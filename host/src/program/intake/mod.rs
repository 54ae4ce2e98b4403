//! Measurements in: tracker CSV files and hexcal datasets, matched by name to the measurement
//! program and assembled into the calibration input (docs/MEASUREMENTS.md).

pub mod csv_file;
pub mod dataset;
pub mod poses;
pub mod read;
pub mod text;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

use hexcal_core::calibration::{DefaultCalibrationInput, HomeMeasurement, Measured, SpindleCircle, SweepPose};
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

/// A measurement file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntakeError {
    /// The file is not a measurement file at all (empty, binary, a JSON array).
    #[error("{}: not a measurement file: {reason}", path.display())]
    NotMeasurements {
        /// The file.
        path: PathBuf,
        /// What it is.
        reason: String,
    },
    /// The file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is longer than [`MAX_MEASUREMENT_FILE_BYTES`].
    #[error("{} is longer than {MAX_MEASUREMENT_FILE_BYTES} bytes: not a measurement file", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
    },
    /// The units are missing, unknown or contradictory.
    #[error("{}: units: {reason}", path.display())]
    Units {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The header line is wrong.
    #[error("{}: line {line}: header: {reason}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A row has a different number of fields than the header.
    #[error("{}: line {line}: {found} fields, the header has {expected}", path.display())]
    Columns {
        /// The file.
        path: PathBuf,
        /// The line.
        line: usize,
        /// Fields in the header.
        expected: usize,
        /// Fields in the row.
        found: usize,
    },
    /// A field is not a valid value.
    #[error("{}: line {line}: {point}field `{field}`: {reason}", path.display())]
    Field {
        /// The file.
        path: PathBuf,
        /// The line.
        line: usize,
        /// The point's name as the message shows it (`` `ST0.R1`: ``), or empty.
        point: String,
        /// The column.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The CSV itself is malformed (an unterminated quote, invalid UTF-8).
    #[error("{}: {reason}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV reader's message.
        reason: String,
    },
    /// The name map is malformed.
    #[error("name map {}: line {line}: {reason}", path.display())]
    Map {
        /// The map file.
        path: PathBuf,
        /// The line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A dataset file is not valid JSON of the dataset schema.
    #[error("dataset {}: {reason}", path.display())]
    Dataset {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A point's name is not in the measurement program.
    #[error("{}: {at}: `{}` is not a point of this machine's measurement program (hexcal plan export lists them)", path.display(), text::shown(name))]
    UnknownName {
        /// The file.
        path: PathBuf,
        /// Where.
        at: String,
        /// The name.
        name: String,
    },
    /// A point was measured from another station than the program's.
    #[error("{}: {at}: `{}` measured from station {found}, the program measures it from station {expected}", path.display(), text::shown(name))]
    StationMismatch {
        /// The file.
        path: PathBuf,
        /// Where.
        at: String,
        /// The name.
        name: String,
        /// The program's station.
        expected: usize,
        /// The file's station.
        found: usize,
    },
    /// A group of points that is used together (a sweep pose, a home repeat, a station's R
    /// points, the spindle's platform points) is incomplete.
    #[error("{}: {what} is incomplete: {} not measured", path.display(), missing.join(", "))]
    Incomplete {
        /// The file.
        path: PathBuf,
        /// The group.
        what: String,
        /// The names missing.
        missing: Vec<String>,
    },
    /// A step has too few points.
    #[error("{}: {step}: {found} measured, at least {needed} needed", path.display())]
    TooFew {
        /// The file.
        path: PathBuf,
        /// The step.
        step: String,
        /// Points (or poses) measured and kept.
        found: usize,
        /// The least the fit needs.
        needed: usize,
    },
    /// An `--exclude` name is unusable.
    #[error("--exclude {}: {reason}", text::shown(name))]
    Exclude {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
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
    let mut b = InputBuilder {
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

struct InputBuilder<'a> {
    path: &'a Path,
    program: &'a Program,
    points: &'a BTreeMap<Role, UsedPoint>,
    /// The points and groups `--exclude` removed (already noted in `left_out`).
    excluded: &'a BTreeSet<Role>,
    input: DefaultCalibrationInput<f64>,
    kept: Kept,
    left_out: Vec<String>,
}

/// Capacity errors cannot happen: the program's lists are the plan's, which validation keeps
/// within the input's capacities.
fn push<T, const N: usize>(
    path: &Path,
    list: &mut heapless::Vec<T, N>,
    item: T,
    what: &str,
) -> Result<(), IntakeError> {
    list.push(item).map_err(|_| IntakeError::TooFew {
        path: path.into(),
        step: format!("{what}: more than {N} entries"),
        found: N + 1,
        needed: N,
    })
}

impl InputBuilder<'_> {
    fn roles(&self, f: impl Fn(&Role) -> bool) -> Vec<Role> {
        self.program.points().map(|(_, p)| p.role).filter(|r| f(r)).collect()
    }

    /// The points of a group that must be complete: all of `roles`, or an error naming the
    /// missing ones. `None` when none of them was measured.
    fn group(&self, what: &str, roles: &[Role]) -> Result<Option<Vec<&UsedPoint>>, IntakeError> {
        let found: Vec<Option<&UsedPoint>> = roles.iter().map(|r| self.points.get(r)).collect();
        if found.iter().all(Option::is_none) {
            return Ok(None);
        }
        let missing: Vec<String> =
            roles.iter().zip(&found).filter(|(_, p)| p.is_none()).map(|(r, _)| r.name()).collect();
        if missing.is_empty() {
            Ok(Some(found.into_iter().flatten().collect()))
        } else {
            Err(IntakeError::Incomplete { path: self.path.into(), what: what.into(), missing })
        }
    }

    fn too_few(&self, step: &str, found: usize, needed: usize) -> Result<(), IntakeError> {
        if found >= needed {
            Ok(())
        } else {
            Err(IntakeError::TooFew { path: self.path.into(), step: step.into(), found, needed })
        }
    }

    fn build(&mut self, fixture_offset_mm: f64) -> Result<(), IntakeError> {
        self.stations()?;
        self.step_one()?;
        self.sweeps()?;
        self.spindle(fixture_offset_mm)?;
        self.home()
    }

    fn stations(&mut self) -> Result<(), IntakeError> {
        let count = self.roles(|r| matches!(r, Role::RGauge { point: 0, .. })).len();
        for station in 0..count {
            let roles: Vec<Role> = (0..3).map(|point| Role::RGauge { station, point }).collect();
            let what = format!("station {station}'s R gauge points");
            let Some(pts) = self.group(&what, &roles)? else {
                let missing = roles.iter().map(Role::name).collect();
                return Err(IntakeError::Incomplete { path: self.path.into(), what, missing });
            };
            let r = [pts[0].point, pts[1].point, pts[2].point];
            push(self.path, &mut self.input.stations, r, "stations")?;
        }
        Ok(())
    }

    fn listed(&mut self, role: fn(usize) -> Role, count: usize) -> (Vec<Measured<f64>>, Vec<usize>) {
        let mut out = Vec::new();
        let mut kept = Vec::new();
        for i in 0..count {
            match self.points.get(&role(i)) {
                Some(p) => {
                    out.push(Measured { station: p.station as u8, point: p.point });
                    kept.push(i);
                }
                None if self.excluded.contains(&role(i)) => {}
                None => self.left_out.push(format!("{}: not measured", role(i).name())),
            }
        }
        (out, kept)
    }

    fn step_one(&mut self) -> Result<(), IntakeError> {
        let n_table = self.roles(|r| matches!(r, Role::Table(_))).len();
        let n_axis = self.roles(|r| matches!(r, Role::XAxis(_))).len();
        let (table, kept) = self.listed(Role::Table, n_table);
        self.too_few("worktable plane", table.len(), 3)?;
        for m in table {
            push(self.path, &mut self.input.table_points, m, "worktable")?;
        }
        self.kept.table = kept;
        let (axis, kept) = self.listed(Role::XAxis, n_axis);
        self.too_few("X axis", axis.len(), 2)?;
        for m in axis {
            push(self.path, &mut self.input.x_axis_points, m, "X axis")?;
        }
        self.kept.x_axis = kept;
        let origin = self.points.get(&Role::Origin).ok_or_else(|| IntakeError::Incomplete {
            path: self.path.into(),
            what: "the machine origin".into(),
            missing: vec![Role::Origin.name()],
        })?;
        self.input.origin = Some(Measured { station: origin.station as u8, point: origin.point });
        Ok(())
    }

    fn sweeps(&mut self) -> Result<(), IntakeError> {
        for strut in 0..6 {
            let poses =
                self.roles(|r| matches!(r, Role::SweepPlatform { strut: s, point: 0, .. } if *s == strut)).len();
            let mut kept = Vec::new();
            for pose in 0..poses {
                let mut roles: Vec<Role> = (0..2).map(|gauge| Role::StrutGauge { strut, pose, gauge }).collect();
                roles.extend((0..3).map(|point| Role::SweepPlatform { strut, pose, point }));
                let what = format!("sweep of strut {strut}, pose {}", pose + 1);
                match self.group(&what, &roles)? {
                    Some(p) => {
                        let sweep = SweepPose {
                            station: p[0].station as u8,
                            strut_points: [p[0].point, p[1].point],
                            platform_points: [p[2].point, p[3].point, p[4].point],
                        };
                        push(self.path, &mut self.input.sweeps[strut], sweep, "sweep")?;
                        kept.push(pose);
                    }
                    None if self.excluded.contains(&Role::SweepPlatform { strut, pose, point: 0 }) => {}
                    None => self.left_out.push(format!("{what}: not measured")),
                }
            }
            // A program without sweeps (the simultaneous identification's) needs none.
            if poses > 0 {
                self.too_few(&format!("sweep of strut {strut} (poses)"), kept.len(), 4)?;
            }
            self.kept.sweeps[strut] = kept;
        }
        Ok(())
    }

    fn spindle(&mut self, fixture_offset_mm: f64) -> Result<(), IntakeError> {
        let roles: Vec<Role> = (0..3).map(Role::SpindlePlatform).collect();
        let what = "the spindle's platform gauge points";
        let Some(pr) = self.group(what, &roles)? else {
            let missing = roles.iter().map(Role::name).collect();
            return Err(IntakeError::Incomplete { path: self.path.into(), what: what.into(), missing });
        };
        let (station, platform_points) = (pr[0].station as u8, [pr[0].point, pr[1].point, pr[2].point]);
        let n = self.roles(|r| matches!(r, Role::Spindle(_))).len();
        let (stops, kept) = self.listed(Role::Spindle, n);
        self.too_few("spindle circle", stops.len(), 3)?;
        let mut gauge_points = heapless::Vec::new();
        for m in stops {
            push(self.path, &mut gauge_points, m.point, "spindle")?;
        }
        self.input.spindle = Some(SpindleCircle { station, platform_points, gauge_points, fixture_offset_mm });
        self.kept.spindle = kept;
        Ok(())
    }

    fn home(&mut self) -> Result<(), IntakeError> {
        let repeats = self.roles(|r| matches!(r, Role::Home { point: 0, .. })).len();
        for repeat in 0..repeats {
            let roles: Vec<Role> = (0..3).map(|point| Role::Home { repeat, point }).collect();
            let what = format!("home repeat {}", repeat + 1);
            match self.group(&what, &roles)? {
                Some(p) => {
                    let h = HomeMeasurement {
                        station: p[0].station as u8,
                        platform_points: [p[0].point, p[1].point, p[2].point],
                    };
                    push(self.path, &mut self.input.home, h, "home")?;
                    self.kept.home.push(repeat);
                }
                None if self.excluded.contains(&Role::Home { repeat, point: 0 }) => {}
                None => self.left_out.push(format!("{what}: not measured")),
            }
        }
        if repeats == 0 {
            return Ok(());
        }
        self.too_few("home repeats", self.kept.home.len(), 1)
    }
}
