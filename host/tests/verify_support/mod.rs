//! What the `hexcal verify` tests share: the shipped measured tests, the sample calibration
//! (made once per test binary), running `hexcal verify`, and edited copies of the shipped
//! files.
#![allow(dead_code)] // each test file uses its own part
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test support: failures should stop loudly

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::common;

/// The sample tracker measurement.
pub const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
/// The shipped measured test files' directory.
pub const TESTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/tests");

/// The shipped measured test files.
pub fn sample_tests() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(TESTS)
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 10, "{files:?}");
    files
}

/// The shipped file `name`, as an argument.
pub fn shipped(name: &str) -> String {
    Path::new(TESTS).join(name).display().to_string()
}

/// `hexcal calibrate` of the sample measurement into `name` (1,000 trials).
pub fn calibrate(name: &str, machine: Option<&Path>) -> PathBuf {
    let out = common::scratch("verify", name);
    let o = out.display().to_string();
    let mut args = vec!["calibrate", SAMPLE, "--out", &o, "--trials", "1000", "--judge-trials", "200"];
    let m = machine.map(|p| p.display().to_string());
    if let Some(m) = &m {
        args.extend(["--machine", m]);
    }
    let (ok, _, err) = common::hexcal(&args);
    assert!(ok, "{err}");
    out
}

/// The sample's calibration, made once for the tests of a binary that share it.
pub fn sample_calibration() -> &'static Path {
    static CAL: OnceLock<PathBuf> = OnceLock::new();
    CAL.get_or_init(|| calibrate("sample", None))
}

/// The sample calibration's prediction (its `montecarlo/`).
pub fn prediction() -> PathBuf {
    sample_calibration().join("montecarlo")
}

/// A JSON file, read.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The arguments of `hexcal verify FILES --prediction DIR EXTRA…`.
fn verify_args(files: &[String], prediction: &Path, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = vec!["verify".into()];
    args.extend(files.iter().cloned());
    args.extend(["--prediction".into(), prediction.display().to_string()]);
    args.extend(extra.iter().map(|s| (*s).to_string()));
    args
}

/// `hexcal verify FILES --prediction DIR EXTRA…`: (success, stdout, stderr).
pub fn verify(files: &[String], prediction: &Path, extra: &[&str]) -> (bool, String, String) {
    let args = verify_args(files, prediction, extra);
    common::hexcal(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// `hexcal verify FILES --prediction DIR EXTRA…`: (exit status, stdout, stderr).
pub fn verify_status(files: &[String], prediction: &Path, extra: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(verify_args(files, prediction, extra)).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `text` of the shipped file `name` changed by `edit`, written to a scratch file.
pub fn edited(name: &str, edit: impl Fn(&str) -> String) -> String {
    let text = std::fs::read_to_string(Path::new(TESTS).join(name)).unwrap();
    static CASE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let case = CASE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = common::scratch("verify", &format!("bad-{case}-{name}"));
    std::fs::write(&path, edit(&text)).unwrap();
    path.display().to_string()
}

/// `hexcal verify` with `--out OUT` and `extra`, which must be refused saying `says` before
/// anything is printed, with no `--out` directory left behind.
pub fn refused(files: &[String], prediction: &Path, extra: &[&str], says: &str) {
    static CASE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let case = CASE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = common::scratch("verify", &format!("refused-out-{case}"));
    let o = out.display().to_string();
    let mut args = vec!["--out", o.as_str()];
    args.extend(extra);
    let (ok, stdout, err) = verify(files, prediction, &args);
    assert!(!ok && err.contains(says), "{says}: {err}");
    assert!(stdout.is_empty(), "nothing computed before the refusal: {stdout}");
    assert!(!out.exists(), "{says}: --out written");
}

/// `text` with `edit` applied to the data rows (lines starting with `start`).
pub fn rows(text: &str, start: &str, edit: impl Fn(Vec<String>) -> Vec<String>) -> String {
    let row = |l: &str| edit(l.split(',').map(String::from).collect()).join(",");
    text.lines().map(|l| if l.starts_with(start) { row(l) } else { l.to_string() } + "\n").collect()
}

/// The names of the files in `dir`, sorted.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}
