//! A hexcal dataset (`simulate --export-dataset`, schema `hexcal-dataset/1` or `/2`) read as
//! measurements: each list entry becomes the reading of the program point it stands for, so
//! simulated data is calibrated exactly as if measured.

use std::path::Path;

use serde::Deserialize;

use super::{IntakeError, Reading, read_bounded};
use crate::program::Role;

#[derive(Deserialize)]
struct Point {
    station: usize,
    xyz_mm: [f64; 3],
}

#[derive(Deserialize)]
struct Sweep {
    station: usize,
    strut_points_mm: [[f64; 3]; 2],
    platform_points_mm: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct Spindle {
    station: usize,
    platform_points_mm: [[f64; 3]; 3],
    gauge_points_mm: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
struct Home {
    station: usize,
    platform_points_mm: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct Dataset {
    stations_r_gauge_points_mm: Vec<[[f64; 3]; 3]>,
    table_points: Vec<Point>,
    x_axis_points: Vec<Point>,
    origin: Option<Point>,
    sweeps: Vec<Vec<Sweep>>,
    spindle: Option<Spindle>,
    home: Vec<Home>,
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

/// Reads a dataset file as readings named by the program's roles.
///
/// # Errors
/// [`IntakeError::Dataset`] for JSON that is not a dataset, another schema, or a
/// non-finite coordinate (naming the entry).
pub fn read(path: &Path) -> Result<Vec<Reading>, IntakeError> {
    parse(path, &read_bounded(path)?)
}

/// Parses the text of a dataset (`path` names it in messages).
///
/// # Errors
/// As [`read`].
pub fn parse(path: &Path, text: &str) -> Result<Vec<Reading>, IntakeError> {
    let bad = |reason: String| IntakeError::Dataset { path: path.into(), reason };
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let schema = value.get("schema").and_then(serde_json::Value::as_str).unwrap_or("(none)");
    if schema != "hexcal-dataset/1" && schema != "hexcal-dataset/2" {
        return Err(bad(format!("schema `{schema}`; this hexcal reads hexcal-dataset/1 and /2")));
    }
    let d: Dataset = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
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
    if let Some(r) = out.readings.iter().find(|r| !r.xyz_mm.iter().all(|v| v.is_finite())) {
        return Err(bad(format!("{}: coordinates not finite", r.at)));
    }
    Ok(out.readings)
}
