//! The calibration certificate's administrative content (ISO/IEC 17025 §7.8): a TOML file
//! the laboratory writes once per job (`hexcal calibrate --certificate FILE.toml`,
//! docs/CERTIFICATE.md). Every field is optional in the file, because a certificate with a
//! field missing is still printed; but the fields §7.8 requires are listed on the page as
//! missing, never left blank silently ([`Certificate::missing`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Largest certificate file read, bytes.
pub const MAX_CERTIFICATE_BYTES: u64 = 1 << 20;

/// Air and machine temperatures a calibration laboratory's environment can have, °C.
pub const TEMPERATURE_RANGE_C: (f64, f64) = (-10.0, 50.0);
/// Air pressures, hPa (from about 5,500 m altitude to a deep mine).
pub const PRESSURE_RANGE_HPA: (f64, f64) = (500.0, 1100.0);
/// Relative humidity, %.
pub const HUMIDITY_RANGE_PERCENT: (f64, f64) = (0.0, 100.0);

/// The reference temperature of dimensional measurements, °C (ISO 1).
pub const REFERENCE_TEMPERATURE_C: f64 = 20.0;

/// A party: the laboratory or the customer.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Party {
    /// Name.
    pub name: Option<String>,
    /// Postal address.
    pub address: Option<String>,
    /// Accreditation body and number (laboratory only), e.g. "DAkkS D-K-12345-01".
    pub accreditation: Option<String>,
    /// Contact person or e-mail.
    pub contact: Option<String>,
}

/// An instrument or artefact used: the laser tracker, a reflector, the weather station.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instrument {
    /// What it is, e.g. "laser tracker" or "1.5 in SMR".
    pub kind: Option<String>,
    /// Manufacturer and model.
    pub model: Option<String>,
    /// Serial number or the laboratory's inventory number.
    pub serial: Option<String>,
    /// The number of its own calibration certificate.
    pub certificate: Option<String>,
    /// The date of that calibration (ISO 8601).
    pub calibrated_on: Option<String>,
    /// When its calibration is due.
    pub due: Option<String>,
    /// To what its calibration is traceable, e.g. "PTB, the SI metre".
    pub traceability: Option<String>,
}

/// The machine calibrated.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Item {
    /// Manufacturer.
    pub manufacturer: Option<String>,
    /// Model.
    pub model: Option<String>,
    /// Serial number.
    pub serial: Option<String>,
    /// Where it stands (the site of the calibration).
    pub location: Option<String>,
    /// Its condition when received (e.g. "warmed up 2 h, spindle off").
    pub condition: Option<String>,
}

/// The environment during the measurement (the tracker file's `# temperature_c:` lines may
/// state it instead, merged by the `conditions` module: docs/MEASUREMENTS.md).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Air temperature, °C.
    pub temperature_c: Option<f64>,
    /// Air pressure, hPa.
    pub pressure_hpa: Option<f64>,
    /// Relative humidity, %.
    pub humidity_percent: Option<f64>,
    /// The machine's temperature, °C, if measured.
    pub machine_temperature_c: Option<f64>,
}

/// Who authorised the certificate.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Authorisation {
    /// Name.
    pub name: Option<String>,
    /// Function, e.g. "head of the calibration laboratory".
    pub function: Option<String>,
}

/// The certificate file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    /// The certificate's unique number.
    pub number: Option<String>,
    /// The date of issue (ISO 8601).
    pub issued: Option<String>,
    /// The dates of measurement (ISO 8601).
    #[serde(default)]
    pub measured_on: Vec<String>,
    /// The reference temperature the results refer to, °C (default 20, ISO 1).
    pub reference_temperature_c: Option<f64>,
    /// The calibration laboratory.
    #[serde(default)]
    pub laboratory: Party,
    /// The customer.
    #[serde(default)]
    pub customer: Party,
    /// The machine.
    #[serde(default)]
    pub item: Item,
    /// The laser tracker.
    #[serde(default)]
    pub tracker: Instrument,
    /// The reflectors (SMRs) and any other instrument used.
    #[serde(default)]
    pub instruments: Vec<Instrument>,
    /// The environment.
    #[serde(default)]
    pub environment: Environment,
    /// Deviations from, additions to or exclusions from the method (§7.8.2.1 n).
    pub deviations: Option<String>,
    /// Who authorises it.
    #[serde(default)]
    pub authorised_by: Authorisation,
}

