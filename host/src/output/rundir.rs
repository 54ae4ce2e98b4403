//! An output directory a run owns.
//!
//! - A new run refuses a directory that holds another run's outputs (or a run-state file),
//!   unless forced; forced, it first removes those outputs — the files hexcal writes, by
//!   name, nothing else.
//! - `run-state.json` says what the directory holds: `running` from the start, `complete`
//!   once every file is in place. A directory whose state is not `complete` holds an
//!   interrupted or failed run.
//! - Every file is written under a temporary name (`NAME.partial`), flushed to disk, and
//!   renamed to its name only when complete: an interrupted run, or a full disk, never leaves
//!   a file that looks complete. The raw trial streams stay `.partial` until the run's last
//!   chunk, keeping every chunk already written.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::output::error::OutputError;

pub mod earlier;

/// The run-state file's name.
pub const STATE_FILE: &str = "run-state.json";

/// The suffix of a file being written.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// Every file a run writes into its directory (besides [`STATE_FILE`]).
pub const OUTPUT_FILES: [&str; 16] = [
    "machine.toml",
    "trials.bin",
    "residuals.bin",
    "acceptance.bin",
    "summary.json",
    "parameters.csv",
    "acceptance.csv",
    "correlation.csv",
    "failures.json",
    "ballbar_XY.svg",
    "ballbar_YZ.svg",
    "ballbar_ZX.svg",
    "ballbar_circle.svg",
    "histogram_circular_deviation.svg",
    "histogram_parameters.svg",
    "contributions.svg",
];

/// Whether `name` is a file (or directory) a run writes into its directory, or its partial
/// form: [`OUTPUT_FILES`], [`STATE_FILE`], the workspace map's `map.csv` and `map_*.svg`, the
/// comparison of `--method both` (`methods.csv`, `methods.svg`, `simultaneous/`), that of
/// `--error-model both` (`error_models.csv`, `physical/`) and the scratch columns.
#[must_use]
pub fn owns(name: &str) -> bool {
    let name = name.strip_suffix(PARTIAL_SUFFIX).unwrap_or(name);
    OUTPUT_FILES.contains(&name)
        || [
            STATE_FILE,
            "map.csv",
            "methods.csv",
            "methods.svg",
            "simultaneous",
            "error_models.csv",
            "physical",
            "columns",
        ]
        .contains(&name)
        || (name.starts_with("map_") && name.ends_with(".svg"))
}

/// What an output directory holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunState {
    /// A run is writing it, or was interrupted or failed while it did.
    Running,
    /// Every output of the run is in place.
    Complete,
}

/// The options a run was started with, so that `--resume` continues it exactly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Trials of the whole run.
    pub trials: u64,
    /// Master seed.
    pub seed: u64,
    /// Shard k of n, if a shard.
    pub shard: Option<(u64, u64)>,
    /// Whether the contribution runs are made.
    pub contributions: bool,
    /// Whether the acceptance tests run.
    pub acceptance: bool,
    /// Whether the linearised propagation runs.
    pub linear: bool,
    /// Whether the trials calibrate by simultaneous identification (absent in run states
    /// written before the option: sequential).
    #[serde(default)]
    pub simultaneous: bool,
    /// The systematic effects' strut drift, mm/s (absent before the option: none).
    #[serde(default)]
    pub drift_mm_per_s: f64,
    /// The systematic effects' station scale errors (absent before the option: none).
    #[serde(default)]
    pub station_scale: [f64; hexcal_core::calibration::MAX_STATIONS],
    /// The part the run plays in two runs on the same trials, compared (absent for a run on
    /// its own): its directory is `complete` only once the second run and the comparison are
    /// written, and `resume` of the first run's directory finishes both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comparison: Option<crate::propagation::run::Comparison>,
    /// Significant digits of u behind the numerical tolerances (absent before the option:
    /// the default).
    #[serde(default = "default_digits")]
    pub digits: u32,
}

fn default_digits() -> u32 {
    crate::propagation::validation::DEFAULT_DIGITS
}

impl RunRecord {
    /// The options of `opts` a run records in its directory's run state, for `resume`.
    #[must_use]
    pub fn of(opts: &crate::propagation::run::Options) -> Self {
        Self {
            trials: opts.trials,
            seed: opts.seed,
            shard: opts.shard,
            contributions: opts.contributions,
            acceptance: opts.acceptance,
            linear: opts.linear,
            simultaneous: opts.simultaneous,
            drift_mm_per_s: opts.effects.drift_mm_per_s,
            station_scale: opts.effects.station_scale,
            comparison: opts.comparison,
            digits: opts.digits,
        }
    }

