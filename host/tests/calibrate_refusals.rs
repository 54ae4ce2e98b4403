//! `hexcal calibrate` refusing what it cannot use: every malformed measurement file with its
//! file, line and field; trial counts `simulate` refuses; intake messages that point to the
//! right place; a dataset in other units converted or refused.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod calibrate_support;

use calibrate_support::{
    dir, edit_rows, hexcal, hexcal_status, largest_difference, parameters, refused, s, sample_in_mm,
};

#[test]
fn every_malformed_measurement_file_is_refused_with_file_line_and_field() {
    let d = dir("malformed");
    let csv = d.join("good.csv");
    assert!(hexcal(&["plan", "simulate", "--no-errors", "-o", s(&csv)]).0);
    let good = std::fs::read_to_string(&csv).unwrap();
    let edit =
        |f: &dyn Fn(&str) -> Option<String>| -> String { good.lines().filter_map(f).map(|l| l + "\n").collect() };
    let cases: Vec<(&str, String, &[&str], &str)> = vec![
        ("nounits.csv", good.replace("# units: mm\n", ""), &[], "no units"),
        ("conflict.csv", good.clone(), &["--units", "in"], "--units says in"),
        ("badunits.csv", good.replace("# units: mm", "# units: furlong"), &[], "unknown units `furlong`"),
        ("missing_col.csv", good.replace("name,x,y,z,station", "name,x,y,station"), &[], "no `z` column"),
        (
            "extra_col.csv",
            good.replace("name,x,y,z,station", "name,x,y,z,station,colour"),
            &[],
            "unknown column `colour`",
        ),
        (
            "nonnumeric.csv",
            edit(&|l| Some(if l.starts_with("TABLE.03,") { "TABLE.03,abc,1,2,0".into() } else { l.into() })),
            &[],
            "field `x`: `abc` is not a number",
        ),
        (
            "nonfinite.csv",
            edit(&|l| Some(if l.starts_with("TABLE.03,") { "TABLE.03,1,NaN,2,0".into() } else { l.into() })),
            &[],
            "field `y`: `NaN` is not finite",
        ),
        (
            "fields.csv",
            edit(&|l| Some(if l.starts_with("TABLE.03,") { "TABLE.03,1,2".into() } else { l.into() })),
            &[],
            "3 fields, the header has 5",
        ),
        (
            "unknown.csv",
            good.replace("TABLE.03,", "TABEL.03,"),
            &[],
            "`TABEL.03` is not a point of this machine's measurement program",
        ),
        (
            "station.csv",
            edit(&|l| {
                Some(if l.starts_with("TABLE.03,") { format!("{},1", l.rsplit_once(',').unwrap().0) } else { l.into() })
            }),
            &[],
            "`TABLE.03` measured from station 1, the program measures it from station 0",
        ),
        (
            "badstation.csv",
            edit(&|l| {
                Some(if l.starts_with("TABLE.03,") { format!("{},x", l.rsplit_once(',').unwrap().0) } else { l.into() })
            }),
            &[],
            "field `station`: `x` is not a station number",
        ),
        (
            "toofew.csv",
            edit(&|l| {
                (!l.starts_with("TABLE.") || l.starts_with("TABLE.01,") || l.starts_with("TABLE.02,")).then(|| l.into())
            }),
            &[],
            "worktable plane: 2 measured, at least 3 needed",
        ),
        (
            "nor.csv",
            edit(&|l| (!l.starts_with("ST1.R2,")).then(|| l.into())),
            &[],
            "station 1's R gauge points is incomplete: ST1.R2 not measured",
        ),
        (
            "pose.csv",
            edit(&|l| (!l.starts_with("SWEEP3.07.PR2,")).then(|| l.into())),
            &[],
            "sweep of strut 3, pose 7 is incomplete: SWEEP3.07.PR2 not measured",
        ),
        (
            "sweep.csv",
            edit(&|l| {
                (!l.starts_with("SWEEP1.") || l.starts_with("SWEEP1.01.") || l.starts_with("SWEEP1.02."))
                    .then(|| l.into())
            }),
            &[],
            "sweep of strut 1 (poses): 2 measured, at least 4 needed",
        ),
        (
            "origin.csv",
            edit(&|l| (!l.starts_with("ORIGIN,")).then(|| l.into())),
            &[],
            "the machine origin is incomplete",
        ),
        ("noheader.csv", "# units: mm\n".into(), &[], "no header line"),
        (
            "exclude_r.csv",
            good.clone(),
            &["--exclude", "ST0.R1"],
            "--exclude ST0.R1: the calibration cannot do without it",
        ),
        (
            "exclude_unknown.csv",
            good.clone(),
            &["--exclude", "NOPE"],
            "--exclude NOPE: not a point of the measurement program",
        ),
        ("quote.csv", good.replace("ORIGIN,", "\"ORIGIN,"), &[], "good"),
        (
            "negative_u.csv",
            good.replace("name,x,y,z,station", "name,x,y,z,station,u")
                .replace(",0\n", ",0,-1\n")
                .replace(",1\n", ",1,0.001\n"),
            &[],
            "field `u`: -1 is not a positive standard uncertainty",
        ),
        (
            "json.csv",
            "{\"schema\": \"other/1\"}".into(),
            &[],
            "schema `other/1`; this hexcal reads hexcal-dataset/1, /2 and /3",
        ),
    ];
    for (name, text, extra, want) in &cases {
        let err = refused(&d, name, text, extra);
        println!("{name}: {err}");
        assert!(err.contains(name) || *name == "exclude_r.csv" || *name == "exclude_unknown.csv", "{name}: {err}");
        if *want != "good" {
            assert!(err.contains(want), "{name}: expected `{want}`, got {err}");
        }
    }
    // Lines are named: the non-numeric field is on TABLE.03's line.
    let line = good.lines().position(|l| l.starts_with("TABLE.03,")).unwrap() + 1;
    let err = refused(&d, "line.csv", &good.replace("TABLE.03,", "TABLE.03,abc;"), &[]);
    assert!(err.contains(&format!("line {line}:")), "{err}");
    // A name map: lab names renamed, malformed maps refused.
    let map = d.join("map.csv");
    std::fs::write(&map, "lab,hexcal\nP_ORIGIN,ORIGIN\n").unwrap();
    let mapped = d.join("mapped.csv");
    std::fs::write(&mapped, good.replace("ORIGIN,", "P_ORIGIN,")).unwrap();
    let (ok, _, err) =
        hexcal(&["calibrate", s(&mapped), "--out", s(&d.join("m")), "--no-monte-carlo", "--map", s(&map)]);
    assert!(ok, "{err}");
    std::fs::write(&map, "lab,hexcal\nA,TABLE.01\nA,TABLE.02\n").unwrap();
    let err = refused(&d, "mapped2.csv", &good, &["--map", s(&map)]);
    assert!(err.contains("line 3: lab name `A` mapped twice"), "{err}");
}

