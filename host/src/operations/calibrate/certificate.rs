//! The calibration certificate's inputs (docs/CERTIFICATE.md), gathered and checked before a
//! calibration runs: the certificate file, completed by the measurement file's header lines
//! (each field with where it came from), and the verification whose conformity statements
//! the page carries (ISO/IEC 17025 §7.8.6).

use std::path::{Path, PathBuf};

use super::CalibrateError;
use crate::config::certificate::{Certificate, CertificateError};
use crate::config::conditions::{Provenance, merge};
use crate::program::intake::read::conditions;
use crate::verify::Verification;

/// Relative difference within which a verification's predicted mean is this run's own.
pub const SAME_MEAN_RELATIVE: f64 = 1e-12;

/// The schema of the `verification.json` a certificate reads.
pub use crate::verify::VERIFICATION_SCHEMA;

/// What the certificate page is made from, before the calibration runs.
#[derive(Clone, Debug)]
pub struct CertificateInputs {
    /// The certificate file completed by the measurement file's header lines.
    pub certificate: Certificate,
    /// Where each field of it came from.
    pub from: Provenance,
    /// The verification of this calibration's prediction (`hexcal verify --spec … --out`),
    /// whose conformity statements the page carries.
    pub verification: Option<Verification>,
    /// The file it was read from.
    pub verification_file: Option<PathBuf>,
}

/// What a certificate asks of the calibration: the files and the run.
#[derive(Clone, Copy, Debug)]
pub struct CertificateRequest<'a> {
    /// The certificate file.
    pub certificate: &'a Path,
    /// The measurement file.
    pub measurements: &'a Path,
    /// The machine file (the built-in default when `None`).
    pub machine: Option<&'a Path>,
    /// The verification file, when conformity is to be stated.
    pub verification: Option<&'a Path>,
    /// The calibration's output directory (its prediction is `montecarlo/` in it).
    pub out: &'a Path,
    /// The calibration's Monte Carlo trials.
    pub trials: u64,
    /// The calibration's master seed.
    pub seed: u64,
}

/// `p` as an absolute path without `.`, `..` or links: canonical when it exists, else its
/// parent's canonical path joined with its name, else absolute as given.
fn canonical(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    match (parent.canonicalize(), p.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()),
    }
}

/// Whether the files at `a` and `b` are the same file or hold the same bytes; `None` when
/// `a` (a path an earlier run recorded, perhaps relative to another directory) cannot be
/// read from here.
fn same_file(a: &Path, b: &Path) -> Option<bool> {
    let (ca, cb) = (a.canonicalize().ok()?, canonical(b));
    if ca == cb {
        return Some(true);
    }
    let (x, y) = (std::fs::read(&ca).ok()?, std::fs::read(&cb).ok()?);
    Some(crate::verify::sha256_hex(&x) == crate::verify::sha256_hex(&y))
}

/// Reads the verification file `path` as a [`Verification`] of the current schema.
///
/// # Errors
/// [`CalibrateError::Output`] for a file that cannot be read as JSON;
/// [`CalibrateError::Usage`] for another schema, with the advice to re-run `hexcal verify`
/// for a verification of an earlier version.
fn read_verification(path: &Path, out: &Path) -> Result<Verification, CalibrateError> {
    let text = std::fs::read_to_string(path).map_err(crate::output::error::OutputError::io("reading", path))?;
    let schema = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("schema").and_then(|s| s.as_str()).map(str::to_owned));
    let bad = |why: String| CalibrateError::Usage(format!("--verification {}: {why}", path.display()));
    if schema.as_deref() == Some("hexcal-verification/1") {
        return Err(bad(format!(
            "made by an earlier hexcal (hexcal-verification/1), which records neither the prediction's seed nor its digest: re-run `hexcal verify … --prediction {} --out DIR` and give its verification.json",
            out.join("montecarlo").display()
        )));
    }
    if schema.as_deref() != Some(VERIFICATION_SCHEMA) {
        return Err(bad(format!(
            "not a verification (its schema is {}, not {VERIFICATION_SCHEMA}): give the verification.json of `hexcal verify --out DIR`",
            schema.map_or("absent".into(), |s| format!("`{s}`"))
        )));
    }
    Ok(serde_json::from_str(&text).map_err(|source| crate::output::error::OutputError::Json {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })?)
}

