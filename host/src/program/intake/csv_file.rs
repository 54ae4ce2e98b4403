//! The tracker measurement CSV (docs/MEASUREMENTS.md): one row per measured point.
//!
//! ```text
//! # units: in
//! name,x,y,z,station,u
//! ST0.R1,-11.811,-11.811,0.787,0,0.0004
//! ```
//!
//! Columns `name`, `x`, `y`, `z` are required; `station` and `u` (the point's standard
//! uncertainty, in the file's units) are optional; no other column is accepted. The units
//! come from a comment line `# units: mm|m|in` before the header, or from `--units`; one of
//! the two must say them, and both must agree. Lines starting with `#` are comments.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::text::{LineCounter, coordinate_mm, shown};
use super::{IntakeError, Reading, Units, read_bounded};
use crate::program::Program;

/// The columns a measurement file may have.
const COLUMNS: [&str; 6] = ["name", "x", "y", "z", "station", "u"];

/// The column indices of a header.
struct Header {
    index: [Option<usize>; 6],
}

fn header(path: &Path, line: usize, fields: &csv::StringRecord, name_optional: bool) -> Result<Header, IntakeError> {
    let mut index = [None; 6];
    for (i, f) in fields.iter().enumerate() {
        let key = f.trim().to_ascii_lowercase();
        let Some(c) = COLUMNS.iter().position(|c| *c == key) else {
            return Err(IntakeError::Header {
                path: path.into(),
                line,
                reason: format!("unknown column `{}` (the columns are {})", shown(f), COLUMNS.join(", ")),
            });
        };
        if index[c].replace(i).is_some() {
            return Err(IntakeError::Header {
                path: path.into(),
                line,
                reason: format!("column `{}` twice", shown(&key)),
            });
        }
    }
    let first = usize::from(name_optional);
    if let Some(c) = (first..4).find(|c| index[*c].is_none()) {
        return Err(IntakeError::Header { path: path.into(), line, reason: format!("no `{}` column", COLUMNS[c]) });
    }
    Ok(Header { index })
}

/// The units stated by `# units: …` comment lines of `text`, with the line of the first.
fn stated_units(path: &Path, text: &str) -> Result<Option<(Units, usize)>, IntakeError> {
    let mut found: Option<(Units, usize)> = None;
    for (i, line) in text.lines().enumerate() {
        let Some(comment) = line.trim_start().strip_prefix('#') else { continue };
        let Some(rest) = comment.trim_start().strip_prefix("units") else { continue };
        let value = rest.trim_start().trim_start_matches([':', '=']).trim();
        let units = Units::parse(value).ok_or_else(|| IntakeError::Units {
            path: path.into(),
            reason: format!("line {}: unknown units `{}` (mm, m or in)", i + 1, shown(value)),
        })?;
        match found {
            Some((u, first)) if u != units => {
                return Err(IntakeError::Units {
                    path: path.into(),
                    reason: format!("line {} says {units}, line {first} says {u}", i + 1),
                });
            }
            Some(_) => {}
            None => found = Some((units, i + 1)),
        }
    }
    Ok(found)
}

/// A CSV reader of `text` as both file kinds are read: no header row taken for granted (the
/// header is checked here), `#` comments, rows of any length (checked here, with the line),
/// fields trimmed.
fn reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
}

/// Reads a measurement CSV, converting to mm.
///
/// # Errors
/// [`IntakeError`] naming the file, line and field of the first defect.
pub fn read(path: &Path, units: Option<Units>) -> Result<Vec<Reading>, IntakeError> {
    read_with(path, units, false).map(|(readings, _)| readings)
}

/// Reads a CSV of points for a single-feature fit: as [`read`], the `name` column optional
/// (a row without one is named by its line). Returns the units the file is in.
///
/// # Errors
/// As [`read`].
pub fn read_points(path: &Path, units: Option<Units>) -> Result<(Vec<Reading>, Units), IntakeError> {
    read_with(path, units, true)
}

fn read_with(path: &Path, units: Option<Units>, name_optional: bool) -> Result<(Vec<Reading>, Units), IntakeError> {
    parse(path, &read_bounded(path)?, units, name_optional)
}

/// Parses the text of a measurement CSV (`path` names it in messages); with `name_optional`
/// the `name` column may be absent (single-feature fits). Returns the readings in mm and the
/// units the file was in.
///
/// # Errors
/// As [`read`].
pub fn parse(
    path: &Path,
    text: &str,
    units: Option<Units>,
    name_optional: bool,
) -> Result<(Vec<Reading>, Units), IntakeError> {
    let units = match (stated_units(path, text)?, units) {
        (Some((a, line)), Some(b)) if a != b => {
            return Err(IntakeError::Units {
                path: path.into(),
                reason: format!("the file says {a} (line {line}), --units says {b}"),
            });
        }
        (Some((a, _)), _) => a,
        (None, Some(b)) => b,
        (None, None) => {
            return Err(IntakeError::Units {
                path: path.into(),
                reason: "no units: add a line `# units: mm` (or m, in) or give --units".into(),
            });
        }
    };
    let mut reader = reader(text);
    let mut lines = LineCounter::default();
    let mut head: Option<Header> = None;
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| IntakeError::Csv { path: path.into(), reason: e.to_string() })?;
        let line = lines.record_line(text, record.position().map_or(0, |p| p.byte() as usize));
        if record.iter().all(str::is_empty) {
            continue;
        }
        let Some(h) = &head else {
            head = Some(header(path, line, &record, name_optional)?);
            continue;
        };
        let columns = h.index.iter().flatten().count();
        if record.len() != columns {
            return Err(IntakeError::Columns { path: path.into(), line, expected: columns, found: record.len() });
        }
        out.push(row(path, line, h, &record, units)?);
    }
    if head.is_none() {
        let line = lines.line(text, text.len()).saturating_sub(usize::from(text.ends_with('\n')));
        return Err(IntakeError::Header {
            path: path.into(),
            line,
            reason: "no header line: the file ends after comments and blank lines".into(),
        });
    }
    Ok((out, units))
}

