//! `--report FILE.html` and `--pdf FILE.pdf` of `hexcal simulate` and `hexcal calibrate`: the
//! report (`crate::output::html`) written, and printed to PDF by headless Chromium when it is
//! installed (docs/REPORT.md).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::output::error::OutputError;
use crate::output::html::{Report, write};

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
}

impl ReportArgs {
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
/// [`ReportError::NoChromium`], [`ReportError::Print`].
pub fn print_pdf(html: &Path, pdf: &Path) -> Result<(), ReportError> {
    let chromium = find_chromium().ok_or_else(|| ReportError::NoChromium {
        looked: format!("HEXCAL_CHROMIUM, then {} on the PATH", CHROMIUM_NAMES.join(", ")),
    })?;
    let partial = crate::output::rundir::partial(pdf);
    let profile = std::env::temp_dir().join(format!("hexcal-chromium-{}", std::process::id()));
    let fail = |reason: String| ReportError::Print { pdf: pdf.to_path_buf(), chromium: chromium.clone(), reason };
    let out = Command::new(&chromium)
        .args(headless_flags(&profile))
        .arg("--no-pdf-header-footer")
        .arg(format!("--print-to-pdf={}", partial.display()))
        .arg(file_url(html)?)
        .output()
        .map_err(|e| fail(e.to_string()))?;
    let _ = std::fs::remove_dir_all(&profile);
    let written = std::fs::read(&partial).map(|b| b.starts_with(b"%PDF")).unwrap_or(false);
    if !out.status.success() || !written {
        let _ = std::fs::remove_file(&partial);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no output");
        return Err(fail(format!("{} ({last})", out.status)));
    }
    crate::output::rundir::commit(pdf)?;
    Ok(())
}

/// Writes the report `args` asks for: the HTML, and the PDF printed from it (from a
/// temporary HTML file when only the PDF is asked for).
///
/// # Errors
/// [`ReportError`].
pub fn deliver(args: &ReportArgs, report: &Report<'_>) -> Result<(), ReportError> {
    if let Some(html) = &args.report {
        write(html, report)?;
        println!("report written to {}", html.display());
    }
    if let Some(pdf) = &args.pdf {
        let (html, temporary) = match &args.report {
            Some(h) => (h.clone(), false),
            None => {
                let mut name = pdf.as_os_str().to_owned();
                name.push(".source.html");
                let h = PathBuf::from(name);
                write(&h, report)?;
                (h, true)
            }
        };
        let printed = print_pdf(&html, pdf);
        if temporary {
            let _ = std::fs::remove_file(&html);
        }
        printed?;
        println!("report printed to {}", pdf.display());
    }
    Ok(())
}
