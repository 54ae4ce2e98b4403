//! The directory a calibration writes into.

use std::path::{Path, PathBuf};

use crate::output::error::OutputError;
use crate::output::rundir;

/// Prepares the output directory: refuses one holding another calibration unless `force`,
/// which removes the earlier calibration's files (also partial ones) and its `montecarlo/`.
pub(super) fn prepare(dir: &Path, force: bool) -> Result<(), OutputError> {
    const OURS: [&str; 7] = [
        "calibrated.toml",
        "measured.toml",
        "calibration.json",
        "parameters.csv",
        "residuals.csv",
        "machine.blk",
        "machine.blk.flagged",
    ];
    std::fs::create_dir_all(dir).map_err(OutputError::io("creating the directory", dir))?;
    let used: Vec<PathBuf> =
        OURS.iter().flat_map(|n| [dir.join(n), rundir::partial(&dir.join(n))]).filter(|p| p.exists()).collect();
    if !used.is_empty() && !force {
        return Err(OutputError::DirectoryInUse { path: dir.to_path_buf(), holds: "another calibration".into() });
    }
    for p in &used {
        std::fs::remove_file(p).map_err(OutputError::io("removing the earlier calibration's", p))?;
    }
    rundir::prepare(dir, force, None)?;
    let mc = dir.join("montecarlo");
    if force && mc.is_dir() {
        if rundir::record(&mc).is_none() {
            return Err(OutputError::DirectoryInUse {
                path: mc,
                holds: "files that are not a hexcal run's (remove them; --force replaces only hexcal's own)".into(),
            });
        }
        std::fs::remove_dir_all(&mc).map_err(OutputError::io("removing the earlier calibration's", &mc))?;
    }
    Ok(())
}
