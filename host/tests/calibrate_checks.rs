//! `hexcal calibrate`'s physical checks: the shipped sample passes them, gross errors of a
//! measurement are flagged and named (exit status 3, nothing written), and `--write-flagged`
//! writes the outputs marked as flagged.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod calibrate_support;

use calibrate_support::{dir, edit_rows, flagged, hexcal, hexcal_status, refused, s, sample_in_mm};

#[test]
fn the_sample_passes_every_physical_check() {
    let d = dir("sample");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let (code, out, err) = hexcal_status(&["calibrate", sample, "--out", s(&d.join("a")), "--no-monte-carlo"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("Physical checks: all 9 passed"), "{out}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("a/calibration.json")).unwrap()).unwrap();
    assert_eq!(json["flagged"], false);
    assert_eq!(json["checks"]["made"].as_array().unwrap().len(), 9);
    assert!(d.join("a/machine.blk").exists() && !d.join("a/machine.blk.flagged").exists());
    // The same measurement in mm passes too.
    let mm = d.join("mm.csv");
    std::fs::write(&mm, sample_in_mm()).unwrap();
    let (code, _, err) = hexcal_status(&["calibrate", s(&mm), "--out", s(&d.join("b")), "--no-monte-carlo"]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn gross_errors_of_a_measurement_are_flagged_and_named() {
    let d = dir("gross");
    let mm = sample_in_mm();
    // A millimetre file labelled m or in: the R triangle is 1,000 or 25.4 times the plan's.
    let err = flagged(&d, "as_m.csv", &mm.replace("# units: mm", "# units: m"), &[]);
    assert!(err.contains("R triangle against the plan: station 0") && err.contains("in mm, read as m"), "{err}");
    let err = flagged(&d, "as_in.csv", &mm.replace("# units: mm", "# units: in"), &[]);
    assert!(err.contains("scale 25.399") && err.contains("these values are in mm, read as in"), "{err}");
    assert!(err.lines().count() < 8, "one line per station, not one per consequence: {err}");
    // One sweep in inches inside the millimetre file.
    let err = flagged(&d, "sweep5.csv", &edit_rows(&mm, "SWEEP5.", &|p| p.map(|v| v / 25.4)), &[]);
    assert!(err.contains("sweep of strut 5") && err.contains("these values are in in, read as mm"), "{err}");
    assert!(!err.contains("strut 4"), "{err}");
    // ST0.R1 50 mm off in z: station 0's R triangle is not station 1's.
    let err = flagged(&d, "r1_50.csv", &edit_rows(&mm, "ST0.R1,", &|p| [p[0], p[1], p[2] + 50.0]), &[]);
    assert!(err.contains("R triangle between stations") && err.contains("likelier culprit ST0.R1"), "{err}");
    // 1 mm in z changes the triangle by 1 µm only: the base joints swept from station 1 move
    // beyond the tolerances, and the point's height above the worktable names it.
    let err = flagged(&d, "r1_1.csv", &edit_rows(&mm, "ST0.R1,", &|p| [p[0], p[1], p[2] + 1.0]), &[]);
    assert!(
        err.contains("parameters against the machine file's tolerances: base3.x (strut 3, swept from station 1)"),
        "{err}"
    );
    assert!(err.contains("ST0.R1 stands 1.0") && err.contains("higher above the worktable"), "{err}");
    // A 50 mm outlier in a strut gauge point: its pose is named before any fit.
    let err = flagged(&d, "g1.csv", &edit_rows(&mm, "SWEEP2.10.G1,", &|p| [p[0] + 50.0, p[1], p[2]]), &[]);
    assert!(err.contains("SWEEP2.10.G1 or SWEEP2.10.G2: G1–G2 106.5"), "{err}");
    // … in a platform gauge point: the point itself.
    let err = flagged(&d, "pr2.csv", &edit_rows(&mm, "SWEEP2.10.PR2,", &|p| [p[0], p[1], p[2] + 50.0]), &[]);
    assert!(err.contains("platform gauge triangles: SWEEP2.10.PR2: its triangle's sides"), "{err}");
    // Both strut gauge points of a pose 50 mm off in z: the fit does not converge, and the
    // pose without which it does is named.
    let text = edit_rows(&edit_rows(&mm, "SWEEP0.01.G1,", &|p| [p[0], p[1], p[2] + 50.0]), "SWEEP0.01.G2,", &|p| {
        [p[0], p[1], p[2] + 50.0]
    });
    let err = refused(&d, "pose.csv", &text, &["--judge-trials", "200"]);
    assert!(err.contains("calibration: platform joint of strut 0: fit did not converge"), "{err}");
    assert!(err.contains("; without sweep of strut 0, pose 1 (with SWEEP0.01.G1) the calibration succeeds"), "{err}");
    // … in a worktable point: the point itself, against the plane of the others, before
    // any parameter.
    let err = flagged(&d, "table.csv", &edit_rows(&mm, "TABLE.05,", &|p| [p[0], p[1], p[2] + 50.0]), &[]);
    assert!(err.contains("worktable points against their plane: TABLE.05: 49.9"), "{err}");
    assert!(!err.contains("parameters against"), "{err}");
    // Two points under one name: their spread is not a tracker's.
    let text = mm.replace("TABLE.04,", "TABLE.03,");
    let err = flagged(&d, "twice.csv", &text, &[]);
    assert!(err.contains("points measured more than once: TABLE.03: 2 readings up to 133."), "{err}");
    // Two lab names mapped to one hexcal name: the map is refused, naming both lines.
    let map = d.join("map.csv");
    std::fs::write(&map, "lab,hexcal\nP3,TABLE.03\nP4,TABLE.03\n").unwrap();
    let text = mm.replace("TABLE.03,", "P3,").replace("TABLE.04,", "P4,");
    let err = refused(&d, "mapped.csv", &text, &["--map", s(&map)]);
    assert!(err.contains("line 3: lab names `P3` (line 2) and `P4` both mapped to `TABLE.03`"), "{err}");
}

#[test]
fn a_gross_error_seen_only_by_the_judgement_flags_the_calibration() {
    let d = dir("judged");
    // SPINDLE.04 1 mm up: the checks pass, the spindle circle's step and the point do not.
    let text = edit_rows(&sample_in_mm(), "SPINDLE.04,", &|p| [p[0], p[1], p[2] + 1.0]);
    let err = flagged(&d, "sp.csv", &text, &[]);
    assert!(err.contains("gross error in the residual judgement: step spindle circle: RMS residual"), "{err}");
    assert!(err.contains("largest normalised residual is SPINDLE.04"), "{err}");
    assert!(err.contains("SPINDLE.04 (spindle circle): residual") && err.contains("possible: |z| ≤ 10"), "{err}");
    // Written on request, marked.
    let (out, sp) = (d.join("w"), d.join("sp.csv"));
    let args = ["calibrate", s(&sp), "--out", s(&out), "--no-monte-carlo", "--judge-trials", "200"];
    let (code, _, err) = hexcal_status(&[&args[..], &["--write-flagged"]].concat());
    assert_eq!(code, Some(3), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap()).unwrap();
    assert_eq!(json["flagged"], true);
    assert!(out.join("machine.blk.flagged").exists() && !out.join("machine.blk").exists());
    // The simultaneous method: one pose's point 1 mm down.
    let both =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured-both.csv")).unwrap();
    let pose = d.join("pose.csv");
    std::fs::write(&pose, edit_rows(&both, "POSE.10.PR2,", &|p| [p[0], p[1], p[2] - 1.0 / 25.4])).unwrap();
    for method in ["simultaneous", "both"] {
        let out = d.join(method);
        let args = ["calibrate", s(&pose), "--method", method, "--out", s(&out), "--no-monte-carlo"];
        let (code, _, err) = hexcal_status(&[&args[..], &["--judge-trials", "200"]].concat());
        assert_eq!(code, Some(3), "{method}: {err}");
        assert!(err.contains("gross error in the residual judgement: POSE.10"), "{method}: {err}");
        assert!(err.contains("nothing was written") && !out.exists(), "{method}: {err}");
    }
}

#[test]
fn write_flagged_writes_the_outputs_marked_as_flagged() {
    let d = dir("write-flagged");
    let path = d.join("r1.csv");
    std::fs::write(&path, edit_rows(&sample_in_mm(), "ST0.R1,", &|p| [p[0], p[1], p[2] + 1.0])).unwrap();
    let out = d.join("a");
    let report = d.join("report.html");
    let args = [
        "calibrate",
        s(&path),
        "--out",
        s(&out),
        "--no-monte-carlo",
        "--judge-trials",
        "200",
        "--write-flagged",
        "--report",
        s(&report),
    ];
    let (code, stdout, err) = hexcal_status(&args);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("are marked as flagged: do not load them into a controller"), "{err}");
    assert!(stdout.contains("controller parameter block: machine.blk.flagged"), "{stdout}");
    let toml = std::fs::read_to_string(out.join("calibrated.toml")).unwrap();
    assert!(
        toml.contains("# FLAGGED: 3 physical check(s) failed") && toml.contains("#   parameters against"),
        "{toml}"
    );
    let (ok, machine, _) = hexcal(&["machine", "--machine", s(&out.join("calibrated.toml"))]);
    assert!(ok && machine.contains("FLAGGED: 3 physical check(s) failed, not for a controller"), "{machine}");
    assert!(!out.join("machine.blk").exists() && out.join("machine.blk.flagged").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap()).unwrap();
    assert_eq!(json["flagged"], true);
    assert_eq!(json["checks"]["failures"][0]["subject"], "base3.x (strut 3, swept from station 1)");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(
        html.contains("FLAGGED: 3 physical check(s) of the measurement failed")
            && html.contains("Failed physical checks")
    );
    // A good calibration over it with --force replaces the flagged block.
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let (code, _, err) = hexcal_status(&["calibrate", sample, "--out", s(&out), "--no-monte-carlo", "--force"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.join("machine.blk").exists() && !out.join("machine.blk.flagged").exists());
}
