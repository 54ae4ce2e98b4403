//! The raw trial format and its JSON helpers. [`RawWriter`] streams a run's per-trial rows
//! (`trials.bin`, `residuals.bin`, `acceptance.bin`) as the run goes, so an interrupted run
//! loses nothing already written, and reopens an interrupted stream after the rows a resume
//! keeps; [`read_raw`], [`read_rows`] and [`read_partial_rows`] read the rows back with the
//! header checked; [`write_json`] and [`read_json`] write (atomically) and read a JSON file,
//! naming the path in every error. Which files a finished run writes is `output::files`;
//! the formats are in `docs/OUTPUT.md`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use hexcal_core::hexapod::PARAMETER_COUNT;

use crate::output::error::OutputError;
use crate::propagation::montecarlo::Outcome;

/// Magic bytes opening a raw trial file.
pub const RAW_MAGIC: &[u8; 8] = b"HEXCALMC";
/// Version of the raw trial format.
pub const RAW_VERSION: u32 = 1;

/// Header of a raw trial file (little-endian, 40 bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawHeader {
    /// Master seed.
    pub seed: u64,
    /// Index of the first trial in the file.
    pub first_index: u64,
    /// Trials in the whole run the file is a shard of.
    pub total_trials: u64,
    /// Values per trial (47).
    pub values: u32,
}

/// Streams trial rows to a raw file: `trials.bin` holds per trial the 47 parameter errors
/// (recovered − true; mm, rad for the axis), `acceptance.bin` the acceptance figures; each
/// little-endian f64, a failed trial a row of NaN.
pub struct RawWriter {
    out: BufWriter<File>,
    values: usize,
    path: PathBuf,
}