fn row(path: &Path, line: usize, h: &Header, record: &csv::StringRecord, units: Units) -> Result<Reading, IntakeError> {
    let field = |c: usize| h.index[c].and_then(|i| record.get(i));
    let name = match (h.index[0], field(0)) {
        (None, _) => format!("line {line}"),
        (Some(_), Some(n)) if !n.is_empty() => n.to_owned(),
        _ => {
            return Err(IntakeError::Field {
                path: path.into(),
                line,
                point: String::new(),
                field: COLUMNS[0],
                reason: "empty name".into(),
            });
        }
    };
    let point = if h.index[0].is_some() { format!("`{}`: ", shown(&name)) } else { String::new() };
    let bad = |c: usize, reason: String| IntakeError::Field {
        path: path.into(),
        line,
        point: point.clone(),
        field: COLUMNS[c],
        reason,
    };
    let number = |c: usize| -> Result<(f64, &str), IntakeError> {
        let text = field(c).unwrap_or_default();
        let v: f64 = text.parse().map_err(|_| bad(c, format!("`{}` is not a number", shown(text))))?;
        if v.is_finite() { Ok((v, text)) } else { Err(bad(c, format!("`{}` is not finite", shown(text)))) }
    };
    let mut xyz_mm = [0.0; 3];
    for (k, v) in xyz_mm.iter_mut().enumerate() {
        let (value, text) = number(k + 1)?;
        *v = coordinate_mm(text, value, units).map_err(|reason| bad(k + 1, reason))?;
    }
    let station = match field(4) {
        None | Some("") => None,
        Some(t) => Some(t.parse::<usize>().map_err(|_| bad(4, format!("`{}` is not a station number", shown(t))))?),
    };
    let u_mm = match field(5) {
        None | Some("") => None,
        Some(_) => {
            let (u, text) = number(5)?;
            if u <= 0.0 {
                return Err(bad(5, format!("{} is not a positive standard uncertainty", shown(text))));
            }
            Some(coordinate_mm(text, u, units).map_err(|reason| bad(5, reason))?)
        }
    };
    Ok(Reading { name, xyz_mm, station, u_mm, at: format!("line {line}") })
}

/// Reads a name map (`--map FILE`): a CSV with the header `lab,hexcal`, one lab name per row
/// and the hexcal name it stands for; every hexcal name must be a point of `program`'s.
///
/// # Errors
/// As [`parse_map`].
pub fn read_map(path: &Path, program: &Program) -> Result<BTreeMap<String, String>, IntakeError> {
    parse_map(path, &read_bounded(path)?, program)
}

/// Parses the text of a name map (`path` names it in messages).
///
/// # Errors
/// [`IntakeError::Map`] naming the line: an empty map, no `lab,hexcal` header, a malformed
/// row, a lab name given twice, two lab names for one hexcal name, a hexcal name that is not
/// a point of the program.
pub fn parse_map(path: &Path, text: &str, program: &Program) -> Result<BTreeMap<String, String>, IntakeError> {
    let bad = |line: usize, reason: String| IntakeError::Map { path: path.into(), line, reason };
    let names: BTreeSet<&str> = program.points().map(|(_, p)| p.name.as_str()).collect();
    let mut reader = reader(text);
    let mut lines = LineCounter::default();
    let mut map = BTreeMap::new();
    let mut target_line: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut header = false;
    for record in reader.records() {
        let record = record.map_err(|e| bad(0, e.to_string()))?;
        let line = lines.record_line(text, record.position().map_or(0, |p| p.byte() as usize));
        if record.iter().all(str::is_empty) {
            continue;
        }
        if record.len() != 2 {
            return Err(bad(line, format!("{} fields; a map row is `lab,hexcal`", record.len())));
        }
        if !header {
            if !(record[0].eq_ignore_ascii_case("lab") && record[1].eq_ignore_ascii_case("hexcal")) {
                return Err(bad(line, "the header must be `lab,hexcal`".into()));
            }
            header = true;
            continue;
        }
        let (lab, to) = (&record[0], &record[1]);
        if !names.contains(to) {
            return Err(bad(
                line,
                format!(
                    "`{}` (for lab name `{}`) is not a point of this machine's measurement program (hexcal plan export lists them)",
                    shown(to),
                    shown(lab)
                ),
            ));
        }
        if map.insert(lab.to_owned(), to.to_owned()).is_some() {
            return Err(bad(line, format!("lab name `{}` mapped twice", shown(lab))));
        }
        if let Some((first, other)) = target_line.insert(to.to_owned(), (line, lab.to_owned())) {
            return Err(bad(
                line,
                format!(
                    "lab names `{}` (line {first}) and `{}` both mapped to `{to}`: one point of the program is one point measured",
                    shown(&other),
                    shown(lab)
                ),
            ));
        }
    }
    if !header {
        return Err(bad(
            lines.line(text, text.len()),
            "empty: a map has the header `lab,hexcal` and a row per name".into(),
        ));
    }
    if map.is_empty() {
        return Err(bad(
            lines.line(text, text.len()),
            "maps no names: give a row `lab,hexcal` per name, or no --map".into(),
        ));
    }
    Ok(map)
}
