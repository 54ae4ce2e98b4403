//! `hexcal plan` and `hexcal calibrate` end to end: the measurement program out, a tracker
//! export in (shuffled, in inches), the calibrated machine out; outliers named; repeated
//! points averaged; the Monte Carlo around the measured machine; `hexcal fit`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod calibrate_support;

use calibrate_support::{dir, hexcal, hexcal_status, largest_difference, parameters, s, truth};

#[test]
fn plan_export_writes_the_program_in_inches_and_mm() {
    let d = dir("plan");
    let (ok, out, err) = hexcal(&["plan", "export", "--out", s(&d.join("in")), "--units", "in"]);
    assert!(ok, "{err}");
    assert!(out.contains("170 stops, 793 points"), "{out}");
    let g = std::fs::read_to_string(d.join("in/program.ngc")).unwrap();
    assert!(g.contains("G20") && g.contains("M0") && g.trim_end().ends_with("M2"));
    assert!(g.contains("(MSG, STOP 3 station 0: measure SWEEP0.01.G1 SWEEP0.01.G2"), "{g}");
    assert!(g.contains("( strut 0 held at "));
    // Comments hold no nested parentheses.
    for line in g.lines().filter(|l| l.starts_with('(')) {
        assert_eq!(line.matches('(').count(), 1, "{line}");
    }
    let stops = std::fs::read_to_string(d.join("in/stops.csv")).unwrap();
    assert!(stops.starts_with("stop,station,action,moves,x_in,"));
    assert_eq!(stops.lines().count(), 171);
    let points = std::fs::read_to_string(d.join("in/points.csv")).unwrap();
    assert_eq!(points.lines().count(), 794);
    assert!(points.contains("HOME.10.PR3,"));
    assert!(hexcal(&["plan", "export", "--out", s(&d.join("mm"))]).0);
    let g = std::fs::read_to_string(d.join("mm/program.ngc")).unwrap();
    assert!(g.contains("G21"));
    let (ok, _, err) = hexcal(&["plan", "export", "--out", s(&d.join("x")), "--feed", "0"]);
    assert!(!ok && err.contains("--feed"), "{err}");
}

