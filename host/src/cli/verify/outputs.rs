//! `hexcal verify`'s outputs, all or nothing: `--out DIR`'s `verification.json` and
//! `verification.csv` are written to their partial names, the report (`--report`, `--pdf`)
//! is delivered, and only then are the files renamed into place. When any of it fails,
//! nothing of the run is left: the partial files and the report are removed, a directory the
//! run created is removed again, and an earlier verification replaced with `--force` stays
//! as it was.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::cli::CliError;
use crate::cli::report::ReportArgs;
use crate::output::error::OutputError;
use crate::output::html::Report;
use crate::output::html::deliver::check_signal;
use crate::output::html::staged::{StagedReport, stage};
use crate::output::rundir::{commit, partial};
use crate::verify::Verification;
use crate::verify::compare::Verdict;

/// The files `--out` receives.
const FILES: [&str; 2] = ["verification.json", "verification.csv"];

/// A file that could not be written, as the command reports it.
pub(super) fn output(e: OutputError) -> CliError {
    crate::cli::report::ReportError::from(e).into()
}

/// Refuses an `--out` holding an earlier verification's files (or their partial names),
/// unless `force`: a check made before any work. Returns the files the earlier verification
/// wrote into `out` (its `verification.json`'s `written`), which a forced run removes once
/// its own outputs are in place, so that nothing of two runs mixes.
///
/// # Errors
/// [`CliError::Usage`] beginning `--out` and the directory.
pub(super) fn refuse_earlier(out: &Path, force: bool) -> Result<Vec<String>, CliError> {
    let held: Vec<PathBuf> =
        FILES.iter().flat_map(|n| [out.join(n), partial(&out.join(n))]).filter(|p| p.exists()).collect();
    if !held.is_empty() && !force {
        let names: Vec<String> =
            held.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
        let complete = FILES.iter().any(|n| out.join(n).exists());
        let holds = if complete {
            format!("an earlier verification ({})", names.join(", "))
        } else {
            format!("the partial files of an interrupted verification ({})", names.join(", "))
        };
        return Err(CliError::Usage(format!(
            "--out {} holds {holds}: give another directory, or --force to replace it",
            out.display()
        )));
    }
    // An interrupted run's partial files: incomplete by their names, replaced by this run.
    for leftover in held.iter().filter(|p| !FILES.iter().any(|n| out.join(n) == **p)) {
        std::fs::remove_file(leftover).map_err(|e| output(OutputError::io("removing", leftover)(e)))?;
    }
    let earlier = std::fs::read_to_string(out.join(FILES[0])).ok();
    let written = earlier.and_then(|t| serde_json::from_str::<Verification>(&t).ok()).map(|v| v.written);
    // Bare names only: a name with a directory in it is not one this command wrote.
    Ok(written.unwrap_or_default().into_iter().filter(|n| Path::new(n).file_name() == Some(n.as_ref())).collect())
}

/// The names of the files a run writes into `out`: `verification.json`, `verification.csv`,
/// and the report and PDF when `args` puts them there.
pub(super) fn written_in(out: &Path, args: &ReportArgs) -> Vec<String> {
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let dir = absolute(out);
    let mut names: Vec<String> = FILES.iter().map(|n| (*n).to_string()).collect();
    for file in [&args.report, &args.pdf].into_iter().flatten() {
        let file = absolute(file);
        if file.parent() == Some(dir.as_path()) {
            names.extend(file.file_name().map(|n| n.to_string_lossy().into_owned()));
        }
    }
    names
}