impl RawWriter {
    /// Creates the file and writes the header.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn create(path: &Path, header: RawHeader) -> Result<Self, OutputError> {
        let temp = crate::output::rundir::partial(path);
        let file = File::create(&temp).map_err(OutputError::io("creating", &temp))?;
        let mut out = BufWriter::new(file);
        let mut bytes = Vec::with_capacity(40);
        bytes.extend_from_slice(RAW_MAGIC);
        bytes.extend_from_slice(&RAW_VERSION.to_le_bytes());
        bytes.extend_from_slice(&header.values.to_le_bytes());
        bytes.extend_from_slice(&header.seed.to_le_bytes());
        bytes.extend_from_slice(&header.first_index.to_le_bytes());
        bytes.extend_from_slice(&header.total_trials.to_le_bytes());
        out.write_all(&bytes).and_then(|()| out.flush()).map_err(OutputError::io("writing", &temp))?;
        Ok(Self { out, values: header.values as usize, path: path.to_path_buf() })
    }

    /// Reopens the partial stream of `path` written with `header` to append after its first
    /// `keep` rows, cutting anything after them (a row the interrupted run was writing).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file, [`OutputError::Format`] when its header is not
    /// `header`.
    pub fn resume(path: &Path, header: RawHeader, keep: usize) -> Result<Self, OutputError> {
        use std::io::{Seek, SeekFrom};
        let temp = crate::output::rundir::partial(path);
        let length_now = std::fs::metadata(&temp).map_err(OutputError::io("reading", &temp))?.len();
        if length_now < 40 {
            // Killed before its header reached the disk: no row either; start it afresh.
            return if keep == 0 {
                Self::create(path, header)
            } else {
                Err(OutputError::Format { path: temp, reason: "it lost its header but rows are to be kept" })
            };
        }
        let (found, _) = read_partial_rows(&temp, Some(header.values as usize))?;
        if found != header {
            return Err(OutputError::Format { path: temp, reason: "its header is not the interrupted run's" });
        }
        let mut file =
            std::fs::OpenOptions::new().write(true).open(&temp).map_err(OutputError::io("opening", &temp))?;
        let length = 40 + (keep * header.values as usize * 8) as u64;
        file.set_len(length).map_err(OutputError::io("cutting", &temp))?;
        file.seek(SeekFrom::End(0)).map_err(OutputError::io("opening", &temp))?;
        Ok(Self { out: BufWriter::new(file), values: header.values as usize, path: path.to_path_buf() })
    }

    /// Rewrites the header's count of trials in the whole run (offset 32) and returns to the
    /// end of the file.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn set_total(&mut self, total: u64) -> Result<(), OutputError> {
        use std::io::{Seek, SeekFrom};
        let temp = crate::output::rundir::partial(&self.path);
        let mut rewrite = || -> std::io::Result<()> {
            self.out.flush()?;
            let file = self.out.get_mut();
            file.seek(SeekFrom::Start(32))?;
            file.write_all(&total.to_le_bytes())?;
            file.seek(SeekFrom::End(0))?;
            Ok(())
        };
        rewrite().map_err(OutputError::io("writing", &temp))
    }

    /// Flushes the file to disk and renames it from its partial name to its own: the stream
    /// is complete.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn finish(self) -> Result<(), OutputError> {
        let temp = crate::output::rundir::partial(&self.path);
        let file = self.out.into_inner().map_err(|e| OutputError::Io {
            action: "flushing",
            path: temp.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(OutputError::io("flushing", &temp))?;
        crate::output::rundir::commit(&self.path)
    }

    /// Appends trials and flushes them to the file.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn append<E>(&mut self, rows: &[Result<Outcome, E>]) -> Result<(), OutputError> {
        self.append_with(rows, |o| o.params.to_vec())
    }

    /// Appends the fit residuals of `rows` (a file created with `values` = 6).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn append_residuals<E>(&mut self, rows: &[Result<Outcome, E>]) -> Result<(), OutputError> {
        self.append_with(rows, |o| o.residuals.to_vec())
    }

    /// Appends the acceptance figures of `rows` (a file created with `values` = the figure
    /// count).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn append_figures<E>(&mut self, rows: &[Result<Outcome, E>]) -> Result<(), OutputError> {
        self.append_with(rows, |o| o.figures.clone())
    }

    fn append_with<E>(
        &mut self,
        rows: &[Result<Outcome, E>],
        values: impl Fn(&Outcome) -> Vec<f64>,
    ) -> Result<(), OutputError> {
        let mut write = || -> std::io::Result<()> {
            for r in rows {
                let row = r.as_ref().map_or_else(|_| vec![f64::NAN; self.values], &values);
                for v in row.iter().chain(std::iter::repeat(&f64::NAN)).take(self.values) {
                    self.out.write_all(&v.to_le_bytes())?;
                }
            }
            self.out.flush()
        };
        write().map_err(OutputError::io("writing", &crate::output::rundir::partial(&self.path)))
    }
}

/// Reads a raw trial file: its header and rows (a NaN row is a failed trial).
///
/// # Errors
/// [`OutputError::Io`] naming the file, or [`OutputError::Format`] for a wrong magic,
/// version, width or a truncated row.
pub fn read_raw(path: &Path) -> Result<(RawHeader, Vec<[f64; PARAMETER_COUNT]>), OutputError> {
    let (header, rows) = read_rows(path, Some(PARAMETER_COUNT))?;
    let rows = rows
        .into_iter()
        .map(|r| {
            let mut a = [0.0; PARAMETER_COUNT];
            a.copy_from_slice(&r);
            a
        })
        .collect();
    Ok((header, rows))
}

/// Reads a raw file of any width (`expect`: the width it must have, if known).
///
/// # Errors
/// As [`read_raw`].
pub fn read_rows(path: &Path, expect: Option<usize>) -> Result<(RawHeader, Vec<Vec<f64>>), OutputError> {
    parse_rows(path, expect, false)
}

/// As [`read_rows`] for a stream an interrupted run left: a last row cut short is dropped.
///
/// # Errors
/// As [`read_raw`], except for a truncated last row.
pub fn read_partial_rows(path: &Path, expect: Option<usize>) -> Result<(RawHeader, Vec<Vec<f64>>), OutputError> {
    parse_rows(path, expect, true)
}

