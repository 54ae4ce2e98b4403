//! `hexcal calibrate` on measurements a careful user may still get wrong: a pose set whose
//! simultaneous half is flagged under `--method both` (nothing written, --out unchanged), a
//! file holding the pose set calibrated by the sequential method (its points listed as left
//! out), and a worktable point 50 mm off (named by the checks of the readings, before any
//! parameter); a joint cone too narrow, a directory calibrate may not replace and a report
//! in a missing directory, refused before anything is written.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs hexcal: its exit status, stdout and stderr.
fn hexcal_status(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A shipped sample's text.
fn sample(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/samples").join(name)).unwrap()
}

/// `text` with the z coordinate of point `name` moved by `dz` (in the file's units).
fn moved_z(text: &str, name: &str, dz: f64) -> String {
    let mut found = false;
    let out = text
        .lines()
        .map(|l| {
            let mut f: Vec<String> = l.split(',').map(str::to_owned).collect();
            if f[0] == name {
                found = true;
                f[3] = format!("{:e}", f[3].parse::<f64>().unwrap() + dz);
            }
            format!("{}\n", f.join(","))
        })
        .collect();
    assert!(found, "{name} is not in the sample");
    out
}

/// Every file under `dir` with its bytes, by its path relative to `dir`.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.insert(path.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

/// A short calibration's options.
const SHORT: [&str; 3] = ["--no-monte-carlo", "--judge-trials", "100"];

#[test]
fn a_flagged_pose_set_under_method_both_writes_nothing() {
    let dir = common::scratch("calibrate-intake", "both");
    std::fs::create_dir_all(&dir).unwrap();
    // One pose-set point 2 in (50.8 mm) off: the sequential half, which does not use it,
    // passes; the simultaneous half is flagged.
    let csv = dir.join("pose.csv");
    std::fs::write(&csv, moved_z(&sample("measured-both.csv"), "POSE.11.PR2", 2.0)).unwrap();
    let out = dir.join("out");
    let args = [&["calibrate", s(&csv), "--method", "both", "--out", s(&out)][..], &SHORT].concat();
    let (code, stdout, err) = hexcal_status(&args);
    assert_eq!(code, Some(3), "{err}");
    assert!(!out.exists(), "a flagged run wrote {}", out.display());
    assert!(err.contains("the calibration is flagged"), "{err}");
    assert!(err.contains("the simultaneous identification's half of --method both"), "{err}");
    assert!(err.ends_with("nothing was written\n") && !err.contains("--write-flagged writes"), "{err}");
    assert!(!stdout.contains("calibration written to"), "{stdout}");
    // Over an earlier calibration, with --force: the directory is left exactly as it was.
    let good = sample("measured-both.csv");
    let good_csv = dir.join("good.csv");
    std::fs::write(&good_csv, good).unwrap();
    let (code, _, err) = hexcal_status(&[&["calibrate", s(&good_csv), "--out", s(&out)][..], &SHORT].concat());
    assert_eq!(code, Some(0), "{err}");
    let before = contents(&out);
    let (code, _, err) = hexcal_status(&[&args[..], &["--force"]].concat());
    assert_eq!(code, Some(3), "{err}");
    assert!(err.ends_with("nothing was written\n"), "{err}");
    assert_eq!(contents(&out), before, "the flagged run changed {}", out.display());
}

#[test]
fn a_sequential_calibration_lists_the_pose_set_points_it_leaves_out() {
    let dir = common::scratch("calibrate-intake", "sequential");
    let both = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv");
    let (code, stdout, err) = hexcal_status(&[&["calibrate", both, "--out", s(&dir)][..], &SHORT].concat());
    assert_eq!(code, Some(0), "{err}");
    let line = stdout.lines().find(|l| l.contains("of the pose set")).unwrap_or_else(|| panic!("{stdout}"));
    assert_eq!(
        line,
        "left out: 180 points of the pose set (POSE.11.PR2, POSE.35.PR2, POSE.36.PR2, POSE.27.PR2, POSE.20.PR2, and 175 more): not used by the sequential method (--method simultaneous or both uses them)"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("calibration.json")).unwrap()).unwrap();
    let left_out: Vec<&str> = json["left_out"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(left_out.iter().any(|l| l.starts_with("180 points of the pose set")), "{left_out:?}");
    // The sequential sample has none, and says nothing.
    let seq = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let other = common::scratch("calibrate-intake", "sequential-only");
    let (code, stdout, err) = hexcal_status(&[&["calibrate", seq, "--out", s(&other)][..], &SHORT].concat());
    assert_eq!(code, Some(0), "{err}");
    assert!(!stdout.contains("left out"), "{stdout}");
}

#[test]
fn a_worktable_point_50_mm_off_is_named_by_the_checks_of_the_readings() {
    let dir = common::scratch("calibrate-intake", "table");
    std::fs::create_dir_all(&dir).unwrap();
    // The sample is in inches: 50 mm is 50/25.4 in.
    let csv = dir.join("table.csv");
    std::fs::write(&csv, moved_z(&sample("measured.csv"), "TABLE.05", 50.0 / 25.4)).unwrap();
    let out = dir.join("out");
    let (code, _, err) = hexcal_status(&[&["calibrate", s(&csv), "--out", s(&out)][..], &SHORT].concat());
    assert_eq!(code, Some(3), "{err}");
    assert!(!out.exists());
    assert!(err.contains("1 physical check(s) failed"), "{err}");
    let at = err.find("worktable points against their plane: TABLE.05: ").unwrap_or_else(|| panic!("{err}"));
    let rest = &err[at + "worktable points against their plane: TABLE.05: ".len()..];
    let (distance, rest) = rest.split_once(" mm from the plane of the other 15 worktable points").unwrap();
    let distance: f64 = distance.parse().unwrap();
    assert!((distance - 50.0).abs() < 0.1, "{distance} mm: {err}");
    assert!(rest.starts_with("; possible: within 0."), "{rest}");
    assert!(!err.contains("parameters against"), "the parameters were judged first: {err}");
}

/// The shipped sequential sample.
fn measured() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv").to_owned()
}

