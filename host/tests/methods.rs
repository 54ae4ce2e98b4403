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

/// R = Rz(C)·Ry(B)·Rx(A) of a pose's `abc_deg`, and its position.
fn pose_of(pose: &serde_json::Value) -> ([f64; 3], [[f64; 3]; 3]) {
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    let pos = [f(&pose["xyz_mm"][0]), f(&pose["xyz_mm"][1]), f(&pose["xyz_mm"][2])];
    let [a, b, c] = [0, 1, 2].map(|k| f(&pose["abc_deg"][k]).to_radians());
    let (sa, ca, sb, cb, sc, cc) = (a.sin(), a.cos(), b.sin(), b.cos(), c.sin(), c.cos());
    let r = [
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ];
    (pos, r)
}

/// The six strut displacements |R·pᵢ + t − bᵢ| − L0ᵢ of `pose` (S in M) by the model
/// `parameters` (`[name, value]` pairs in the layout's order: base joints in M, platform
/// joints in S, initial lengths).
fn displacements(parameters: &serde_json::Value, pose: &serde_json::Value) -> [f64; 6] {
    let p: Vec<f64> = parameters.as_array().unwrap().iter().map(|x| x[1].as_f64().unwrap()).collect();
    let (t, r) = pose_of(pose);
    std::array::from_fn(|i| {
        let strut: Vec<f64> =
            (0..3).map(|k| t[k] + (0..3).map(|m| r[k][m] * p[18 + 3 * i + m]).sum::<f64>() - p[3 * i + k]).collect();
        strut.iter().map(|x| x * x).sum::<f64>().sqrt() - p[36 + i]
    })
}

#[test]
fn the_dataset_carries_the_pose_set_for_every_method_and_rebuilds_its_readings() {
    for method in ["sequential", "simultaneous", "both"] {
        let path = temp(&format!("dataset-{method}.json"));
        let (ok, _, err) = hexcal(&["simulate", "--method", method, "--export-dataset", path.to_str().unwrap()]);
        assert!(ok, "{method}: {err}");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(v["schema"], "hexcal-dataset/3");
        let set = &v["procedure"]["pose_set"];
        let poses = set["poses"].as_array().unwrap();
        assert_eq!((poses.len(), v["poses"].as_array().unwrap().len()), (60, 60));
        // The design starts at home: the spindle nose 400 mm up, no rotation.
        assert_eq!(poses[0]["commanded"]["xyz_mm"], serde_json::json!([0.0, 0.0, 400.0]));
        let f = |x: &serde_json::Value| x.as_f64().unwrap();
        let station = &v["procedure"]["stations"][set["station"].as_u64().unwrap() as usize];
        let (mut worst, mut worst_d) = (0.0_f64, 0.0_f64);
        for (j, pose) in poses.iter().enumerate() {
            let (pos, r) = pose_of(&pose["physical"]);
            let reading = &v["poses"][j];
            assert_eq!(reading["displacements_mm"], pose["displacements_mm"]);
            // The displacement readings: the machine file's model's inverse kinematics of the
            // commanded pose, and the true machine's struts at the physical pose, each minus
            // its initial lengths.
            for (model, at) in [("nominal_parameters", "commanded"), ("true_parameters", "physical")] {
                let d = displacements(&v[model], &pose[at]);
                for (i, d) in d.iter().enumerate() {
                    worst_d = worst_d.max((d - f(&pose["displacements_mm"][i])).abs());
                }
            }
            assert!(pose["pose_per_length"][5][5].is_number());
            for g in 0..3 {
                let s = &v["procedure"]["platform_gauge_points_s_mm"][g];
                let m: Vec<f64> = (0..3).map(|i| pos[i] + (0..3).map(|k| r[i][k] * f(&s[k])).sum::<f64>()).collect();
                for j2 in 0..3 {
                    let meas: f64 = (0..3)
                        .map(|i| f(&station["rotation"][i][j2]) * (m[i] - f(&station["translation_mm"][i])))
                        .sum();
                    worst = worst.max((meas - f(&reading["platform_points_mm"][g][j2])).abs());
                }
            }
        }
        assert!(worst < 1e-9, "{method}: pose-set readings rebuilt from the procedure differ by {worst:e} mm");
        assert!(worst_d < 1e-9, "{method}: displacement readings rebuilt from the parameters differ by {worst_d:e} mm");
    }
}
