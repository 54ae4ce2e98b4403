//! The directory a calibration writes into: the one table of what a calibration owns there
//! ([`OWNED`]), its preparation (an earlier calibration replaced only with `--force`,
//! another command's run never) and the all-or-nothing delivery of its outputs (a failed or
//! interrupted calibration removes what it wrote).

use std::path::{Path, PathBuf};

use super::CalibrateError;
use crate::operations::Progress;
use crate::output::error::OutputError;
use crate::output::rundir;

/// The controller's parameter block.
pub const BLOCK: &str = "machine.blk";
/// The parameter block of a flagged calibration written with `--write-flagged`.
pub const FLAGGED_BLOCK: &str = "machine.blk.flagged";
/// The Monte Carlo around the measured machine.
pub const MONTE_CARLO: &str = "montecarlo";
/// `--method both`'s simultaneous calibration, a calibration's directory of its own.
pub const SIMULTANEOUS: &str = "simultaneous";
/// `--method both`'s comparison of the two calibrations.
pub const METHODS: &str = "methods.csv";

/// What an entry of a calibration's directory is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owned {
    /// A file of the calibration, removed one by one (with its partial name) when `--force`
    /// replaces it.
    File,
    /// A directory of the calibration (the Monte Carlo's run, `--method both`'s simultaneous
    /// half), removed as a whole and only when it holds nothing hexcal did not write.
    Directory,
    /// A file of the calibration's directory as a whole (the run state, `--method both`'s
    /// comparison), removed with the run state.
    Record,
}

/// Everything a calibration writes into its directory, once: the name, and what it is.
/// `machine.blk.flagged` replaces `machine.blk` for a flagged calibration (`--write-flagged`);
/// `methods.csv` and `simultaneous/` are `--method both`'s.
pub const OWNED: [(&str, Owned); 11] = [
    ("calibrated.toml", Owned::File),
    ("measured.toml", Owned::File),
    ("calibration.json", Owned::File),
    ("parameters.csv", Owned::File),
    ("residuals.csv", Owned::File),
    (BLOCK, Owned::File),
    (FLAGGED_BLOCK, Owned::File),
    (MONTE_CARLO, Owned::Directory),
    (SIMULTANEOUS, Owned::Directory),
    (METHODS, Owned::Record),
    (rundir::STATE_FILE, Owned::Record),
];

/// The calibration's own files ([`Owned::File`]).
fn files() -> impl Iterator<Item = &'static str> {
    OWNED.iter().filter(|(_, kind)| *kind == Owned::File).map(|(name, _)| *name)
}

/// Whether `name` (in a calibration's directory, its partial name too) is a calibration's.
#[must_use]
pub fn calibration_owns(name: &str) -> bool {
    let name = name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name);
    OWNED.iter().any(|(n, _)| *n == name)
}

/// Prepares the output directory: refuses one holding another calibration unless `force`,
/// which removes the earlier calibration's files (also partial ones), its `montecarlo/` and
/// the simultaneous calibration of an earlier `--method both` (`simultaneous/`). Refused
/// before anything is created or removed, even with `force`: a directory holding another
/// command's run, and a `montecarlo/` holding a file hexcal did not write.
///
/// # Errors
/// [`CalibrateError::NotReplaced`], [`CalibrateError::Output`].
pub fn prepare(dir: &Path, force: bool) -> Result<(), CalibrateError> {
    refuse_foreign(dir, force)?;
    std::fs::create_dir_all(dir).map_err(OutputError::io("creating the directory", dir))?;
    if !earlier(dir).is_empty() && !force {
        return Err(OutputError::DirectoryInUse { path: dir.to_path_buf(), holds: "another calibration".into() }.into());
    }
    if force {
        remove(dir)?;
        let simultaneous = dir.join(SIMULTANEOUS);
        if simultaneous.is_dir() && !earlier(&simultaneous).is_empty() {
            remove(&simultaneous)?;
            rundir::earlier::remove(&rundir::earlier::outputs(&simultaneous)?)?;
            if std::fs::read_dir(&simultaneous).map_err(OutputError::io("listing", &simultaneous))?.next().is_none() {
                std::fs::remove_dir(&simultaneous).map_err(OutputError::io("removing", &simultaneous))?;
            }
        }
    }
    Ok(rundir::prepare(dir, force, None)?)
}

