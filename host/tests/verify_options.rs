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
    assert!(line.contains("U 1.4 µm from --uncertainty axis_X.A=1.4e0um: conform"), "{line}");
    refused(&[], &mc, &["--spec", "axis_X.A<=2e"], "--spec `axis_X.A<=2e`: unit `e` is not um, mm, urad or rad");
}

#[test]
fn a_limit_or_an_uncertainty_in_the_wrong_unit_is_refused_saying_what_was_probably_meant() {
    let mc = prediction();
    let x = vec![shipped("positioning_X.csv")];
    // A limit meant in µm, written in mm: every machine would conform.
    for files in [x.clone(), Vec::new()] {
        refused(
            &files,
            &mc,
            &["--spec", "axis_X.A<=200 mm"],
            "hexcal: --spec `axis_X.A<=200 mm`: the limit 200000 µm is beyond 20 × the prediction's scale of axis_X.A (its largest trial value, ",
        );
        refused(
            &files,
            &mc,
            &["--spec", "axis_X.A<=200 mm"],
            "µm): every machine would conform to it; did you mean 200 µm (`axis_X.A<=200um`)?\n",
        );
    }
    refused(&[], &mc, &["--spec", "pose_P1.AP_a_rad<=300rad"], "did you mean 300 µrad (`pose_P1.AP_a_rad<=300urad`)?");
    // A U meant in µm, written in mm: larger than anything the test measured.
    refused(
        &x,
        &mc,
        &["--uncertainty", "axis_X.A=1.4mm"],
        "hexcal: --uncertainty `axis_X.A=1.4mm`: U = 1400 µm is larger than every figure its test measured (the largest, axis_X.A, is 172.5",
    );
    refused(
        &x,
        &mc,
        &["--uncertainty", "axis_X.A=1.4mm"],
        "not the uncertainty of a test instrument; did you mean 1.4 µm (`axis_X.A=1.4um`)?\n",
    );
    // The same in a file: `1.4` in a file in mm is 1,400 µm.
    let file =
        edited("positioning_X.csv", |t| t.replacen("# expanded_uncertainty: 0.0014", "# expanded_uncertainty: 1.4", 1));
    refused(
        &[file],
        &mc,
        &[],
        "positioning_X.csv: line 6: `# expanded_uncertainty: 1.4`: read in the file's units (mm), U = 1400 µm is larger than every figure its test measured (the largest, axis_X.A, is 172.5",
    );
    let file =
        edited("positioning_X.csv", |t| t.replacen("# expanded_uncertainty: 0.0014", "# expanded_uncertainty: 1.4", 1));
    refused(
        &[file],
        &mc,
        &[],
        "µm): not the uncertainty of a test instrument; did you mean 1.4 µm (`# expanded_uncertainty: 0.0014` in mm)?",
    );
    // A U for a figure not measured is held against the prediction's scale alone.
    refused(
        &[],
        &mc,
        &["--spec", "circle_XY.G_bidirectional<=150um", "--uncertainty", "circle_XY.G_bidirectional=20mm"],
        "--uncertainty `circle_XY.G_bidirectional=20mm`: U = 20000 µm is larger than the prediction's scale of circle_XY.G_bidirectional (its largest trial value, ",
    );
    // What fits the scale is taken.
    let (ok, _, err) = verify(&x, &mc, &["--spec", "axis_X.A<=2mm", "--uncertainty", "axis_X.A=0.1mm"]);
    assert!(ok, "{err}");
}

#[test]
fn the_same_file_named_twice_is_said_to_be_named_twice() {
    let mc = prediction();
    let x = shipped("positioning_X.csv");
    refused(
        &[x.clone(), x.clone()],
        &mc,
        &[],
        &format!("hexcal: {x}: the same measured test file is named twice on the command line; name each file once\n"),
    );
    let alias = format!("{TESTS}/./positioning_X.csv");
    refused(
        &[x.clone(), alias.clone()],
        &mc,
        &[],
        &format!("hexcal: {alias}: the same measured test file is named twice (also as {x}) on the command line"),
    );
    // Two files of one test are still that.
    let other = edited("positioning_X.csv", |t| t.to_string());
    refused(&[x.clone(), other], &mc, &[], &format!("hexcal: {x}: test `axis_X` is measured by more than one file: "));
    // A directory is not a test file; the message says what to name.
    let dir = common::scratch("verify", "a-directory");
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.display().to_string();
    refused(
        std::slice::from_ref(&d),
        &mc,
        &[],
        &format!("hexcal: {d}: is a directory, not a measured test file: name the files in it (e.g. tests/*.csv)\n"),
    );
}

