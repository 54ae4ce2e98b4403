//! `hexcal verify`: the shipped measured tests of the sample calibration verify as consistent,
//! a prediction with the tracker's MPE halved is reported worse with the tracker named, the
//! shipped files are what the generator writes, a prediction alone gives each limit's
//! probabilities, and the exit status tells a script what was found.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;
mod verify_support;

use std::path::Path;

use verify_support::*;

#[test]
fn the_sample_calibration_verifies_as_consistent_and_conformity_is_decided_with_its_guard_band() {
    let mc = sample_calibration().join("montecarlo");
    let out = common::scratch("verify", "consistent-out");
    let o = out.display().to_string();
    let (status, stdout, err) = verify_status(
        &sample_tests(),
        &mc,
        &[
            "--spec",
            "circle_XY.G_bidirectional<=150um",
            "--spec",
            "axis_X.A<=200um",
            "--spec",
            "pose_P1.AP<=100um",
            "--spec",
            "circle_YZ.G_bidirectional<=118um",
            "--uncertainty",
            "pose_P1.AP=5um",
            "--out",
            &o,
        ],
    );
    // A non-conforming figure: exit status 4, with everything written.
    assert_eq!(status, 4, "{err}");
    assert!(err.ends_with("hexcal: does not conform: circle_XY.G_bidirectional<=150um (exit status 4)\n"), "{err}");
    assert!(stdout.contains("the measurement is consistent with the budget"), "{stdout}");
    assert!(stdout.contains("Decision rule: ISO 14253-1 guarded acceptance"), "{stdout}");
    // Each conformity line says where its U came from, as the report's "U from" does.
    let line = |spec: &str| stdout.lines().find(|l| l.starts_with(&format!("  {spec}: "))).unwrap().to_string();
    let xy = line("circle_XY.G_bidirectional<=150um");
    assert!(xy.contains("U 1.0 µm from ") && xy.contains(".csv (# expanded_uncertainty): non-conform;"), "{xy}");
    let p1 = line("pose_P1.AP<=100um");
    assert!(p1.contains("U 5.0 µm from --uncertainty pose_P1.AP=5um: conform;"), "{p1}");
    let v = json(&out.join("verification.json"));
    assert_eq!(v["overall"]["verdict"], "consistent");
    // 3 circles × 7 (with F_max, F_min), 3 axes × (5 + 11 targets + 7 unidirectional and B̄),
    // 5 poses × 8.
    assert_eq!(v["figures"].as_array().unwrap().len(), 130, "every figure measured");
    for f in v["figures"].as_array().unwrap() {
        if f["name"].as_str().unwrap().ends_with(".G_bidirectional") {
            assert_eq!(f["verdict"], "consistent", "{f}");
        }
        let (p, z) = (f["percentile"].as_f64().unwrap(), f["z"].as_f64().unwrap());
        assert!((0.0..=100.0).contains(&p) && z.is_finite(), "{f}");
    }
    let c = v["conformity"].as_array().unwrap();
    // G_XY measured 183.3 µm against 150 µm; X accuracy 172.5 µm against 200 µm; P1 AP 52.8 µm
    // with U 5 µm against 100 µm; G_YZ 117.9 µm within 1 µm (its U) of 118 µm: undecided.
    let decisions: Vec<&str> = c.iter().map(|s| s["decision"].as_str().unwrap()).collect();
    assert_eq!(decisions, ["non-conform", "conform", "conform", "undecided"]);
    assert_eq!(c[2]["uncertainty_from"], "--uncertainty pose_P1.AP=5um");
    let from = c[0]["uncertainty_from"].as_str().unwrap();
    assert!(from.contains("ballbar_XY_c") && from.ends_with(".csv (# expanded_uncertainty)"), "{from}");
    for s in c {
        let p = s["probability_meets"].as_f64().unwrap();
        assert!(p > 0.0 && p < 1.0 && s["trials"] == 1000, "{s}");
        assert!(s["probability_conforming_test"].as_f64().unwrap() <= p);
    }
    let csv = std::fs::read_to_string(out.join("verification.csv")).unwrap();
    assert_eq!(csv.lines().count(), 131, "a header and every figure");
    assert!(csv.starts_with("figure,unit,value,trials,mean,u,symmetric_low,symmetric_high,percentile,z,verdict"));
}