#[test]
fn a_joint_cone_too_narrow_is_refused_before_the_judgement_and_leaves_nothing() {
    let dir = common::scratch("calibrate-intake", "cone");
    std::fs::create_dir_all(&dir).unwrap();
    let (_, text, _) = common::hexcal(&["machine"]);
    let narrow: String = text
        .lines()
        .map(|l| if l.starts_with("joint_cone_half_angle_deg") { "joint_cone_half_angle_deg = 5.0" } else { l })
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(narrow, text, "the machine file has no joint cone");
    let machine = dir.join("cone.toml");
    std::fs::write(&machine, narrow).unwrap();
    let sample = measured();
    for extra in [&["--no-monte-carlo"][..], &["--trials", "200"]] {
        let out = dir.join("out");
        let args = ["calibrate", &sample, "--machine", s(&machine), "--error-model", "physical", "--out", s(&out)];
        let (code, stdout, err) = hexcal_status(&[&args[..], extra, &["--judge-trials", "100"]].concat());
        assert_eq!(code, Some(1), "{extra:?}: {err}");
        assert!(err.contains("joint_cone_half_angle_deg = 5°: strut"), "{extra:?}: {err}");
        assert!(!stdout.contains("Fit residuals against the budget") && !out.exists(), "{extra:?}: {stdout}");
    }
    let out = dir.join("sim");
    let (ok, _, err) = common::hexcal(&[
        "simulate",
        "--machine",
        s(&machine),
        "--error-model",
        "physical",
        "--trials",
        "20",
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("joint_cone_half_angle_deg = 5°"), "{err}");
    assert!(!out.exists(), "simulate left {}", out.display());
}

#[test]
fn calibrate_refuses_a_directory_it_may_not_replace_before_the_first_trial() {
    let dir = common::scratch("calibrate-intake", "dirs");
    std::fs::create_dir_all(&dir).unwrap();
    let sample = measured();
    // Another command's run: --force replaces only a calibration's outputs.
    let sim = dir.join("sim");
    let (ok, _, err) =
        common::hexcal(&["simulate", "--trials", "40", "--no-contributions", "--no-acceptance", "--out", s(&sim)]);
    assert!(ok, "{err}");
    let before = contents(&sim);
    let (code, _, err) = hexcal_status(&[&["calibrate", &sample, "--out", s(&sim), "--force"][..], &SHORT].concat());
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("holds another command's run (") && err.contains("summary.json"), "{err}");
    assert!(err.contains("--force replaces only an earlier calibration's outputs"), "{err}");
    assert_eq!(contents(&sim), before, "calibrate --force changed the simulate run");
    // A file of the user's in montecarlo/, with and without --force.
    let user = dir.join("user");
    std::fs::create_dir_all(user.join("montecarlo")).unwrap();
    std::fs::write(user.join("montecarlo/mine.txt"), "mine").unwrap();
    let before = contents(&user);
    for (force, want) in
        [(false, "give another directory, or remove it"), (true, "--force removes only the files hexcal writes")]
    {
        let args = [&["calibrate", &sample, "--out", s(&user), "--trials", "200"][..], &SHORT[1..]].concat();
        let args = if force { [&args[..], &["--force"]].concat() } else { args };
        let (code, _, err) = hexcal_status(&args);
        assert_eq!(code, Some(1), "{err}");
        assert!(err.contains("mine.txt, a file hexcal did not write") && err.contains(want), "{force}: {err}");
        assert_eq!(contents(&user), before, "{force}: the directory changed");
    }
    // The same in the simultaneous half's montecarlo/ (an earlier --method both run).
    let both = dir.join("both");
    std::fs::create_dir_all(both.join("simultaneous/montecarlo")).unwrap();
    std::fs::write(both.join("simultaneous/montecarlo/notes.txt"), "mine").unwrap();
    let before = contents(&both);
    let args = [&["calibrate", &sample, "--out", s(&both), "--trials", "200", "--force"][..], &SHORT[1..]].concat();
    let (code, _, err) = hexcal_status(&args);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("notes.txt, a file hexcal did not write"), "{err}");
    assert_eq!(contents(&both), before, "the simultaneous half's directory changed");
    // A report in a directory that does not exist, inside --out.
    let cr = dir.join("cr");
    let report = cr.join("sub/x.html");
    let (code, _, err) =
        hexcal_status(&[&["calibrate", &sample, "--out", s(&cr), "--report", s(&report)][..], &SHORT].concat());
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("its directory") && err.contains("does not exist"), "{err}");
    assert!(!cr.exists(), "the refused run left {}", cr.display());
}

#[test]
fn a_closed_stdout_leaves_no_half_written_calibration() {
    use std::io::BufRead as _;
    // The summary's heading is printed before the calibration starts and the rest of the
    // output once it is complete: a reader gone after the heading ends the program when the
    // summary is printed (exit status 141), and the calibration it finished is kept whole.
    let dir = common::scratch("calibrate-intake", "closed");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("ch");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(["calibrate", &measured(), "--out", s(&out), "--trials", "200", "--judge-trials", "100"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut lines = std::io::BufReader::new(stdout).lines();
    assert_eq!(lines.next().unwrap().unwrap(), "Summary");
    drop(lines);
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(141), "{err}");
    assert!(!err.contains("panicked") && !err.contains("was removed"), "{err}");
    let state = std::fs::read_to_string(out.join("run-state.json")).unwrap();
    assert!(state.contains("\"complete\"") && out.join("calibration.json").exists(), "{state}");
}
