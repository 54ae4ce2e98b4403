//! `hexcal simulate --method`: the simultaneous identification and the comparison of the two
//! methods on identical trials.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hexcal;

fn temp(name: &str) -> std::path::PathBuf {
    common::scratch("methods", name)
}

#[test]
fn both_methods_run_on_the_same_trials_and_are_compared() {
    let out = temp("both");
    let (ok, stdout, err) = hexcal(&[
        "simulate",
        "--method",
        "both",
        "--trials",
        "300",
        "--no-contributions",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("Identifiability of the pose set") && stdout.contains("least determined combination"),
        "{stdout}"
    );
    assert!(stdout.contains("Sequential method against simultaneous identification (300 trials each"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("methods.csv")).unwrap();
    assert!(
        csv.starts_with("figure,unit,sequential,simultaneous\n") && csv.contains("circle_XY.G_bidirectional: p95,µm,"),
        "{csv}"
    );
    assert!(out.join("summary.json").exists() && out.join("simultaneous/summary.json").exists());
    // The shared measurements (frames, spindle) have the same draws: the spindle
    // parameters' errors are identical in both runs.
    let summary = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap()
    };
    let (seq, sim) = (summary(&out), summary(&out.join("simultaneous")));
    let nose = |s: &serde_json::Value| s["parameters"][42]["monte_carlo"]["std"].as_f64().unwrap();
    assert_eq!(seq["parameters"][42]["name"], "nose.x");
    assert!((nose(&seq) - nose(&sim)).abs() < 1e-3 * nose(&seq), "{} vs {}", nose(&seq), nose(&sim));
}

#[test]
fn a_machine_without_a_pose_set_cannot_run_the_simultaneous_method() {
    let (ok, machine, _) = hexcal(&["machine"]);
    assert!(ok);
    let start = machine.find("[plan.simultaneous]").unwrap();
    let end = machine[start + 5..].find("\n[").map_or(machine.len(), |e| start + 5 + e + 1);
    let file = temp("no-pose-set.toml");
    std::fs::write(&file, format!("{}{}", &machine[..start], &machine[end..])).unwrap();
    let (ok, _, err) =
        hexcal(&["simulate", "--machine", file.to_str().unwrap(), "--method", "simultaneous", "--trials", "20"]);
    assert!(!ok && err.contains("needs the pose set: a [plan.simultaneous] table"), "{err}");
}

#[test]
fn the_simultaneous_method_refuses_what_it_cannot_do() {
    let (ok, _, err) = hexcal(&["simulate", "--method", "both", "--shard", "0/2", "--out", "/tmp/x"]);
    assert!(!ok && err.contains("--method simultaneous and both run fixed whole runs"), "{err}");
    let (ok, _, err) = hexcal(&["simulate", "--method", "simultaneous", "--adaptive"]);
    assert!(!ok && err.contains("not with --shard, --adaptive"), "{err}");
}

#[test]
fn the_effects_options_are_bounded() {
    let (ok, _, err) = hexcal(&["simulate", "--drift-um-per-h", "NaN", "--trials", "20"]);
    assert!(!ok && err.contains("--drift-um-per-h and --station-bias-ppm must be finite"), "{err}");
    let (ok, _, err) = hexcal(&["simulate", "--station-bias-ppm", "1e9", "--trials", "20"]);
    assert!(!ok && err.contains("within ±10000"), "{err}");
}
