//! The files a finished run writes: `summary.json`, `parameters.csv`, `acceptance.csv`,
//! `correlation.csv`, `failures.json` and the plots, and the raw trial streams written chunk
//! by chunk as it runs. Formats in `docs/OUTPUT.md`.

use std::path::Path;

use hexcal_core::hexapod::PARAMETER_COUNT;

use crate::output::error::OutputError;
use crate::output::raw::{RawHeader, RawWriter, write_json};
use crate::output::rundir::write_atomic;
use crate::propagation::columns::{Columns, parameter_correlation};
use crate::propagation::montecarlo::{Outcome, RESIDUALS};
use crate::propagation::summary::RunSummary;

/// The raw trial streams of one run: parameters, fit residuals and, with the acceptance
/// tests, their figures.
pub struct Writers {
    params: RawWriter,
    residuals: RawWriter,
    figures: Option<RawWriter>,
}

impl Writers {
    /// Creates `trials.bin`, `residuals.bin` and (for `figures` > 0) `acceptance.bin` in `dir`
    /// with their headers.
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn create(dir: &Path, seed: u64, first_index: u64, total: u64, figures: usize) -> Result<Self, OutputError> {
        let header = |values: usize| RawHeader { seed, first_index, total_trials: total, values: values as u32 };
        Ok(Self {
            params: RawWriter::create(&dir.join("trials.bin"), header(PARAMETER_COUNT))?,
            residuals: RawWriter::create(&dir.join("residuals.bin"), header(RESIDUALS))?,
            figures: if figures > 0 {
                Some(RawWriter::create(&dir.join("acceptance.bin"), header(figures))?)
            } else {
                None
            },
        })
    }

    /// Reopens the partial streams of an interrupted run in `dir` (same header fields as
    /// [`Writers::create`]) to append after their first `keep` rows.
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn resume(
        dir: &Path,
        seed: u64,
        first_index: u64,
        total: u64,
        figures: usize,
        keep: usize,
    ) -> Result<Self, OutputError> {
        let header = |values: usize| RawHeader { seed, first_index, total_trials: total, values: values as u32 };
        Ok(Self {
            params: RawWriter::resume(&dir.join("trials.bin"), header(PARAMETER_COUNT), keep)?,
            residuals: RawWriter::resume(&dir.join("residuals.bin"), header(RESIDUALS), keep)?,
            figures: if figures > 0 {
                Some(RawWriter::resume(&dir.join("acceptance.bin"), header(figures), keep)?)
            } else {
                None
            },
        })
    }

    /// Writes `total` as the run's trial count into every stream's header (the adaptive
    /// procedure knows it only when it stops).
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn set_total(&mut self, total: u64) -> Result<(), OutputError> {
        self.params.set_total(total)?;
        self.residuals.set_total(total)?;
        self.figures.as_mut().map_or(Ok(()), |f| f.set_total(total))
    }

    /// Completes every stream: flushed to disk and renamed from its partial name.
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn finish(self) -> Result<(), OutputError> {
        self.params.finish()?;
        self.residuals.finish()?;
        self.figures.map_or(Ok(()), RawWriter::finish)
    }

    /// Appends the rows of `rows` to every stream and flushes them.
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn append<E>(&mut self, rows: &[Result<Outcome, E>]) -> Result<(), OutputError> {
        self.params.append(rows)?;
        self.residuals.append_residuals(rows)?;
        if let Some(f) = self.figures.as_mut() {
            f.append_figures(rows)?;
        }
        Ok(())
    }
}

fn summary_csv_row(name: &str, unit: &str, m: &crate::propagation::stats::Summary) -> Vec<String> {
    vec![
        name.to_string(),
        unit.to_string(),
        format!("{}", m.trials),
        format!("{:e}", m.mean),
        format!("{:e}", m.std),
        format!("{:e}", m.symmetric_low),
        format!("{:e}", m.symmetric_high),
        format!("{:e}", m.shortest_low),
        format!("{:e}", m.shortest_high),
        format!("{:e}", m.max_abs),
        format!("{:e}", m.p95),
    ]
}

const SUMMARY_COLUMNS: [&str; 11] = [
    "name",
    "unit",
    "trials",
    "mean",
    "u",
    "symmetric_low",
    "symmetric_high",
    "shortest_low",
    "shortest_high",
    "max_abs",
    "p95",
];

/// Writes the summary, the per-parameter and acceptance CSVs, the correlation matrix, the
/// failures and the plots.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write_outputs<C>(dir: &Path, summary: &RunSummary, columns: &C) -> Result<(), OutputError>
where
    C: Columns + ?Sized,
    OutputError: From<C::Error>,
{
    write_json(&dir.join("summary.json"), summary)?;
    let mut head: Vec<String> = SUMMARY_COLUMNS.iter().map(|s| s.to_string()).collect();
    head.extend(
        ["true_value", "linear_u", "validation", "delta", "d_low", "d_high", "monte_carlo_tolerance"].map(String::from),
    );
    let mut records = vec![head];
    for r in &summary.parameters {
        let mut row = summary_csv_row(&r.name, &r.unit, &r.monte_carlo);
        row.push(format!("{}", r.true_value));
        row.push(r.linear_u.map_or(String::new(), |u| format!("{u:e}")));
        match r.validation {
            Some(v) => row.extend([
                v.verdict.text().to_string(),
                format!("{:e}", v.tolerance),
                format!("{:e}", v.d_low),
                format!("{:e}", v.d_high),
                format!("{:e}", v.monte_carlo_tolerance),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 5)),
        }
        records.push(row);
    }
    write_csv(&dir.join("parameters.csv"), &records)?;
    if let Some(a) = &summary.acceptance {
        let mut head = vec!["model".to_string()];
        head.extend(SUMMARY_COLUMNS.iter().map(|s| s.to_string()));
        let mut records = vec![head];
        for (label, list) in [("calibrated", &a.calibrated), ("nominal", &a.nominal)] {
            for (name, m) in a.names.iter().zip(list) {
                let mut row = vec![label.to_string()];
                row.extend(summary_csv_row(name, crate::acceptance::figure_quantity(name).symbol(), m));
                records.push(row);
            }
        }
        write_csv(&dir.join("acceptance.csv"), &records)?;
    }
    if let Some(m) = &summary.map {
        write_csv(&dir.join("map.csv"), &crate::output::map::map_records(m))?;
    }
    let corr = parameter_correlation(columns)?;
    let mut head = vec![String::from("parameter")];
    head.extend(crate::machine::params::names());
    let mut records = vec![head];
    for (k, row) in corr.iter().enumerate() {
        let mut rec = vec![crate::machine::params::name(k)];
        rec.extend(row.iter().map(|c| format!("{c:.6}")));
        records.push(rec);
    }
    write_csv(&dir.join("correlation.csv"), &records)?;
    write_json(&dir.join("failures.json"), &summary.failures)?;
    crate::output::plots::write_all(dir, summary, columns)?;
    Ok(())
}

/// Writes `records` as CSV to `path`, by way of its partial name (`rundir::write_atomic`).
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write_csv(path: &Path, records: &[Vec<String>]) -> Result<(), OutputError> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    for record in records {
        csv.write_record(record).map_err(OutputError::csv(path))?;
    }
    let bytes = csv.into_inner().map_err(|e| OutputError::Io {
        action: "writing",
        path: path.to_path_buf(),
        source: e.into_error(),
    })?;
    write_atomic(path, &bytes)
}