/// Removes what an interrupted delivery of the report `args` asks for left: the partial
/// HTML and PDF, the HTML a PDF is printed from and the printer's log (none of them complete).
fn remove_report_leftovers(args: &ReportArgs) -> Result<(), CliError> {
    use crate::output::html::deliver::pdf_source;
    let html = args.report.iter().map(|h| partial(h));
    let pdf = args.pdf.iter().flat_map(|p| {
        [partial(p), pdf_source(p), partial(&pdf_source(p)), partial(&pdf_source(p).with_extension("log"))]
    });
    for leftover in html.chain(pdf).filter(|p| p.exists()) {
        std::fs::remove_file(&leftover).map_err(|e| output(OutputError::io("removing", &leftover)(e)))?;
    }
    Ok(())
}

/// Refuses an existing file at `--report` or `--pdf` unless `force`: a check made before any
/// work (with `force` it is replaced only when the run's outputs are all written).
///
/// # Errors
/// [`CliError::Usage`] for a `--report` named `.pdf` (the report is HTML);
/// [`OutputError::FileExists`] naming the option and the file.
pub(super) fn refuse_existing_report(args: &ReportArgs, force: bool) -> Result<(), CliError> {
    let pdf = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("pdf"));
    if let Some(path) = args.report.as_ref().filter(|p| pdf(p)) {
        let p = path.display();
        return Err(CliError::Usage(format!(
            "--report {p}: the report --report writes is HTML; name it FILE.html, and give --pdf {p} to print it to PDF"
        )));
    }
    if force {
        remove_report_leftovers(args)?;
    }
    for (option, file) in [("--report", &args.report), ("--pdf", &args.pdf)] {
        if let Some(path) = file.as_ref().filter(|p| p.exists() && !force) {
            return Err(output(OutputError::FileExists { option, path: path.clone() }));
        }
    }
    Ok(())
}

/// `--out`'s files written to their partial names, not yet in place.
struct Staged {
    /// The directory.
    out: PathBuf,
    /// The directories the run created for it, deepest first.
    created: Vec<PathBuf>,
}

impl Staged {
    /// Creates `out` when absent and writes the files' partial names.
    fn write(out: &Path, v: &Verification) -> Result<Self, CliError> {
        let created: Vec<PathBuf> =
            out.ancestors().take_while(|d| !d.as_os_str().is_empty() && !d.exists()).map(Path::to_path_buf).collect();
        let staged = Self { out: out.to_path_buf(), created };
        std::fs::create_dir_all(out).map_err(|e| output(OutputError::io("creating the directory", out)(e)))?;
        let json = out.join(FILES[0]);
        let text = serde_json::to_string_pretty(v)
            .map_err(|source| output(OutputError::Json { action: "writing", path: json.clone(), source }));
        let written = text
            .and_then(|t| write_partial(&json, t.as_bytes()))
            .and_then(|()| write_partial(&out.join(FILES[1]), csv(v).as_bytes()));
        if let Err(e) = written {
            staged.discard();
            return Err(e);
        }
        Ok(staged)
    }

    /// Removes the partial files and the directories the run created (when empty).
    fn discard(&self) {
        for name in FILES {
            let _ = std::fs::remove_file(partial(&self.out.join(name)));
        }
        for dir in &self.created {
            let _ = std::fs::remove_dir(dir);
        }
    }

    /// Removes the files of an earlier run, `earlier`, that this run, `written`, did not
    /// write again.
    fn remove_stale(&self, earlier: &[String], written: &[String]) {
        for name in earlier.iter().filter(|n| !written.contains(n)) {
            let _ = std::fs::remove_file(self.out.join(name));
        }
    }

    /// Removes the files renamed into place, when what goes with them cannot be delivered.
    fn remove_committed(&self) {
        for name in FILES {
            let _ = std::fs::remove_file(self.out.join(name));
        }
    }

    /// Renames the files into place; when the second cannot be, the first is removed again
    /// (the caller then discards the rest).
    fn commit(&self) -> Result<(), CliError> {
        let [json, csv] = FILES.map(|n| self.out.join(n));
        commit(&json).map_err(output)?;
        commit(&csv).map_err(|e| {
            let _ = std::fs::remove_file(&json);
            output(e)
        })
    }
}

