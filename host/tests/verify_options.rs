//! `hexcal verify`'s options: `--uncertainty` and `--spec` in their own syntax, refused when
//! given twice for a figure, exponent notation, the messages beginning with the option or the
//! file at fault, and a `--prediction` that is not a run directory.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;
mod verify_support;

use std::path::{Path, PathBuf};

use verify_support::*;

#[test]
fn uncertainty_statements_are_refused_in_their_own_syntax_and_the_same_rule_as_a_files() {
    let mc = sample_calibration().join("montecarlo");
    let poses = vec![Path::new(TESTS).join("poses.csv").display().to_string()];
    for (text, says) in [
        ("pose_P1.AP", "write FIGURE=VALUE UNIT, e.g. pose_P1.AP=5um"),
        ("pose_P1.AP=5", "no unit after the value"),
        ("pose_P1.AP=5furlong", "unit `furlong` is not um, mm, urad or rad"),
        ("pose_P1.AP=5urad", "pose_P1.AP is a length, not urad"),
        ("pose_P1.AP<=5um", "(FIGURE<=VALUE UNIT is a limit: --spec)"),
        ("pose_P1.AP=0um", "an expanded uncertainty must be positive and finite"),
        ("pose_P1.AP=-2um", "an expanded uncertainty must be positive and finite"),
        ("pose_P9.AP=5um", "pose_P9.AP is not among the measured figures"),
    ] {
        let (ok, stdout, err) = verify(&poses, &mc, &["--uncertainty", text]);
        let last = err.lines().last().unwrap_or("");
        assert!(!ok && last.starts_with(&format!("hexcal: --uncertainty `{text}`: ")) && last.contains(says), "{err}");
        assert!(!err.contains("<=") || text.contains("<="), "no --spec limit invented: {err}");
        assert!(!stdout.contains("Conformity"), "{stdout}");
        refused(&poses, &mc, &["--uncertainty", text], says);
    }
    // A file's zero U is refused by the same rule, at its line; so is a U field no figure of
    // the file uses.
    for (field, zero) in [
        ("# expanded_uncertainty: 0.0014", "# expanded_uncertainty: 0"),
        ("# units: mm", "# units: mm\n# expanded_uncertainty_angle: 0.0"),
    ] {
        let file = edited("positioning_X.csv", |t| t.replacen(field, zero, 1));
        let key = zero.lines().last().unwrap();
        refused(&[file], &mc, &[], &format!("line 6: `{key}`: an expanded uncertainty must be positive and finite"));
    }
}

#[test]
fn verify_messages_begin_with_the_option_or_the_file_at_fault() {
    let mc = sample_calibration().join("montecarlo");
    let poses = vec![Path::new(TESTS).join("poses.csv").display().to_string()];
    let m = mc.display().to_string();
    for (files, extra, begins) in [
        (
            poses.clone(),
            vec!["--spec", "pose_P1.AP<100um"],
            "--spec `pose_P1.AP<100um`: write FIGURE<=VALUE UNIT".to_string(),
        ),
        (
            poses.clone(),
            vec!["--spec", "pose_P1.AP<=0um"],
            "--spec `pose_P1.AP<=0um`: the limit must be positive".into(),
        ),
        (
            poses.clone(),
            vec!["--spec", "pose_P9.AP<=1um"],
            "--spec `pose_P9.AP<=1um`: the prediction has no figure".into(),
        ),
        (poses.clone(), vec!["--uncertainty", "x"], "--uncertainty `x`: ".into()),
        (poses.clone(), vec!["--out", &m], format!("--out {m} is --prediction's {m} as well")),
        (vec!["missing.csv".into()], vec![], "cannot read missing.csv: ".into()),
    ] {
        let (ok, _, err) = verify(&files, &mc, &extra);
        let last = err.lines().last().unwrap_or("");
        assert!(!ok && last.starts_with(&format!("hexcal: {begins}")), "{begins}: {err}");
    }
}

#[test]
fn a_prediction_that_is_not_a_run_directory_says_what_it_is() {
    let files = sample_tests();
    let nowhere = common::scratch("verify", "nowhere");
    let empty = common::scratch("verify", "empty");
    std::fs::create_dir_all(&empty).unwrap();
    let cal = sample_calibration();
    let file = PathBuf::from(&files[0]);
    for (dir, says) in [
        (
            nowhere.clone(),
            format!(
                "--prediction {}: no such directory; give the output directory of `hexcal simulate --out`",
                nowhere.display()
            ),
        ),
        (empty.clone(), format!("--prediction {}: not a run directory (it has no run-state.json)", empty.display())),
        (file.clone(), format!("--prediction {}: a file, not a run directory", file.display())),
        (
            cal.to_path_buf(),
            format!(
                "--prediction {}: a calibration's directory, not its prediction: give {}",
                cal.display(),
                cal.join("montecarlo").display()
            ),
        ),
    ] {
        refused(&files, &dir, &[], &says);
    }
}

#[test]
fn a_figure_limited_or_given_its_uncertainty_twice_is_refused_naming_both_values() {
    let mc = prediction();
    let poses = vec![shipped("poses.csv")];
    refused(
        &poses,
        &mc,
        &["--spec", "pose_P1.AP<=100um", "--spec", "pose_P1.AP<=0.08mm", "--uncertainty", "pose_P1.AP=5um"],
        "hexcal: --spec `pose_P1.AP<=100um` and --spec `pose_P1.AP<=0.08mm`: two limits on pose_P1.AP (100 µm and 80 µm); give one\n",
    );
    refused(
        &poses,
        &mc,
        &["--uncertainty", "pose_P1.AP=5um", "--uncertainty", "pose_P1.AP = 3 um"],
        "hexcal: --uncertainty `pose_P1.AP=5um` and --uncertainty `pose_P1.AP = 3 um`: two expanded uncertainties of pose_P1.AP (5 µm and 3 µm); give one\n",
    );
    // The same limit twice is one limit given twice: refused all the same.
    refused(
        &poses,
        &mc,
        &["--spec", "pose_P1.AP<=100um", "--spec", "pose_P1.AP<=100um"],
        "two limits on pose_P1.AP (100 µm and 100 µm)",
    );
}

#[test]
fn spec_and_uncertainty_values_take_exponent_notation() {
    let mc = prediction();
    let (ok, stdout, err) = verify(
        &[shipped("positioning_X.csv")],
        &mc,
        &["--spec", "axis_X.A<=2.0e2um", "--uncertainty", "axis_X.A=1.4e0um"],
    );
    assert!(ok, "{err}");
    let line = stdout.lines().find(|l| l.starts_with("  axis_X.A<=2.0e2um: ")).unwrap();
    assert!(line.contains("U 1.40 µm from --uncertainty axis_X.A=1.4e0um: conform"), "{line}");
    refused(&[], &mc, &["--spec", "axis_X.A<=2e"], "--spec `axis_X.A<=2e`: unit `e` is not um, mm, urad or rad");
}
