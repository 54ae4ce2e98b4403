//! `--export-dataset`: the perfect dataset, the true parameters and the budget as JSON, so
//! that any other tool can run the same calibration on identical data (schema in
//! `docs/OUTPUT.md`).

use std::path::Path;

use hexcal_core::calibration::{DefaultCalibrationInput, Measured};
use nalgebra::Point3;
use serde::Serialize;

use crate::config::{Budget, MachineConfig};
use crate::output::error::OutputError;
use crate::procedure::budget::NoErrors;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;

fn xyz(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

#[derive(Serialize)]
struct Point {
    station: u8,
    xyz_mm: [f64; 3],
}

fn point(m: &Measured<f64>) -> Point {
    Point { station: m.station, xyz_mm: xyz(&m.point) }
}

#[derive(Serialize)]
struct Sweep {
    station: u8,
    strut_points_mm: [[f64; 3]; 2],
    platform_points_mm: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct Spindle {
    station: u8,
    platform_points_mm: [[f64; 3]; 3],
    gauge_points_mm: Vec<[f64; 3]>,
    fixture_offset_mm: f64,
}

#[derive(Serialize)]
struct Home {
    station: u8,
    platform_points_mm: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct Dataset<'a> {
    schema: &'static str,
    units: &'static str,
    machine: &'a str,
    stations_r_gauge_points_mm: Vec<[[f64; 3]; 3]>,
    table_points: Vec<Point>,
    x_axis_points: Vec<Point>,
    origin: Option<Point>,
    sweeps: Vec<Vec<Sweep>>,
    spindle: Option<Spindle>,
    home: Vec<Home>,
    true_parameters: Vec<(String, f64)>,
    budget: &'a Budget,
}

fn dataset<'a>(config: &'a MachineConfig, input: &DefaultCalibrationInput<f64>, truth: [f64; 47]) -> Dataset<'a> {
    Dataset {
        schema: "hexcal-dataset/1",
        units: "mm; every point in the frame of the station that measured it",
        machine: &config.name,
        stations_r_gauge_points_mm: input.stations.iter().map(|s| s.map(|p| xyz(&p))).collect(),
        table_points: input.table_points.iter().map(point).collect(),
        x_axis_points: input.x_axis_points.iter().map(point).collect(),
        origin: input.origin.as_ref().map(point),
        sweeps: input
            .sweeps
            .iter()
            .map(|s| {
                s.iter()
                    .map(|p| Sweep {
                        station: p.station,
                        strut_points_mm: p.strut_points.map(|q| xyz(&q)),
                        platform_points_mm: p.platform_points.map(|q| xyz(&q)),
                    })
                    .collect()
            })
            .collect(),
        spindle: input.spindle.as_ref().map(|s| Spindle {
            station: s.station,
            platform_points_mm: s.platform_points.map(|q| xyz(&q)),
            gauge_points_mm: s.gauge_points.iter().map(xyz).collect(),
            fixture_offset_mm: s.fixture_offset_mm,
        }),
        home: input
            .home
            .iter()
            .map(|h| Home { station: h.station, platform_points_mm: h.platform_points.map(|q| xyz(&q)) })
            .collect(),
        true_parameters: truth.iter().enumerate().map(|(i, v)| (crate::machine::params::name(i), *v)).collect(),
        budget: &config.budget,
    }
}

/// Why the perfect dataset could not be exported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The perfect dataset cannot be built.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Writes the perfect dataset of `config` to `path`.
///
/// # Errors
/// [`ExportError`]: a dataset that cannot be built, or a file that cannot be written.
pub fn write_dataset(config: &MachineConfig, path: &Path) -> Result<(), ExportError> {
    let data = PerfectDataset::build(config)?;
    let input = data.input(&mut NoErrors);
    let json = dataset(config, &input, data.procedure.truth.hexapod.to_parameters());
    crate::output::raw::write_json(path, &json)?;
    Ok(())
}
