//! `hexcal calibrate --method simultaneous|both` and the output directory: the pose set's
//! program out, perfect pose-set data returning the truth, incomplete pose sets refused, the
//! shipped sample's two calibrations agreeing, and `--force` over an interrupted calibration.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod calibrate_support;

use calibrate_support::{dir, hexcal, largest_difference, parameters, s, truth};

#[test]
fn force_over_an_interrupted_calibration_leaves_no_stale_monte_carlo() {
    let d = dir("stale");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let out = d.join("a");
    let mc = ["calibrate", sample, "--out", s(&out), "--trials", "200", "--no-acceptance", "--judge-trials", "100"];
    let (ok, _, err) = hexcal(&mc);
    assert!(ok, "{err}");
    // Interrupted in the Monte Carlo: the calibration's own files not yet written, the
    // directory still running.
    for f in ["calibrated.toml", "measured.toml", "calibration.json", "parameters.csv", "residuals.csv", "machine.blk"]
    {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let state = out.join("run-state.json");
    std::fs::write(&state, std::fs::read_to_string(&state).unwrap().replace("complete", "running")).unwrap();
    let again = ["calibrate", sample, "--out", s(&out), "--no-monte-carlo"];
    let (ok, _, err) = hexcal(&again);
    assert!(!ok && err.contains("holds"), "{err}");
    let (ok, _, err) = hexcal(&[&again[..], &["--force"]].concat());
    assert!(ok, "{err}");
    assert!(!out.join("montecarlo").exists(), "the earlier Monte Carlo stayed");
    assert!(std::fs::read_to_string(&state).unwrap().contains("complete"));
    // A montecarlo/ that is not hexcal's is not removed.
    std::fs::create_dir_all(out.join("montecarlo")).unwrap();
    std::fs::write(out.join("montecarlo/notes.txt"), "mine").unwrap();
    let (ok, _, err) = hexcal(&[&again[..], &["--force"]].concat());
    assert!(!ok && err.contains("notes.txt, a file hexcal did not write: --force removes only"), "{err}");
    assert!(out.join("montecarlo/notes.txt").exists());
}

#[test]
fn plan_export_writes_the_pose_set_and_one_program_for_both_methods() {
    let d = dir("plan-poses");
    let (ok, out, err) = hexcal(&["plan", "export", "--method", "simultaneous", "--out", s(&d.join("sim"))]);
    assert!(ok, "{err}");
    assert!(out.contains("75 stops, 220 points"), "{out}");
    let stops = std::fs::read_to_string(d.join("sim/stops.csv")).unwrap();
    assert!(stops.contains("\"pose set, pose 1 of 60: read the six strut displacements\",yes,0.0000,0.0000,400.0000,"));
    let g = std::fs::read_to_string(d.join("sim/program.ngc")).unwrap();
    assert!(g.contains("(MSG, STOP 3 station 0: measure POSE.01.PR1 POSE.01.PR2 POSE.01.PR3)"), "{g}");
    assert!(!g.contains("SWEEP") && !g.contains("HOME.") && !g.contains("ST1."));
    let (ok, out, err) = hexcal(&["plan", "export", "--method", "both", "--out", s(&d.join("both"))]);
    assert!(ok, "{err}");
    assert!(out.contains("230 stops, 973 points"), "{out}");
    let points = std::fs::read_to_string(d.join("both/points.csv")).unwrap();
    for name in ["POSE.60.PR3,", "SWEEP5.24.PR3,", "HOME.10.PR1,", "SPINDLE.12,"] {
        assert_eq!(points.matches(name).count(), 1, "{name}");
    }
}

#[test]
fn perfect_pose_set_data_through_calibrate_simultaneous_returns_the_truth() {
    let d = dir("simultaneous-perfect");
    let csv = d.join("perfect.csv");
    let args = ["plan", "simulate", "--method", "simultaneous", "--no-errors", "-o", s(&csv), "--units", "in"];
    assert!(hexcal(&[&args[..], &["--shuffle", "3"]].concat()).0);
    let truth = truth(&d);
    let (ok, out, err) =
        hexcal(&["calibrate", s(&csv), "--method", "simultaneous", "--out", s(&d.join("a")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    assert!(out.contains("Simultaneous identification from 60 measured poses"), "{out}");
    assert!(out.contains("pose-set length 5"), "{out}");
    let vs_truth = largest_difference(&parameters(&d.join("a")), &truth);
    // The dataset's pose set calibrates the same way.
    let dataset = d.join("dataset.json");
    let (ok, _, err) =
        hexcal(&["calibrate", s(&dataset), "--method", "simultaneous", "--out", s(&d.join("b")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    let dataset_vs_truth = largest_difference(&parameters(&d.join("b")), &truth);
    println!("simultaneous, perfect data: CSV vs truth {vs_truth:e} mm, dataset vs truth {dataset_vs_truth:e} mm");
    assert!(vs_truth <= 1e-9 && dataset_vs_truth <= 1e-9, "{vs_truth:e} {dataset_vs_truth:e}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/calibration.json")).unwrap()).unwrap();
    assert_eq!(json["method"], "simultaneous");
    assert_eq!(json["identification"].as_array().unwrap().len(), 6);
    // A dataset whose displacement readings are not this machine file's commanded ones (made
    // with another pose set) is refused, not identified against the program's displacements.
    let mut other: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&dataset).unwrap()).unwrap();
    let d3 = other["poses"][3]["displacements_mm"][2].as_f64().unwrap();
    other["poses"][3]["displacements_mm"][2] = serde_json::json!(d3 + 0.01);
    let edited = d.join("other.json");
    std::fs::write(&edited, serde_json::to_string(&other).unwrap()).unwrap();
    let (ok, _, err) =
        hexcal(&["calibrate", s(&edited), "--method", "simultaneous", "--out", s(&d.join("c")), "--no-monte-carlo"]);
    assert!(!ok, "a dataset of another pose set was calibrated");
    assert!(
        err.contains("poses[3].displacements_mm differs from the commanded displacements of pose 4")
            && err.contains("1.000e-2 mm"),
        "{err}"
    );
    assert!(!d.join("c").exists(), "nothing written");
}

#[test]
fn a_pose_set_measurement_is_refused_when_incomplete_too_short_or_for_the_other_method() {
    let d = dir("simultaneous-refused");
    let csv = d.join("perfect.csv");
    assert!(hexcal(&["plan", "simulate", "--method", "simultaneous", "--no-errors", "-o", s(&csv)]).0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let run = |name: &str, keep: &dyn Fn(&str) -> bool, extra: &[&str]| {
        let file = d.join(name);
        let kept: String = text.lines().filter(|l| keep(l)).map(|l| format!("{l}\n")).collect();
        std::fs::write(&file, kept).unwrap();
        let out = d.join(format!("out-{name}"));
        let args = ["calibrate", s(&file), "--method", "simultaneous", "--out", s(&out), "--no-monte-carlo"];
        hexcal(&[&args[..], extra].concat())
    };
    let (ok, _, err) = run("incomplete.csv", &|l| !l.starts_with("POSE.05.PR2,"), &[]);
    assert!(!ok && err.contains("pose 5 of the pose set is incomplete: POSE.05.PR2 not measured"), "{err}");
    let short = |l: &str| !l.starts_with("POSE.") || l[5..7].parse::<usize>().is_ok_and(|p| p <= 7);
    let (ok, _, err) = run("short.csv", &short, &[]);
    assert!(!ok && err.contains("pose set (poses): 7 measured, at least 8 needed"), "{err}");
    let (ok, out, err) = run("excluded.csv", &|_| true, &["--exclude", "POSE.05.PR1", "--exclude", "SWEEP2.10.G1"]);
    assert!(ok, "{err}");
    assert!(out.contains("left out: pose 5 of the pose set: excluded with POSE.05.PR1 (--exclude)"), "{out}");
    assert!(out.contains("left out: --exclude SWEEP2.10.G1: not used by this method"), "{out}");
    assert!(out.contains("Simultaneous identification from 59 measured poses"), "{out}");
    let (ok, _, err) = run("typo.csv", &|_| true, &["--exclude", "POSE.99.PR1"]);
    assert!(!ok && err.contains("--exclude POSE.99.PR1: not a point of the measurement program"), "{err}");
    // The pose set alone cannot be calibrated sequentially (it has no station 1, no sweeps).
    let (ok, _, err) = hexcal(&["calibrate", s(&csv), "--out", s(&d.join("seq")), "--no-monte-carlo"]);
    assert!(!ok && err.contains("station 1's R gauge points is incomplete: ST1.R1, ST1.R2, ST1.R3"), "{err}");
}

#[test]
fn the_shipped_samples_two_calibrations_agree_within_their_uncertainties() {
    let d = dir("both");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv");
    let out = d.join("cal");
    let args = ["--trials", "1000", "--judge-trials", "200", "--no-acceptance"];
    let (ok, stdout, err) = hexcal(&[&["calibrate", sample, "--method", "both", "--out", s(&out)][..], &args].concat());
    assert!(ok, "{err}");
    assert!(stdout.contains("Sequential against simultaneous calibration"), "{stdout}");
    assert!(stdout.contains("0 of 47 parameters disagree"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("methods.csv")).unwrap();
    assert!(csv.starts_with("name,unit,sequential,simultaneous,difference,"), "{csv}");
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 47);
    for r in &rows {
        let (diff, u_diff): (f64, f64) = (r[4].parse().unwrap(), r[8].parse().unwrap());
        assert!(diff.abs() <= 3.27 * u_diff || (diff.abs() <= 1e-9 && r[10] == "shared"), "{r:?}");
        assert!(r[10] == "yes" || r[10] == "shared", "{r:?}");
    }
    // The methods differ: the joints and initial lengths by hundreds of µm on this sample.
    let largest = rows.iter().map(|r| r[4].parse::<f64>().unwrap().abs()).fold(0.0, f64::max);
    assert!(largest > 0.1, "{largest}");
    assert!(out.join("calibrated.toml").exists() && out.join("simultaneous/calibrated.toml").exists());
    assert!(out.join("simultaneous/montecarlo/trials.bin").exists());
}
