//! The paper's section 6: acceptance tests measured on the calibrated machine held against
//! the prediction, and conformity with specification limits (docs/VERIFY.md).
//!
//! - [`formats`] reads the measured test files (ball-bar traces, ISO 230-2 runs, ISO 9283
//!   poses) into the acceptance code's readings and computes their figures with the
//!   simulation's own functions;
//! - [`compare`] holds each figure against the predicted distribution (a `calibrate` or
//!   `simulate` run's trials), and [`diagnosis`] says what a pattern of disagreements points
//!   at;
//! - [`conformity`] decides against specification limits (ISO 14253-1), with the expanded
//!   uncertainties [`stated`] in the files or by `--uncertainty`; [`plausible`] refuses a
//!   limit or U out of scale (a value in the wrong unit);
//! - [`generate`] simulates measured test files from a machine file and a seed.

pub mod compare;
pub mod conformity;
pub mod diagnosis;
mod error;
mod file;
pub mod formats;
pub mod generate;
pub mod gross;
pub mod intake;
pub mod plausible;
mod poses;
mod scale;
pub mod stated;
mod units;

use serde::{Deserialize, Serialize};

pub use error::VerifyError;
pub use formats::{MeasuredFigure, MeasuredTest, read_measured};
pub use stated::Statement;

use crate::config::MachineConfig;
use crate::planning::target::Limit;
use crate::propagation::summary::RunSummary;

/// A prediction: a finished `simulate` run (or a `calibrate` run's `montecarlo/`).
#[derive(Clone, Debug)]
pub struct Prediction {
    /// Its directory, as given.
    pub dir: String,
    /// The machine file it ran (`machine.toml`).
    pub config: MachineConfig,
    /// Its summary (`summary.json`).
    pub summary: RunSummary,
    /// Every trial's calibrated acceptance figures (`acceptance.bin`), NaN where a trial
    /// failed or a test did not run.
    pub rows: Vec<Vec<f64>>,
    /// What identifies it on disk: its canonical path and the digests of its files.
    pub identity: Identity,
}

/// What identifies a prediction on disk, as verification.json records it: a calibration
/// given this verification checks that its prediction is the verified one by these.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Identity {
    /// The canonical absolute path of its directory (as given when it cannot be resolved).
    pub path: String,
    /// SHA-256 of its `summary.json`, lower-case hexadecimal.
    pub summary_sha256: String,
    /// SHA-256 of its `machine.toml` (the machine it ran: a calibration's measured machine).
    pub machine_sha256: String,
}

/// SHA-256 of `bytes`, lower-case hexadecimal.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest as _;
    sha2::Sha256::digest(bytes).iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = std::fmt::Write::write_fmt(&mut s, format_args!("{b:02x}"));
        s
    })
}

impl Identity {
    /// The identity of the prediction in `dir`, by its `summary.json` and `machine.toml`.
    ///
    /// # Errors
    /// [`VerifyError::Prediction`] for a file that cannot be read.
    pub fn of(dir: &std::path::Path) -> Result<Identity, VerifyError> {
        let digest = |name: &str| {
            std::fs::read(dir.join(name))
                .map(|b| sha256_hex(&b))
                .map_err(|e| VerifyError::Prediction { dir: dir.to_path_buf(), reason: format!("{name}: {e}") })
        };
        let path = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        Ok(Identity {
            path: path.display().to_string(),
            summary_sha256: digest("summary.json")?,
            machine_sha256: digest("machine.toml")?,
        })
    }
}

