//! A finished run's trials read back column by column from its raw files (`trials.bin`,
//! `residuals.bin`, `acceptance.bin`), so that its statistics need one column in memory, not
//! the run: 10⁷ trials are 3.8 GB of parameter rows, but one column is 80 MB.
//!
//! One pass over the row files writes each column's values (the successful trials', and for
//! a figure those in which its test ran) to its own scratch file in `DIR/columns.partial/`;
//! each column is then read whole, summarised and dropped. The scratch directory is removed
//! when the columns are dropped (and its `.partial` name says it is not an output).

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use hexcal_core::hexapod::PARAMETER_COUNT;

use crate::output::error::OutputError;
use crate::output::raw::{HEADER_LEN, RawHeader, parse_header};
use crate::propagation::columns::Columns;
use crate::propagation::montecarlo::RESIDUALS;

/// Rows read at a time from a row file.
const CHUNK_ROWS: usize = 4096;

/// The columns of the run in a directory.
pub struct DiskColumns {
    dir: PathBuf,
    scratch: PathBuf,
    trials: usize,
    successes: usize,
    figures: usize,
}

/// A row file opened past its header, its rows verified against the header's checksum as
/// they are read.
struct Rows {
    input: BufReader<File>,
    width: usize,
    path: PathBuf,
    /// Rows the header's checksum covers not read yet.
    remaining: u64,
    digest: crate::output::rundir::Crc32Digest,
    crc: u32,
    verified: bool,
}

impl Rows {
    fn open(path: &Path, width: usize) -> Result<(Self, RawHeader), OutputError> {
        let file = File::open(path).map_err(OutputError::io("reading", path))?;
        let mut input = BufReader::with_capacity(1 << 20, file);
        let mut head = [0u8; HEADER_LEN];
        input
            .read_exact(&mut head)
            .map_err(|_| OutputError::Format { path: path.to_path_buf(), reason: "not a hexcal trial file" })?;
        let (header, checked) = parse_header(path, &head, Some(width))?;
        let rows = Self {
            input,
            width,
            path: path.to_path_buf(),
            remaining: checked.rows,
            digest: crate::output::raw::crc32().digest(),
            crc: checked.crc,
            verified: false,
        };
        Ok((rows, header))
    }

    /// Up to [`CHUNK_ROWS`] rows into `buf` (flat); `Ok(0)` at the end. A row cut short, a
    /// checksum that fails or bytes past the header's rows are errors: the run's files are
    /// complete.
    fn next_chunk(&mut self, buf: &mut Vec<f64>) -> Result<usize, OutputError> {
        self.chunk(buf, false)
    }

    /// As [`Rows::next_chunk`] for a stream an interrupted run left: the rows past those
    /// its header's checksum covers (a chunk being written) are not read.
    fn next_chunk_partial(&mut self, buf: &mut Vec<f64>) -> Result<usize, OutputError> {
        self.chunk(buf, true)
    }

    fn chunk(&mut self, buf: &mut Vec<f64>, partial: bool) -> Result<usize, OutputError> {
        buf.clear();
        let bad = |reason| OutputError::Format { path: self.path.clone(), reason };
        let mut bytes = vec![0u8; 8 * self.width];
        for _ in 0..CHUNK_ROWS {
            if self.remaining == 0 {
                break;
            }
            match read_full(&mut self.input, &mut bytes).map_err(OutputError::io("reading", &self.path))? {
                n if n < bytes.len() => return Err(bad("it holds fewer rows than its header records (cut short)")),
                _ => {
                    self.digest.update(&bytes);
                    self.remaining -= 1;
                    buf.extend(bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))));
                }
            }
        }
        if self.remaining == 0 && !self.verified {
            self.verified = true;
            if self.digest.clone().finalize() != self.crc {
                return Err(bad("the checksum of its rows does not match its header: the file is corrupt"));
            }
            if !partial
                && read_full(&mut self.input, &mut bytes[..1]).map_err(OutputError::io("reading", &self.path))? > 0
            {
                return Err(bad("it holds more than the rows its header records"));
            }
        }
        Ok(buf.len() / self.width)
    }
}

