//! Two compared runs (`--method both`, `--error-model both`) are one run: the first run's
//! directory is `running` until the second run and the comparison are written, and
//! `--resume` of it, interrupted in either run or in the comparison, finishes what is missing
//! and leaves every file byte for byte as an uninterrupted run's.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::{hexcal, scratch};
use hexcal::output::rundir::{self, RunState};
use std::collections::BTreeMap;
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file under `dir` by its path relative to `dir`, with its bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_tree(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// Asserts that `dir` holds exactly the files of `whole`, byte for byte.
fn assert_same_files(whole: &Path, dir: &Path) {
    let (a, b) = (tree(whole), tree(dir));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs after resuming");
    }
}

/// Makes the complete run in `dir` one stopped while its statistics were written: state
/// `running`, the outputs gone but a partial summary, `acceptance.bin` not yet renamed.
fn stop_in_statistics(dir: &Path) {
    rundir::set_state(dir, RunState::Running).unwrap();
    for name in ["parameters.csv", "correlation.csv", "failures.json", "map.csv"] {
        std::fs::remove_file(dir.join(name)).unwrap();
    }
    std::fs::rename(dir.join("summary.json"), dir.join("summary.json.partial")).unwrap();
    std::fs::rename(dir.join("acceptance.bin"), dir.join("acceptance.bin.partial")).unwrap();
}

/// A case: its name, how it stops a complete two-model run, and what the resume says.
type Stop = (&'static str, fn(&Path), &'static str);

#[test]
fn a_two_model_run_stopped_anywhere_resumes_to_the_uninterrupted_outputs() {
    let whole = scratch("compared", "models-whole");
    let args = ["simulate", "--trials", "100", "--seed", "6", "--no-contributions", "--error-model", "both"];
    let (ok, _, err) = hexcal(&[&args[..], &["--out", s(&whole)]].concat());
    assert!(ok, "{err}");
    assert_eq!(rundir::state(&whole), Some(RunState::Complete));
    assert_eq!(rundir::state(&whole.join("physical")), Some(RunState::Complete));
    assert!(whole.join("error_models.csv").exists());
    let cases: [Stop; 3] = [
        (
            "in the paper model's statistics",
            |d| {
                stop_in_statistics(d);
                std::fs::remove_dir_all(d.join("physical")).unwrap();
                std::fs::remove_file(d.join("error_models.csv")).unwrap();
            },
            "starting the second run in",
        ),
        (
            "in the physical model's statistics",
            |d| {
                rundir::set_state(d, RunState::Running).unwrap();
                stop_in_statistics(&d.join("physical"));
                std::fs::remove_file(d.join("error_models.csv")).unwrap();
            },
            "resuming the second run in",
        ),
        (
            "before the comparison",
            |d| {
                rundir::set_state(d, RunState::Running).unwrap();
                std::fs::remove_file(d.join("error_models.csv")).unwrap();
            },
            "resuming the second run in",
        ),
    ];
    for (k, (name, stop, says)) in cases.into_iter().enumerate() {
        let dir = scratch("compared", &format!("models-stopped-{k}"));
        copy_tree(&whole, &dir);
        stop(&dir);
        if dir.join("physical").exists() {
            let (ok, _, err) = hexcal(&["simulate", "--resume", s(&dir.join("physical"))]);
            assert!(!ok && err.contains("the second of two compared runs"), "{name}: {err}");
        }
        let (ok, out, err) = hexcal(&["simulate", "--resume", s(&dir)]);
        assert!(ok, "{name}: {err}");
        assert!(out.contains(says) && out.contains("comparison written to"), "{name}: {out}");
        assert_same_files(&whole, &dir);
        let (ok, _, err) = hexcal(&["simulate", "--resume", s(&dir)]);
        assert!(!ok && err.contains("nothing to resume"), "{name}: {err}");
    }
}

/// SIGKILL while the simultaneous run of `--method both` runs: the sequential run's directory
/// is still `running`, and `--resume` of it finishes both runs and the comparison.
#[test]
fn a_two_method_run_killed_in_its_second_run_is_running_and_resumes() {
    let (whole, killed) = (scratch("compared", "methods-whole"), scratch("compared", "methods-killed"));
    let args = |dir: &Path| {
        ["simulate", "--trials", "300", "--seed", "5", "--no-contributions", "--method", "both", "--out", s(dir)]
            .map(String::from)
    };
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(args(&killed))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let second = killed.join("simultaneous").join(rundir::STATE_FILE);
    let started = std::time::Instant::now();
    while !second.exists() && started.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let first_state = rundir::state(&killed);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(second.exists(), "the second run did not start");
    assert_eq!(first_state, Some(RunState::Running), "the first run's directory while the second runs");
    assert!(!killed.join("methods.csv").exists(), "the run finished before the kill");
    assert_eq!(rundir::state(&killed), Some(RunState::Running));
    let (ok, out, err) = hexcal(&["simulate", "--resume", s(&killed)]);
    assert!(ok, "{err}");
    assert!(out.contains("(resumed)") && out.contains("the second run in"), "{out}");
    assert!(out.contains("comparison written to"), "{out}");
    let whole_args = args(&whole);
    let (ok, _, err) = hexcal(&whole_args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{err}");
    assert_eq!(rundir::state(&killed), Some(RunState::Complete));
    assert_same_files(&whole, &killed);
}