#[test]
fn shuffled_inches_calibrate_exactly_as_the_dataset_and_return_the_truth() {
    let d = dir("roundtrip");
    let csv = d.join("perfect.csv");
    assert!(hexcal(&["plan", "simulate", "--no-errors", "-o", s(&csv), "--units", "in", "--shuffle", "5"]).0);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.contains("# units: in"));
    let truth = truth(&d);
    let (ok, out, err) = hexcal(&["calibrate", s(&csv), "--out", s(&d.join("a")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    assert!(out.contains("Calibrated parameters"), "{out}");
    let (ok, _, err) = hexcal(&["calibrate", s(&d.join("dataset.json")), "--out", s(&d.join("b")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    let (a, b) = (parameters(&d.join("a")), parameters(&d.join("b")));
    let csv_vs_dataset = largest_difference(&a, &b);
    let vs_truth = largest_difference(&a, &truth);
    println!("CSV vs dataset {csv_vs_dataset:e} mm, vs truth {vs_truth:e} mm");
    assert!(csv_vs_dataset <= 1e-9 && vs_truth <= 1e-9);
    // The calibrated machine file is a machine file: the program and simulate run on it.
    let machine = d.join("a/calibrated.toml");
    let (ok, out, err) = hexcal(&["machine", "--machine", s(&machine)]);
    assert!(ok && out.contains("[kinematics]"), "{err}");
    assert!(hexcal(&["plan", "export", "--machine", s(&machine), "--out", s(&d.join("p"))]).0);
    // The controller's block of the calibrated machine is written and reads back.
    let (ok, out, err) = hexcal(&["export", "block", "--read", s(&d.join("a/machine.blk"))]);
    assert!(ok && out.contains("layout version 2"), "{err}");
    // And the LinuxCNC configuration of the calibrated machine, with the export's effect.
    let (ok, out, err) = hexcal(&["export", "linuxcnc", "--machine", s(&machine), "-o", s(&d.join("cnc"))]);
    assert!(ok && out.contains("workspace poses: tool position"), "{err}");
    let hal = std::fs::read_to_string(d.join("cnc/hexcal-genhexkins.hal")).unwrap();
    assert!(hal.contains("setp genhexkins.platform.5.z") && hal.contains("calibrated parameters"), "{hal}");
    let ini = std::fs::read_to_string(d.join("cnc/hexcal-genhexkins.ini")).unwrap();
    assert!(ini.contains("LINEAR_UNITS = inch") && ini.contains("[JOINT_5]") && ini.contains("HOME_OFFSET = "));
    // A used output directory is refused without --force.
    let (ok, _, err) = hexcal(&["calibrate", s(&csv), "--out", s(&d.join("a")), "--no-monte-carlo"]);
    assert!(!ok && err.contains("another calibration"), "{err}");
}

#[test]
fn a_planted_outlier_is_named_and_excluding_it_restores_the_truth() {
    let d = dir("outlier");
    let csv = d.join("perfect.csv");
    assert!(hexcal(&["plan", "simulate", "--no-errors", "-o", s(&csv)]).0);
    let truth = truth(&d);
    let text = std::fs::read_to_string(&csv).unwrap();
    let planted: String = text
        .lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("SWEEP2.10.G1,") {
                let mut f: Vec<String> = rest.split(',').map(str::to_owned).collect();
                f[0] = (f[0].parse::<f64>().unwrap() + 0.5).to_string();
                format!("SWEEP2.10.G1,{}\n", f.join(","))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let bad = d.join("outlier.csv");
    std::fs::write(&bad, planted).unwrap();
    // A gross error (z far beyond 10): flagged, written only on request, marked.
    let (code, out, err) =
        hexcal_status(&["calibrate", s(&bad), "--out", s(&d.join("a")), "--no-monte-carlo", "--write-flagged"]);
    assert_eq!(code, Some(3), "{err}");
    let first = out.lines().skip_while(|l| !l.starts_with("Largest normalised")).nth(1).unwrap();
    assert!(first.contains("SWEEP2.10.G1") && first.contains("OUTLIER"), "{out}");
    assert!(err.contains("gross error in the residual judgement: SWEEP2.10.G1"), "{err}");
    assert!(largest_difference(&parameters(&d.join("a")), &truth) > 0.05);
    let (ok, out, err) =
        hexcal(&["calibrate", s(&bad), "--out", s(&d.join("b")), "--no-monte-carlo", "--exclude", "SWEEP2.10.G1"]);
    assert!(ok, "{err}");
    assert!(out.contains("left out: sweep of strut 2, pose 10: excluded with SWEEP2.10.G1"), "{out}");
    let back = largest_difference(&parameters(&d.join("b")), &truth);
    println!("excluded: {back:e} mm from the truth");
    assert!(back <= 1e-9);
    // With noise, the planted point is still the one named first.
    let noisy = d.join("noisy.csv");
    assert!(hexcal(&["plan", "simulate", "-o", s(&noisy), "--seed", "3"]).0);
    let text = std::fs::read_to_string(&noisy).unwrap().replace("SWEEP4.05.PR1,", "SWEEP4.05.PRX,");
    let planted: String = text
        .lines()
        .map(|l| match l.strip_prefix("SWEEP4.05.G2,") {
            Some(rest) => {
                let mut f: Vec<String> = rest.split(',').map(str::to_owned).collect();
                f[2] = (f[2].parse::<f64>().unwrap() - 0.5).to_string();
                format!("SWEEP4.05.G2,{}\n", f.join(","))
            }
            None => format!("{}\n", l.replace("SWEEP4.05.PRX,", "SWEEP4.05.PR1,")),
        })
        .collect();
    std::fs::write(&noisy, planted).unwrap();
    let (code, out, err) = hexcal_status(&["calibrate", s(&noisy), "--out", s(&d.join("c")), "--no-monte-carlo"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(!d.join("c").exists(), "a gross error wrote outputs");
    let first = out.lines().skip_while(|l| !l.starts_with("Largest normalised")).nth(1).unwrap();
    assert!(first.contains("SWEEP4.05.G2") && first.contains("OUTLIER"), "{out}");
}

#[test]
fn calibrate_runs_the_monte_carlo_around_the_measured_machine() {
    let d = dir("mc");
    let csv = d.join("m.csv");
    assert!(hexcal(&["plan", "simulate", "-o", s(&csv), "--seed", "2"]).0);
    let (ok, out, err) = hexcal(&[
        "calibrate",
        s(&csv),
        "--out",
        s(&d.join("a")),
        "--trials",
        "2000",
        "--no-acceptance",
        "--judge-trials",
        "500",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("Monte Carlo around the measured machine"), "{out}");
    let params = std::fs::read_to_string(d.join("a/parameters.csv")).unwrap();
    let row = params.lines().find(|l| l.starts_with("L0_0,")).unwrap();
    let f: Vec<f64> = row.split(',').skip(2).map(|v| v.parse().unwrap()).collect();
    // calibrated, nominal, deviation, u, low, high: the interval holds the estimate.
    assert!(f[3] > 0.0 && f[4] < f[0] && f[0] < f[5], "{row}");
    assert!(d.join("a/montecarlo/summary.json").exists());
    let measured = std::fs::read_to_string(d.join("a/measured.toml")).unwrap();
    assert!(measured.contains("[true_machine.kinematics]"), "{measured}");
}

#[test]
fn repeated_points_are_averaged_with_their_spread_reported() {
    let d = dir("repeats");
    let csv = d.join("m.csv");
    assert!(hexcal(&["plan", "simulate", "--no-errors", "-o", s(&csv)]).0);
    let good = std::fs::read_to_string(&csv).unwrap();
    // TABLE.05 measured three times, 0.01 mm above and below its value and at it.
    let row = good.lines().find(|l| l.starts_with("TABLE.05,")).unwrap();
    let f: Vec<&str> = row.split(',').collect();
    let z: f64 = f[3].parse().unwrap();
    let extra = format!("TABLE.05,{},{},{},0\nTABLE.05,{},{},{},0\n", f[1], f[2], z + 0.01, f[1], f[2], z - 0.01);
    std::fs::write(&csv, good.clone() + &extra).unwrap();
    let (ok, out, err) = hexcal(&["calibrate", s(&csv), "--out", s(&d.join("a")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    assert!(out.contains("1 points measured more than once (means used; largest spread 10.00 µm)"), "{out}");
    let json = std::fs::read_to_string(d.join("a/calibration.json")).unwrap();
    assert!(json.contains("\"name\": \"TABLE.05\"") && json.contains("\"count\": 3"), "{json}");
    // An excluded point is reported once, as excluded; a point never measured as not measured.
    let without: String = good.lines().filter(|l| !l.starts_with("XAXIS.02,")).map(|l| format!("{l}\n")).collect();
    std::fs::write(&csv, without).unwrap();
    let (ok, out, err) =
        hexcal(&["calibrate", s(&csv), "--out", s(&d.join("b")), "--no-monte-carlo", "--exclude", "TABLE.03"]);
    assert!(ok, "{err}");
    assert_eq!(out.matches("TABLE.03").count(), 1, "{out}");
    assert!(
        out.contains("left out: TABLE.03: excluded (--exclude)") && out.contains("left out: XAXIS.02: not measured"),
        "{out}"
    );
}

#[test]
fn fit_prints_each_feature_and_refuses_degenerate_points() {
    let d = dir("fit");
    // Eight exact points of the sphere centred (10, -20, 30) mm, radius 50 mm, in inches.
    let mut text = String::from("# units: in\nname,x,y,z\n");
    let dirs = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.6, 0.8, 0.0],
        [0.0, 0.6, -0.8],
        [0.48, 0.6, 0.64],
    ];
    for (i, u) in dirs.iter().enumerate() {
        let p = [10.0 + 50.0 * u[0], -20.0 + 50.0 * u[1], 30.0 + 50.0 * u[2]].map(|v| v / 25.4);
        text += &format!("P{i},{:e},{:e},{:e}\n", p[0], p[1], p[2]);
    }
    let path = d.join("sphere.csv");
    std::fs::write(&path, &text).unwrap();
    let (ok, out, err) = hexcal(&["fit", "sphere", s(&path), "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c: Vec<f64> = v["point_mm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((c[0] - 10.0).abs() < 1e-9 && (c[1] + 20.0).abs() < 1e-9 && (c[2] - 30.0).abs() < 1e-9, "{out}");
    assert!((v["radius_mm"].as_f64().unwrap() - 50.0).abs() < 1e-9 && v["rms_mm"].as_f64().unwrap() < 1e-9);
    let (ok, out, _) = hexcal(&["fit", "sphere", s(&path)]);
    assert!(
        ok && out.contains("sphere fitted to 8 points (in)") && out.contains("radius") && out.contains("iterations"),
        "{out}"
    );
    // Points on the circle z = 30 of the same sphere's equator: a circle of radius 50.
    let mut ring = String::from("x,y,z\n");
    for k in 0..7 {
        let a = f64::from(k) * 0.9;
        ring += &format!("{},{},30\n", 10.0 + 50.0 * a.cos(), -20.0 + 50.0 * a.sin());
    }
    let path = d.join("ring.csv");
    std::fs::write(&path, &ring).unwrap();
    let (ok, out, err) = hexcal(&["fit", "circle", s(&path), "--units", "mm", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["radius_mm"].as_f64().unwrap() - 50.0).abs() < 1e-9, "{out}");
    let (ok, out, _) = hexcal(&["fit", "plane", s(&path), "--units", "mm"]);
    assert!(ok && out.contains("normal"), "{out}");
    let (ok, out, _) = hexcal(&["fit", "line", s(&path), "--units", "mm"]);
    assert!(ok && out.contains("direction") && out.contains("largest residual"), "{out}");
    // Coplanar points are no sphere; one point is no line; no units is refused.
    let (ok, _, err) = hexcal(&["fit", "sphere", s(&path), "--units", "mm"]);
    assert!(!ok && err.contains("Sphere fit"), "{err}");
    std::fs::write(&path, "x,y,z\n1,2,3\n").unwrap();
    let (ok, _, err) = hexcal(&["fit", "line", s(&path), "--units", "mm"]);
    assert!(!ok && err.contains("Line fit"), "{err}");
    let (ok, _, err) = hexcal(&["fit", "line", s(&path)]);
    assert!(!ok && err.contains("no units"), "{err}");
}