/// Reads until `buf` is full or the input ends; the bytes read.
fn read_full(input: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match input.read(&mut buf[got..])? {
            0 => break,
            n => got += n,
        }
    }
    Ok(got)
}

/// One scratch column being written.
struct ColumnWriter {
    out: BufWriter<File>,
    path: PathBuf,
}

impl ColumnWriter {
    fn create(path: PathBuf) -> Result<Self, OutputError> {
        let file = File::create(&path).map_err(OutputError::io("creating", &path))?;
        Ok(Self { out: BufWriter::with_capacity(1 << 16, file), path })
    }

    fn push(&mut self, v: f64) -> Result<(), OutputError> {
        self.out.write_all(&v.to_le_bytes()).map_err(OutputError::io("writing", &self.path))
    }

    fn finish(mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(OutputError::io("writing", &self.path))
    }
}

impl DiskColumns {
    /// Splits the complete row files of the run in `dir` into scratch columns (`figures`
    /// acceptance figures per trial, 0 without the tests).
    ///
    /// # Errors
    /// [`OutputError`] naming the file that cannot be read or written.
    pub fn build(dir: &Path, figures: usize) -> Result<Self, OutputError> {
        let scratch = dir.join("columns.partial");
        if scratch.exists() {
            std::fs::remove_dir_all(&scratch).map_err(OutputError::io("removing", &scratch))?;
        }
        std::fs::create_dir_all(&scratch).map_err(OutputError::io("creating the directory", &scratch))?;
        let mut columns = Self { dir: dir.to_path_buf(), scratch, trials: 0, successes: 0, figures };
        let (trials, successes) = columns.split("trials.bin", "p", PARAMETER_COUNT, true)?;
        columns.trials = trials;
        columns.successes = successes;
        columns.split("residuals.bin", "r", RESIDUALS, true)?;
        if figures > 0 {
            columns.split("acceptance.bin", "f", figures, false)?;
        }
        Ok(columns)
    }

    /// One row file into its columns: each value that is not NaN (with `whole_rows`, each
    /// row whose first value is not NaN: a failed trial's row is all NaN). Returns the rows
    /// and the rows kept.
    fn split(&self, file: &str, prefix: &str, width: usize, whole_rows: bool) -> Result<(usize, usize), OutputError> {
        let (mut rows, _) = Rows::open(&self.dir.join(file), width)?;
        let mut writers: Vec<ColumnWriter> =
            (0..width).map(|k| ColumnWriter::create(self.column_path(prefix, k))).collect::<Result<_, _>>()?;
        let (mut count, mut kept) = (0, 0);
        let mut buf = Vec::with_capacity(CHUNK_ROWS * width);
        while rows.next_chunk(&mut buf)? > 0 {
            for row in buf.chunks_exact(width) {
                count += 1;
                if whole_rows && row[0].is_nan() {
                    continue;
                }
                kept += 1;
                for (w, v) in writers.iter_mut().zip(row) {
                    if !v.is_nan() {
                        w.push(*v)?;
                    }
                }
            }
        }
        for w in writers {
            w.finish()?;
        }
        Ok((count, kept))
    }

    fn column_path(&self, prefix: &str, k: usize) -> PathBuf {
        self.scratch.join(format!("{prefix}{k}.bin"))
    }

    /// Column `k` read straight into its vector (no second copy of its bytes).
    fn read_column(&self, prefix: &str, k: usize) -> Result<Vec<f64>, OutputError> {
        let path = self.column_path(prefix, k);
        let io = OutputError::io("reading", &path);
        let file = File::open(&path).map_err(OutputError::io("reading", &path))?;
        let length = file.metadata().map_err(OutputError::io("reading", &path))?.len();
        let mut input = BufReader::with_capacity(1 << 16, file);
        let mut out = Vec::with_capacity(usize::try_from(length / 8).unwrap_or(0));
        let mut bytes = [0u8; 8];
        loop {
            match read_full(&mut input, &mut bytes) {
                Ok(8) => out.push(f64::from_le_bytes(bytes)),
                Ok(_) => break,
                Err(e) => return Err(io(e)),
            }
        }
        Ok(out)
    }
}

