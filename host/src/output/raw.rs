//! The raw trial format and its JSON helpers. [`RawWriter`] streams a run's per-trial rows
//! (`trials.bin`, `residuals.bin`, `acceptance.bin`) as the run goes, so an interrupted run
//! loses nothing already written, and reopens an interrupted stream after the rows a resume
//! keeps; [`read_raw`] and [`read_rows`] read the rows back, [`verify_stream`] checks a stream, with the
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
/// Version of the raw trial format (2: the header carries the checksums).
pub const RAW_VERSION: u32 = 2;
/// Bytes of the header before the first row.
pub const HEADER_LEN: usize = 56;

pub use crate::output::rundir::crc32;

/// Header of a raw trial file (little-endian, [`HEADER_LEN`] bytes; docs/OUTPUT.md).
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

/// What the header records of the rows after it: how many the checksum covers, and their
/// CRC-32. A complete file holds exactly those rows; a stream being written may hold a chunk
/// more, written before its header was brought up to date.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Checked {
    /// Rows the checksum covers.
    pub rows: u64,
    /// CRC-32 of their bytes.
    pub crc: u32,
}

fn header_bytes(header: RawHeader, checked: Checked) -> [u8; HEADER_LEN] {
    let mut b = [0u8; HEADER_LEN];
    b[..8].copy_from_slice(RAW_MAGIC);
    b[8..12].copy_from_slice(&RAW_VERSION.to_le_bytes());
    b[12..16].copy_from_slice(&header.values.to_le_bytes());
    b[16..24].copy_from_slice(&header.seed.to_le_bytes());
    b[24..32].copy_from_slice(&header.first_index.to_le_bytes());
    b[32..40].copy_from_slice(&header.total_trials.to_le_bytes());
    b[40..48].copy_from_slice(&checked.rows.to_le_bytes());
    b[48..52].copy_from_slice(&checked.crc.to_le_bytes());
    let own = crc32().checksum(&b[..52]);
    b[52..].copy_from_slice(&own.to_le_bytes());
    b
}

/// Streams trial rows to a raw file: `trials.bin` holds per trial the 47 parameter errors
/// (recovered − true; mm, rad for the axis), `acceptance.bin` the acceptance figures; each
/// little-endian f64, a failed trial a row of NaN. After every append the header is brought
/// up to date with the rows written and their checksum.
pub struct RawWriter {
    out: BufWriter<File>,
    values: usize,
    path: PathBuf,
    header: RawHeader,
    rows: u64,
    digest: crate::output::rundir::Crc32Digest,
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
        let bytes = header_bytes(header, Checked { rows: 0, crc: crc32().checksum(&[]) });
        out.write_all(&bytes).and_then(|()| out.flush()).map_err(OutputError::io("writing", &temp))?;
        Ok(Self {
            out,
            values: header.values as usize,
            path: path.to_path_buf(),
            header,
            rows: 0,
            digest: crc32().digest(),
        })
    }

    /// Reopens the partial stream of `path` written with `header` to append after its first
    /// `keep` rows, cutting anything after them (rows past the header's checksum, which the
    /// interrupted run was writing). The rows the header covers are verified first.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file, [`OutputError::Format`] when its header is not
    /// `header`, its checksum fails, or it covers fewer than `keep` rows.
    pub fn resume(path: &Path, header: RawHeader, keep: usize) -> Result<Self, OutputError> {
        use std::io::{Seek, SeekFrom};
        let temp = crate::output::rundir::partial(path);
        let length_now = std::fs::metadata(&temp).map_err(OutputError::io("reading", &temp))?.len();
        if length_now < HEADER_LEN as u64 {
            // Killed before its header reached the disk: no row either; start it afresh.
            return if keep == 0 {
                Self::create(path, header)
            } else {
                Err(OutputError::Format { path: temp, reason: "it lost its header but rows are to be kept" })
            };
        }
        let (found, digest) = verify_stream(&temp, header.values as usize, true, keep as u64)?;
        if found != header {
            return Err(OutputError::Format { path: temp, reason: "its header is not the interrupted run's" });
        }
        let mut file =
            std::fs::OpenOptions::new().write(true).open(&temp).map_err(OutputError::io("opening", &temp))?;
        let length = HEADER_LEN as u64 + (keep * header.values as usize * 8) as u64;
        file.set_len(length).map_err(OutputError::io("cutting", &temp))?;
        file.seek(SeekFrom::End(0)).map_err(OutputError::io("opening", &temp))?;
        let mut w = Self {
            out: BufWriter::new(file),
            values: header.values as usize,
            path: path.to_path_buf(),
            header,
            rows: keep as u64,
            digest,
        };
        w.checkpoint()?;
        Ok(w)
    }

    /// Rewrites the header with the rows written so far and their checksum, and returns to
    /// the end of the file.
    fn checkpoint(&mut self) -> Result<(), OutputError> {
        use std::io::{Seek, SeekFrom};
        let temp = crate::output::rundir::partial(&self.path);
        let bytes = header_bytes(self.header, Checked { rows: self.rows, crc: self.digest.clone().finalize() });
        let mut rewrite = || -> std::io::Result<()> {
            self.out.flush()?;
            let file = self.out.get_mut();
            file.seek(SeekFrom::Start(0))?;
            file.write_all(&bytes)?;
            file.seek(SeekFrom::End(0))?;
            Ok(())
        };
        rewrite().map_err(OutputError::io("writing", &temp))
    }

    /// Rewrites the header's count of trials in the whole run and returns to the end of the
    /// file.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn set_total(&mut self, total: u64) -> Result<(), OutputError> {
        self.header.total_trials = total;
        self.checkpoint()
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
            let mut bytes = Vec::with_capacity(8 * self.values);
            for r in rows {
                let row = r.as_ref().map_or_else(|_| vec![f64::NAN; self.values], &values);
                bytes.clear();
                for v in row.iter().chain(std::iter::repeat(&f64::NAN)).take(self.values) {
                    bytes.extend_from_slice(&v.to_le_bytes());
                }
                self.out.write_all(&bytes)?;
                self.digest.update(&bytes);
            }
            self.out.flush()
        };
        write().map_err(OutputError::io("writing", &crate::output::rundir::partial(&self.path)))?;
        self.rows += rows.len() as u64;
        self.checkpoint()
    }
}