/// What `hexcal verify` finds (`verification.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// [`VERIFICATION_SCHEMA`], `hexcal-verification/2`.
    pub schema: String,
    /// The prediction's directory, its canonical absolute path.
    pub prediction: String,
    /// The prediction's machine.
    pub machine: String,
    /// The prediction's trials.
    pub trials: usize,
    /// The prediction's master seed (absent from version 1, read as 0: an earlier
    /// verification's `written` stays readable for a forced run).
    #[serde(default)]
    pub seed: u64,
    /// SHA-256 of the prediction's `summary.json` when it was verified, lower-case hex.
    #[serde(default)]
    pub summary_sha256: String,
    /// SHA-256 of the prediction's `machine.toml` (a calibration's measured machine) when
    /// it was verified, lower-case hex.
    #[serde(default)]
    pub machine_sha256: String,
    /// How the normalised score is defined.
    pub score: String,
    /// How a verdict is reached.
    pub verdict_rule: String,
    /// The measured tests and their figures.
    pub tests: Vec<MeasuredTest>,
    /// Every measured figure against the prediction.
    pub figures: Vec<compare::FigureCheck>,
    /// All of them together.
    pub overall: diagnosis::Overall,
    /// The decision rule of the conformity statements.
    pub decision_rule: String,
    /// Each specification limit, measured and predicted.
    pub conformity: Vec<conformity::SpecResult>,
    /// What limits the reading of the results: a prediction with fewer trials than its 95 %
    /// intervals need ([`trial_warning`]), a limit or U out of scale taken as given, a limit
    /// not above its own U ([`plausible`]).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The names of the files the run wrote into its `--out` directory (verification.json,
    /// verification.csv, and the report and PDF when written there); a later run forced into
    /// the same directory removes those it does not write again. Empty without `--out`.
    #[serde(default)]
    pub written: Vec<String>,
}

/// The warning of a prediction with fewer than `propagation::limits::MIN_INTERVAL_TRIALS`
/// trials (GUM S1 §7.2.2), stated in every output; `None` with enough of them.
#[must_use]
pub fn trial_warning(trials: usize) -> Option<String> {
    let min = crate::propagation::limits::MIN_INTERVAL_TRIALS;
    ((trials as u64) < min).then(|| {
        format!(
            "the prediction has {trials} trials: its 95 % intervals need at least {min} (GUM S1 §7.2.2); the verdicts and probabilities are indicative only"
        )
    })
}

/// The schema of a verification.json (what `calibrate --verification` reads). Version 2
/// records the prediction's canonical path, seed and file digests; version 1 did not.
pub const VERIFICATION_SCHEMA: &str = "hexcal-verification/2";

/// The normalised score's definition, as the outputs state it.
pub const SCORE: &str = "z = (x − mean) / u, x the measured figure, mean and u the predicted distribution's mean and standard deviation over the calibrated trials";
/// The verdict rule, as the outputs state it.
pub const VERDICT_RULE: &str = "consistent with the budget when the measured figure lies inside the predicted probabilistically symmetric 95 % coverage interval (GUM S1 §7.7); outside it, better than predicted when its magnitude is below the end it passed, worse when above; over all figures, the measurement disagrees with the prediction when more figures lie outside than in 95 % of the prediction's own trials";

/// Applies `--uncertainty FIGURE=VALUE UNIT` statements to the measured figures (they take
/// the place of a file's `# expanded_uncertainty:`); a statement on a figure not measured
/// but limited by a `--spec` is the U of the test to be run, which the conformity's
/// prediction uses.
///
/// # Errors
/// [`VerifyError::Usage`] for a statement naming a figure that was neither measured nor
/// limited.
pub fn state_uncertainties(
    tests: &mut [MeasuredTest],
    statements: &[Statement],
    limits: &[Limit],
) -> Result<(), VerifyError> {
    for s in statements {
        let Some(f) = tests.iter_mut().flat_map(|t| &mut t.figures).find(|f| f.name == s.figure) else {
            if limits.iter().any(|l| l.figure == s.figure) {
                continue;
            }
            return Err(VerifyError::Usage(format!(
                "--uncertainty `{}`: {} is not among the measured figures, nor limited by a --spec",
                s.text, s.figure
            )));
        };
        f.expanded_uncertainty = Some(s.u);
        f.uncertainty_from = Some(format!("--uncertainty {}", s.text));
    }
    Ok(())
}

