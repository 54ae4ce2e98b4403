//! `hexcal verify`'s measured test files: bad ones refused with the file and line, files in
//! other units than they state, readings out of scale, a byte-order mark, unknown fields, and
//! the uncertainty each figure takes from its own file.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;
mod verify_support;

use std::path::Path;

use verify_support::*;

#[test]
fn bad_measured_files_are_refused_with_the_file_and_line() {
    let mc = sample_calibration().join("montecarlo");
    let ccw = Path::new(TESTS).join("ballbar_XY_ccw.csv").display().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![edited("ballbar_XY_cw.csv", |t| t.replace("# units: mm\n", ""))], "no `# units:` line"),
        (
            vec![edited("ballbar_XY_cw.csv", |t| t.replace("# plane: XY", "# plane: YZ")), ccw.clone()],
            "`# plane: YZ` in a file of test circle_XY",
        ),
        (
            vec![edited("ballbar_XY_cw.csv", |t| t.replacen("\n-2,", "\n-2.5,", 1)), ccw.clone()],
            "line 13: angle -2.5° after -1°",
        ),
        (
            vec![
                edited("ballbar_XY_cw.csv", |t| t.replace("# nominal_radius: 150", "# nominal_radius: 100")),
                ccw.clone(),
            ],
            "not the same test",
        ),
        (vec![edited("ballbar_XY_ccw.csv", |t| t.to_string()), ccw.clone()], "a second counter-clockwise trace"),
        (vec![edited("ballbar_XY_cw.csv", |t| t.to_string())], "circle_XY needs a cw and a ccw trace"),
        (
            vec![edited("ballbar_XY_cw.csv", |t| t.replace("# test: circle_XY", "# test: circle_XZ"))],
            "test `circle_XZ` is not one the prediction ran",
        ),
        (
            vec![edited("ballbar_XY_cw.csv", |t| t.replacen("\n-1,", "\n-1,abc,", 1)), ccw.clone()],
            "line 12: 3 fields, the header has 2",
        ),
        (
            vec![edited("positioning_X.csv", |t| t.replacen("X,-200,1,up,", "X,-200,1,sideways,", 1))],
            "direction `sideways` is not up or down",
        ),
        (
            vec![edited("positioning_X.csv", |t| t.replacen("X,-200,1,up,", "X,-190,1,up,", 1))],
            "target -190 mm is not one of the prediction's targets",
        ),
        (
            vec![edited("positioning_X.csv", |t| t.replacen("X,-160,1,up,", "X,-200,1,up,", 1))],
            "target -200 mm, run 1, up given twice",
        ),
        (vec![edited("poses.csv", |t| t.replacen("\nP1,1,", "\nP6,1,", 1))], "pose `P6` is not P1 to P5"),
        (
            vec![edited("positioning_X.csv", |t| {
                let at = t.find("# expanded_uncertainty:").unwrap();
                let end = at + t[at..].find('\n').unwrap();
                format!("{}# expanded_uncertainty: -1{}", &t[..at], &t[end..])
            })],
            "an expanded uncertainty must be positive",
        ),
        (vec![edited("poses.csv", |t| t.replace("# angle_units: rad", "# angle_units: grad"))], "angle units `grad`"),
    ];
    for (files, says) in cases {
        let (ok, _, err) = verify(&files, &mc, &[]);
        assert!(!ok && err.contains(says), "{says}: {err}");
        assert!(
            err.contains("bad-") || err.contains(TESTS) || err.contains("measured by more"),
            "names the file: {err}"
        );
    }
    // A specification on a measured figure without a stated uncertainty cannot be decided.
    let poses = Path::new(TESTS).join("poses.csv").display().to_string();
    let (ok, _, err) = verify(std::slice::from_ref(&poses), &mc, &["--spec", "pose_P1.AP<=100um"]);
    assert!(!ok && err.contains("has no stated uncertainty") && err.contains("--uncertainty pose_P1.AP="), "{err}");
    let (ok, _, err) = verify(&[poses], &mc, &["--spec", "pose_P9.AP<=100um"]);
    assert!(!ok && err.contains("the prediction has no figure `pose_P9.AP`"), "{err}");
}

