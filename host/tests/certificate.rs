//! The calibration certificate's inputs (docs/CERTIFICATE.md): the measurement file's header
//! lines (environment, dates, tracker) carried into calibration.json and onto the page with
//! where each came from, a disagreement with the certificate file refused before the run,
//! and the conformity statements of a verification of the calibration's own prediction.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::path::{Path, PathBuf};

mod common;

use common::hexcal;

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");

/// The header lines the tests add after the sample's `# units: in` (its line 2): lines 3–7.
const CONDITIONS: &str = "# temperature_c: 20.1\n# pressure_hpa: 1009.5\n# humidity_percent: 41\n# measured_on: 2026-12-15\n# tracker_serial: T-1\n";

fn temp(name: &str) -> PathBuf {
    common::scratch("certificate", name)
}

/// The sample measurement with `lines` after its units line, written into `dir`.
fn sample_with(dir: &Path, lines: &str) -> PathBuf {
    let text = std::fs::read_to_string(SAMPLE).unwrap();
    let (head, rest) = text.split_once("# units: in\n").unwrap();
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("measured.csv");
    std::fs::write(&path, format!("{head}# units: in\n{lines}{rest}")).unwrap();
    path
}

/// A certificate file without the environment and the dates of measurement, with `extra`.
fn certificate(dir: &Path, extra: &str) -> PathBuf {
    let text = "number = \"HX-2026-0143\"\nissued = \"2026-12-17\"\n\
        laboratory = { name = \"Example Metrology Lab\", address = \"1 Gauge Street\" }\n\
        customer = { name = \"Example Machine Builder\", address = \"2 Spindle Road\" }\n\
        item = { manufacturer = \"Example Hexapods\", serial = \"SN-0042\", location = \"Hall 3\" }\n\
        tracker = { model = \"Tracker T\", serial = \"T-1\", certificate = \"TC-77\", traceability = \"the SI metre\" }\n\
        authorised_by = { name = \"A. Person\", function = \"head of laboratory\" }\n";
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("certificate.toml");
    std::fs::write(&path, format!("{text}{extra}")).unwrap();
    path
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The value of attribute `name` in the opening tag `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

/// Checks every number of `html` marked as coming from `source` against `doc`; returns how
/// many there are.
fn check_numbers(html: &str, source: &str, doc: &serde_json::Value) -> usize {
    let mut checked = 0;
    for piece in html.split("<td class=\"n\"").skip(1) {
        let (tag, rest) = piece.split_once('>').unwrap();
        if attr(tag, "data-src") != Some(source) {
            continue;
        }
        let shown = rest.split("</td>").next().unwrap();
        let key = attr(tag, "data-key").unwrap();
        let scale: f64 = attr(tag, "data-scale").unwrap().parse().unwrap();
        let digits: i32 = attr(tag, "data-digits").unwrap().parse().unwrap();
        let value = doc.pointer(key).unwrap_or_else(|| panic!("{source}{key} is not in the file")).as_f64().unwrap();
        let s = 10f64.powi(digits);
        let r = (value * scale * s).round() / s;
        assert_eq!(shown, format!("{:.*}", digits.max(0) as usize, if r == 0.0 { 0.0 } else { r }), "{source}{key}");
        checked += 1;
    }
    checked
}

/// `calibrate` of `measurements` into `out` with the certificate and `extra` options; the
/// report's certificate page.
fn calibrate(measurements: &Path, out: &Path, cert: &Path, extra: &[&str]) -> Result<String, String> {
    calibrate_printing(measurements, out, cert, extra).map(|(page, _)| page)
}

/// [`calibrate`], with what it printed.
fn calibrate_printing(
    measurements: &Path,
    out: &Path,
    cert: &Path,
    extra: &[&str],
) -> Result<(String, String), String> {
    let report = out.with_extension("html");
    let mut args = vec!["calibrate", measurements.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend(["--trials", "200", "--judge-trials", "200", "--report", report.to_str().unwrap()]);
    args.extend(["--certificate", cert.to_str().unwrap()]);
    args.extend(extra);
    let (ok, stdout, err) = hexcal(&args);
    if !ok {
        return Err(err);
    }
    let html = std::fs::read_to_string(&report).unwrap();
    let page = html.split("<section id=\"certificate\">").nth(1).unwrap().split("</section>").next().unwrap();
    Ok((page.to_owned(), stdout))
}

#[test]
fn the_measurement_files_conditions_and_a_verifications_conformity_reach_the_certificate() {
    let dir = temp("conditions");
    let measured = sample_with(&dir, CONDITIONS);
    let cert = certificate(&dir, "");
    let out = dir.join("cal");
    let page = calibrate(&measured, &out, &cert, &[]).unwrap();
    let calibration = json(&out.join("calibration.json"));
    assert_eq!(
        calibration.pointer("/conditions/temperature_c").unwrap(),
        &serde_json::json!({"value": 20.1, "line": 3})
    );
    assert_eq!(calibration.pointer("/conditions/measured_on/0/value").unwrap(), "2026-12-15");
    assert_eq!(calibration.pointer("/conditions/tracker/serial/line").unwrap(), 7);
    for field in [
        "20.1 °C <span class=\"from\">(measurement file, line 3)</span>",
        "1009.5 hPa <span class=\"from\">(measurement file, line 4)</span>",
        "41 % <span class=\"from\">(measurement file, line 5)</span>",
        "2026-12-15 <span class=\"from\">(measurement file, line 6)</span>",
        "serial from the certificate file and measurement file, line 7",
        "Statement of conformity: none is made",
    ] {
        assert!(page.contains(field), "the certificate lacks {field}");
    }
    assert!(!page.contains("class=\"missing\""), "the measurement file completes the certificate: {page}");

    // The verification of this calibration's prediction, and the certificate issued with it.
    let verified = dir.join("verified");
    let tests = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/tests");
    let mut files: Vec<String> =
        std::fs::read_dir(tests).unwrap().map(|e| e.unwrap().path().display().to_string()).collect();
    files.sort();
    let mut args = vec!["verify"];
    args.extend(files.iter().map(String::as_str));
    let prediction = out.join("montecarlo").display().to_string();
    let v_out = verified.display().to_string();
    args.extend(["--prediction", &prediction, "--spec", "circle_XY.G_bidirectional<=150um"]);
    args.extend(["--spec", "pose_P1.AP<=100um", "--uncertainty", "pose_P1.AP=5um", "--out", &v_out]);
    // A limit the measurement does not meet: verify writes everything and ends with its
    // non-conformity status, 4 (docs/VERIFY.md).
    let (ok, _, err) = hexcal(&args);
    assert!(!ok && err.contains("does not conform: circle_XY.G_bidirectional<=150um (exit status 4)"), "{err}");
    let file = verified.join("verification.json");
    let elsewhere = calibrate(&measured, &dir.join("other"), &cert, &["--verification", file.to_str().unwrap()]);
    assert!(elsewhere.unwrap_err().contains("not this calibration's"), "another calibration's prediction refused");
    let (page, stdout) =
        calibrate_printing(&measured, &out, &cert, &["--force", "--verification", file.to_str().unwrap()]).unwrap();
    let v = json(&file);
    // The summary the output leads with states the conformity and flags the limit not met.
    let summary = stdout.split("  (the full tables follow").next().unwrap();
    let conformity = format!("  conformity (from {}, ISO 14253-1 guarded acceptance): ", file.display());
    assert!(summary.contains(&conformity), "{summary}");
    assert!(summary.contains("    - conformity: circle_XY.G_bidirectional<=150um does not conform\n"), "{summary}");
    assert!(page.contains("Statement of conformity (ISO/IEC 17025 §7.8.6)"), "{page}");
    assert!(page.contains("Decision rule: ISO 14253-1 guarded acceptance"), "the decision rule");
    for c in v["conformity"].as_array().unwrap() {
        let words = match c["decision"].as_str().unwrap() {
            "conform" => "<td>conforms</td>",
            "non-conform" => "<td>does not conform</td>",
            _ => "the value lies within the guard band",
        };
        let spec = c["spec"].as_str().unwrap().replace('<', "&lt;");
        let row = page.split(&format!("<td>{spec}</td>")).nth(1).unwrap();
        assert!(row.split("</tr>").next().unwrap().contains(words), "{} states {words}", c["spec"]);
    }
    assert_eq!(check_numbers(&page, "verification", &v), 2 * 4, "limit, measured, U, P(meets) of each");
    another_run_of_the_same_directory_is_refused(&measured, &out, &cert, &file);
}

/// A verification of this directory's prediction given to another run of it is refused
/// before the run, the verified calibration left as it was: another seed or number of trials
/// (the message states the verified ones), another machine file, another error model (by the
/// measured machine), predicted means that are not the prediction's, a verification of an
/// earlier schema; the same calibration named by another path is accepted; a prediction
/// replaced since it was verified is refused whatever the seed.
fn another_run_of_the_same_directory_is_refused(measured: &Path, out: &Path, cert: &Path, file: &Path) {
    let report = out.with_extension("html");
    let args_for = |file: &Path, extra: &[&str]| {
        let mut args: Vec<String> =
            ["calibrate", measured.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force"]
                .map(String::from)
                .to_vec();
        args.extend(["--report", report.to_str().unwrap()].map(String::from));
        args.extend(["--judge-trials", "200", "--certificate", cert.to_str().unwrap()].map(String::from));
        args.extend(["--verification", file.to_str().unwrap()].map(String::from));
        args.extend(extra.iter().map(|s| (*s).to_owned()));
        args
    };
    let intact =
        || (std::fs::read(out.join("calibration.json")).ok(), std::fs::read(out.join("montecarlo/summary.json")).ok());
    let refused = |file: &Path, extra: &[&str]| {
        let before = intact();
        assert!(before.0.is_some() && before.1.is_some());
        let args = args_for(file, extra);
        let (ok, stdout, err) = hexcal(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(!ok, "{args:?} was not refused");
        assert!(!stdout.contains("Monte Carlo around the measured machine"), "refused after the run: {stdout}");
        assert_eq!(intact(), before, "the verified calibration changed after {args:?}: {err}");
        err
    };
    let err = refused(file, &["--trials", "200", "--seed", "2"]);
    assert!(err.contains("it verified the prediction of seed 1 and 200 trials, this calibration's has seed 2 and 200 trials: give --seed 1 --trials 200"), "{err}");
    let err = refused(file, &["--trials", "300"]);
    assert!(
        err.contains(
            "it verified the prediction of seed 1 and 200 trials, this calibration's has seed 1 and 300 trials"
        ),
        "{err}"
    );
    // Another machine file than the verified calibration's (the built-in default machine).
    let machine = out.with_file_name("another-machine.toml");
    std::fs::copy(out.join("measured.toml"), &machine).unwrap();
    let err = refused(file, &["--trials", "200", "--machine", machine.to_str().unwrap()]);
    assert!(err.contains("the calibration it verified used the machine file built-in default, this one"), "{err}");
    // The same files, another measured machine: refused after the judgement, before the
    // Monte Carlo and before anything is removed.
    let err = refused(file, &["--trials", "200", "--error-model", "physical"]);
    assert!(err.contains("this calibration's measured machine is not the one whose prediction it verified"), "{err}");
    // The same seed and trials, but a verification whose predicted means are another run's.
    let mut v = json(file);
    let mean = v["figures"][0]["mean"].as_f64().unwrap();
    v["figures"][0]["mean"] = serde_json::json!(mean * 1.01);
    let other = out.with_file_name("other-verification.json");
    std::fs::write(&other, serde_json::to_string(&v).unwrap()).unwrap();
    let err = refused(&other, &["--trials", "200"]);
    let name = v["figures"][0]["name"].as_str().unwrap();
    assert!(
        err.contains(&format!("it verified another prediction than this calibration's: {name} predicted mean")),
        "{err}"
    );
    let mut old = json(file);
    old["schema"] = serde_json::json!("hexcal-verification/1");
    std::fs::write(&other, serde_json::to_string(&old).unwrap()).unwrap();
    let err = refused(&other, &["--trials", "200"]);
    assert!(
        err.contains("made by an earlier hexcal (hexcal-verification/1)") && err.contains("re-run `hexcal verify"),
        "{err}"
    );
    the_same_prediction_by_another_path_is_accepted(out, &args_for);
    a_prediction_replaced_since_is_refused(measured, out, file, &refused);
}