/// The header at the start of `bytes` (at least its 40 bytes) of the raw file `path`,
/// checked: magic, version, and a width of `expect` values when given (never 0).
///
/// # Errors
/// [`OutputError::Format`] naming the file.
pub fn parse_header(path: &Path, bytes: &[u8], expect: Option<usize>) -> Result<RawHeader, OutputError> {
    let bad = |reason: &'static str| OutputError::Format { path: path.to_path_buf(), reason };
    if bytes.len() < 40 || bytes.get(..8) != Some(&RAW_MAGIC[..]) {
        return Err(bad("not a hexcal trial file"));
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap_or([0; 4]));
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap_or([0; 8]));
    if u32_at(8) != RAW_VERSION {
        return Err(bad("unsupported version"));
    }
    let header = RawHeader { values: u32_at(12), seed: u64_at(16), first_index: u64_at(24), total_trials: u64_at(32) };
    let width = header.values as usize;
    if expect.is_some_and(|w| w != width) || width == 0 {
        return Err(bad("wrong number of values per trial"));
    }
    Ok(header)
}

fn parse_rows(path: &Path, expect: Option<usize>, allow_cut: bool) -> Result<(RawHeader, Vec<Vec<f64>>), OutputError> {
    let bytes = std::fs::read(path).map_err(OutputError::io("reading", path))?;
    let bad = |reason: &'static str| OutputError::Format { path: path.to_path_buf(), reason };
    let header = parse_header(path, &bytes, expect)?;
    let width = header.values as usize;
    let body = &bytes[40..];
    let row = 8 * width;
    if body.len() % row != 0 && !allow_cut {
        return Err(bad("truncated trial row"));
    }
    let rows = body
        .chunks_exact(row)
        .map(|chunk| chunk.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))).collect())
        .collect();
    Ok((header, rows))
}

/// Writes `value` as pretty JSON.
///
/// # Errors
/// I/O or serialisation errors.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(value).map_err(|source| OutputError::Json {
        action: "writing",
        path: path.to_path_buf(),
        source,
    })?;
    crate::output::rundir::write_atomic(path, (text + "\n").as_bytes())
}

/// Reads a JSON file written by [`write_json`].
///
/// # Errors
/// [`OutputError::Io`] or [`OutputError::Json`] naming the file.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, OutputError> {
    let text = std::fs::read_to_string(path).map_err(OutputError::io("reading", path))?;
    serde_json::from_str(&text).map_err(|source| OutputError::Json {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_file_and_the_action() {
        let path = std::path::Path::new("/nonexistent-hexcal-dir/summary.json");
        let err = write_json(path, &1).unwrap_err().to_string();
        assert!(err.starts_with("creating /nonexistent-hexcal-dir/summary.json.partial: "), "{err}");
        let err = read_raw(std::path::Path::new("/nonexistent-hexcal-dir/trials.bin")).unwrap_err().to_string();
        assert!(err.starts_with("reading /nonexistent-hexcal-dir/trials.bin: "), "{err}");
    }

    #[test]
    fn raw_round_trip_and_corruption() {
        let dir = std::env::temp_dir().join(format!("hexcal-raw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trials.bin");
        let header = RawHeader { seed: 5, first_index: 10, total_trials: 30, values: PARAMETER_COUNT as u32 };
        let mut w = RawWriter::create(&path, header).unwrap();
        let rows: Vec<crate::propagation::montecarlo::TrialResult> = vec![
            Ok(Outcome { params: [1.5; PARAMETER_COUNT], figures: vec![], residuals: [0.0; 6] }),
            Err(hexcal_core::calibration::CalibrationError::MissingStep(hexcal_core::calibration::Step::Home).into()),
        ];
        w.append(&rows).unwrap();
        w.finish().unwrap();
        let (h, r) = read_raw(&path).unwrap();
        assert_eq!(h, header);
        assert_eq!(r[0], [1.5; PARAMETER_COUNT]);
        assert!(r[1][0].is_nan());
        let mut bytes = std::fs::read(&path).unwrap();
        bytes.truncate(bytes.len() - 3);
        std::fs::write(&path, &bytes).unwrap();
        assert!(read_raw(&path).unwrap_err().to_string().contains("truncated"));
        std::fs::write(&path, b"garbage").unwrap();
        assert!(read_raw(&path).unwrap_err().to_string().contains("not a hexcal trial file"));
    }
}
