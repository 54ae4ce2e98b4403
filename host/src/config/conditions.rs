//! The conditions of a measurement that a tracker file states in its header lines
//! (`# temperature_c: 20.1`, docs/MEASUREMENTS.md): the environment, the dates of
//! measurement, and the tracker's identification with its calibration status. The
//! certificate (docs/CERTIFICATE.md) takes each field from the measurement file or the
//! certificate file, refuses the two when they disagree, and states where each came from
//! ([`merge`]).

use std::collections::BTreeMap;
use std::fmt;

use serde::Serialize;

use super::certificate::Certificate;
pub use super::certificate::{HUMIDITY_RANGE_PERCENT, PRESSURE_RANGE_HPA, TEMPERATURE_RANGE_C};
use super::date::check_date;

/// A value a measurement file states, with its line (from 1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stated<T> {
    /// The value, in the unit the key names.
    pub value: T,
    /// The line that states it.
    pub line: usize,
}

/// What a measurement file's header lines state; each field is absent when the file does not
/// state it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MeasurementConditions {
    /// Air temperature, °C (`# temperature_c:`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature_c: Option<Stated<f64>>,
    /// Air pressure, hPa (`# pressure_hpa:`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_hpa: Option<Stated<f64>>,
    /// Relative humidity, % (`# humidity_percent:`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub humidity_percent: Option<Stated<f64>>,
    /// The machine's temperature, °C (`# machine_temperature_c:`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub machine_temperature_c: Option<Stated<f64>>,
    /// The dates of measurement, ISO 8601 (`# measured_on:`, one or more, comma-separated
    /// or on several lines), in the file's order without repeats.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub measured_on: Vec<Stated<String>>,
    /// The tracker's identification and calibration status (`# tracker_model:` …), by the
    /// certificate file's key under `[tracker]`.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub tracker: BTreeMap<&'static str, Stated<String>>,
}

/// The tracker fields a measurement file may state, as `# tracker_<field>:`; those marked
/// `true` are dates.
pub const TRACKER_FIELDS: [(&str, bool); 6] = [
    ("model", false),
    ("serial", false),
    ("certificate", false),
    ("calibrated_on", true),
    ("due", true),
    ("traceability", false),
];

/// The keys a measurement file's header lines may state (any other `#` line is a comment).
pub const CONDITION_KEYS: [&str; 11] = [
    "temperature_c",
    "pressure_hpa",
    "humidity_percent",
    "machine_temperature_c",
    "measured_on",
    "tracker_model",
    "tracker_serial",
    "tracker_certificate",
    "tracker_calibrated_on",
    "tracker_due",
    "tracker_traceability",
];

fn quantity(value: &str, (low, high): (f64, f64), unit: &str) -> Result<f64, String> {
    let v: f64 = value.parse().map_err(|_| format!("`{value}` is not a number"))?;
    if v.is_finite() && (low..=high).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{value} {unit} is outside what a calibration laboratory's environment can be ({low} to {high} {unit})"
        ))
    }
}

/// `value` once per key: a second line must say the same.
fn once<T: PartialEq + fmt::Display>(slot: &mut Option<Stated<T>>, value: T, line: usize) -> Result<(), String> {
    match slot {
        Some(first) if first.value != value => Err(format!("says {value}, line {} says {}", first.line, first.value)),
        Some(_) => Ok(()),
        None => {
            *slot = Some(Stated { value, line });
            Ok(())
        }
    }
}

impl MeasurementConditions {
    /// Whether the file states nothing.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// Takes the header line `key: value` at `line`; `Ok(false)` when `key` is not one of
    /// [`CONDITION_KEYS`] (the line is then a comment).
    ///
    /// # Errors
    /// What is wrong with the value: empty, not a number, out of range, not a date, or
    /// different from an earlier line's.
    pub fn state(&mut self, key: &str, value: &str, line: usize) -> Result<bool, String> {
        if !CONDITION_KEYS.contains(&key) {
            return Ok(false);
        }
        if value.is_empty() {
            return Err(format!("`{key}:` states no value"));
        }
        let at = |e: String| format!("{key}: {e}");
        let kept = match key {
            "temperature_c" => {
                once(&mut self.temperature_c, quantity(value, TEMPERATURE_RANGE_C, "°C").map_err(at)?, line)
            }
            "machine_temperature_c" => {
                once(&mut self.machine_temperature_c, quantity(value, TEMPERATURE_RANGE_C, "°C").map_err(at)?, line)
            }
            "pressure_hpa" => {
                once(&mut self.pressure_hpa, quantity(value, PRESSURE_RANGE_HPA, "hPa").map_err(at)?, line)
            }
            "humidity_percent" => {
                once(&mut self.humidity_percent, quantity(value, HUMIDITY_RANGE_PERCENT, "%").map_err(at)?, line)
            }
            "measured_on" => {
                for date in value.split(',').map(str::trim) {
                    check_date(date).map_err(|why| at(format!("`{date}` is {why}")))?;
                    if !self.measured_on.iter().any(|d| d.value == date) {
                        self.measured_on.push(Stated { value: date.to_owned(), line });
                    }
                }
                Ok(())
            }
            _ => {
                let field = key.trim_start_matches("tracker_");
                let Some((name, is_date)) = TRACKER_FIELDS.iter().find(|(f, _)| *f == field) else { return Ok(false) };
                if *is_date {
                    check_date(value).map_err(|why| at(format!("`{value}` is {why}")))?;
                }
                let mut slot = self.tracker.remove(name);
                let kept = once(&mut slot, value.to_owned(), line);
                if let Some(s) = slot {
                    self.tracker.insert(*name, s);
                }
                kept
            }
        };
        kept.map_err(at).map(|()| true)
    }
}

