//! A report delivered where a command's options ask for it: the HTML written, and printed to
//! PDF (A4) by headless Chromium when it is installed (docs/REPORT.md); all or nothing for
//! a command whose other outputs go with the report.

use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::output::error::OutputError;
use crate::output::html::{Report, write};

/// Where the report goes: the HTML file, the PDF file, and how long Chromium may take.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReportTargets {
    /// The HTML report (`--report FILE.html`).
    pub report: Option<PathBuf>,
    /// The PDF report (`--pdf FILE.pdf`).
    pub pdf: Option<PathBuf>,
    /// Seconds Chromium may take to print the PDF before it is stopped (and the PDF refused).
    pub pdf_timeout_s: u64,
}

impl ReportTargets {
    /// Whether a report is asked for.
    #[must_use]
    pub fn wanted(&self) -> bool {
        self.report.is_some() || self.pdf.is_some()
    }
}

/// Why the report could not be delivered.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The report could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// No Chromium to print the PDF with.
    #[error(
        "--pdf needs headless Chromium, and none was found (looked for {looked}); install it (Debian: apt-get install chromium) or set HEXCAL_CHROMIUM to its path; the HTML report is written with --report"
    )]
    NoChromium {
        /// The programs looked for.
        looked: String,
    },
    /// SIGINT or SIGTERM came while the report was delivered: the browser (when one was
    /// printing the PDF) was stopped and the partial files removed.
    #[error(
        "stopped by {}: {}the run's partial files removed",
        crate::output::signals::name(*signal),
        if *browser { "the browser was stopped and " } else { "" }
    )]
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// Whether a browser printing the PDF was stopped.
        browser: bool,
    },
    /// Chromium ran but wrote no PDF.
    #[error("printing {} with {}: {reason}", pdf.display(), chromium.display())]
    Print {
        /// The PDF asked for.
        pdf: PathBuf,
        /// The browser run.
        chromium: PathBuf,
        /// What went wrong (its exit status and last output line).
        reason: String,
    },
}

impl ReportError {
    /// The signal that stopped the delivery, for [`ReportError::Interrupted`].
    #[must_use]
    pub fn interrupted_by(&self) -> Option<i32> {
        match self {
            Self::Interrupted { signal, .. } => Some(*signal),
            _ => None,
        }
    }
}

/// Refuses to go on once SIGINT or SIGTERM was caught ([`crate::output::signals`]).
///
/// # Errors
/// [`ReportError::Interrupted`].
pub fn check_signal() -> Result<(), ReportError> {
    crate::output::signals::caught().map_or(Ok(()), |signal| Err(ReportError::Interrupted { signal, browser: false }))
}

/// The names headless Chromium goes by.
const CHROMIUM_NAMES: [&str; 4] = ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"];

/// The Chromium to print with: HEXCAL_CHROMIUM, else the first of `CHROMIUM_NAMES` on the
/// PATH.
#[must_use]
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HEXCAL_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).find_map(|dir| CHROMIUM_NAMES.iter().map(|n| dir.join(n)).find(|p| p.is_file()))
}

/// The flags of a headless Chromium run: no network, no first-run work, a fresh profile.
#[must_use]
pub fn headless_flags(profile: &Path) -> Vec<String> {
    [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("--user-data-dir={}", profile.display())])
    .collect()
}

/// `file://` URL of `path`, made absolute.
fn file_url(path: &Path) -> Result<String, OutputError> {
    let abs = std::fs::canonicalize(path).map_err(OutputError::io("resolving", path))?;
    Ok(format!("file://{}", abs.display()))
}

/// Prints `html` to `pdf` (A4, no header or footer) by way of its partial name.
///
/// # Errors
/// [`ReportError::NoChromium`], [`ReportError::Print`], [`ReportError::Interrupted`] (the
/// browser stopped, the partial PDF removed).
pub fn print_pdf(html: &Path, pdf: &Path, timeout_s: u64) -> Result<(), ReportError> {
    print_pdf_partial(html, pdf, timeout_s)?;
    crate::output::rundir::commit(pdf)?;
    Ok(())
}