#[test]
fn calibrate_refuses_the_trial_counts_simulate_refuses() {
    let d = dir("trials");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let out = d.join("a");
    for (option, value, want) in [
        ("--trials", "0", "--trials 0 is too few for the calibration's uncertainties: at least 100"),
        ("--trials", "1", "--trials 1 is too few for the calibration's uncertainties: at least 100"),
        ("--trials", "100000000", "--trials 100000000 is more than the 10000000 one run holds: give at most"),
        ("--trials", "2", "--trials 2 is too few for the calibration's uncertainties: at least 100"),
        ("--trials", "99", "--trials 99 is too few"),
        ("--judge-trials", "0", "--judge-trials 0 is too few to judge the residuals by: at least 100"),
        ("--judge-trials", "1", "--judge-trials 1 is too few to judge the residuals by: at least 100"),
        ("--judge-trials", "99", "--judge-trials 99 is too few"),
        ("--judge-trials", "2000000", "--judge-trials 2000000 is more than the 1000000 trials held in memory"),
    ] {
        let (code, _, err) = hexcal_status(&["calibrate", sample, "--out", s(&out), option, value]);
        assert_eq!(code, Some(1), "{option} {value}: {err}");
        assert!(err.contains(want), "{option} {value}: {err}");
        assert!(!out.exists(), "{option} {value} wrote outputs");
    }
    // The same counts and messages as simulate's.
    let (ok, _, err) = hexcal(&["simulate", "--trials", "100000000", "--out", s(&out)]);
    assert!(!ok && err.contains("--trials 100000000 is more than the 10000000 one run holds"), "{err}");
    // calibrate has no --shard: its own advice.
    let (_, _, err) = hexcal_status(&["calibrate", sample, "--out", s(&out), "--trials", "10000001"]);
    assert!(
        err.contains("hexcal simulate --machine DIR/measured.toml --shard k/n") && !err.contains("split it"),
        "{err}"
    );
}

