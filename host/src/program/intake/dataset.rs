//! A hexcal dataset (`simulate --export-dataset`, schema `hexcal-dataset/1`, `/2` or `/3`) read as
//! measurements: each list entry becomes the reading of the program point it stands for, so
//! simulated data is calibrated exactly as if measured.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::text::{coordinate_mm, shown};
use super::{IntakeError, Reading, Units, read_bounded};
use crate::program::Role;

/// A reading with its station, as a dataset lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetPoint {
    /// The station that measured it.
    pub station: usize,
    /// Its coordinates in that station's frame, mm.
    pub xyz_mm: [f64; 3],
}

/// One sweep pause as a dataset lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetSweep {
    /// The station.
    pub station: usize,
    /// The two strut gauge points, mm.
    pub strut_points_mm: [[f64; 3]; 2],
    /// The three platform gauge points, mm.
    pub platform_points_mm: [[f64; 3]; 3],
}

/// The spindle circle as a dataset lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetSpindle {
    /// The station.
    pub station: usize,
    /// The platform gauge points while the spindle turned, mm.
    pub platform_points_mm: [[f64; 3]; 3],
    /// The gauge point at each stop, mm.
    pub gauge_points_mm: Vec<[f64; 3]>,
    /// The gauge point's distance from the nose along the axis, mm.
    pub fixture_offset_mm: f64,
}

/// One home repeat as a dataset lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetHome {
    /// The station.
    pub station: usize,
    /// The platform gauge points, mm.
    pub platform_points_mm: [[f64; 3]; 3],
}

/// One pose of the simultaneous identification's pose set as a dataset lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetPose {
    /// The station.
    pub station: usize,
    /// The three platform gauge points, mm.
    pub platform_points_mm: [[f64; 3]; 3],
    /// The six strut displacement readings (the commanded displacements), mm.
    pub displacements_mm: [f64; 6],
}

/// The readings of a dataset, step by step, each point in its station's frame (mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetReadings {
    /// The three R gauge points as each station measured them.
    pub stations_r_gauge_points_mm: Vec<[[f64; 3]; 3]>,
    /// Worktable points.
    pub table_points: Vec<DatasetPoint>,
    /// X-axis points.
    pub x_axis_points: Vec<DatasetPoint>,
    /// The origin.
    pub origin: Option<DatasetPoint>,
    /// Each strut's sweep pauses.
    pub sweeps: Vec<Vec<DatasetSweep>>,
    /// The spindle circle.
    pub spindle: Option<DatasetSpindle>,
    /// The home repeats.
    pub home: Vec<DatasetHome>,
    /// The pose set's poses (schema 3; empty for a machine file without a pose set).
    #[serde(default)]
    pub poses: Vec<DatasetPose>,
}

/// Whether `text` looks like a dataset (a JSON object) rather than a CSV.
#[must_use]
pub fn is_dataset(text: &str) -> bool {
    text.trim_start().starts_with('{')
}

struct Out {
    readings: Vec<Reading>,
}

impl Out {
    fn add(&mut self, role: Role, station: usize, xyz_mm: [f64; 3], at: String) {
        self.readings.push(Reading { name: role.name(), xyz_mm, station: Some(station), u_mm: None, at });
    }
}

/// Reads a dataset file as readings named by the program's roles, in mm: a dataset states
/// its units (`"units": "mm; …"`, also `m` or `in`, converted).
///
/// # Errors
/// [`IntakeError::Dataset`] for JSON that is not a dataset, another schema, no or unknown
/// units, or a coordinate that is not finite or beyond any tracker's reach (naming the
/// entry).
pub fn read(path: &Path) -> Result<Vec<Reading>, IntakeError> {
    parse(path, &read_bounded(path)?)
}

/// Parses the text of a dataset (`path` names it in messages).
///
/// # Errors
/// As [`read`].
pub fn parse(path: &Path, text: &str) -> Result<Vec<Reading>, IntakeError> {
    parse_with_units(path, text).map(|(readings, _)| readings)
}

/// The displacement readings of each pose of a dataset's pose set (mm, in the dataset's
/// order; empty without one).
///
/// # Errors
/// As [`read`].
pub fn pose_displacements(path: &Path, text: &str) -> Result<Vec<[f64; 6]>, IntakeError> {
    let bad = |reason: String| IntakeError::Dataset { path: path.into(), reason };
    let d: DatasetReadings = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    Ok(d.poses.iter().map(|p| p.displacements_mm).collect())
}

