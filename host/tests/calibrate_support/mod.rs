//! What the `hexcal calibrate` test files share: running hexcal, scratch directories, the
//! calibrated parameters of an output directory, the default machine's truth, and the shipped
//! sample edited or refused.
#![allow(dead_code)] // each test file uses its own part
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test support: failures should stop loudly

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs hexcal: its exit status, stdout and stderr.
pub fn hexcal_status(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs hexcal with `env` added: success, stdout and stderr.
pub fn hexcal_env(args: &[&str], env: &[(&str, &str)]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).envs(env.iter().copied()).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn hexcal(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexcal-calibrate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The calibrated parameters of an output directory, by name.
pub fn parameters(out: &Path) -> BTreeMap<String, f64> {
    let text = std::fs::read_to_string(out.join("parameters.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_owned(), f[2].parse().unwrap())
        })
        .collect()
}

pub fn largest_difference(a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>) -> f64 {
    assert_eq!(a.len(), 47);
    a.iter().map(|(k, v)| (v - b[k]).abs()).fold(0.0, f64::max)
}

/// The true parameters of the default machine, from the dataset export.
pub fn truth(d: &Path) -> BTreeMap<String, f64> {
    let path = d.join("dataset.json");
    assert!(hexcal(&["simulate", "--export-dataset", s(&path)]).0);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["true_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_str().unwrap().to_owned(), p[1].as_f64().unwrap()))
        .collect()
}

/// Writes `text` as a measurement file and calibrates it; the error message.
pub fn refused(d: &Path, name: &str, text: &str, extra: &[&str]) -> String {
    let path = d.join(name);
    std::fs::write(&path, text).unwrap();
    let out = d.join(format!("{name}.out"));
    let mut args = vec!["calibrate", s(&path), "--out", s(&out), "--no-monte-carlo"];
    args.extend_from_slice(extra);
    let (ok, _, err) = hexcal(&args);
    assert!(!ok, "{name} was accepted");
    assert!(!out.join("calibration.json").exists(), "{name} left outputs");
    err
}

/// The shipped sample (inches) in mm: every coordinate × 25.4, labelled mm.
pub fn sample_in_mm() -> String {
    let sample = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv")).unwrap();
    sample
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with("name,") {
                return format!("{}\n", l.replace("# units: in", "# units: mm"));
            }
            let mut f: Vec<String> = l.split(',').map(str::to_owned).collect();
            for v in &mut f[1..4] {
                *v = format!("{:e}", v.parse::<f64>().unwrap() * 25.4);
            }
            format!("{}\n", f.join(","))
        })
        .collect()
}

/// `text` with the coordinates of the rows whose name starts with `prefix` changed by `f`.
pub fn edit_rows(text: &str, prefix: &str, f: &dyn Fn([f64; 3]) -> [f64; 3]) -> String {
    text.lines()
        .map(|l| match l.strip_prefix(prefix) {
            Some(_) if !l.starts_with('#') => {
                let mut fields: Vec<String> = l.split(',').map(str::to_owned).collect();
                let p: Vec<f64> = fields[1..4].iter().map(|v| v.parse().unwrap()).collect();
                let q = f([p[0], p[1], p[2]]);
                for k in 0..3 {
                    fields[k + 1] = format!("{:e}", q[k]);
                }
                format!("{}\n", fields.join(","))
            }
            _ => format!("{l}\n"),
        })
        .collect()
}

/// Calibrates `text` (written as `name` in `d`): the exit status must be 3 (flagged), nothing
/// written; the message.
pub fn flagged(d: &Path, name: &str, text: &str, extra: &[&str]) -> String {
    let path = d.join(name);
    std::fs::write(&path, text).unwrap();
    let out = d.join(format!("{name}.out"));
    let mut args = vec!["calibrate", s(&path), "--out", s(&out), "--no-monte-carlo", "--judge-trials", "200"];
    args.extend_from_slice(extra);
    let (code, _, err) = hexcal_status(&args);
    assert_eq!(code, Some(3), "{name}: {err}");
    assert!(!out.exists(), "{name} wrote {}", out.display());
    assert!(err.contains("the calibration is flagged") && err.contains("nothing was written"), "{name}: {err}");
    err
}