/// Verifies the raw file `path` in one streaming pass: its header, and the checksum of the
/// rows the header covers. A complete file (`partial` false) must hold exactly those rows; a
/// partial stream may hold more (dropped). Returns the header and the checksum's state after
/// the first `keep` rows (to continue it), which must be covered.
///
/// # Errors
/// [`OutputError::Format`] naming the file and what is wrong.
pub fn verify_stream(
    path: &Path,
    width: usize,
    partial: bool,
    keep: u64,
) -> Result<(RawHeader, crate::output::rundir::Crc32Digest), OutputError> {
    use std::io::Read as _;
    let file = File::open(path).map_err(OutputError::io("reading", path))?;
    let mut input = std::io::BufReader::with_capacity(1 << 20, file);
    let mut head = [0u8; HEADER_LEN];
    input
        .read_exact(&mut head)
        .map_err(|_| OutputError::Format { path: path.to_path_buf(), reason: "not a hexcal trial file" })?;
    let (header, checked) = parse_header(path, &head, Some(width))?;
    let bad = |reason: &'static str| OutputError::Format { path: path.to_path_buf(), reason };
    if keep > checked.rows {
        return Err(bad("it holds fewer checked rows than the run's other streams"));
    }
    let mut digest = crc32().digest();
    let mut kept = None;
    let mut row = vec![0u8; 8 * width];
    for i in 0..checked.rows {
        if i == keep {
            kept = Some(digest.clone());
        }
        input.read_exact(&mut row).map_err(|_| bad("it holds fewer rows than its header records (cut short)"))?;
        digest.update(&row);
    }
    let kept = kept.unwrap_or_else(|| digest.clone());
    if digest.finalize() != checked.crc {
        return Err(bad("the checksum of its rows does not match its header: the file is corrupt"));
    }
    if !partial && input.read(&mut row[..1]).map_err(OutputError::io("reading", path))? > 0 {
        return Err(bad("it holds more than the rows its header records"));
    }
    Ok((header, kept))
}

/// Reads a raw trial file: its header and rows (a NaN row is a failed trial).
///
/// # Errors
/// [`OutputError::Io`] naming the file, or [`OutputError::Format`] for a wrong magic,
/// version, width, checksum or a row count that is not the header's.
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

/// Reads a complete raw file of any width (`expect`: the width it must have, if known),
/// verified against its header's checksum.
///
/// # Errors
/// As [`read_raw`].
pub fn read_rows(path: &Path, expect: Option<usize>) -> Result<(RawHeader, Vec<Vec<f64>>), OutputError> {
    let bytes = std::fs::read(path).map_err(OutputError::io("reading", path))?;
    let bad = |reason: &'static str| OutputError::Format { path: path.to_path_buf(), reason };
    let (header, checked) = parse_header(path, &bytes, expect)?;
    let row = 8 * header.values as usize;
    let body = &bytes[HEADER_LEN..];
    if body.len() as u64 != checked.rows.saturating_mul(row as u64) {
        return Err(bad("it holds another number of rows than its header records (cut short, or extended)"));
    }
    if crc32().checksum(body) != checked.crc {
        return Err(bad("the checksum of its rows does not match its header: the file is corrupt"));
    }
    let rows = body
        .chunks_exact(row)
        .map(|chunk| chunk.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))).collect())
        .collect();
    Ok((header, rows))
}

/// The header at the start of `bytes` (at least its [`HEADER_LEN`] bytes) of the raw file
/// `path`, checked: magic, version, its own checksum, and a width of `expect` values when
/// given (never 0).
///
/// # Errors
/// [`OutputError::Format`] naming the file.
pub fn parse_header(path: &Path, bytes: &[u8], expect: Option<usize>) -> Result<(RawHeader, Checked), OutputError> {
    let bad = |reason: &'static str| OutputError::Format { path: path.to_path_buf(), reason };
    if bytes.len() < HEADER_LEN || bytes.get(..8) != Some(&RAW_MAGIC[..]) {
        return Err(bad("not a hexcal trial file"));
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap_or([0; 4]));
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap_or([0; 8]));
    if u32_at(8) != RAW_VERSION {
        return Err(bad("unsupported version (this hexcal reads version 2)"));
    }
    if crc32().checksum(&bytes[..52]) != u32_at(52) {
        return Err(bad("the checksum of its header does not match: the file is corrupt"));
    }
    let header = RawHeader { values: u32_at(12), seed: u64_at(16), first_index: u64_at(24), total_trials: u64_at(32) };
    let width = header.values as usize;
    if expect.is_some_and(|w| w != width) || width == 0 {
        return Err(bad("wrong number of values per trial"));
    }
    Ok((header, Checked { rows: u64_at(40), crc: u32_at(48) }))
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
mod tests;
