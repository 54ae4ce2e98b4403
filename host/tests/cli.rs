//! The `hexcal` command line: bad inputs give a clear error and a non-zero exit; the export
//! writes the documented schema.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::process::Command;

fn hexcal(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hexcal-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn zero_trials_is_refused() {
    let (ok, _, err) = hexcal(&["simulate", "--trials", "0"]);
    assert!(!ok);
    assert!(err.contains("--trials must be at least 1"), "{err}");
}

#[test]
fn a_bad_machine_file_names_the_key_and_line() {
    let (ok, text, _) = hexcal(&["machine"]);
    assert!(ok);
    let path = temp("bad.toml");
    std::fs::write(&path, text.replace("table_grid = 4", "table_gird = 4")).unwrap();
    let (ok, _, err) = hexcal(&["budget", "--machine", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("table_gird") && err.contains("line"), "{err}");
    std::fs::write(&path, "this is = not [toml").unwrap();
    let (ok, _, err) = hexcal(&["simulate", "--trials", "10", "--machine", path.to_str().unwrap()]);
    assert!(!ok && err.starts_with("hexcal: machine file"), "{err}");
    let (ok, _, err) = hexcal(&["simulate", "--machine", "/nonexistent/machine.toml"]);
    assert!(!ok && err.contains("cannot read machine file"), "{err}");
}

#[test]
fn an_impossible_plan_is_refused() {
    let (_, text, _) = hexcal(&["machine"]);
    let path = temp("reach.toml");
    std::fs::write(&path, text.replace("sweep_reach_mm = 200.0", "sweep_reach_mm = 20000.0")).unwrap();
    let (ok, _, err) = hexcal(&["simulate", "--trials", "10", "--machine", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("sweep of strut"), "{err}");
}

#[test]
fn budget_prints_the_papers_tables() {
    let (ok, out, _) = hexcal(&["budget"]);
    assert!(ok);
    assert!(out.contains("Table 1") && out.contains("0.016") && out.contains("0.015"), "{out}");
}

#[test]
fn a_bad_shard_is_refused() {
    let (ok, _, err) = hexcal(&["simulate", "--shard", "3/3"]);
    assert!(!ok);
    assert!(err.contains("need 0 ≤ k < n"), "{err}");
    let (ok, _, err) = hexcal(&["simulate", "--shard", "0/3", "--trials", "30"]);
    assert!(!ok);
    assert!(err.contains("give --out DIR"), "{err}");
}

#[test]
fn export_writes_the_documented_schema() {
    let path = temp("dataset.json");
    let (ok, _, err) = hexcal(&["simulate", "--export-dataset", path.to_str().unwrap()]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["schema"], "hexcal-dataset/3");
    assert_eq!(v["sweeps"].as_array().unwrap().len(), 6);
    assert_eq!(v["sweeps"][0].as_array().unwrap().len(), 24);
    assert_eq!(v["true_parameters"].as_array().unwrap().len(), 47);
    assert_eq!(v["home"].as_array().unwrap().len(), 10);
    // Schema 2 carries the procedure: from it alone an independent tool places every platform
    // gauge reading (physical pose · gauge point in S, into the station's frame).
    let p = &v["procedure"];
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    let vec3 = |x: &serde_json::Value| [f(&x[0]), f(&x[1]), f(&x[2])];
    let mut worst = 0.0_f64;
    for strut in 0..6 {
        let station = &p["stations"][p["sweep_station"][strut].as_u64().unwrap() as usize];
        let rot = |i: usize, j: usize| f(&station["rotation"][i][j]);
        let t = vec3(&station["translation_mm"]);
        for (k, pause) in p["sweeps"][strut].as_array().unwrap().iter().enumerate() {
            let pos = vec3(&pause["physical"]["xyz_mm"]);
            let [a, b, c] = vec3(&pause["physical"]["abc_deg"]).map(f64::to_radians);
            // R = Rz(C)·Ry(B)·Rx(A)
            let (sa, ca, sb, cb, sc, cc) = (a.sin(), a.cos(), b.sin(), b.cos(), c.sin(), c.cos());
            let r = [
                [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
                [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
                [-sb, cb * sa, cb * ca],
            ];
            for g in 0..3 {
                let s = vec3(&p["platform_gauge_points_s_mm"][g]);
                let m: Vec<f64> = (0..3).map(|i| pos[i] + (0..3).map(|j| r[i][j] * s[j]).sum::<f64>()).collect();
                // p_meas = Rᵀ·(p_M − t)
                let meas: Vec<f64> = (0..3).map(|j| (0..3).map(|i| rot(i, j) * (m[i] - t[i])).sum()).collect();
                let want = vec3(&v["sweeps"][strut][k]["platform_points_mm"][g]);
                worst = worst.max((0..3).map(|i| (meas[i] - want[i]).abs()).fold(0.0, f64::max));
            }
        }
    }
    assert!(worst < 1e-9, "gauge readings rebuilt from the procedure differ by {worst:e} mm");
    assert_eq!(p["sweeps"][3].as_array().unwrap().len(), 24);
    assert!(p["gauge_fixture_mm"].as_f64().unwrap() > 0.0 && p["home_pose_per_length"][5][5].is_number());
}

/// A ball bar the machine cannot reach, and linear travels beyond the stroke: the run
/// completes (no panic after the outputs are written), says which tests could not run, and
/// writes every file.
#[test]
fn unreachable_acceptance_tests_are_reported_not_a_crash() {
    let (_, text, _) = hexcal(&["machine"]);
    for (name, from, to) in [
        ("ballbar.toml", "ball_bar_radius_mm = 150.0", "ball_bar_radius_mm = 340.0"),
        ("travel.toml", "linear_half_travel_mm = 200.0", "linear_half_travel_mm = 5000.0"),
    ] {
        assert!(text.contains(from), "{from}");
        let path = temp(name);
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let out = temp(&format!("{name}.out"));
        let (ok, stdout, err) = hexcal(&[
            "simulate",
            "--trials",
            "30",
            "--no-contributions",
            "--machine",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{name}: {err}");
        assert!(stdout.contains("could not run in 30 of the calibrated trials"), "{name}: {stdout}");
        // The header counts every trial; only the test that could not run is reported.
        assert!(stdout.contains("30 calibrated trials, 30 with the nominal model)"), "{name}: {stdout}");
        assert!(!stdout.contains("with the nominal model ("), "{name}: {stdout}");
        assert!(stdout.contains("over 30 trials, 0 failed"), "{name}: {stdout}");
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(summary.contains("\"not_run\""), "{name}");
    }
}

/// The column lists docs/OUTPUT.md gives are the headers the files are written with.
#[test]
fn the_documented_csv_headers_are_the_written_ones() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/OUTPUT.md")).unwrap();
    let documented = |file: &str| -> String {
        let row = doc.lines().find(|l| l.starts_with(&format!("| `{file}`"))).unwrap();
        let after = row.split("columns `").nth(1).unwrap();
        after.split('`').next().unwrap().to_owned()
    };
    let out = temp("headers");
    let (ok, _, err) = hexcal(&["simulate", "--trials", "40", "--no-contributions", "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    for file in ["parameters.csv", "acceptance.csv", "map.csv"] {
        let written = std::fs::read_to_string(out.join(file)).unwrap();
        assert_eq!(written.lines().next().unwrap(), documented(file), "{file}");
    }
    let correlation = std::fs::read_to_string(out.join("correlation.csv")).unwrap();
    assert!(correlation.starts_with(&format!("{},base0.x,", documented("correlation.csv"))));
    for file in ["residuals.bin", "acceptance.bin", "trials.bin", "failures.json", "summary.json", "machine.toml"] {
        assert!(out.join(file).exists(), "{file}");
        assert!(doc.contains(&format!("`{file}`")), "{file} undocumented");
    }
}

/// Options out of range, or that would do nothing in their combination, are refused naming
/// the option; sizes that drive work or memory have limits.
#[test]
fn meaningless_or_unbounded_options_are_refused() {
    let out = temp("combo");
    let out = out.to_str().unwrap();
    for (args, expect) in [
        (vec!["simulate", "--trials", "1"], "--trials 1 gives no standard uncertainty"),
        (vec!["simulate", "--trials", "20000000"], "--shard k/n"),
        (vec!["simulate", "--trials", "2000000"], "without --out would hold every trial in memory"),
        (vec!["simulate", "--adaptive", "--shard", "0/2", "--out", out], "--shard and --adaptive"),
        (vec!["simulate", "--export-dataset", "/tmp/x.json", "--out", out], "--export-dataset writes only the dataset"),
        (vec!["simulate", "--threads", "0"], "--threads must be at least 1"),
        (vec!["simulate", "--threads", "100000000"], "--threads 100000000 is more than 256"),
        (vec!["bench", "--trials", "0"], "at least 1"),
        (vec!["bench", "--repeat", "0"], "at least 1"),
        (vec!["machine", "--machine", "/dev/zero"], "longer than 1048576 bytes"),
    ] {
        let (ok, _, err) = hexcal(&args);
        assert!(!ok, "{args:?} was accepted");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

/// `hexcal machine` runs the checks a run makes before its first trial: a plan the machine
/// cannot execute is refused there too, and sizes beyond their limits are refused.
#[test]
fn machine_validates_what_simulate_validates() {
    let (_, text, _) = hexcal(&["machine"]);
    for (name, from, to, expect) in [
        ("reach2.toml", "sweep_reach_mm = 200.0", "sweep_reach_mm = 20000.0", "sweep of strut"),
        ("points.toml", "ball_bar_points = 360", "ball_bar_points = 1000000000", "tests.ball_bar_points"),
        ("runs.toml", "linear_runs = 5", "linear_runs = 1000000000", "tests.linear_runs"),
        ("targets.toml", "linear_targets = 11", "linear_targets = 100000", "tests.linear_targets"),
    ] {
        assert!(text.contains(from), "{from}");
        let path = temp(name);
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let (ok, _, err) = hexcal(&["machine", "--machine", path.to_str().unwrap()]);
        assert!(!ok && err.contains(expect), "{name}: {err}");
    }
}

/// Fewer trials than the interval ends need: a warning, not silence.
#[test]
fn few_trials_are_warned_about() {
    let (ok, _, err) = hexcal(&["simulate", "--trials", "50", "--no-contributions", "--no-acceptance"]);
    assert!(ok, "{err}");
    assert!(err.contains("warning: 50 trials") && err.contains("2000"), "{err}");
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

/// `hexcal export block` writes the controller's parameter block; `--read` checks and prints
/// one, and refuses a corrupt one.
#[test]
fn the_parameter_block_is_written_and_read_back() {
    let path = temp("machine.blk");
    let (ok, out, err) = hexcal(&["export", "block", "-o", path.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("written to") && out.contains("rounding to f32"), "{out}");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), hexcal_core::block::BLOCK_LEN);
    let (ok, out, err) = hexcal(&["export", "block", "--read", path.to_str().unwrap()]);
    assert!(ok && out.contains("layout version 2") && out.contains("platform-below-base"), "{err}");
    let mut bad = bytes.clone();
    bad[100] ^= 0x01;
    let corrupt = temp("corrupt.blk");
    std::fs::write(&corrupt, &bad).unwrap();
    let (ok, _, err) = hexcal(&["export", "block", "--read", corrupt.to_str().unwrap()]);
    assert!(!ok && err.contains("corrupt"), "{err}");
    let long = temp("long.blk");
    std::fs::write(&long, [bytes.as_slice(), &[0u8; 10]].concat()).unwrap();
    let (ok, _, err) = hexcal(&["export", "block", "--read", long.to_str().unwrap()]);
    assert!(!ok && err.contains("bytes, expected"), "{err}");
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

#[test]
fn the_iso_9283_figures_are_written_with_their_units() {
    let out = temp("iso9283");
    let _ = std::fs::remove_dir_all(&out);
    let (ok, stdout, err) =
        hexcal(&["simulate", "--trials", "40", "--no-contributions", "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(stdout.contains("pose_P5.RP_c_rad") && stdout.contains("µrad for _rad"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("acceptance.csv")).unwrap();
    assert!(csv.contains("calibrated,pose_P1.AP,mm,40,") && csv.contains("nominal,pose_P3.AP_b_rad,rad,40,"), "{csv}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"pose_P2.RP\""), "summary.json lacks the pose figures");
}

#[test]
fn the_workspace_map_is_written_with_its_worst_pose() {
    let out = temp("map");
    let _ = std::fs::remove_dir_all(&out);
    let (ok, stdout, err) =
        hexcal(&["simulate", "--trials", "100", "--no-contributions", "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(stdout.contains("Workspace map: 900 grid poses (0 left out), 100 trials"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 900);
    assert!(csv.lines().nth(1).unwrap().starts_with("calibrated,-200,-200,250,0,0,0,100,"), "{csv}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let worst = &summary["map"]["calibrated"]["worst_p95_mm"];
    assert!(worst["value"].as_f64().unwrap() > 0.0 && worst["pose"]["position_mm"].is_array(), "{worst}");
    for label in ["level", "A+15", "A-15", "B+15", "B-15", "C-30", "C-15", "C+15", "C+30"] {
        let svg = std::fs::read_to_string(out.join(format!("map_{label}.svg"))).unwrap();
        assert!(svg.contains("calibrated, z = 550 mm") && svg.contains("nominal, z = 250 mm"), "{label}");
    }
}