/// A figure's value as the messages show it: in µm or µrad, to 10⁻⁶ of them.
fn shown(figure: &str, value: f64) -> String {
    let q = crate::acceptance::figure_quantity(figure);
    format!("{} {}", (value * q.display_scale() * 1e6).round() / 1e6, q.display_symbol())
}

/// Refuses two `--spec` limits, or two `--uncertainty` statements, on the same figure: the
/// last would otherwise win, or two verdicts contradict each other.
///
/// # Errors
/// [`VerifyError::Usage`] naming the option, the figure and both values.
pub fn refuse_repeated(limits: &[Limit], statements: &[Statement]) -> Result<(), VerifyError> {
    for (i, l) in limits.iter().enumerate() {
        if let Some(first) = limits[..i].iter().find(|f| f.figure == l.figure) {
            return Err(VerifyError::Usage(format!(
                "--spec `{}` and --spec `{}`: two limits on {} ({} and {}); give one",
                first.text,
                l.text,
                l.figure,
                shown(&l.figure, first.limit),
                shown(&l.figure, l.limit)
            )));
        }
    }
    for (i, s) in statements.iter().enumerate() {
        if let Some(first) = statements[..i].iter().find(|f| f.figure == s.figure) {
            return Err(VerifyError::Usage(format!(
                "--uncertainty `{}` and --uncertainty `{}`: two expanded uncertainties of {} ({} and {}); give one",
                first.text,
                s.text,
                s.figure,
                shown(&s.figure, first.u),
                shown(&s.figure, s.u)
            )));
        }
    }
    Ok(())
}

/// The measured `tests` against `prediction`, and every limit.
///
/// # Errors
/// [`VerifyError::Line`] for a pose file whose orientations fit the prediction only in another
/// angle unit than it states, [`VerifyError::Test`] for a figure out of scale
/// ([`gross::check`]), [`VerifyError::Usage`] or [`VerifyError::Line`] for a stated U or a
/// limit refused as a unit slip ([`plausible::check_uncertainties`],
/// [`plausible::check_limits`]), [`VerifyError::Prediction`] for a measured figure the
/// prediction does not have,
/// [`VerifyError::Usage`] for a limit on a figure it does not have or on a measured figure
/// without a stated uncertainty.
pub fn verify(
    prediction: &Prediction,
    tests: Vec<MeasuredTest>,
    limits: &[Limit],
    statements: &[Statement],
) -> Result<Verification, VerifyError> {
    scale::check_angle_units(prediction, &tests)?;
    gross::check(prediction, &tests)?;
    let mut notes = plausible::check_uncertainties(prediction, &tests, statements)?;
    notes.extend(plausible::check_limits(prediction, limits, &tests, statements)?);
    let s = &prediction.summary;
    let names = s.acceptance.as_ref().map(|a| a.names.clone()).unwrap_or_default();
    let at_prediction = |reason| VerifyError::Prediction { dir: prediction.dir.clone().into(), reason };
    let figures = compare::compare(&tests, s, &prediction.rows).map_err(at_prediction)?;
    let overall = diagnosis::overall(&figures, s, &prediction.rows, &prediction.config.budget);
    let conformity =
        conformity::conformity(limits, &names, &prediction.rows, &tests, statements).map_err(VerifyError::Usage)?;
    Ok(Verification {
        schema: VERIFICATION_SCHEMA.into(),
        prediction: prediction.identity.path.clone(),
        machine: prediction.config.name.clone(),
        trials: s.trials,
        seed: s.seed,
        summary_sha256: prediction.identity.summary_sha256.clone(),
        machine_sha256: prediction.identity.machine_sha256.clone(),
        score: SCORE.into(),
        verdict_rule: VERDICT_RULE.into(),
        tests,
        figures,
        overall,
        decision_rule: conformity::DECISION_RULE.into(),
        conformity,
        warnings: trial_warning(s.trials).into_iter().chain(notes).collect(),
        written: Vec::new(),
    })
}