#[test]
fn a_file_in_other_units_than_it_states_is_refused_at_its_units_line() {
    let mc = sample_calibration().join("montecarlo");
    let ccw = Path::new(TESTS).join("ballbar_XY_ccw.csv").display().to_string();
    // Every number of the named columns divided by `per_mm`: the file written in another unit
    // than its `# units:` line states.
    let rescaled = |name: &str, columns: &[&str], per_mm: f64, units: &str| {
        edited(name, |t| {
            let mut header: Vec<String> = Vec::new();
            let mut out = String::new();
            for line in t.lines() {
                let line = if line.starts_with("# units:") { format!("# units: {units}") } else { line.to_string() };
                if line.starts_with('#') || header.is_empty() {
                    if !line.starts_with('#') {
                        header = line.split(',').map(String::from).collect();
                    }
                    out += &format!("{line}\n");
                    continue;
                }
                let row: Vec<String> = line
                    .split(',')
                    .zip(&header)
                    .map(|(v, h)| {
                        if columns.contains(&h.as_str()) {
                            (v.parse::<f64>().unwrap() / per_mm).to_string()
                        } else {
                            v.to_string()
                        }
                    })
                    .collect();
                out += &format!("{}\n", row.join(","));
            }
            out
        })
    };
    let cases = [
        (
            vec![rescaled("positioning_X.csv", &["target", "deviation"], 25.4, "mm")],
            "line 5: `# units: mm` does not fit the values: the targets are the prediction's after ×25.4, the numbers being inches, not mm; state `# units: in`",
        ),
        (
            vec![rescaled("positioning_Y.csv", &[], 1.0, "m")],
            "line 5: `# units: m` does not fit the values: the targets are the prediction's after ÷1000, the numbers being millimetres, not m; state `# units: mm`",
        ),
        (
            vec![rescaled("poses.csv", &["x", "y", "z"], 25.4, "mm")],
            "line 5: `# units: mm` does not fit the values: the attained positions are the prediction's after ×25.4",
        ),
        (
            vec![edited("ballbar_XY_cw.csv", |t| t.replace("# nominal_radius: 150", "# nominal_radius: 0.15")), ccw],
            "`# units: mm` does not fit the values: the nominal radius is the prediction's after ×1000, the numbers being metres, not mm; state `# units: m`",
        ),
    ];
    for (files, says) in cases {
        refused(&files, &mc, &[], says);
    }
}

#[test]
fn orientations_in_other_angle_units_than_stated_are_refused_at_the_angle_units_line() {
    let mc = sample_calibration().join("montecarlo");
    // Radians labelled degrees: 57 times too small.
    let deg = edited("poses.csv", |t| t.replace("# angle_units: rad", "# angle_units: deg"));
    refused(
        std::slice::from_ref(&deg),
        &mc,
        &[],
        "line 6: `# angle_units: deg` does not fit the values: the attained orientations are 1/",
    );
    refused(&[deg], &mc, &[], "fit it after ×57.296, the numbers being radians, not deg; state `# angle_units: rad`");
    // Microradians labelled radians.
    let urad = edited("poses.csv", |t| {
        let scaled = |l: &str| {
            let mut f: Vec<String> = l.split(',').map(String::from).collect();
            for v in &mut f[5..8] {
                *v = (v.parse::<f64>().unwrap() * 1e6).to_string();
            }
            f.join(",")
        };
        t.lines().map(|l| if l.starts_with('P') { scaled(l) } else { l.to_string() } + "\n").collect()
    });
    refused(&[urad], &mc, &[], "the numbers being microradians, not rad; state `# angle_units: urad`");
}