/// Reads and checks the verification file `path` against the calibration `request` makes,
/// before anything is removed: the prediction it verified is this calibration's
/// `montecarlo/` (canonical paths) and still the one on disk (the digest of its
/// summary.json), of the request's seed and trials, calibrated from the request's
/// measurement and machine files (those the earlier calibration.json records).
///
/// # Errors
/// Those of [`read_verification`]; [`CalibrateError::Usage`] for a verification of another
/// prediction, of one replaced since, of another seed, number of trials, measurement or
/// machine, or one without limits.
fn verification(path: &Path, request: &CertificateRequest<'_>) -> Result<Verification, CalibrateError> {
    let v = read_verification(path, request.out)?;
    let bad = |why: String| CalibrateError::Usage(format!("--verification {}: {why}", path.display()));
    let ours = request.out.join("montecarlo");
    let verify_again =
        format!("run `hexcal verify … --prediction {} --out DIR` and give its verification.json", ours.display());
    if canonical(Path::new(&v.prediction)) != canonical(&ours) {
        return Err(bad(format!(
            "it verified the prediction {}, not this calibration's {}: {verify_again} after the calibration",
            v.prediction,
            canonical(&ours).display(),
        )));
    }
    let summary = ours.join("summary.json");
    if std::fs::read(&summary).map(|b| crate::verify::sha256_hex(&b)).ok().as_deref() != Some(&v.summary_sha256) {
        return Err(bad(format!(
            "the prediction it verified has been replaced since ({} is not the file it verified): verify the current one: {verify_again}",
            summary.display()
        )));
    }
    // The prediction on disk is the verified one: its means are the verification's, checked
    // now rather than after the run (whose refusal would come after --force removed it).
    let earlier: crate::propagation::summary::RunSummary = crate::output::raw::read_json(&summary)?;
    check_prediction(&v, &earlier).map_err(|e| match e {
        CalibrateError::Usage(why) => bad(why.trim_start_matches("--verification: ").to_owned()),
        other => other,
    })?;
    if v.seed != request.seed || v.trials as u64 != request.trials {
        return Err(bad(format!(
            "it verified the prediction of seed {} and {} trials, this calibration's has seed {} and {} trials: give --seed {} --trials {} as the calibration it verified",
            v.seed, v.trials, request.seed, request.trials, v.seed, v.trials
        )));
    }
    same_inputs(request).map_err(bad)?;
    if v.conformity.is_empty() {
        return Err(bad(
            "it states no specification limits (hexcal verify --spec FIGURE<=LIMIT): no conformity to state".into(),
        ));
    }
    Ok(v)
}

/// Refuses a request whose measurement or machine file is not the one the earlier
/// calibration in its directory (whose prediction was verified) used, by its
/// calibration.json: the same file or the same bytes. A recorded path that cannot be read
/// from here is left to [`check_measured`].
fn same_inputs(request: &CertificateRequest<'_>) -> Result<(), String> {
    let Ok(text) = std::fs::read_to_string(request.out.join("calibration.json")) else { return Ok(()) };
    let Ok(earlier) = serde_json::from_str::<serde_json::Value>(&text) else { return Ok(()) };
    let recorded = |key: &str| earlier.get(key).and_then(|m| m.as_str()).map(str::to_owned);
    let advice =
        "give the calibration's own files, or verify this calibration's prediction after it runs (into another --out)";
    if let Some(m) = recorded("measurements")
        && same_file(Path::new(&m), request.measurements) == Some(false)
    {
        return Err(format!(
            "the calibration it verified was of the measurement file {m}, this one is of {}: {advice}",
            request.measurements.display()
        ));
    }
    let Some(m) = recorded("machine") else { return Ok(()) };
    let differs = match (m.as_str(), request.machine) {
        ("built-in default", None) => false,
        ("built-in default", Some(_)) | (_, None) => true,
        (m, Some(ours)) => same_file(Path::new(m), ours) == Some(false),
    };
    if differs {
        return Err(format!(
            "the calibration it verified used the machine file {m}, this one {}: {advice}",
            request.machine.map_or("the built-in default".into(), |p| p.display().to_string())
        ));
    }
    Ok(())
}