impl Drop for DiskColumns {
    fn drop(&mut self) {
        // Scratch only: a failure to remove it leaves a `.partial` directory, never an output.
        let _ = std::fs::remove_dir_all(&self.scratch);
    }
}

impl Columns for DiskColumns {
    type Error = OutputError;

    fn trials(&self) -> usize {
        self.trials
    }

    fn successes(&self) -> usize {
        self.successes
    }

    fn figure_count(&self) -> usize {
        self.figures
    }

    fn parameter(&self, k: usize) -> Result<Vec<f64>, OutputError> {
        self.read_column("p", k)
    }

    fn figure(&self, k: usize) -> Result<Vec<f64>, OutputError> {
        self.read_column("f", k)
    }

    fn residual(&self, k: usize) -> Result<Vec<f64>, OutputError> {
        self.read_column("r", k)
    }

    fn parameter_rows(&self, visit: &mut dyn FnMut(&[f64; PARAMETER_COUNT])) -> Result<(), OutputError> {
        let (mut rows, _) = Rows::open(&self.dir.join("trials.bin"), PARAMETER_COUNT)?;
        let mut buf = Vec::with_capacity(CHUNK_ROWS * PARAMETER_COUNT);
        let mut row = [0.0; PARAMETER_COUNT];
        while rows.next_chunk(&mut buf)? > 0 {
            for r in buf.chunks_exact(PARAMETER_COUNT) {
                if r[0].is_nan() {
                    continue;
                }
                row.copy_from_slice(r);
                visit(&row);
            }
        }
        Ok(())
    }

    fn figure_rows(&self, n: usize) -> Result<Vec<Vec<f64>>, OutputError> {
        if self.figures == 0 {
            return Ok(Vec::new());
        }
        let (mut rows, _) = Rows::open(&self.dir.join("acceptance.bin"), self.figures)?;
        let mut out = Vec::new();
        let mut buf = Vec::with_capacity(CHUNK_ROWS * self.figures);
        while out.len() < n && rows.next_chunk(&mut buf)? > 0 {
            out.extend(buf.chunks_exact(self.figures).take(n - out.len()).map(<[f64]>::to_vec));
        }
        Ok(out)
    }
}

/// The rows of `width` values the header of the partial raw file `path` covers with its
/// checksum (0 when it has no header yet: a stream killed before its header reached the
/// disk). The rows are verified when the stream is reopened (`RawWriter::resume`).
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn partial_rows(path: &Path, width: usize) -> Result<usize, OutputError> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(HEADER_LEN);
    let file = File::open(path).map_err(OutputError::io("reading", path))?;
    file.take(HEADER_LEN as u64).read_to_end(&mut head).map_err(OutputError::io("reading", path))?;
    if head.len() < HEADER_LEN {
        return Ok(0);
    }
    let (_, checked) = parse_header(path, &head, Some(width))?;
    Ok(usize::try_from(checked.rows).unwrap_or(usize::MAX))
}

/// The indices (from 0) of the rows among the first `limit` of the partial raw file `path`
/// whose first value is NaN: the failed trials. The file is scanned, not loaded.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn failed_rows(path: &Path, width: usize, limit: usize) -> Result<Vec<usize>, OutputError> {
    if limit == 0 {
        return Ok(Vec::new());
    }
    let (mut rows, _) = Rows::open(path, width)?;
    let mut out = Vec::new();
    let mut buf = Vec::with_capacity(CHUNK_ROWS * width);
    let mut index = 0;
    while index < limit && rows.next_chunk_partial(&mut buf)? > 0 {
        for row in buf.chunks_exact(width) {
            if index >= limit {
                break;
            }
            if row[0].is_nan() {
                out.push(index);
            }
            index += 1;
        }
    }
    Ok(out)
}