/// Refuses `dir` when it holds another command's run (a `simulate` run's files, which
/// `--force` must not remove), or when its `montecarlo/` holds a file hexcal did not write
/// (the Monte Carlo would mix its files in; `--force` removes only hexcal's own).
///
/// # Errors
/// [`CalibrateError::NotReplaced`], [`CalibrateError::Output`] for a directory that cannot
/// be listed.
pub fn refuse_foreign(dir: &Path, force: bool) -> Result<(), CalibrateError> {
    let names = |d: &Path| -> Result<Vec<String>, OutputError> {
        match std::fs::read_dir(d) {
            Ok(entries) => Ok(entries.filter_map(|e| e.ok()?.file_name().into_string().ok()).collect()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
            Err(e) => Err(OutputError::io("listing the directory", d)(e)),
        }
    };
    let mut other: Vec<String> = names(dir)?.into_iter().filter(|n| rundir::owns(n) && !calibration_owns(n)).collect();
    other.sort();
    if !other.is_empty() {
        return Err(CalibrateError::NotReplaced {
            path: dir.to_path_buf(),
            holds: format!("another command's run ({}), not a calibration", other.join(", ")),
            remedy: "give another directory (--force replaces only an earlier calibration's outputs)",
        });
    }
    // The Monte Carlo directories a calibration replaces: its own and, with --method both or
    // over such a run, the simultaneous half's.
    for mc in [dir.join(MONTE_CARLO), dir.join(SIMULTANEOUS).join(MONTE_CARLO)] {
        let mut foreign: Vec<String> = names(&mc)?.into_iter().filter(|n| !rundir::owns(n)).collect();
        foreign.sort();
        if let Some(first) = foreign.first() {
            let remedy = if force {
                "--force removes only the files hexcal writes: remove it yourself, or give another directory"
            } else {
                "give another directory, or remove it (--force would not: it removes only the files hexcal writes)"
            };
            return Err(CalibrateError::NotReplaced {
                path: mc.clone(),
                holds: format!("{}, a file hexcal did not write{}", mc.join(first).display(), more(foreign.len())),
                remedy,
            });
        }
    }
    Ok(())
}

/// ` and N more` for a count above one.
fn more(n: usize) -> String {
    if n > 1 { format!(" (and {} more)", n - 1) } else { String::new() }
}

/// The calibration's files in `dir`, partial ones included.
fn earlier(dir: &Path) -> Vec<PathBuf> {
    files().flat_map(|n| [dir.join(n), rundir::partial(&dir.join(n))]).filter(|p| p.exists()).collect()
}

/// Removes the calibration in `dir`: its files ([`Owned::File`]) and its `montecarlo/` (refused, before
/// anything is removed, when that is not a hexcal run's).
fn remove(dir: &Path) -> Result<(), OutputError> {
    let mc = dir.join(MONTE_CARLO);
    if mc.is_dir() && rundir::record(&mc).is_none() {
        return Err(OutputError::DirectoryInUse {
            path: mc,
            holds: "files that are not a hexcal run's (remove them; --force replaces only hexcal's own)".into(),
        });
    }
    for p in &earlier(dir) {
        std::fs::remove_file(p).map_err(OutputError::io("removing the earlier calibration's", p))?;
    }
    if mc.is_dir() {
        std::fs::remove_dir_all(&mc).map_err(OutputError::io("removing the earlier calibration's", &mc))?;
    }
    Ok(())
}

/// Removes what a calibration wrote into `dir` (its files, `montecarlo/`, the run state,
/// `--method both`'s comparison and `simultaneous/`), and `dir` itself once nothing else is
/// in it.
///
/// # Errors
/// [`OutputError`] naming what could not be removed.
pub fn discard(dir: &Path) -> Result<(), OutputError> {
    if !dir.is_dir() {
        return Ok(());
    }
    discard(&dir.join(SIMULTANEOUS))?;
    remove(dir)?;
    rundir::earlier::remove(&rundir::earlier::outputs(dir)?)?;
    if std::fs::read_dir(dir).map_err(OutputError::io("listing", dir))?.next().is_none() {
        std::fs::remove_dir(dir).map_err(OutputError::io("removing", dir))?;
    }
    Ok(())
}

/// `written` as it is, except that a failure other than a flagged calibration (which
/// `--write-flagged` wrote on purpose) removes what the run wrote into `dir` ([`discard`]):
/// a failed calibration leaves no directory that looks complete or blocks the next run.
///
/// # Errors
/// The error of `written`.
pub fn discard_on_failure<T>(
    dir: &Path,
    written: Result<T, CalibrateError>,
    progress: &dyn Progress,
) -> Result<T, CalibrateError> {
    match written {
        Err(e) if !matches!(e, CalibrateError::Flagged { .. }) => {
            match discard(dir) {
                Ok(()) => {
                    progress.warn(&format!("the calibration failed: what it wrote into {} was removed", dir.display()))
                }
                Err(d) => progress.warn(&format!("the calibration failed, and removing what it wrote failed too: {d}")),
            }
            Err(e)
        }
        other => other,
    }
}

/// Has a closed stdout (`hexcal calibrate … | head -1`, exit status 141) remove what the
/// calibration wrote into `dir` unless it is complete: an interrupted calibration leaves no
/// directory that blocks the next run.
pub fn discard_on_closed_stdout(dir: &Path) {
    let dir = dir.to_path_buf();
    crate::before_closed_stdout_exit(Box::new(move || {
        if rundir::state(&dir) != Some(rundir::RunState::Complete) && discard(&dir).is_ok() {
            eprintln!(
                "hexcal: stdout closed: the calibration stopped, and what it wrote into {} was removed",
                dir.display()
            );
        }
    }));
}