/// A verification made from the calibration's parent directory with a relative prediction
/// path records the canonical one, and a calibration naming its directory by the absolute
/// path is accepted (its Monte Carlo gives the verified prediction again).
fn the_same_prediction_by_another_path_is_accepted(out: &Path, args_for: &dyn Fn(&Path, &[&str]) -> Vec<String>) {
    let parent = out.parent().unwrap();
    let tests = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/tests");
    let mut files: Vec<String> =
        std::fs::read_dir(tests).unwrap().map(|e| e.unwrap().path().display().to_string()).collect();
    files.sort();
    let prediction = format!("{}/montecarlo", out.file_name().unwrap().to_str().unwrap());
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .current_dir(parent)
        .arg("verify")
        .args(&files)
        .args(["--prediction", &prediction, "--spec", "pose_P1.AP<=100um", "--uncertainty", "pose_P1.AP=5um"])
        .args(["--out", "relative"])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let relative = parent.join("relative/verification.json");
    let recorded = json(&relative)["prediction"].as_str().unwrap().to_owned();
    assert_eq!(Path::new(&recorded), out.join("montecarlo").canonicalize().unwrap(), "a canonical path");
    let args = args_for(&relative, &["--trials", "200"]);
    let (ok, _, err) = hexcal(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "the same calibration by its absolute path was refused: {err}");
}

