//! Why a measurement file cannot be used: one error per defect, naming the file, line, field
//! or point.

use std::path::PathBuf;

use super::{MAX_MEASUREMENT_FILE_BYTES, text};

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
    /// A header line stating a condition of the measurement (`# temperature_c: …`) is wrong.
    #[error("{}: line {line}: {reason}", path.display())]
    Conditions {
        /// The file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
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
    /// A dataset's displacement readings of a pose are not the commanded displacements of
    /// that pose of the machine file's pose set: the dataset was made with another machine
    /// file or pose set, whose readings would be mixed with this program's displacements.
    #[error("{}: poses[{pose}].displacements_mm differs from the commanded displacements of pose {} of the machine file's pose set by {difference_mm:.3e} mm: the dataset was made with another machine file or pose set (give that one with --machine)", path.display(), pose + 1)]
    Displacements {
        /// The dataset.
        path: PathBuf,
        /// The pose (from 0).
        pose: usize,
        /// The largest difference of its six displacements, mm.
        difference_mm: f64,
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