/// Where a certificate field came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The measurement file's header line.
    MeasurementFile {
        /// The line.
        line: usize,
    },
    /// The certificate file.
    CertificateFile,
    /// Both, agreeing.
    Both {
        /// The measurement file's line.
        line: usize,
    },
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MeasurementFile { line } => write!(f, "measurement file, line {line}"),
            Self::CertificateFile => f.write_str("certificate file"),
            Self::Both { line } => write!(f, "certificate file and measurement file, line {line}"),
        }
    }
}

/// Where each field of a merged certificate came from, by its dotted key
/// (`environment.temperature_c`, `measured_on`, `tracker.serial`).
pub type Provenance = BTreeMap<&'static str, Origin>;

/// A field the certificate file and the measurement file both state, differently.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Conflict {
    /// The certificate file's dotted key.
    pub key: &'static str,
    /// The certificate file's value.
    pub certificate: String,
    /// The measurement file's value.
    pub measurement: String,
    /// The measurement file's line.
    pub line: usize,
}

/// Fills `field` from `stated` (or keeps the certificate file's value), recording its origin.
fn take<T: PartialEq + Clone + fmt::Display>(
    key: &'static str,
    field: &mut Option<T>,
    stated: Option<&Stated<T>>,
    from: &mut Provenance,
) -> Result<(), Conflict> {
    match (field.as_ref(), stated) {
        (Some(a), Some(s)) if *a != s.value => {
            return Err(Conflict { key, certificate: a.to_string(), measurement: s.value.to_string(), line: s.line });
        }
        (Some(_), Some(s)) => from.insert(key, Origin::Both { line: s.line }),
        (Some(_), None) => from.insert(key, Origin::CertificateFile),
        (None, Some(s)) => {
            *field = Some(s.value.clone());
            from.insert(key, Origin::MeasurementFile { line: s.line })
        }
        (None, None) => None,
    };
    Ok(())
}

