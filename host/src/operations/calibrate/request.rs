//! What a calibration is asked to do ([`CalibrateRequest`]) and the checks of the request
//! made before anything is read or written: trial counts, options that do nothing together,
//! a report in a directory that does not exist, and an output directory a calibration may not
//! replace.

use std::path::PathBuf;

use super::CalibrateError;
use crate::operations::limits;
use crate::output::html::deliver::ReportTargets;
use crate::program::Method;
use crate::program::intake::Units;
use crate::propagation::limits::{TrialUse, check_trials};

/// A calibration of a measurement: what to read, how to judge it, the Monte Carlo around
/// the measured machine, and where its outputs and report go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CalibrateRequest {
    /// The measurements: a tracker CSV or a hexcal dataset.
    pub measurements: PathBuf,
    /// The machine file the measurement program came from; the built-in default machine
    /// when `None` (recorded in calibration.json).
    pub machine: Option<PathBuf>,
    /// The output directory.
    pub out: PathBuf,
    /// Replace an earlier calibration's outputs in `out`.
    pub force: bool,
    /// Units of a CSV without a `# units:` line.
    pub units: Option<Units>,
    /// The lab's point names renamed to hexcal's by this CSV.
    pub map: Option<PathBuf>,
    /// Points left out.
    pub exclude: Vec<String>,
    /// Monte Carlo trials around the measured machine.
    pub trials: u64,
    /// Trials of the simulation that predicts the residuals.
    pub judge_trials: u64,
    /// Master seed of both simulations.
    pub seed: u64,
    /// Worker threads (all cores when `None`).
    pub threads: Option<usize>,
    /// Skip the Monte Carlo around the measured machine.
    pub no_monte_carlo: bool,
    /// Skip the simulated acceptance tests in the Monte Carlo.
    pub no_acceptance: bool,
    /// Calibrate (and write the outputs of) a measurement that failed a physical check.
    pub write_flagged: bool,
    /// The calibration method.
    pub method: Method,
    /// Where the report goes (none when neither file is given).
    pub report: ReportTargets,
    /// The calibration certificate's fields (a TOML file): the report then opens with the
    /// certificate page.
    pub certificate: Option<PathBuf>,
    /// The verification of this calibration's prediction (a `hexcal verify` verification.json)
    /// whose conformity statements the certificate page carries.
    pub verification: Option<PathBuf>,
    /// The command line recorded in calibration.json and the report.
    pub command: String,
}

/// Fewest trials of the Monte Carlo around the measured machine: its intervals decide which
/// corrections are significant, and with fewer than this they are noise (simulate accepts 2,
/// a run whose figures are only explored, not marked on a calibration).
pub const MIN_CALIBRATE_TRIALS: u64 = 100;

/// Refuses a `--trials` count the Monte Carlo around the measured machine cannot use, with
/// calibrate's own advice (it has no `--shard`).
fn check_monte_carlo_trials(trials: u64) -> Result<(), CalibrateError> {
    use crate::propagation::limits::MAX_TRIALS;
    if trials > MAX_TRIALS {
        return Err(CalibrateError::Usage(format!(
            "--trials {trials} is more than the {MAX_TRIALS} one run holds: give at most {MAX_TRIALS}, or run the Monte Carlo around the measured machine (measured.toml in --out, written with --no-monte-carlo) with `hexcal simulate --machine DIR/measured.toml --shard k/n` and `hexcal merge`"
        )));
    }
    // Calibrate's own minimum first: the general bound (2 trials) would name a count that is
    // then refused.
    if trials < MIN_CALIBRATE_TRIALS {
        return Err(CalibrateError::Usage(format!(
            "--trials {trials} is too few for the calibration's uncertainties: at least {MIN_CALIBRATE_TRIALS} (the 95 % intervals decide which corrections are significant; 2,000 make their ends meaningful, GUM S1 §7.2.2)"
        )));
    }
    check_trials("--trials", trials, TrialUse::OnDisk).map_err(|e| CalibrateError::Usage(e.to_string()))?;
    Ok(())
}

impl CalibrateRequest {
    /// Refuses trial counts the runs cannot use, options that do nothing together, a report
    /// in a directory that does not exist and an output directory a calibration may not
    /// replace, and starts the worker threads the request asks for.
    ///
    /// # Errors
    /// [`CalibrateError::Usage`], [`CalibrateError::NotReplaced`],
    /// [`CalibrateError::MonteCarlo`] for threads that cannot start.
    pub fn prepare(&self) -> Result<(), CalibrateError> {
        check_trials("--judge-trials", self.judge_trials, TrialUse::Judge)
            .map_err(|e| CalibrateError::Usage(e.to_string()))?;
        if !self.no_monte_carlo {
            check_monte_carlo_trials(self.trials)?;
        }
        if self.no_monte_carlo && self.no_acceptance {
            return Err(CalibrateError::Usage("--no-acceptance does nothing with --no-monte-carlo".into()));
        }
        if let Some(t) = self.threads {
            limits::start_threads(Some(t)).map_err(|e| CalibrateError::MonteCarlo(Box::new(e.into())))?;
        }
        self.check_report_dirs()?;
        // Before the judgement's trials; checked again when the outputs are written.
        super::outputs::refuse_foreign(&self.out, self.force)?;
        self.check_combinations()
    }

    /// Refuses options that do nothing together or that the method cannot honour.
    fn check_combinations(&self) -> Result<(), CalibrateError> {
        if self.certificate.is_some() && !self.report.wanted() {
            return Err(CalibrateError::Usage(
                "--certificate is a page of the report: give --report FILE.html or --pdf FILE.pdf".into(),
            ));
        }
        if self.verification.is_some() && self.no_monte_carlo {
            return Err(CalibrateError::Usage(
                "--verification states conformity on this calibration's prediction: --no-monte-carlo makes none".into(),
            ));
        }
        if self.verification.is_some() && self.no_acceptance {
            return Err(CalibrateError::Usage(
                "--verification states conformity on this calibration's predicted acceptance figures: --no-acceptance predicts none".into(),
            ));
        }
        if self.method != Method::Sequential && self.write_flagged {
            return Err(CalibrateError::Usage(
                "--write-flagged writes a flagged sequential calibration: with --method simultaneous or both a flagged measurement writes nothing".into(),
            ));
        }
        if self.method != Method::Sequential && self.certificate.is_some() {
            return Err(CalibrateError::Usage(
                "--certificate is a page of the sequential calibration's report: give it with --method sequential"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Refuses a `--report` or `--pdf` whose directory does not exist (calibrate creates
    /// `out`, nothing inside it), before the first trial.
    fn check_report_dirs(&self) -> Result<(), CalibrateError> {
        use std::path::{Component, Path};
        let plain = |p: &Path| p.components().filter(|c| *c != Component::CurDir).collect::<PathBuf>();
        for (option, path) in [("--report", self.report.report.as_deref()), ("--pdf", self.report.pdf.as_deref())] {
            let Some(path) = path else { continue };
            let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) else { continue };
            if !parent.is_dir() && plain(parent) != plain(&self.out) {
                return Err(CalibrateError::Usage(format!(
                    "{option} {}: its directory {} does not exist (calibrate creates --out, nothing inside it): create it first, or give another path",
                    path.display(),
                    parent.display()
                )));
            }
        }
        Ok(())
    }

    /// The machine file as calibration.json records it.
    #[must_use]
    pub fn machine_label(&self) -> String {
        self.machine.as_ref().map_or("built-in default".into(), |p| p.display().to_string())
    }
}