#[test]
fn readings_out_of_scale_are_refused_with_the_figure_and_the_likely_cause() {
    let mc = sample_calibration().join("montecarlo");
    let ccw = Path::new(TESTS).join("ballbar_XY_ccw.csv").display().to_string();
    let times = |k: f64, at: usize| {
        move |mut f: Vec<String>| {
            f[at] = (f[at].parse::<f64>().unwrap() * k).to_string();
            f
        }
    };
    // Deviations in µm in a millimetre file.
    let um = edited("positioning_X.csv", |t| rows(t, "X,", times(1000.0, 4)));
    refused(&[um], &mc, &[], "axis_X.A = ");
    let um = edited("positioning_X.csv", |t| rows(t, "X,", times(1000.0, 4)));
    refused(&[um], &mc, &[], "is beyond 20 × the largest of the prediction's trial values");
    // A deviation of 1e308: not a finite figure.
    let huge = edited("positioning_X.csv", |t| {
        let first = t.lines().find(|l| l.starts_with("X,")).unwrap();
        let (head, _) = first.rsplit_once(',').unwrap();
        t.replacen(first, &format!("{head},1e308"), 1)
    });
    refused(&[huge], &mc, &[], "is inf: the readings are out of scale; check the units of the values");
    // A pose shifted 20 mm.
    let shifted = edited("poses.csv", |t| {
        rows(t, "P2,", |mut f| {
            f[2] = (f[2].parse::<f64>().unwrap() + 20.0).to_string();
            f
        })
    });
    refused(&[shifted], &mc, &[], "pose_P2.AP = ");
    // A `radius` column holding deviations: each reading 150 mm off the bar's radius.
    let deviations = edited("ballbar_XY_cw.csv", |t| {
        let mut out = String::new();
        for l in t.lines() {
            let data = l.starts_with(|c: char| c.is_ascii_digit() || c == '-');
            let line = if data {
                let (a, r) = l.split_once(',').unwrap();
                format!("{a},{}", r.parse::<f64>().unwrap() - 150.0)
            } else {
                l.to_string()
            };
            out += &(line + "\n");
        }
        out
    });
    refused(&[deviations, ccw], &mc, &[], "is beyond 10 % of the nominal radius 150 mm");
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_first_line() {
    let mc = prediction();
    let spec = ["--spec", "axis_X.A<=200um"];
    let bom = edited("positioning_X.csv", |t| format!("\u{feff}{t}"));
    let (ok, with_bom, err) = verify(&[bom], &mc, &spec);
    assert!(ok, "{err}");
    let (ok, plain, err) = verify(&[shipped("positioning_X.csv")], &mc, &spec);
    assert!(ok, "{err}");
    let row = |out: &str| out.lines().find(|l| l.starts_with("axis_X.A ")).unwrap().to_string();
    assert_eq!(row(&with_bom), row(&plain), "the same figures");
}

#[test]
fn an_unknown_field_is_refused_with_its_line_and_the_known_fields() {
    let mc = prediction();
    let with = |line: &str| {
        let line = line.to_string();
        edited("positioning_X.csv", move |t| t.replacen("# units: mm\n", &format!("# units: mm\n{line}\n"), 1))
    };
    refused(
        &[with("# operator: J. Smith")],
        &mc,
        &[],
        "positioning_X.csv: line 6: unknown field `# operator:` (the fields of a positioning run are test, units, instrument, expanded_uncertainty; a comment of prose has more than one word before a colon, or none)",
    );
    // A field of another format is unknown in this one.
    refused(&[with("# plane: XY")], &mc, &[], "line 6: unknown field `# plane:` (the fields of a positioning run");
    let ball = edited("ballbar_XY_cw.csv", |t| t.replacen("# plane: XY\n", "# plane: XY\n# angle_units: deg\n", 1));
    refused(
        &[ball, shipped("ballbar_XY_ccw.csv")],
        &mc,
        &[],
        "unknown field `# angle_units:` (the fields of a ball-bar trace are test, units, instrument, expanded_uncertainty, plane, direction, nominal_radius;",
    );
    // The U of angle figures in a file whose test has none is refused at its line, not ignored.
    refused(
        &[with("# expanded_uncertainty_angle: 5")],
        &mc,
        &[],
        "positioning_X.csv: line 6: `# expanded_uncertainty_angle: 5`: test axis_X has no angle figures, so this U would apply to nothing (a positioning run states the U of its lengths with `# expanded_uncertainty:`; the angle U is the pose file's)",
    );
    let ball = edited("ballbar_XY_ccw.csv", |t| {
        t.replacen("# plane: XY\n", "# plane: XY\n# expanded_uncertainty_angle: 2\n", 1)
    });
    refused(
        &[shipped("ballbar_XY_cw.csv"), ball],
        &mc,
        &[],
        "ballbar_XY_ccw.csv: line 7: `# expanded_uncertainty_angle: 2`: test circle_XY has no angle figures",
    );
    let poses = edited("poses.csv", |t| {
        t.replacen("# angle_units: rad\n", "# angle_units: rad\n# expanded_uncertainty_angle: 2e-5\n", 1)
    });
    let (ok, _, err) = verify(&[poses], &mc, &[]);
    assert!(ok, "the pose file's angle U is its own: {err}");
    // Prose is not a field.
    let (ok, _, err) = verify(&[with("# measured by J. Smith: after a warm-up of 2 h")], &mc, &[]);
    assert!(ok, "{err}");
}

#[test]
fn each_direction_of_a_circle_takes_its_own_files_uncertainty() {
    let mc = prediction();
    let ccw = edited("ballbar_XY_ccw.csv", |t| {
        t.replacen("# expanded_uncertainty: 0.001", "# expanded_uncertainty: 0.003", 1)
    });
    let out = common::scratch("verify", "own-u");
    let o = out.display().to_string();
    let (ok, _, err) = verify(&[shipped("ballbar_XY_cw.csv"), ccw], &mc, &["--out", &o]);
    assert!(ok, "{err}");
    let v = json(&out.join("verification.json"));
    let figure =
        |name: &str| v["tests"][0]["figures"].as_array().unwrap().iter().find(|f| f["name"] == name).unwrap().clone();
    for (name, u, file) in [
        ("circle_XY.G_cw", 0.001, "ballbar_XY_cw.csv"),
        ("circle_XY.G_ccw", 0.003, "ballbar_XY_ccw.csv"),
        ("circle_XY.G_bidirectional", 0.003, "ballbar_XY_ccw.csv"),
    ] {
        let f = figure(name);
        assert_eq!(f["expanded_uncertainty"], u, "{f}");
        assert!(f["uncertainty_from"].as_str().unwrap().ends_with(&format!("{file} (# expanded_uncertainty)")), "{f}");
    }
}