/// Refuses, before the earlier outputs are removed, a calibration whose measured machine is
/// not the one whose prediction `v` verified (the digest of that prediction's
/// `machine.toml`): another measurement, machine file, `--exclude`, `--map`, `--units` or
/// `--error-model`. With the same measured machine, seed and trials the Monte Carlo gives
/// the verified prediction again (the same numbers at any thread count), so
/// [`check_prediction`] after the run cannot refuse a request that passed.
///
/// # Errors
/// [`CalibrateError::Usage`] naming what to give; [`CalibrateError::Output`] for a machine
/// that cannot be written as TOML.
pub fn check_measured(
    v: &Verification,
    file: &Path,
    measured: &crate::config::MachineConfig,
) -> Result<(), CalibrateError> {
    let text = measured
        .to_toml()
        .map_err(|source| crate::output::error::OutputError::Toml { path: PathBuf::from("measured.toml"), source })?;
    if crate::verify::sha256_hex(text.as_bytes()) != v.machine_sha256 {
        return Err(CalibrateError::Usage(format!(
            "--verification {}: this calibration's measured machine is not the one whose prediction it verified (its machine.toml): another measurement, machine file, --exclude, --map, --units or --error-model than the calibration it verified; give the same, or verify this calibration's prediction after it runs (into another --out)",
            file.display()
        )));
    }
    Ok(())
}

/// Checks that `v` verified the prediction `summary` is (before the run against the
/// prediction on disk, after it against the run's own, a guard that a request passing the
/// checks before the run cannot fail): every figure's predicted mean the same (the same seed, trials and machine give the same numbers) to [`SAME_MEAN_RELATIVE`]
/// (the JSON round trip of `summary.json` may move the last bit; another seed moves a mean
/// by its Monte Carlo noise, u/√trials, many orders more).
///
/// # Errors
/// [`CalibrateError::Usage`] naming the first figure whose mean differs, or that the run
/// lacks.
pub fn check_prediction(
    v: &Verification,
    summary: &crate::propagation::summary::RunSummary,
) -> Result<(), CalibrateError> {
    let a = summary.acceptance.as_ref();
    for f in &v.figures {
        let ours =
            a.and_then(|a| a.names.iter().position(|n| *n == f.name).and_then(|k| a.calibrated.get(k)).map(|c| c.mean));
        let same = ours.is_some_and(|m| (m - f.mean).abs() <= SAME_MEAN_RELATIVE * m.abs().max(f.mean.abs()));
        if !same {
            return Err(CalibrateError::Usage(format!(
                "--verification: it verified another prediction than this calibration's: {} predicted mean {} there, {} here; verify this calibration's prediction and give its verification.json",
                f.name,
                f.mean,
                ours.map_or("none".into(), |m| m.to_string())
            )));
        }
    }
    Ok(())
}

/// The certificate's inputs: the certificate file, completed by the measurement file's
/// header lines, and the verification.
///
/// # Errors
/// [`CalibrateError::Certificate`] for an unusable certificate file or a field it and the
/// measurement file state differently; [`CalibrateError::Intake`] for the measurement file's
/// header lines; the errors of the verification file.
pub fn prepare(request: &CertificateRequest<'_>) -> Result<CertificateInputs, CalibrateError> {
    let file = Certificate::load(request.certificate)?;
    let stated = conditions(request.measurements)?;
    let (certificate, from) = merge(&file, &stated).map_err(|c| CertificateError::Conflict {
        path: request.certificate.to_path_buf(),
        measurements: request.measurements.to_path_buf(),
        key: c.key,
        certificate: c.certificate,
        measurement: c.measurement,
        line: c.line,
    })?;
    let verification = request.verification.map(|p| verification(p, request)).transpose()?;
    Ok(CertificateInputs {
        certificate,
        from,
        verification,
        verification_file: request.verification.map(Path::to_path_buf),
    })
}