#[test]
fn a_prediction_with_the_trackers_mpe_halved_is_reported_worse_with_the_tracker_named() {
    let (ok, toml, _) = common::hexcal(&["machine"]);
    assert!(ok);
    let mut halved = toml.clone();
    for (key, value) in [
        ("distance_a_mm = 0.005", "distance_a_mm = 0.0025"),
        ("distance_b_mm_per_m = 0.0005", "distance_b_mm_per_m = 0.00025"),
        ("transverse_a_mm = 0.01\n", "transverse_a_mm = 0.005\n"),
        ("transverse_b_mm_per_m = 0.01", "transverse_b_mm_per_m = 0.005"),
    ] {
        assert!(halved.contains(key), "{key}");
        halved = halved.replacen(key, value, 1);
    }
    let file = common::scratch("verify", "halved.toml");
    std::fs::write(&file, halved).unwrap();
    let cal = calibrate("halved", Some(&file));
    let out = common::scratch("verify", "halved-out");
    let o = out.display().to_string();
    let (status, stdout, err) = verify_status(&sample_tests(), &cal.join("montecarlo"), &["--out", &o]);
    // Worse than predicted: exit status 6, with everything written.
    assert_eq!(status, 6, "{err}");
    assert!(
        err.contains("the measurement disagrees with the prediction (worse)") && err.ends_with("(exit status 6)\n"),
        "{err}"
    );
    let v = json(&out.join("verification.json"));
    assert_eq!(v["overall"]["verdict"], "worse", "{stdout}");
    assert_eq!(v["overall"]["points_at"], "instrument", "{stdout}");
    let statement = v["overall"]["statement"].as_str().unwrap();
    assert!(statement.contains("points at the instrument") && statement.contains("tracker"), "{statement}");
    assert!(v["overall"]["outside"].as_u64().unwrap() > v["overall"]["chance_95"].as_u64().unwrap());
    // The figures that disagree name the tracker as what could explain them.
    let worse: Vec<&serde_json::Value> =
        v["figures"].as_array().unwrap().iter().filter(|f| f["verdict"] == "worse").collect();
    assert!(!worse.is_empty());
    assert!(
        worse.iter().all(|f| f["could_explain"][0]["source"].as_str().unwrap().starts_with("tracker")),
        "{worse:?}"
    );
    // The instrument is named by its own components: a half-strut component (joint
    // sphericity …) is the machine's, however large its share of a disagreeing figure.
    let named = statement.split("the errors of ").nth(1).unwrap();
    assert!(!named.contains("half:") && !named.contains("sphericity"), "{statement}");
}

#[test]
fn the_shipped_samples_are_what_the_generator_writes() {
    let cal = common::scratch("verify", "generate-cal");
    let c = cal.display().to_string();
    let (ok, _, err) = common::hexcal(&["calibrate", SAMPLE, "--out", &c, "--no-monte-carlo"]);
    assert!(ok, "{err}");
    let out = common::scratch("verify", "generated");
    let model = cal.join("calibrated.toml").display().to_string();
    let o = out.display().to_string();
    let (ok, stdout, err) = common::hexcal(&["verify", "generate", "--model", &model, "--seed", "11", "--out", &o]);
    assert!(ok, "{err}");
    assert!(stdout.contains("10 measured test files written"), "{stdout}");
    for shipped in sample_tests() {
        let name = Path::new(&shipped).file_name().unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            std::fs::read_to_string(&shipped).unwrap(),
            "{name:?}"
        );
    }
    // Files of the same names are not replaced without --force: every path is checked before
    // any is written.
    let (ok, _, err) = common::hexcal(&["verify", "generate", "--model", &model, "--seed", "12", "--out", &o]);
    assert!(
        !ok && err.contains(&format!("--out {o}: holds 10 of the files this run writes (ballbar_XY_cw.csv, "))
            && err.contains("or --force to replace them"),
        "{err}"
    );
    let shipped = std::fs::read_to_string(Path::new(TESTS).join("ballbar_XY_cw.csv")).unwrap();
    assert_eq!(std::fs::read_to_string(out.join("ballbar_XY_cw.csv")).unwrap(), shipped, "nothing replaced");
    let one = common::scratch("verify", "generated-one");
    std::fs::create_dir_all(&one).unwrap();
    std::fs::write(one.join("poses.csv"), "mine\n").unwrap();
    let (ok, _, err) = common::hexcal(&["verify", "generate", "--model", &model, "--out", one.to_str().unwrap()]);
    assert!(!ok && err.contains("holds 1 of the files this run writes (poses.csv)"), "{err}");
    assert_eq!(names_in(&one), ["poses.csv"], "no file written before the refusal");
    assert_eq!(std::fs::read_to_string(one.join("poses.csv")).unwrap(), "mine\n");
    // Another seed gives other readings, with --force.
    let (ok, _, err) =
        common::hexcal(&["verify", "generate", "--model", &model, "--seed", "12", "--out", &o, "--force"]);
    assert!(ok, "{err}");
    let a = std::fs::read_to_string(out.join("ballbar_XY_cw.csv")).unwrap();
    assert_ne!(a, shipped);
}

