//! A report written to its partial names first, renamed into place only when every output
//! of the command is written: what lets a command deliver its report and its other outputs
//! all or nothing ([`deliver_all_or_nothing`], `hexcal verify`).

use std::path::{Path, PathBuf};

use super::deliver::{ReportError, ReportTargets, check_signal, print_report};
use crate::output::error::OutputError;
use crate::output::html::Report;

/// Writes the report `args` asks for as [`super::deliver::deliver`] does, all or nothing: [`stage`]d, then,
/// unless SIGINT or SIGTERM was caught, renamed into place ([`StagedReport::commit`]). Prints
/// nothing: returns the lines saying what was written, for the caller to print once its
/// other outputs are in place.
///
/// # Errors
/// [`ReportError`]; no file of the report is then left, and an earlier file at `--report` or
/// `--pdf` is untouched.
pub fn deliver_all_or_nothing(args: &ReportTargets, report: &Report<'_>) -> Result<Vec<String>, ReportError> {
    let staged = stage(args, report)?;
    if let Err(e) = check_signal() {
        staged.discard();
        return Err(e);
    }
    staged.commit()
}

/// A report written to its partial names (the HTML's and the PDF's), not yet in place: the
/// files at its names, an earlier report's, are untouched until [`StagedReport::commit`].
#[derive(Debug)]
#[must_use]
pub struct StagedReport {
    /// The HTML report, when asked for.
    html: Option<PathBuf>,
    /// The PDF report, when asked for.
    pdf: Option<PathBuf>,
}

impl StagedReport {
    /// The report's files, the HTML first.
    fn files(&self) -> impl Iterator<Item = &PathBuf> {
        self.html.iter().chain(&self.pdf)
    }

    /// Removes the partial files; an earlier file at the report's names stays as it was.
    pub fn discard(&self) {
        for file in self.files() {
            let _ = std::fs::remove_file(crate::output::rundir::partial(file));
        }
    }

    /// Renames the files into place, the HTML first, and returns the lines saying what was
    /// written. No signal is looked for: the caller's last look is before it, and renames
    /// take no time a signal could use.
    ///
    /// # Errors
    /// [`ReportError::Output`] when a file cannot be renamed: those already renamed are
    /// removed and the rest discarded, so that no part of the report is left.
    pub fn commit(&self) -> Result<Vec<String>, ReportError> {
        let mut done: Vec<&PathBuf> = Vec::new();
        for file in self.files() {
            if let Err(e) = crate::output::rundir::commit(file) {
                for placed in done {
                    let _ = std::fs::remove_file(placed);
                }
                self.discard();
                return Err(e.into());
            }
            done.push(file);
        }
        let html = self.html.iter().map(|h| format!("report written to {}", h.display()));
        Ok(html.chain(self.pdf.iter().map(|p| format!("report printed to {}", p.display()))).collect())
    }
}

/// Writes the report `args` asks for to its partial names: the HTML to `partial(html)`, the
/// PDF printed (from a temporary HTML file: Chromium takes a file whose name does not end in
/// .html for text) to `partial(pdf)`. Nothing is in place until [`StagedReport::commit`].
///
/// # Errors
/// [`ReportError`]; no file of the report is then left.
pub fn stage(args: &ReportTargets, report: &Report<'_>) -> Result<StagedReport, ReportError> {
    let staged = StagedReport { html: args.report.clone(), pdf: args.pdf.clone() };
    if let Some(html) = &args.report {
        write_partial_html(html, report)?;
    }
    if let Some(Err(e)) = args.pdf.as_ref().map(|pdf| print_report(None, args.pdf_timeout_s, report, pdf)) {
        staged.discard();
        return Err(e);
    }
    Ok(staged)
}

/// Writes the report's HTML to `partial(html)`, flushed to disk; removed again when it
/// cannot be written.
fn write_partial_html(html: &Path, report: &Report<'_>) -> Result<(), ReportError> {
    use std::io::Write as _;
    let temp = crate::output::rundir::partial(html);
    let written = crate::output::html::render(report).and_then(|text| {
        let mut file = std::fs::File::create(&temp).map_err(OutputError::io("creating", &temp))?;
        file.write_all(text.as_bytes()).map_err(OutputError::io("writing", &temp))?;
        file.sync_all().map_err(OutputError::io("flushing", &temp))
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&temp);
        return Err(e.into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_report_leaves_the_earlier_file_until_it_is_committed() {
        let dir = std::env::temp_dir().join(format!("hexcal-staged-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let html = dir.join("report.html");
        std::fs::write(&html, "earlier").unwrap();
        let config = crate::config::MachineConfig::default();
        let report = Report {
            config: &config,
            summary: None,
            calibration: None,
            plots_dir: None,
            command: "hexcal verify",
            verification: None,
            methods: None,
            certificate: None,
        };
        let targets = ReportTargets { report: Some(html.clone()), pdf: None, pdf_timeout_s: 1 };
        let staged = stage(&targets, &report).unwrap();
        assert_eq!(std::fs::read_to_string(&html).unwrap(), "earlier", "staged, not in place");
        assert!(crate::output::rundir::partial(&html).exists());
        staged.discard();
        assert_eq!(std::fs::read_to_string(&html).unwrap(), "earlier", "discarded: the earlier file stays");
        assert!(!crate::output::rundir::partial(&html).exists(), "no partial file left");
        let lines = stage(&targets, &report).unwrap().commit().unwrap();
        assert!(std::fs::read_to_string(&html).unwrap().starts_with("<!DOCTYPE html>"), "committed: in place");
        assert_eq!(lines, [format!("report written to {}", html.display())]);
        assert!(!crate::output::rundir::partial(&html).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