/// Parses the text of a dataset: the readings in mm and the units the dataset stated.
///
/// # Errors
/// As [`read`].
pub fn parse_with_units(path: &Path, text: &str) -> Result<(Vec<Reading>, Units), IntakeError> {
    let bad = |reason: String| IntakeError::Dataset { path: path.into(), reason };
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let schema = value.get("schema").and_then(serde_json::Value::as_str).unwrap_or("(none)");
    if !["hexcal-dataset/1", "hexcal-dataset/2", "hexcal-dataset/3"].contains(&schema) {
        return Err(bad(format!("schema `{schema}`; this hexcal reads hexcal-dataset/1, /2 and /3")));
    }
    let units = units(&value).map_err(&bad)?;
    let d: DatasetReadings = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
    let mut out = Out { readings: Vec::new() };
    for (station, pts) in d.stations_r_gauge_points_mm.iter().enumerate() {
        for (point, p) in pts.iter().enumerate() {
            out.add(
                Role::RGauge { station, point },
                station,
                *p,
                format!("stations_r_gauge_points_mm[{station}][{point}]"),
            );
        }
    }
    for (i, p) in d.table_points.iter().enumerate() {
        out.add(Role::Table(i), p.station, p.xyz_mm, format!("table_points[{i}]"));
    }
    for (i, p) in d.x_axis_points.iter().enumerate() {
        out.add(Role::XAxis(i), p.station, p.xyz_mm, format!("x_axis_points[{i}]"));
    }
    if let Some(p) = &d.origin {
        out.add(Role::Origin, p.station, p.xyz_mm, "origin".into());
    }
    for (strut, sweep) in d.sweeps.iter().enumerate() {
        for (pose, s) in sweep.iter().enumerate() {
            let at = format!("sweeps[{strut}][{pose}]");
            for (gauge, p) in s.strut_points_mm.iter().enumerate() {
                out.add(
                    Role::StrutGauge { strut, pose, gauge },
                    s.station,
                    *p,
                    format!("{at}.strut_points_mm[{gauge}]"),
                );
            }
            for (point, p) in s.platform_points_mm.iter().enumerate() {
                let role = Role::SweepPlatform { strut, pose, point };
                out.add(role, s.station, *p, format!("{at}.platform_points_mm[{point}]"));
            }
        }
    }
    if let Some(s) = &d.spindle {
        for (k, p) in s.platform_points_mm.iter().enumerate() {
            out.add(Role::SpindlePlatform(k), s.station, *p, format!("spindle.platform_points_mm[{k}]"));
        }
        for (i, p) in s.gauge_points_mm.iter().enumerate() {
            out.add(Role::Spindle(i), s.station, *p, format!("spindle.gauge_points_mm[{i}]"));
        }
    }
    for (repeat, h) in d.home.iter().enumerate() {
        for (point, p) in h.platform_points_mm.iter().enumerate() {
            out.add(Role::Home { repeat, point }, h.station, *p, format!("home[{repeat}].platform_points_mm[{point}]"));
        }
    }
    for (pose, p) in d.poses.iter().enumerate() {
        for (point, q) in p.platform_points_mm.iter().enumerate() {
            let at = format!("poses[{pose}].platform_points_mm[{point}]");
            out.add(Role::PosePlatform { pose, point }, p.station, *q, at);
        }
    }
    for r in &mut out.readings {
        for v in &mut r.xyz_mm {
            *v = coordinate_mm(&format!("{v:e}"), *v, units).map_err(|e| bad(format!("{} ({}): {e}", r.at, r.name)))?;
        }
    }
    Ok((out.readings, units))
}

/// The units a dataset states: the first word of its `units` (`"mm; every point in the
/// frame of the station that measured it"`).
fn units(value: &serde_json::Value) -> Result<Units, String> {
    let Some(text) = value.get("units") else {
        return Err("no `units`: a dataset states its units (`\"units\": \"mm\"`); nothing is assumed".into());
    };
    let text = text.as_str().ok_or_else(|| format!("`units` is {}, not text", shown(&text.to_string())))?;
    let word = text.split([';', ',', ' ']).next().unwrap_or_default();
    Units::parse(word).ok_or_else(|| format!("units `{}`: this hexcal reads mm, m or in", shown(word)))
}