    /// The options (as given on the command line) in which `other` differs from this run,
    /// the shard index aside: the options that change the trials or what is made of them.
    #[must_use]
    pub fn differences(&self, other: &Self) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut differ = |same: bool, option| {
            if !same {
                out.push(option);
            }
        };
        differ(self.trials == other.trials, "--trials");
        differ(self.seed == other.seed, "--seed");
        differ(self.shard.map(|s| s.1) == other.shard.map(|s| s.1), "--shard (the shard count)");
        differ(self.contributions == other.contributions, "--no-contributions");
        differ(self.acceptance == other.acceptance, "--no-acceptance");
        differ(self.linear == other.linear && self.simultaneous == other.simultaneous, "--method");
        differ(self.drift_mm_per_s.to_bits() == other.drift_mm_per_s.to_bits(), "--drift-um-per-h");
        let scale = |r: &Self| r.station_scale.map(f64::to_bits);
        differ(scale(self) == scale(other), "--station-bias-ppm");
        differ(self.comparison == other.comparison, "--method both or --error-model both");
        differ(self.digits == other.digits, "--digits");
        out
    }
}

/// The run-state file's content.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateRecord {
    /// What the directory holds.
    pub state: RunState,
    /// The program that wrote it, `hexcal <version>`.
    pub program: String,
    /// The run's options (absent for a merge).
    #[serde(default)]
    pub run: Option<RunRecord>,
    /// CRC-32 of the run's `machine.toml` as it was written (absent before it was written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine_crc32: Option<u32>,
    /// CRC-32 of `run` as JSON, so that an edit of the recorded options is seen.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_crc32: Option<u32>,
}

/// CRC-32 of `run`'s JSON (what [`StateRecord::run_crc32`] holds).
#[must_use]
pub fn run_checksum(run: &RunRecord) -> u32 {
    crc32().checksum(serde_json::to_string(run).unwrap_or_default().as_bytes())
}

/// Why a run directory's recorded inputs cannot be trusted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// `run-state.json` is missing or unreadable.
    #[error("{}: missing or not a hexcal run state", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
    },
    /// A recorded file or the recorded options changed after the run started.
    #[error("{}: {what} changed after the run started (its checksum is not the one {} records)", path.display(), STATE_FILE)]
    Edited {
        /// The file.
        path: PathBuf,
        /// What changed.
        what: &'static str,
    },
}

/// The run state of `dir`, verified: the recorded options against their checksum, and
/// `machine.toml` against the checksum recorded when it was written.
///
/// # Errors
/// [`RecordError`] naming the file.
pub fn verified_record(dir: &Path) -> Result<StateRecord, RecordError> {
    let path = dir.join(STATE_FILE);
    let record = record(dir).ok_or_else(|| RecordError::Unreadable { path: path.clone() })?;
    if let Some(run) = &record.run
        && record.run_crc32 != Some(run_checksum(run))
    {
        return Err(RecordError::Edited { path, what: "the recorded options" });
    }
    if let Some(crc) = record.machine_crc32 {
        let machine = dir.join("machine.toml");
        let bytes = std::fs::read(&machine).unwrap_or_default();
        if crc32().checksum(&bytes) != crc {
            return Err(RecordError::Edited { path: machine, what: "the machine file" });
        }
    }
    Ok(record)
}

/// Records the checksum of `dir/machine.toml` as written (after `prepare`).
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn record_machine(dir: &Path) -> Result<(), OutputError> {
    let machine = dir.join("machine.toml");
    let bytes = std::fs::read(&machine).map_err(OutputError::io("reading", &machine))?;
    let mut r =
        record(dir).ok_or_else(|| OutputError::Format { path: dir.join(STATE_FILE), reason: "no run state" })?;
    r.machine_crc32 = Some(crc32().checksum(&bytes));
    write_record(dir, &r)
}

/// `path` with [`PARTIAL_SUFFIX`] appended: where a file is written until it is complete.
#[must_use]
pub fn partial(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(PARTIAL_SUFFIX);
    PathBuf::from(name)
}

/// Renames the complete `partial(path)` to `path`.
///
/// # Errors
/// [`OutputError::Io`] naming the file.
pub fn commit(path: &Path) -> Result<(), OutputError> {
    std::fs::rename(partial(path), path).map_err(OutputError::io("renaming into place", path))
}