#[test]
fn intake_messages_point_to_the_right_place() {
    let d = dir("places");
    let mm = sample_in_mm();
    // A header error on line 3 is on line 3.
    let text = mm.replace("name,x,y,z,station", "name,x,y,station");
    let line = text.lines().position(|l| l.starts_with("name,")).unwrap() + 1;
    assert_eq!(line, 3);
    let err = refused(&d, "header.csv", &text, &[]);
    assert!(err.contains("header.csv: line 3: header: no `z` column"), "{err}");
    let err = refused(&d, "comments.csv", "# units: mm\n# a\n\n# b\n", &[]);
    assert!(err.contains("line 4: header: no header line"), "{err}");
    // An empty file, binary data and a JSON array are named for what they are.
    for (name, text, want) in [
        ("empty.csv", "", "empty.csv: not a measurement file: the file is empty"),
        ("binary.csv", "\u{7f}ELF\u{2}\u{1}\u{1}\0\0", "binary.csv: not a measurement file: binary data"),
        ("array.json", "[{\"schema\": \"hexcal-dataset/2\"}]", "array.json: not a measurement file: a JSON array"),
    ] {
        let err = refused(&d, name, text, &[]);
        assert!(err.contains(want) && !err.contains("no units"), "{name}: {err}");
    }
    // A 10 MB name is not echoed whole.
    let long = "N".repeat(10_000_000);
    let err = refused(&d, "long.csv", &mm.replace("TABLE.03,", &format!("{long},")), &[]);
    assert!(
        err.len() < 400 && err.contains("… (10000000 characters)` is not a point"),
        "{}",
        &err[..err.len().min(400)]
    );
    // A coordinate of 1e308 is refused with its line and point, in a few characters.
    let row = mm.lines().position(|l| l.starts_with("TABLE.03,")).unwrap() + 1;
    let err = refused(&d, "huge.csv", &edit_rows(&mm, "TABLE.03,", &|p| [1e308, p[1], p[2]]), &[]);
    assert!(
        err.contains(&format!("line {row}: `TABLE.03`: field `x`: `1e308` mm is beyond the reach of any tracker")),
        "{err}"
    );
    assert!(err.len() < 300, "{err}");
    // The name map: an unknown target is the map's error, not the measurement file's; an
    // empty map or one that maps nothing is refused.
    let map = d.join("map.csv");
    std::fs::write(&map, "lab,hexcal\nP_ORIGIN,ORIGN\n").unwrap();
    let err = refused(&d, "target.csv", &mm.replace("ORIGIN,", "P_ORIGIN,"), &["--map", s(&map)]);
    assert!(
        err.starts_with(&format!(
            "hexcal: name map {}: line 2: `ORIGN` (for lab name `P_ORIGIN`) is not a point",
            s(&map)
        )),
        "{err}"
    );
    assert!(!err.contains("target.csv"), "{err}");
    for (text, want) in [("", "line 1: empty"), ("\n\n", "empty"), ("lab,hexcal\n", "maps no names")] {
        std::fs::write(&map, text).unwrap();
        let err = refused(&d, "emptymap.csv", &mm, &["--map", s(&map)]);
        assert!(err.contains("name map") && err.contains(want), "{text:?}: {err}");
    }
}

#[test]
fn a_dataset_in_other_units_is_converted_or_refused() {
    let d = dir("dataset-units");
    let path = d.join("mm.json");
    assert!(hexcal(&["simulate", "--export-dataset", s(&path)]).0);
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let (ok, _, err) = hexcal(&["calibrate", s(&path), "--out", s(&d.join("mm")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    // Every coordinate in inches, stated so: the same calibration.
    fn scale(v: &mut serde_json::Value, by: f64, inside: bool) {
        match v {
            serde_json::Value::Number(n) if inside => *v = serde_json::json!(n.as_f64().unwrap() * by),
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| scale(x, by, inside)),
            serde_json::Value::Object(o) => {
                for (k, x) in o.iter_mut() {
                    scale(x, by, inside || k.ends_with("_mm") || k == "xyz_mm");
                }
            }
            _ => {}
        }
    }
    let mut inches = v.clone();
    for key in ["stations_r_gauge_points_mm", "table_points", "x_axis_points", "origin", "sweeps", "home"] {
        scale(&mut inches[key], 1.0 / 25.4, key == "stations_r_gauge_points_mm");
    }
    scale(&mut inches["spindle"]["platform_points_mm"], 1.0 / 25.4, true);
    scale(&mut inches["spindle"]["gauge_points_mm"], 1.0 / 25.4, true);
    inches["units"] = "in".into();
    let path_in = d.join("in.json");
    std::fs::write(&path_in, inches.to_string()).unwrap();
    let (ok, _, err) = hexcal(&["calibrate", s(&path_in), "--out", s(&d.join("in")), "--no-monte-carlo"]);
    assert!(ok, "{err}");
    let diff = largest_difference(&parameters(&d.join("mm")), &parameters(&d.join("in")));
    assert!(diff < 1e-9, "{diff}");
    // Unknown or missing units are refused, never read as mm.
    v["units"] = "furlong".into();
    let err = refused(&d, "furlong.json", &v.to_string(), &[]);
    assert!(err.contains("dataset") && err.contains("units `furlong`: this hexcal reads mm, m or in"), "{err}");
    v.as_object_mut().unwrap().remove("units");
    let err = refused(&d, "nounits.json", &v.to_string(), &[]);
    assert!(err.contains("no `units`"), "{err}");
}
