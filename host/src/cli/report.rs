//! `--report FILE.html` and `--pdf FILE.pdf` of `hexcal simulate`, `calibrate` and `verify`:
//! the options, and the report delivered where they ask for it
//! (`crate::output::html::deliver`, docs/REPORT.md).

use std::path::PathBuf;

use crate::output::html::Report;
use crate::output::html::deliver::ReportTargets;

pub use crate::output::html::deliver::{ReportError, check_signal, find_chromium, headless_flags, pdf_source};

/// The report options.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ReportArgs {
    /// Write the report as one self-contained HTML file (inline SVG and CSS, no scripts).
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Print the report to PDF (A4) with headless Chromium (`chromium` on the PATH, or the
    /// program HEXCAL_CHROMIUM names).
    #[arg(long, value_name = "FILE.pdf")]
    pub pdf: Option<PathBuf>,
    /// Seconds Chromium may take to print the PDF before it is stopped (and the PDF refused).
    #[arg(long, value_name = "S", default_value_t = 120, value_parser = clap::value_parser!(u64).range(1..=3600))]
    pub pdf_timeout_s: u64,
}

impl ReportArgs {
    /// Whether a report is asked for.
    #[must_use]
    pub fn wanted(&self) -> bool {
        self.report.is_some() || self.pdf.is_some()
    }

    /// Where these options send the report.
    #[must_use]
    pub fn targets(&self) -> ReportTargets {
        ReportTargets { report: self.report.clone(), pdf: self.pdf.clone(), pdf_timeout_s: self.pdf_timeout_s }
    }
}

/// Writes the report `args` asks for ([`crate::output::html::deliver::deliver`]).
///
/// # Errors
/// [`ReportError`].
pub fn deliver(args: &ReportArgs, report: &Report<'_>) -> Result<(), ReportError> {
    crate::output::html::deliver::deliver(&args.targets(), report)
}

/// Refuses `--pdf` when there is no Chromium to print it with
/// ([`crate::output::html::deliver::check_printer`]).
///
/// # Errors
/// [`ReportError::NoChromium`].
pub fn check_printer(args: &ReportArgs) -> Result<(), ReportError> {
    crate::output::html::deliver::check_printer(&args.targets())
}

/// Writes the report `args` asks for all or nothing
/// ([`crate::output::html::staged::deliver_all_or_nothing`]): the lines saying what was
/// written.
///
/// # Errors
/// [`ReportError`]; no file of the report is then left.
pub fn deliver_all_or_nothing(args: &ReportArgs, report: &Report<'_>) -> Result<Vec<String>, ReportError> {
    crate::output::html::staged::deliver_all_or_nothing(&args.targets(), report)
}
