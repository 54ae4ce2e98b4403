//! The `hexcal` command line: bad inputs give a clear error and a non-zero exit; the export
//! writes the documented schema.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hexcal;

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
        assert!(stdout.contains("30 calibrated trials, 30 with the nominal model)."), "{name}: {stdout}");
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

#[test]
fn the_error_model_is_printed_chosen_and_recorded() {
    let (ok, text, _) = hexcal(&["budget"]);
    assert!(ok);
    assert!(text.starts_with("Error model: paper"), "{text}");
    assert!(text.contains("repeatable (joint direction)") && text.contains("drift (measurement clock)"), "{text}");
    assert!(text.contains("not applied by the paper model"), "{text}");
    let (ok, machine, _) = hexcal(&["machine"]);
    assert!(ok && machine.contains("error_model = \"paper\"") && machine.contains("character = \"joint_form\""));
    let path = temp("physical.toml");
    std::fs::write(&path, machine.replace("error_model = \"paper\"", "error_model = \"physical\"")).unwrap();
    let (ok, text, _) = hexcal(&["budget", "--machine", path.to_str().unwrap()]);
    assert!(ok && text.starts_with("Error model: physical"), "{text}");
    let out = temp("physical-run");
    let args = ["simulate", "--trials", "20", "--no-contributions", "--no-acceptance", "--error-model", "physical"];
    let (ok, text, err) = hexcal(&[&args[..], &["--out", out.to_str().unwrap(), "--force"]].concat());
    assert!(ok, "{err}");
    assert!(text.contains("\nError model: physical"), "{text}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"preset\": \"physical\"") && summary.contains("\"sampled_as\": \"repeatable (strut load)\"")
    );
    // A working cone narrower than the plan's joint directions is refused, naming the key.
    std::fs::write(&path, machine.replace("joint_cone_half_angle_deg = 45.0", "joint_cone_half_angle_deg = 1.0"))
        .unwrap();
    let (ok, _, err) =
        hexcal(&["simulate", "--trials", "20", "--error-model", "physical", "--machine", path.to_str().unwrap()]);
    assert!(!ok && err.contains("budget.physical.joint_cone_half_angle_deg = 1°"), "{err}");
}

#[test]
fn error_model_both_is_refused_with_options_it_cannot_serve() {
    let (ok, _, err) = hexcal(&["simulate", "--trials", "20", "--error-model", "both", "--method", "both"]);
    assert!(!ok && err.contains("--error-model both runs two fixed whole runs"), "{err}");
    let (ok, _, err) = hexcal(&["simulate", "--error-model", "warm"]);
    assert!(!ok && err.contains("warm"), "{err}");
}

#[test]
fn calibrate_takes_the_error_model_and_records_it() {
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let out = temp("calibrate-physical");
    let (ok, _, err) = hexcal(&[
        "calibrate",
        sample,
        "--no-monte-carlo",
        "--judge-trials",
        "100",
        "--error-model",
        "physical",
        "--force",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let recorded = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| std::fs::read_to_string(e.unwrap().path()).ok())
        .any(|text| text.contains("error_model = \"physical\""));
    assert!(recorded, "no machine file in {} records the physical model", out.display());
}