/// The certificate file's fields completed by the measurement file's `conditions`, with
/// where each came from.
///
/// # Errors
/// [`Conflict`] for the first field both state differently (the dates of measurement
/// compared as sets).
pub fn merge(
    certificate: &Certificate,
    conditions: &MeasurementConditions,
) -> Result<(Certificate, Provenance), Conflict> {
    let mut c = certificate.clone();
    let mut from = Provenance::new();
    let e = &mut c.environment;
    take("environment.temperature_c", &mut e.temperature_c, conditions.temperature_c.as_ref(), &mut from)?;
    take("environment.pressure_hpa", &mut e.pressure_hpa, conditions.pressure_hpa.as_ref(), &mut from)?;
    take("environment.humidity_percent", &mut e.humidity_percent, conditions.humidity_percent.as_ref(), &mut from)?;
    let machine = conditions.machine_temperature_c.as_ref();
    take("environment.machine_temperature_c", &mut e.machine_temperature_c, machine, &mut from)?;
    let t = &mut c.tracker;
    let fields = [
        ("tracker.model", &mut t.model),
        ("tracker.serial", &mut t.serial),
        ("tracker.certificate", &mut t.certificate),
        ("tracker.calibrated_on", &mut t.calibrated_on),
        ("tracker.due", &mut t.due),
        ("tracker.traceability", &mut t.traceability),
    ];
    for (key, field) in fields {
        take(key, field, conditions.tracker.get(key.trim_start_matches("tracker.")), &mut from)?;
    }
    let stated: Vec<String> = conditions.measured_on.iter().map(|d| d.value.clone()).collect();
    let sorted = |v: &[String]| {
        let mut v = v.to_vec();
        v.sort();
        v.dedup();
        v
    };
    match (c.measured_on.is_empty(), conditions.measured_on.first()) {
        (false, Some(first)) if sorted(&c.measured_on) != sorted(&stated) => {
            return Err(Conflict {
                key: "measured_on",
                certificate: c.measured_on.join(", "),
                measurement: stated.join(", "),
                line: first.line,
            });
        }
        (false, Some(first)) => _ = from.insert("measured_on", Origin::Both { line: first.line }),
        (false, None) => _ = from.insert("measured_on", Origin::CertificateFile),
        (true, Some(first)) => {
            c.measured_on = stated;
            from.insert("measured_on", Origin::MeasurementFile { line: first.line });
        }
        (true, None) => {}
    }
    Ok((c, from))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stated(lines: &[(&str, &str)]) -> Result<MeasurementConditions, String> {
        let mut c = MeasurementConditions::default();
        for (i, (k, v)) in lines.iter().enumerate() {
            c.state(k, v, i + 1)?;
        }
        Ok(c)
    }

    #[test]
    fn header_lines_are_checked_and_kept_with_their_lines() {
        let c = stated(&[
            ("temperature_c", "20.1"),
            ("pressure_hpa", "1013.2"),
            ("measured_on", "2026-12-01, 2026-12-02"),
            ("measured_on", "2026-12-02"),
            ("tracker_serial", "T-1"),
            ("temperature_c", "20.1"),
        ])
        .unwrap();
        assert_eq!(c.temperature_c, Some(Stated { value: 20.1, line: 1 }));
        assert_eq!(
            c.measured_on.iter().map(|d| (d.value.as_str(), d.line)).collect::<Vec<_>>(),
            [("2026-12-01", 3), ("2026-12-02", 3)]
        );
        assert_eq!(c.tracker.get("serial"), Some(&Stated { value: "T-1".into(), line: 5 }));
        let mut c = MeasurementConditions::default();
        assert_eq!(c.state("operator", "A. Person", 1), Ok(false), "another key is a comment");
        assert!(c.is_empty());
    }

    #[test]
    fn impossible_values_are_refused_naming_the_key() {
        let refused = |k: &str, v: &str| stated(&[(k, v)]).unwrap_err();
        assert!(refused("temperature_c", "2000").contains("temperature_c: 2000 °C is outside"));
        assert!(refused("temperature_c", "warm").contains("`warm` is not a number"));
        assert!(refused("pressure_hpa", "101.3").contains("(500 to 1100 hPa)"));
        assert!(refused("humidity_percent", "-5").contains("humidity_percent: -5 %"));
        assert!(refused("humidity_percent", "NaN").contains("outside"));
        assert!(refused("measured_on", "2026-02-30").contains("`2026-02-30` is a day that month does not have"));
        assert!(refused("tracker_due", "next year").contains("tracker_due: `next year` is not a date"));
        assert!(refused("pressure_hpa", "").contains("`pressure_hpa:` states no value"));
        let e = stated(&[("temperature_c", "20.1"), ("temperature_c", "20.3")]).unwrap_err();
        assert_eq!(e, "temperature_c: says 20.3, line 1 says 20.1");
    }

    #[test]
    fn the_merge_fills_from_either_file_and_refuses_a_disagreement() {
        let mut cert = Certificate::default();
        cert.environment.pressure_hpa = Some(1013.2);
        cert.tracker.serial = Some("T-1".into());
        let file =
            stated(&[("temperature_c", "20.4"), ("tracker_serial", "T-1"), ("measured_on", "2026-12-15")]).unwrap();
        let (merged, from) = merge(&cert, &file).unwrap();
        assert_eq!(merged.environment.temperature_c, Some(20.4));
        assert_eq!(merged.environment.pressure_hpa, Some(1013.2));
        assert_eq!(merged.measured_on, ["2026-12-15"]);
        assert_eq!(from["environment.temperature_c"], Origin::MeasurementFile { line: 1 });
        assert_eq!(from["environment.pressure_hpa"], Origin::CertificateFile);
        assert_eq!(from["tracker.serial"], Origin::Both { line: 2 });
        assert_eq!(from["measured_on"].to_string(), "measurement file, line 3");
        assert!(!from.contains_key("environment.humidity_percent"), "stated by neither");
        cert.environment.temperature_c = Some(20.5);
        let e = merge(&cert, &file).unwrap_err();
        assert_eq!(
            (e.key, e.certificate.as_str(), e.measurement.as_str(), e.line),
            ("environment.temperature_c", "20.5", "20.4", 1)
        );
        cert.environment.temperature_c = None;
        cert.measured_on = vec!["2026-12-16".into()];
        assert_eq!(merge(&cert, &file).unwrap_err().key, "measured_on");
    }
}