/// Why a certificate file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CertificateError {
    /// The file could not be read.
    #[error("reading the certificate file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Larger than [`MAX_CERTIFICATE_BYTES`].
    #[error("the certificate file {} is larger than {limit} bytes", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit.
        limit: u64,
    },
    /// Malformed TOML, an unknown key or a value of the wrong type (the message names the
    /// key and line).
    #[error("the certificate file {}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        source: Box<toml::de::Error>,
    },
    /// A value is impossible.
    #[error("the certificate file {}: {key} = {value}: {why}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted key (`instruments[1].due`).
        key: String,
        /// The value given.
        value: String,
        /// What is possible.
        why: &'static str,
    },
    /// The certificate file and the measurement file state one field differently.
    #[error(
        "{key}: the certificate file {} says {certificate}, the measurement file {} says {measurement} (line {line}): state it in one of them, or make them agree",
        path.display(),
        measurements.display()
    )]
    Conflict {
        /// The certificate file.
        path: PathBuf,
        /// The measurement file.
        measurements: PathBuf,
        /// The certificate file's dotted key.
        key: &'static str,
        /// The certificate file's value.
        certificate: String,
        /// The measurement file's value.
        measurement: String,
        /// The measurement file's line.
        line: usize,
    },
}

impl Certificate {
    /// Reads and checks a certificate file.
    ///
    /// # Errors
    /// [`CertificateError`] naming the file, and the key for an impossible value.
    pub fn load(path: &Path) -> Result<Self, CertificateError> {
        let io = |source| CertificateError::Io { path: path.to_path_buf(), source };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_CERTIFICATE_BYTES {
            return Err(CertificateError::TooLarge { path: path.to_path_buf(), limit: MAX_CERTIFICATE_BYTES });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let c: Self = toml::from_str(&text)
            .map_err(|e| CertificateError::Parse { path: path.to_path_buf(), source: Box::new(e) })?;
        c.check().map_err(|(key, value, why)| CertificateError::Invalid {
            path: path.to_path_buf(),
            key,
            value,
            why,
        })?;
        Ok(c)
    }

    /// The environment's and the reference temperature's values within what a dimensional
    /// laboratory can meet, and every date a calendar date (ISO 8601), no calibration due
    /// before it was made.
    fn check(&self) -> Result<(), (String, String, &'static str)> {
        let e = &self.environment;
        let ranges: [(&'static str, Option<f64>, (f64, f64)); 5] = [
            ("reference_temperature_c", self.reference_temperature_c, TEMPERATURE_RANGE_C),
            ("environment.temperature_c", e.temperature_c, TEMPERATURE_RANGE_C),
            ("environment.machine_temperature_c", e.machine_temperature_c, TEMPERATURE_RANGE_C),
            ("environment.pressure_hpa", e.pressure_hpa, PRESSURE_RANGE_HPA),
            ("environment.humidity_percent", e.humidity_percent, HUMIDITY_RANGE_PERCENT),
        ];
        for (key, value, (low, high)) in ranges {
            if let Some(v) = value
                && !(v.is_finite() && (low..=high).contains(&v))
            {
                return Err((key.into(), v.to_string(), "outside what a calibration laboratory's environment can be"));
            }
        }
        for (key, date) in self.dates() {
            crate::config::date::check_date(date).map_err(|why| (key, format!("\"{date}\""), why))?;
        }
        for (key, i) in self.instruments() {
            if let (Some(on), Some(due)) = (&i.calibrated_on, &i.due)
                && due < on
            {
                return Err((format!("{key}.due"), format!("\"{due}\""), "earlier than its calibrated_on"));
            }
        }
        Ok(())
    }

    /// The tracker and every other instrument, by dotted key.
    fn instruments(&self) -> impl Iterator<Item = (String, &Instrument)> {
        let others = self.instruments.iter().enumerate().map(|(k, i)| (format!("instruments[{k}]"), i));
        std::iter::once(("tracker".to_owned(), &self.tracker)).chain(others)
    }

    /// Every date of the file, by dotted key.
    fn dates(&self) -> Vec<(String, &str)> {
        let mut out: Vec<(String, &str)> = self.issued.iter().map(|d| ("issued".to_owned(), d.as_str())).collect();
        out.extend(self.measured_on.iter().enumerate().map(|(k, d)| (format!("measured_on[{k}]"), d.as_str())));
        for (key, i) in self.instruments() {
            out.extend(i.calibrated_on.iter().map(|d| (format!("{key}.calibrated_on"), d.as_str())));
            out.extend(i.due.iter().map(|d| (format!("{key}.due"), d.as_str())));
        }
        out
    }

    /// The instruments whose calibration was due before a date of measurement, as sentences
    /// (`the laser tracker's calibration was due 2026-06-01, before the measurement on
    /// 2026-12-15`): ISO/IEC 17025 §6.4 wants the equipment used calibrated and its calibration status known.
    #[must_use]
    pub fn expired(&self) -> Vec<String> {
        let Some(last) = self.measured_on.iter().max() else { return Vec::new() };
        self.instruments()
            .filter_map(|(key, i)| {
                let due = i.due.as_ref().filter(|due| due.as_str() < last.as_str())?;
                let what = if key == "tracker" {
                    "the laser tracker".to_owned()
                } else {
                    format!("{key} ({})", i.kind.as_deref().unwrap_or("instrument"))
                };
                Some(format!("{what}'s calibration was due {due}, before the measurement on {last}"))
            })
            .collect()
    }

    /// The reference temperature, °C.
    #[must_use]
    pub fn reference_temperature(&self) -> f64 {
        self.reference_temperature_c.unwrap_or(REFERENCE_TEMPERATURE_C)
    }

    /// The fields ISO/IEC 17025 §7.8.2 and §7.8.4 require that this certificate lacks, by
    /// their dotted key; `environment` is the environment actually known (from the tracker
    /// file or the certificate file).
    #[must_use]
    pub fn missing(&self, environment: &Environment) -> Vec<&'static str> {
        let t = &self.tracker;
        let required: [(&'static str, bool); 17] = [
            ("number", self.number.is_some()),
            ("issued", self.issued.is_some()),
            ("measured_on", !self.measured_on.is_empty()),
            ("laboratory.name", self.laboratory.name.is_some()),
            ("laboratory.address", self.laboratory.address.is_some()),
            ("customer.name", self.customer.name.is_some()),
            ("customer.address", self.customer.address.is_some()),
            ("item.manufacturer", self.item.manufacturer.is_some()),
            ("item.serial", self.item.serial.is_some()),
            ("item.location", self.item.location.is_some()),
            ("tracker.model", t.model.is_some()),
            ("tracker.serial", t.serial.is_some()),
            ("tracker.certificate", t.certificate.is_some()),
            ("tracker.traceability", t.traceability.is_some()),
            ("environment.temperature_c", environment.temperature_c.is_some()),
            ("authorised_by.name", self.authorised_by.name.is_some()),
            ("authorised_by.function", self.authorised_by.function.is_some()),
        ];
        required.iter().filter(|(_, present)| !present).map(|(k, _)| *k).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hexcal-certificate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn an_empty_file_lists_every_required_field_as_missing() {
        let c = Certificate::load(&write("empty.toml", "")).unwrap();
        let missing = c.missing(&c.environment);
        assert_eq!(missing.len(), 17);
        assert!(missing.contains(&"tracker.traceability") && missing.contains(&"environment.temperature_c"));
        assert_eq!(c.reference_temperature(), 20.0);
    }

    #[test]
    fn a_complete_file_lacks_nothing() {
        let text = r#"
number = "HX-0001"
issued = "2026-12-17"
measured_on = ["2026-12-15", "2026-12-16"]
laboratory = { name = "Lab", address = "1 Street", accreditation = "D-K-1" }
customer = { name = "Customer", address = "2 Road" }
item = { manufacturer = "Maker", model = "H1", serial = "S-9", location = "Hall 3" }
tracker = { model = "Tracker T", serial = "T-1", certificate = "C-77", calibrated_on = "2026-06-01", traceability = "the SI metre" }
environment = { temperature_c = 20.4, pressure_hpa = 1013.2, humidity_percent = 45 }
authorised_by = { name = "A. Person", function = "head of laboratory" }
"#;
        let c = Certificate::load(&write("full.toml", text)).unwrap();
        assert!(c.missing(&c.environment).is_empty(), "{:?}", c.missing(&c.environment));
    }

    #[test]
    fn unknown_keys_and_impossible_values_are_refused_by_name() {
        let e = Certificate::load(&write("typo.toml", "numbr = \"x\"\n")).unwrap_err().to_string();
        assert!(e.contains("unknown field `numbr`") && e.contains("line 1"), "{e}");
        let e = Certificate::load(&write("hot.toml", "[environment]\ntemperature_c = 2000\n")).unwrap_err().to_string();
        assert!(e.contains("environment.temperature_c = 2000"), "{e}");
        let e = Certificate::load(&write("garbage.toml", "x")).unwrap_err().to_string();
        assert!(e.contains("certificate file"), "{e}");
    }

    #[test]
    fn dates_are_calendar_dates_and_an_expired_calibration_is_named() {
        let e = Certificate::load(&write("date.toml", "issued = \"17.12.2026\"\n")).unwrap_err().to_string();
        assert!(e.contains("issued = \"17.12.2026\": not a date YYYY-MM-DD"), "{e}");
        let text = "[[instruments]]\nkind = \"reflector\"\ncalibrated_on = \"2026-06-01\"\ndue = \"2026-02-30\"\n";
        let e = Certificate::load(&write("due.toml", text)).unwrap_err().to_string();
        assert!(e.contains("instruments[0].due = \"2026-02-30\": a day that month does not have"), "{e}");
        let text = "[tracker]\ncalibrated_on = \"2026-06-01\"\ndue = \"2025-06-01\"\n";
        let e = Certificate::load(&write("order.toml", text)).unwrap_err().to_string();
        assert!(e.contains("tracker.due = \"2025-06-01\": earlier than its calibrated_on"), "{e}");
        let text = "measured_on = [\"2026-12-15\"]\n[tracker]\ndue = \"2026-12-01\"\n[[instruments]]\nkind = \"reflector\"\ndue = \"2027-01-01\"\n";
        let c = Certificate::load(&write("expired.toml", text)).unwrap();
        assert_eq!(
            c.expired(),
            ["the laser tracker's calibration was due 2026-12-01, before the measurement on 2026-12-15"]
        );
    }
}