/// Writes `bytes` to `partial(path)`, flushed to disk.
fn write_partial(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let temp = partial(path);
    let mut file = std::fs::File::create(&temp).map_err(|e| output(OutputError::io("creating", &temp)(e)))?;
    file.write_all(bytes).map_err(|e| output(OutputError::io("writing", &temp)(e)))?;
    file.sync_all().map_err(|e| output(OutputError::io("flushing", &temp)(e)))
}

/// Writes `--out`'s files (when `out`) and the report `args` asks for, all or nothing, and
/// then says what was written; the files of an earlier run in `out` that this one does not
/// write (`earlier`, from [`refuse_earlier`]) are removed once its own are in place.
///
/// Every file is first written to its partial name (`verification.json.partial`, the
/// report's HTML and PDF); SIGINT and SIGTERM, watched from the start
/// ([`crate::output::signals`]), are looked for once after that, and then the files are
/// renamed into place, `verification.json` and `verification.csv` before the report. No
/// signal is acted upon between the renames: a signal caught after the last look finds the
/// outputs complete, so a report is never left without its `verification.json`.
///
/// # Errors
/// [`CliError`] naming the file that could not be written, or the signal; nothing of the run
/// is then left, and an earlier verification or report stays as it was (unless a rename
/// into place itself fails).
pub(super) fn deliver(
    out: Option<&Path>,
    v: &Verification,
    args: &ReportArgs,
    report: &Report<'_>,
    earlier: &[String],
) -> Result<(), CliError> {
    crate::output::signals::watch().map_err(|e| CliError::Usage(format!("watching for SIGINT and SIGTERM: {e}")))?;
    let staged = out.map(|o| Staged::write(o, v)).transpose()?;
    let discard = |r: Option<&StagedReport>| {
        r.into_iter().for_each(StagedReport::discard);
        staged.iter().for_each(Staged::discard);
    };
    let report = if args.wanted() {
        let r = stage(&args.targets(), report);
        Some(r.map_err(|e| {
            discard(None);
            CliError::from(e)
        })?)
    } else {
        None
    };
    // The last look for a signal: from here on the outputs are renamed into place, all of them.
    if let Err(e) = check_signal() {
        discard(report.as_ref());
        return Err(e.into());
    }
    if let Some(Err(e)) = staged.as_ref().map(Staged::commit) {
        discard(report.as_ref());
        return Err(e);
    }
    let lines = match &report {
        Some(r) => r.commit().map_err(|e| {
            staged.iter().for_each(Staged::remove_committed);
            discard(None);
            CliError::from(e)
        })?,
        None => Vec::new(),
    };
    if let Some(s) = &staged {
        s.remove_stale(earlier, &v.written);
        outln!("verification written to {} (verification.json, verification.csv)", s.out.display());
    }
    for line in lines {
        outln!("{line}");
    }
    if let Some(signal) = crate::output::signals::caught() {
        eprintln!(
            "hexcal: {} came when the outputs were complete: they are all in place",
            crate::output::signals::name(signal)
        );
    }
    Ok(())
}

fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Consistent => "consistent",
        Verdict::Better => "better",
        Verdict::Worse => "worse",
    }
}

/// `verification.csv`: one row per measured figure, lengths in mm and angles in rad.
fn csv(v: &Verification) -> String {
    let mut csv = String::from(
        "figure,unit,value,trials,mean,u,symmetric_low,symmetric_high,percentile,z,verdict,could_explain\n",
    );
    for f in &v.figures {
        let explain: Vec<String> =
            f.could_explain.iter().map(|s| format!("{} {:.0} %", s.source, 100.0 * s.share)).collect();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},\"{}\"",
            f.name,
            f.unit,
            f.value,
            f.trials,
            f.mean,
            f.u,
            f.low,
            f.high,
            f.percentile,
            f.z,
            verdict_word(f.verdict),
            explain.join("; ")
        );
    }
    csv
}