/// Writes `bytes` to `path` by way of its partial name: written, flushed to disk, renamed.
///
/// # Errors
/// [`OutputError::Io`] naming the file; the partial file is left, never the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let temp = partial(path);
    let mut file = std::fs::File::create(&temp).map_err(OutputError::io("creating", &temp))?;
    file.write_all(bytes).map_err(OutputError::io("writing", &temp))?;
    file.sync_all().map_err(OutputError::io("flushing", &temp))?;
    commit(path)
}

/// Prepares `dir` for a new run: creates it, refuses it when another run's outputs or state
/// (anything [`owns`] names) are in it, unless `force`, which removes them first (by name,
/// [`earlier::remove`]: a user's own files stay), and marks it `running`.
///
/// # Errors
/// [`OutputError::DirectoryInUse`] naming the directory and what it holds, or
/// [`OutputError::Io`].
pub fn prepare(dir: &Path, force: bool, run: Option<RunRecord>) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(OutputError::io("creating the directory", dir))?;
    let ours = earlier::outputs(dir)?;
    if !ours.is_empty() {
        if !force {
            return Err(OutputError::DirectoryInUse { path: dir.to_path_buf(), holds: describe(dir) });
        }
        earlier::remove(&ours)?;
    }
    let run_crc32 = run.as_ref().map(run_checksum);
    write_record(
        dir,
        &StateRecord { state: RunState::Running, program: program(), run, machine_crc32: None, run_crc32 },
    )
}

fn program() -> String {
    format!("hexcal {}", env!("CARGO_PKG_VERSION"))
}

/// Writes the run state of `dir`, keeping the run's recorded options.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn set_state(dir: &Path, state: RunState) -> Result<(), OutputError> {
    let kept = record(dir);
    let run = kept.as_ref().and_then(|r| r.run);
    let (machine_crc32, run_crc32) = kept.map_or((None, None), |r| (r.machine_crc32, r.run_crc32));
    write_record(dir, &StateRecord { state, program: program(), run, machine_crc32, run_crc32 })
}

/// The run-state record of `dir`, if it has a readable one.
#[must_use]
pub fn record(dir: &Path) -> Option<StateRecord> {
    let text = std::fs::read_to_string(dir.join(STATE_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

fn write_record(dir: &Path, record: &StateRecord) -> Result<(), OutputError> {
    let path = dir.join(STATE_FILE);
    let text = serde_json::to_string_pretty(&record).map_err(|source| OutputError::Json {
        action: "writing",
        path: path.clone(),
        source,
    })?;
    write_atomic(&path, (text + "\n").as_bytes())
}

/// What `dir` holds, for messages: its recorded state, or "another run's outputs".
fn describe(dir: &Path) -> String {
    match state(dir) {
        Some(RunState::Complete) => "a complete run".into(),
        Some(RunState::Running) => "an interrupted or running run".into(),
        None => "another run's outputs".into(),
    }
}

/// The state `dir` records, if any.
#[must_use]
pub fn state(dir: &Path) -> Option<RunState> {
    record(dir).map(|r| r.state)
}

/// The raw files' checksum: CRC-32/ISO-HDLC (zlib's `crc32`, Python's `zlib.crc32`), computed
/// 16 bytes a step (the `crc` crate's slice-by-16 table, 16 KiB; the same checksum as its
/// byte-at-a-time table in about a quarter of the instructions).
pub type Crc32 = crc::Crc<u32, crc::Table<16>>;

/// A running [`Crc32`] over a stream's bytes.
pub type Crc32Digest = crc::Digest<'static, u32, crc::Table<16>>;

static CRC32: Crc32 = Crc32::new(&crc::CRC_32_ISO_HDLC);

/// The raw files' checksum algorithm.
#[must_use]
pub fn crc32() -> &'static Crc32 {
    &CRC32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_used_directory_is_refused_unless_forced() {
        let dir = std::env::temp_dir().join(format!("hexcal-rundir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        prepare(&dir, false, None).unwrap();
        assert_eq!(state(&dir), Some(RunState::Running));
        write_atomic(&dir.join("summary.json"), b"{}\n").unwrap();
        assert!(!partial(&dir.join("summary.json")).exists());
        set_state(&dir, RunState::Complete).unwrap();
        let err = prepare(&dir, false, None).unwrap_err().to_string();
        assert!(err.contains("holds a complete run") && err.contains("--force"), "{err}");
        // A user's own file is never touched; hexcal's outputs are removed when forced.
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        prepare(&dir, true, None).unwrap();
        assert!(!dir.join("summary.json").exists());
        assert!(dir.join("notes.txt").exists());
        assert_eq!(state(&dir), Some(RunState::Running));
    }
}