/// The calibration's prediction replaced after it was verified (another seed): the
/// verification is refused before the run, with the request's seed or the verified one, and
/// the calibration now there is left as it is.
fn a_prediction_replaced_since_is_refused(
    measured: &Path,
    out: &Path,
    file: &Path,
    refused: &dyn Fn(&Path, &[&str]) -> String,
) {
    let mut args = vec!["calibrate", measured.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force"];
    args.extend(["--trials", "200", "--judge-trials", "200", "--seed", "2"]);
    let (ok, _, err) = hexcal(&args);
    assert!(ok, "{err}");
    for seed in ["1", "2"] {
        let err = refused(file, &["--trials", "200", "--seed", seed]);
        assert!(
            err.contains("the prediction it verified has been replaced since")
                && err.contains("verify the current one"),
            "--seed {seed}: {err}"
        );
    }
}

#[test]
fn a_disagreement_a_bad_header_line_or_a_bad_verification_is_refused_before_the_run() {
    let dir = temp("refused");
    let measured = sample_with(&dir, CONDITIONS);
    let out = dir.join("cal");
    let cert = certificate(&dir, "[environment]\ntemperature_c = 20.4\n");
    let err = calibrate(&measured, &out, &cert, &[]).unwrap_err();
    assert!(
        err.contains("environment.temperature_c: the certificate file")
            && err.contains("says 20.4")
            && err.contains("says 20.1 (line 3)"),
        "{err}"
    );
    let hot = sample_with(&dir.join("hot"), "# humidity_percent: 140\n");
    let (ok, _, err) = hexcal(&["calibrate", hot.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!ok && err.contains("measured.csv: line 3: humidity_percent: 140 % is outside"), "{err}");
    let cert = certificate(&dir, "");
    let not_one = dir.join("calibration.json");
    std::fs::write(&not_one, "{\"schema\": \"hexcal-calibration/1\"}").unwrap();
    let err = calibrate(&measured, &out, &cert, &["--verification", not_one.to_str().unwrap()]).unwrap_err();
    assert!(err.contains("not a verification (its schema is `hexcal-calibration/1`"), "{err}");
    let (ok, _, err) = hexcal(&["calibrate", SAMPLE, "--out", out.to_str().unwrap(), "--verification", "v.json"]);
    assert!(!ok && err.contains("--certificate"), "--verification needs --certificate: {err}");
    assert!(!out.exists(), "nothing written");
}