/// Prints `html` to the partial name of `pdf`, left there for the caller to rename into
/// place; an earlier file at `pdf` is untouched.
///
/// # Errors
/// As [`print_pdf`]; the partial PDF is then removed.
fn print_pdf_partial(html: &Path, pdf: &Path, timeout_s: u64) -> Result<(), ReportError> {
    let chromium = find_chromium().ok_or_else(|| ReportError::NoChromium {
        looked: format!("HEXCAL_CHROMIUM, then {} on the PATH", CHROMIUM_NAMES.join(", ")),
    })?;
    let partial = crate::output::rundir::partial(pdf);
    let profile = std::env::temp_dir().join(format!("hexcal-chromium-{}", std::process::id()));
    let fail = |reason: String| ReportError::Print { pdf: pdf.to_path_buf(), chromium: chromium.clone(), reason };
    // Chromium's messages go to a file, not a pipe: a pipe that fills would stop it.
    let log = crate::output::rundir::partial(&pdf_source(pdf).with_extension("log"));
    let log_file = std::fs::File::create(&log).map_err(OutputError::io("creating", &log))?;
    // Its own process group: stopped, the browser's helper processes go with it.
    let status = Command::new(&chromium)
        .process_group(0)
        .args(headless_flags(&profile))
        .arg("--no-pdf-header-footer")
        .arg(format!("--print-to-pdf={}", partial.display()))
        .arg(file_url(html)?)
        .stdout(std::process::Stdio::null())
        .stderr(log_file)
        .spawn()
        .map_err(Stopped::from)
        .and_then(|child| wait_for(child, timeout_s));
    let messages = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_file(&log);
    let _ = std::fs::remove_dir_all(&profile);
    let written = std::fs::read(&partial).map(|b| b.starts_with(b"%PDF")).unwrap_or(false);
    if !status.as_ref().is_ok_and(std::process::ExitStatus::success) || !written {
        let _ = std::fs::remove_file(&partial);
        let last = messages.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no output");
        return Err(match status {
            Err(Stopped::Signal(signal)) => ReportError::Interrupted { signal, browser: true },
            Err(Stopped::Failed(e)) => fail(e),
            Ok(status) => fail(format!("{status} ({last})")),
        });
    }
    if let Err(e) = check_signal() {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    Ok(())
}

/// Why the browser's run ended without its exit status.
enum Stopped {
    /// SIGINT or SIGTERM came: the browser was stopped.
    Signal(i32),
    /// It could not be run or waited for, or took too long: what happened.
    Failed(String),
}

impl From<std::io::Error> for Stopped {
    fn from(e: std::io::Error) -> Self {
        Self::Failed(e.to_string())
    }
}

/// Stops `child` and its process group (the browser's helpers), and reaps it.
fn stop(child: &mut std::process::Child) {
    let group = rustix::process::Pid::from_child(child);
    let _ = rustix::process::kill_process_group(group, rustix::process::Signal::KILL);
    let _ = child.kill();
    let _ = child.wait();
}

/// Waits for `child` at most `timeout_s` seconds; past it, or when SIGINT or SIGTERM is
/// caught, stops it.
fn wait_for(mut child: std::process::Child, timeout_s: u64) -> Result<std::process::ExitStatus, Stopped> {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(timeout_s);
    loop {
        if let Some(signal) = crate::output::signals::caught() {
            stop(&mut child);
            return Err(Stopped::Signal(signal));
        }
        if let Some(status) = child.try_wait()? {
            return Ok(status);
        }
        if std::time::Instant::now() >= deadline {
            stop(&mut child);
            return Err(Stopped::Failed(format!("no PDF after {timeout_s} s (--pdf-timeout-s): stopped")));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Writes the report `args` asks for: the HTML, and the PDF printed from it (from a
/// temporary HTML file when only the PDF is asked for).
///
/// # Errors
/// [`ReportError`].
pub fn deliver(args: &ReportTargets, report: &Report<'_>) -> Result<(), ReportError> {
    if let Some(html) = &args.report {
        write(html, report)?;
        outln!("report written to {}", html.display());
    }
    if let Some(pdf) = &args.pdf {
        print_report(args.report.as_deref(), args.pdf_timeout_s, report, pdf)?;
        crate::output::rundir::commit(pdf)?;
        outln!("report printed to {}", pdf.display());
    }
    Ok(())
}

/// The temporary HTML `--pdf FILE` prints from when no `--report` is asked for.
#[must_use]
pub fn pdf_source(pdf: &Path) -> PathBuf {
    let mut name = pdf.as_os_str().to_owned();
    name.push(".source.html");
    PathBuf::from(name)
}

/// Refuses `--pdf` when there is no Chromium to print it with: a check a command makes
/// before its work.
///
/// # Errors
/// [`ReportError::NoChromium`].
pub fn check_printer(args: &ReportTargets) -> Result<(), ReportError> {
    if args.pdf.is_some() && find_chromium().is_none() {
        return Err(ReportError::NoChromium {
            looked: format!("HEXCAL_CHROMIUM, then {} on the PATH", CHROMIUM_NAMES.join(", ")),
        });
    }
    Ok(())
}

/// Prints the report to the partial name of `pdf`: from `html` (`--report`'s, written) when
/// given, else from a temporary HTML file, removed after.
pub(super) fn print_report(
    html: Option<&Path>,
    timeout_s: u64,
    report: &Report<'_>,
    pdf: &Path,
) -> Result<(), ReportError> {
    let (html, temporary) = match html {
        Some(h) => (h.to_path_buf(), false),
        None => {
            let h = pdf_source(pdf);
            if let Err(e) = write(&h, report) {
                let _ = std::fs::remove_file(crate::output::rundir::partial(&h));
                return Err(e.into());
            }
            (h, true)
        }
    };
    let printed = print_pdf_partial(&html, pdf, timeout_s);
    if temporary {
        let _ = std::fs::remove_file(&html);
    }
    printed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_signal_names_the_browser_only_when_one_was_stopped() {
        let pdf = ReportError::Interrupted { signal: 15, browser: true }.to_string();
        assert!(pdf.contains("the browser was stopped and the run's partial files removed"), "{pdf}");
        let html = ReportError::Interrupted { signal: 15, browser: false }.to_string();
        assert!(html.ends_with(": the run's partial files removed") && !html.contains("browser"), "{html}");
    }
}
