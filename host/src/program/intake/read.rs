//! A measurement file read whole: its kind found ([`text::classify`]), parsed as a tracker
//! CSV or a dataset, and its names mapped by `--map`.

use std::path::Path;

use super::conditions::stated_conditions;
use super::text::{self, FileKind};
use super::{IntakeError, Reading, Units, csv_file, dataset, read_bounded};
use crate::config::conditions::MeasurementConditions;
use crate::program::Program;

/// The readings of a measurement file, in mm, the units the file was in, and the conditions
/// of the measurement it states.
#[derive(Clone, Debug, PartialEq)]
pub struct Readings {
    /// Every reading, named as the program names its points (after `--map`).
    pub readings: Vec<Reading>,
    /// The units the file stated (or `--units` gave).
    pub units: Units,
    /// A dataset's displacement readings of each pose of the pose set, in the dataset's
    /// order (mm; empty for a tracker CSV, whose displacement readings are the program's
    /// commanded displacements).
    pub pose_displacements_mm: Vec<[f64; 6]>,
    /// The environment, dates and tracker a CSV's header lines state (a dataset states none).
    pub conditions: MeasurementConditions,
}

/// Parses the text of a measurement file (`path` names it in messages): a dataset when it is
/// a JSON object, else a tracker CSV (`units` is `--units`, for a CSV only).
///
/// # Errors
/// [`IntakeError`]: not a measurement file (empty, binary, a JSON array), `--units` given
/// for a dataset, or any defect of the CSV or dataset.
pub fn parse(path: &Path, text: &str, units: Option<Units>) -> Result<Readings, IntakeError> {
    match text::classify(path, text)? {
        FileKind::Dataset => {
            if units.is_some() {
                return Err(IntakeError::Units {
                    path: path.into(),
                    reason: "a dataset states its own units; --units applies to CSV files".into(),
                });
            }
            let (readings, units) = dataset::parse_with_units(path, text)?;
            let pose_displacements_mm = dataset::pose_displacements(path, text)?;
            Ok(Readings { readings, units, pose_displacements_mm, conditions: MeasurementConditions::default() })
        }
        FileKind::Csv => {
            let (readings, units) = csv_file::parse(path, text, units, false)?;
            Ok(Readings {
                readings,
                units,
                pose_displacements_mm: Vec::new(),
                conditions: stated_conditions(path, text)?,
            })
        }
    }
}

/// The conditions of the measurement that the file `path` states (none for a dataset), read
/// before a run that needs them (the certificate's fields).
///
/// # Errors
/// As [`parse`], for the file's kind and its header lines.
pub fn conditions(path: &Path) -> Result<MeasurementConditions, IntakeError> {
    let text = read_bounded(path)?;
    match text::classify(path, &text)? {
        FileKind::Dataset => Ok(MeasurementConditions::default()),
        FileKind::Csv => stated_conditions(path, &text),
    }
}

/// Reads the measurement file `path` and renames its points by the name map `map`, whose
/// hexcal names must be `program`'s.
///
/// # Errors
/// As [`parse`], and [`IntakeError::Map`] for the map.
pub fn read(path: &Path, units: Option<Units>, map: Option<&Path>, program: &Program) -> Result<Readings, IntakeError> {
    let mut out = parse(path, &read_bounded(path)?, units)?;
    if let Some(map_path) = map {
        let map = csv_file::read_map(map_path, program)?;
        for r in &mut out.readings {
            if let Some(to) = map.get(&r.name) {
                r.name.clone_from(to);
            }
        }
    }
    Ok(out)
}