#[test]
fn plausible_values_out_of_scale_are_taken_with_a_note() {
    let mc = prediction();
    let z = vec![shipped("positioning_Z.csv")];
    // A generous limit written in µm is the user's own.
    let (ok, stdout, err) = verify(&z, &mc, &["--spec", "axis_Z.B_mean<=100um"]);
    assert!(ok, "{err}");
    assert!(err.contains("warning: --spec `axis_Z.B_mean<=100um`: the limit 100 µm is beyond 20 × the prediction's scale of axis_Z.B_mean") && err.contains("taken as given"), "{err}");
    assert!(stdout.contains("axis_Z.B_mean<=100um: measured"), "{stdout}");
    // In mm, but its µm reading (0.3 µm) would lie below the measured 9.36 µm and its U: not a slip.
    let (ok, stdout, err) = verify(&z, &mc, &["--spec", "axis_Z.B<=0.3mm"]);
    assert!(ok && !err.contains("did you mean"), "{err}");
    assert!(stdout.contains("axis_Z.B<=0.3mm: measured 9.4 µm"), "{stdout}");
    // A 2 µm U on a micrometre-class axis (deviations / 100, A = 1.73 µm) is sound.
    let fine = edited("positioning_X.csv", |t| {
        let mut out = String::new();
        for line in t.lines() {
            let fields: Vec<&str> = line.split(',').collect();
            match fields.as_slice() {
                _ if line.starts_with("# expanded_uncertainty:") => out.push_str("# expanded_uncertainty: 0.002"),
                [a, target, run, dir, dev] if *a == "X" => {
                    let d: f64 = dev.parse().unwrap();
                    out.push_str(&format!("{a},{target},{run},{dir},{}", d / 100.0));
                }
                _ => out.push_str(line),
            }
            out.push('\n');
        }
        out
    });
    let (ok, stdout, err) = verify(&[fine], &mc, &["--spec", "axis_X.A<=10um"]);
    assert!(ok && !err.contains("did you mean"), "{err}");
    assert!(stdout.contains("axis_X.A<=10um: measured 1.7 µm, U 2.0 µm"), "{stdout}");
    // A U in µm larger than everything measured and predicted is taken, with a note.
    let x = vec![shipped("positioning_X.csv")];
    let (ok, _, err) = verify(&x, &mc, &["--spec", "axis_X.A<=200000um", "--uncertainty", "axis_X.A=1400um"]);
    assert!(ok, "{err}");
    assert!(err.contains("warning: --spec `axis_X.A<=200000um`: the limit 200000 µm is beyond 20 ×"), "{err}");
    assert!(err.contains("warning: --uncertainty `axis_X.A=1400um`: U = 1400 µm is larger than every figure"), "{err}");
    // A limit not above its own U can never conform.
    let (_, _, err) = verify(&x, &mc, &["--spec", "axis_X.A<=1um"]);
    assert!(err.contains("warning: --spec `axis_X.A<=1um`: the limit 1 µm is not above its own U (1.4 µm): a measurement with this U can never be found conforming"), "{err}");
}

#[test]
fn absurd_and_vanishing_values_are_refused_in_plain_words() {
    let mc = prediction();
    for (spec, says) in [
        (
            "axis_X.A<=1e308um",
            "hexcal: --spec `axis_X.A<=1e308um`: the limit is beyond 1 km: no figure of a machine is that large; check the value and its unit\n",
        ),
        ("axis_X.A<=1e400um", "hexcal: --spec `axis_X.A<=1e400um`: the limit is not finite\n"),
        (
            "axis_X.A<=0.15",
            "hexcal: --spec `axis_X.A<=0.15`: no unit after the value: give a unit: um, mm, urad or rad\n",
        ),
    ] {
        refused(&[], &mc, &["--spec", spec], says);
    }
    for (u, says) in [
        (
            "1e-300",
            "`# expanded_uncertainty: 1e-300`: read in the file's units (mm), U = 1.000e-297 µm is below 0.005 µm, the smallest the outputs print",
        ),
        ("1e308", "`# expanded_uncertainty: 1e308`: read in the file's units (mm), U is beyond 1 km"),
        ("1e400", "`expanded_uncertainty`: `1e400` is not finite"),
    ] {
        let file = edited("positioning_X.csv", |t| {
            t.replacen("# expanded_uncertainty: 0.0014", &format!("# expanded_uncertainty: {u}"), 1)
        });
        refused(
            std::slice::from_ref(&file),
            &mc,
            &["--spec", "axis_X.A<=200um"],
            &format!("hexcal: {file}: line 6: {says}"),
        );
    }
    refused(
        &[],
        &mc,
        &["--spec", "axis_X.A<=200um", "--uncertainty", "axis_X.A=1e-9um"],
        "hexcal: --uncertainty `axis_X.A=1e-9um`: U = 1.000e-9 µm is below 0.005 µm",
    );
    // An angle figure without its U names the angle field and unit.
    let poses = vec![shipped("poses.csv")];
    refused(
        &poses,
        &mc,
        &["--spec", "pose_P1.AP_a_rad<=0.005rad"],
        "# expanded_uncertainty_angle: VALUE, k = 2, in the file's angle units) or with --uncertainty pose_P1.AP_a_rad=VALUEurad",
    );
    // The report is HTML: a .pdf name is refused before any work.
    refused(
        &[shipped("positioning_X.csv")],
        &mc,
        &["--report", "r.pdf"],
        "hexcal: --report r.pdf: the report --report writes is HTML",
    );
}

#[test]
fn verify_generate_names_its_out_option_first() {
    for option in ["--machine", "--model"] {
        let out = common::scratch("verify", &format!("generate-{}", &option[2..]));
        let o = out.display().to_string();
        let (ok, _, err) = common::hexcal(&["verify", "generate", option, "/nonexistent/m.toml", "--out", &o]);
        assert!(!ok && err.starts_with(&format!("hexcal: {option} /nonexistent/m.toml: ")), "{err}");
    }
    let file = common::scratch("verify", "generate-out-file");
    std::fs::write(&file, "not a directory").unwrap();
    for out in [file.clone(), file.join("sub")] {
        let o = out.display().to_string();
        let (ok, _, err) = common::hexcal(&["verify", "generate", "--out", &o]);
        assert!(!ok && err.starts_with(&format!("hexcal: --out {o}: ")), "{err}");
    }
    let out = common::scratch("verify", "generate-out-held");
    let o = out.display().to_string();
    let (ok, _, err) = common::hexcal(&["verify", "generate", "--out", &o]);
    assert!(ok, "{err}");
    let (ok, _, err) = common::hexcal(&["verify", "generate", "--out", &o]);
    assert!(!ok && err.starts_with(&format!("hexcal: --out {o}: holds 10 of the files this run writes")), "{err}");
}
