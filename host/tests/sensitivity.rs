//! `hexcal plan sensitivity` and the sensitivity `plan optimise` reports: the surrogate agrees
//! with the Monte Carlo, is reproducible whatever the threads, and the command writes its
//! table.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hexcal;
use hexcal::config::MachineConfig;
use hexcal::planning::sensitivity::{Category, Method, analyse};
use hexcal::planning::target::Target;

#[test]
fn the_surrogate_agrees_with_the_monte_carlo_and_names_what_limits_it() {
    let config = MachineConfig::default();
    let target: Target = "circle_XY.G_bidirectional.p95<=200um".parse().unwrap();
    let s = analyse(&config, &target, 1_000, 7).unwrap();
    let mc = hexcal::planning::evaluate(&config, &target, 4_000, 8).unwrap();
    println!(
        "XY G p95: surrogate {:.1} µm, Monte Carlo {:.1} ± {:.1} µm",
        s.with_all * 1e3,
        mc.value * 1e3,
        mc.numerical_u * 1e3
    );
    assert_eq!(s.method, Method::Surrogate);
    assert!((s.with_all - mc.value).abs() < 0.08 * mc.value, "{} vs {}", s.with_all, mc.value);
    // On the default plan the tracker's transverse error limits the XY circle most.
    let top = s.largest().unwrap();
    assert_eq!((top.group.as_str(), top.category), ("tracker, across the beam", Category::Instrument), "{top:?}");
    // Removing a group never makes the machine worse by more than the sampling allows.
    for e in &s.effects {
        assert!(e.without <= s.with_all * 1.03, "{e:?}");
    }
}

#[test]
fn the_surrogate_is_reproducible_whatever_the_threads() {
    let config = MachineConfig::default();
    let target: Target = "axis_X.A.mean<=1mm".parse().unwrap();
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| analyse(&config, &target, 200, 3).unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_group_target_is_decomposed_by_the_law_of_propagation() {
    let config = MachineConfig::default();
    let target: Target = "u.base_joints<=1mm".parse().unwrap();
    let s = analyse(&config, &target, 100, 1).unwrap();
    assert_eq!((s.method, s.samples), (Method::Linear, 0));
    let linear = hexcal::planning::linear_value(&config, &target).unwrap();
    assert!((s.with_all - linear).abs() < 1e-12 * linear);
    // No group of the test itself for a parameter's u.
    assert!(s.effects.iter().all(|e| !e.in_test));
}

#[test]
fn the_command_prints_and_writes_the_table_and_refuses_a_bad_target() {
    let out = common::scratch("sensitivity", "table");
    std::fs::create_dir_all(&out).unwrap();
    let csv = out.join("sensitivity.csv");
    let (ok, stdout, err) =
        hexcal(&["plan", "sensitivity", "--target", "u.platform_joints<=100um", "-o", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(stdout.contains("What limits it most:") && stdout.contains("strut 0's sweep"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(header, "category,group,calibration_inputs,in_test,without_µm,share");
    assert!(text.lines().count() > 20, "{text}");
    let (ok, _, err) = hexcal(&["plan", "sensitivity", "--target", "circle_QQ.G_cw.p95<=1um"]);
    assert!(!ok && err.contains("is not an acceptance figure"), "{err}");
    let (ok, _, err) = hexcal(&["plan", "sensitivity", "--target", "u.base_joints<=1mm", "--samples", "5"]);
    assert!(!ok && err.contains("--samples must be"), "{err}");
}
