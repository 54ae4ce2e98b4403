//! The calibration certificate's inputs (docs/CERTIFICATE.md), gathered and checked before a
//! calibration runs: the certificate file, completed by the measurement file's header lines
//! (each field with where it came from), and the verification whose conformity statements
//! the page carries (ISO/IEC 17025 §7.8.6).

use std::path::{Component, Path, PathBuf};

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
    /// The verification file, when conformity is to be stated.
    pub verification: Option<&'a Path>,
    /// The calibration's output directory (its prediction is `montecarlo/` in it).
    pub out: &'a Path,
    /// The calibration's Monte Carlo trials.
    pub trials: u64,
    /// The calibration's master seed.
    pub seed: u64,
}

/// `p` without `.` components, for comparing paths as given.
fn plain(p: &Path) -> PathBuf {
    p.components().filter(|c| *c != Component::CurDir).collect()
}

/// Whether `prediction` (as the verification names it) is `out`'s `montecarlo/`.
fn same_prediction(prediction: &Path, out: &Path) -> bool {
    let ours = out.join("montecarlo");
    if let (Ok(a), Ok(b)) = (prediction.canonicalize(), ours.canonicalize()) {
        return a == b;
    }
    plain(prediction) == plain(&ours)
}

/// Reads and checks the verification file `path` against the calibration `request` makes.
///
/// # Errors
/// [`CalibrateError::Output`] for a file that cannot be read as JSON;
/// [`CalibrateError::Usage`] for another schema, a verification of another prediction than
/// this calibration's `montecarlo/`, of another number of trials or of another seed, or one
/// without limits.
fn verification(path: &Path, request: &CertificateRequest<'_>) -> Result<Verification, CalibrateError> {
    let text = std::fs::read_to_string(path).map_err(crate::output::error::OutputError::io("reading", path))?;
    let schema = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("schema").and_then(|s| s.as_str()).map(str::to_owned));
    let bad = |why: String| CalibrateError::Usage(format!("--verification {}: {why}", path.display()));
    if schema.as_deref() != Some(VERIFICATION_SCHEMA) {
        return Err(bad(format!(
            "not a verification (its schema is {}, not {VERIFICATION_SCHEMA}): give the verification.json of `hexcal verify --out DIR`",
            schema.map_or("absent".into(), |s| format!("`{s}`"))
        )));
    }
    let v: Verification = serde_json::from_str(&text).map_err(|source| crate::output::error::OutputError::Json {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })?;
    if !same_prediction(Path::new(&v.prediction), request.out) {
        return Err(bad(format!(
            "it verified the prediction {}, not this calibration's {}: run `hexcal verify … --prediction {}` after the calibration, then give its verification.json",
            v.prediction,
            request.out.join("montecarlo").display(),
            request.out.join("montecarlo").display()
        )));
    }
    if v.trials as u64 != request.trials {
        return Err(bad(format!(
            "it verified a prediction of {} trials, this calibration's has {}: give the same --trials (and --seed) as the calibration it verified",
            v.trials, request.trials
        )));
    }
    if let Some(seed) = prediction_seed(Path::new(&v.prediction)).filter(|s| *s != request.seed) {
        return Err(bad(format!(
            "it verified the prediction of seed {seed}, this calibration's has seed {}: give the same --seed (and --trials) as the calibration it verified",
            request.seed
        )));
    }
    if v.conformity.is_empty() {
        return Err(bad(
            "it states no specification limits (hexcal verify --spec FIGURE<=LIMIT): no conformity to state".into(),
        ));
    }
    Ok(v)
}

/// The master seed the prediction in `dir` records (its `summary.json`), when it is there to
/// read: before a calibration replaces it with `--force`, the seed of the prediction the
/// verification was made against. (A prediction replaced since is caught after the run by
/// [`check_prediction`].)
fn prediction_seed(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str::<serde_json::Value>(&text).ok()?.get("seed")?.as_u64()
}

/// Checks that `v` verified the prediction `summary` is: every figure's predicted mean the
/// same (the same seed, trials and machine give the same numbers) to [`SAME_MEAN_RELATIVE`]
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
                "--verification: it verified another prediction than this calibration's: {} predicted mean {} there, {} here; give the same --seed and --trials as the calibration it verified",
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