#[test]
fn a_prediction_alone_gives_the_probability_of_meeting_each_limit() {
    let mc = sample_calibration().join("montecarlo");
    let (ok, stdout, err) = verify(&[], &mc, &["--spec", "circle_XY.G_bidirectional<=150um"]);
    assert!(ok, "{err}");
    assert!(stdout.contains("circle_XY.G_bidirectional<=150um: not measured; predicted P(meets)"), "{stdout}");
    assert!(!stdout.contains("P(a conforming test)"), "no U, no chance of a conforming test: {stdout}");
    // With the U of the test to be run, the prediction alone gives the chance of a conforming
    // test: the share of the trials with |x| <= L - U, written to verification.json.
    let out = common::scratch("verify", "prediction-alone");
    let o = out.display().to_string();
    let (ok, stdout, err) = verify(
        &[],
        &mc,
        &["--spec", "circle_XY.G_bidirectional<=150um", "--uncertainty", "circle_XY.G_bidirectional=20um", "--out", &o],
    );
    assert!(ok, "{err}");
    let line = stdout.lines().find(|l| l.starts_with("  circle_XY.G_bidirectional<=150um: ")).unwrap();
    assert!(
        line.contains("not measured, the test's U 20 µm from --uncertainty circle_XY.G_bidirectional=20um")
            && line.contains("P(a conforming test)"),
        "{line}"
    );
    let c = &json(&out.join("verification.json"))["conformity"][0];
    let (meets, conforming) =
        (c["probability_meets"].as_f64().unwrap(), c["probability_conforming_test"].as_f64().unwrap());
    assert!(conforming < meets && conforming > 0.0, "{c}");
    assert!(c["decision"].is_null() && c["measured"].is_null() && c["expanded_uncertainty"] == 0.02, "{c}");
    // The trials' own share, recomputed from acceptance.csv's column.
    let (ok, stdout, _) = verify(&[], &mc, &["--spec", "circle_XY.G_bidirectional<=130um"]);
    assert!(ok);
    let at_130 = stdout.lines().find(|l| l.contains("<=130um")).unwrap();
    let share = |l: &str| l.split("P(meets) ").nth(1).unwrap().split(' ').next().unwrap().parse::<f64>().unwrap();
    assert!(
        (share(at_130) - 100.0 * conforming).abs() < 0.051,
        "P(conforming test) at 150 - 20 µm is P(meets) at 130 µm: {at_130} {conforming}"
    );
}

#[test]
fn the_exit_status_says_non_conform_undecided_or_worse_with_everything_written() {
    let mc = prediction();
    let files = sample_tests();
    // The sample against its prediction: consistent; G_YZ 117.9 µm (U 1 µm) conforms to 150 µm,
    // is undecided against 118 µm; G_XY 183.3 µm does not conform to 150 µm, and that decides
    // the status over an undecided one. (Worse than predicted, 6: the halved MPE's test.)
    for (specs, status) in [
        (vec![], 0),
        (vec!["circle_YZ.G_bidirectional<=150um"], 0),
        (vec!["circle_YZ.G_bidirectional<=118um"], 5),
        (vec!["circle_XY.G_bidirectional<=150um", "circle_YZ.G_bidirectional<=118um"], 4),
    ] {
        let out = common::scratch("verify", &format!("status-{status}-{}", specs.len()));
        let o = out.display().to_string();
        let mut extra: Vec<&str> = specs.iter().flat_map(|s| ["--spec", *s]).collect();
        extra.extend(["--out", &o]);
        let (code, stdout, err) = verify_status(&files, &mc, &extra);
        assert_eq!(code, status, "{specs:?}: {err}");
        assert!(stdout.contains("verification written to"), "everything written: {stdout}");
        assert_eq!(names_in(&out), ["verification.csv", "verification.json"]);
        let last = err.lines().last().unwrap_or("");
        if status == 0 {
            assert!(!last.starts_with("hexcal:"), "{err}");
        } else {
            assert!(last.starts_with("hexcal: ") && last.ends_with(&format!("(exit status {status})")), "{err}");
        }
        if status == 5 {
            assert!(
                last.contains("conformity undecided (within the guard band): circle_YZ.G_bidirectional<=118um"),
                "{err}"
            );
        }
    }
}
