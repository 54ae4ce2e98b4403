//! The `hexcal` command line's interrupted and split runs: a run killed part way or out of
//! disk leaves nothing that looks complete and resumes to an uninterrupted run's files; shards
//! from a scheduler merge to the single run.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hexcal;
use std::process::Command;

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hexcal-cli-runs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A run killed part way leaves no file that looks complete and a run state saying so; a new
/// run into that directory is refused unless forced, and then completes.
#[test]
fn an_interrupted_run_leaves_nothing_that_looks_complete() {
    let dir = temp("interrupted");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(["simulate", "--trials", "2000000", "--no-contributions", "--no-acceptance", "--out", d])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for the raw stream to start, then a little more, then SIGKILL.
    let started = std::time::Instant::now();
    while !dir.join("trials.bin.partial").exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    for complete_looking in ["summary.json", "parameters.csv", "trials.bin", "failures.json"] {
        assert!(!dir.join(complete_looking).exists(), "{complete_looking} after a kill");
    }
    let state = std::fs::read_to_string(dir.join("run-state.json")).unwrap();
    assert!(state.contains("\"running\""), "{state}");
    // Refused without --force, naming what the directory holds.
    let (ok, _, err) = hexcal(&["simulate", "--trials", "30", "--no-contributions", "--no-acceptance", "--out", d]);
    assert!(!ok && err.contains("holds an interrupted or running run") && err.contains("--force"), "{err}");
    // Forced: the earlier partial files are removed and the run completes.
    let (ok, _, err) =
        hexcal(&["simulate", "--trials", "30", "--no-contributions", "--no-acceptance", "--out", d, "--force"]);
    assert!(ok, "{err}");
    assert!(dir.join("summary.json").exists() && dir.join("trials.bin").exists());
    assert!(!dir.join("trials.bin.partial").exists());
    let state = std::fs::read_to_string(dir.join("run-state.json")).unwrap();
    assert!(state.contains("\"complete\""), "{state}");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// Every file of a directory, by name.
fn files(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// SIGKILL part way, `--resume`, and the directory is byte for byte that of an uninterrupted
/// run with the same options.
#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let (whole, killed) = (temp("resume-whole"), temp("resume-killed"));
    for d in [&whole, &killed] {
        let _ = std::fs::remove_dir_all(d);
    }
    let args = |dir: &std::path::Path| {
        vec![
            "simulate".to_string(),
            "--trials".into(),
            "20000".into(),
            "--seed".into(),
            "9".into(),
            "--no-contributions".into(),
            "--out".into(),
            dir.to_str().unwrap().into(),
        ]
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(args(&killed))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill once the first chunk of 16,384 trials is on disk in every stream: acceptance.bin,
    // written last, records the rows its checksum covers in its header (bytes 40–47).
    let started = std::time::Instant::now();
    let partial = killed.join("acceptance.bin.partial");
    let checked = |bytes: &[u8]| bytes.get(40..48).map_or(0, |b| u64::from_le_bytes(b.try_into().unwrap()));
    while checked(&std::fs::read(&partial).unwrap_or_default()) < 16_384 && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!killed.join("summary.json").exists(), "the run finished before the kill");
    let (ok, out, err) = hexcal(&["simulate", "--resume", killed.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("(resumed)") && out.contains("resuming after the 16384 trials already on disk"), "{out}");
    let refs: Vec<String> = args(&whole);
    let refs: Vec<&str> = refs.iter().map(String::as_str).collect();
    let (ok, _, err) = hexcal(&refs);
    assert!(ok, "{err}");
    let (a, b) = (files(&whole), files(&killed));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs after resuming");
    }
    // A complete run has nothing to resume.
    let (ok, _, err) = hexcal(&["simulate", "--resume", killed.to_str().unwrap()]);
    assert!(!ok && err.contains("nothing to resume"), "{err}");
}

/// n shards as concurrent processes, their indices from the scheduler's variables (SLURM and
/// Kubernetes), merged: every output byte for byte the single run's (the run state aside,
/// which records how the directory was made).
#[test]
fn shards_from_the_scheduler_merge_to_the_single_run() {
    let base = temp("scheduler");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let common = ["simulate", "--trials", "600", "--seed", "3", "--no-contributions"];
    let single = base.join("single");
    let mut args: Vec<&str> = common.to_vec();
    args.extend(["--out", single.to_str().unwrap()]);
    let (ok, _, err) = hexcal(&args);
    assert!(ok, "{err}");
    for (scheduler, envs) in [
        ("slurm", vec![("SLURM_ARRAY_TASK_MIN", 1), ("SLURM_ARRAY_TASK_COUNT", 3)]),
        ("k8s", vec![("HEXCAL_SHARD_COUNT", 3)]),
    ] {
        let pattern = base.join(format!("{scheduler}-{{k}}"));
        let children: Vec<_> = (0..3)
            .map(|k| {
                let mut c = Command::new(env!("CARGO_BIN_EXE_hexcal"));
                c.args(common).args(["--shard", scheduler, "--out", pattern.to_str().unwrap()]);
                for (name, v) in &envs {
                    c.env(name, v.to_string());
                }
                match scheduler {
                    "slurm" => c.env("SLURM_ARRAY_TASK_ID", (k + 1).to_string()),
                    _ => c.env("JOB_COMPLETION_INDEX", k.to_string()),
                };
                c.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap()
            })
            .collect();
        for child in children {
            let out = child.wait_with_output().unwrap();
            assert!(out.status.success(), "{scheduler}: {}", String::from_utf8_lossy(&out.stderr));
        }
        let shards: Vec<String> =
            (0..3).map(|k| base.join(format!("{scheduler}-{k}")).to_string_lossy().into_owned()).collect();
        let merged = base.join(format!("{scheduler}-merged"));
        let mut args = vec!["merge"];
        args.extend(shards.iter().map(String::as_str));
        args.extend(["--out", merged.to_str().unwrap()]);
        let (ok, _, err) = hexcal(&args);
        assert!(ok, "{scheduler}: {err}");
        let (a, mut b) = (files(&single), files(&merged));
        b.remove("run-state.json");
        let mut a = a;
        a.remove("run-state.json");
        assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{scheduler}");
        for (name, bytes) in &a {
            assert!(bytes == &b[name], "{scheduler}: {name} differs from the single run's");
        }
    }
    // A missing variable is named.
    let (ok, _, err) = hexcal(&["simulate", "--trials", "10", "--shard", "k8s", "--out", "/tmp/x-{k}"]);
    assert!(!ok && err.contains("JOB_COMPLETION_INDEX is not set"), "{err}");
}

/// Runs hexcal with every file it writes limited to `kib` KiB (RLIMIT_FSIZE, with SIGXFSZ
/// ignored so that a write past it fails as on a full disk, EFBIG instead of ENOSPC).
fn hexcal_limited(kib: u32, args: &[&str]) -> (bool, String) {
    let script = format!("trap '' XFSZ; ulimit -f {kib}; exec \"$0\" \"$@\"");
    let out = Command::new("bash").arg("-c").arg(script).arg(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// No file of `dir` looks complete but those that are: every output is absent or partial,
/// and the run state says `running`.
fn nothing_looks_complete(dir: &std::path::Path) {
    let state = std::fs::read_to_string(dir.join("run-state.json")).unwrap();
    assert!(state.contains("\"state\": \"running\""), "{state}");
    for name in ["summary.json", "parameters.csv", "acceptance.csv", "correlation.csv", "failures.json"] {
        assert!(!dir.join(name).exists(), "{name} looks complete");
    }
    assert!(!dir.join("columns.partial").exists(), "scratch columns left behind");
}

#[test]
fn a_full_disk_leaves_no_file_that_looks_complete_and_the_run_resumes() {
    // The parameter stream cannot grow past 500 KiB: the run stops with the file named.
    let dir = temp("full-a");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let args = ["simulate", "--trials", "20000", "--no-contributions", "--no-acceptance", "--out", d];
    let (ok, err) = hexcal_limited(500, &args);
    assert!(!ok && err.contains("trials.bin.partial") && err.contains("File too large"), "{err}");
    assert!(!dir.join("trials.bin").exists());
    nothing_looks_complete(&dir);
    // Room again: --resume completes it, with the outputs of an uninterrupted run.
    let (ok, _, err) = hexcal(&["simulate", "--resume", d]);
    assert!(ok, "{err}");
    let whole = temp("full-whole");
    let _ = std::fs::remove_dir_all(&whole);
    let w = whole.to_str().unwrap();
    let (ok, _, err) = hexcal(&["simulate", "--trials", "20000", "--no-contributions", "--no-acceptance", "--out", w]);
    assert!(ok, "{err}");
    for name in ["summary.json", "trials.bin", "parameters.csv", "correlation.csv"] {
        assert_eq!(std::fs::read(dir.join(name)).unwrap(), std::fs::read(whole.join(name)).unwrap(), "{name}");
    }
    // The raw streams (at most 83 KB for 100 trials) fit but the summary (about 320 KB) does
    // not: it stays partial, the run `running`.
    let dir = temp("full-b");
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, err) =
        hexcal_limited(120, &["simulate", "--trials", "100", "--no-contributions", "--out", dir.to_str().unwrap()]);
    assert!(!ok && err.contains("summary.json.partial"), "{err}");
    nothing_looks_complete(&dir);
}
