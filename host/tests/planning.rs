//! `hexcal plan optimise`: the plan it reports meets the target in a fresh Monte Carlo, and
//! the search is reproducible for a seed.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hexcal;
use hexcal::config::MachineConfig;
use hexcal::planning::space::grid;
use hexcal::planning::target::Target;

#[test]
fn the_reported_plan_meets_its_target_with_a_fresh_seed() {
    let out = common::scratch("planning", "optimise");
    let target = "circle_XY.G_bidirectional.p95<=200um";
    let (ok, stdout, err) = hexcal(&[
        "plan",
        "optimise",
        "--target",
        target,
        "--screen-trials",
        "100",
        "--confirm-trials",
        "2000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}\n{stdout}");
    assert!(stdout.contains("The cheapest plan that meets") && stdout.contains("Pareto front"), "{stdout}");
    assert!(stdout.contains("Sensitivity of circle_XY.G_bidirectional.p95"), "{stdout}");
    assert!(stdout.contains("What limits it most:"), "{stdout}");
    assert!(stdout.contains("Every acceptance figure at the chosen plan against the machine file's"), "{stdout}");
    for f in ["plan.toml", "candidates.csv", "front.csv", "front.svg", "sensitivity.csv", "figures.csv"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The headers docs/OUTPUT.md gives.
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/OUTPUT.md")).unwrap();
    let documented = |file: &str| -> String {
        let row = doc.lines().find(|l| l.starts_with(&format!("| `{file}`"))).unwrap();
        row.split("columns `").nth(1).unwrap().split('`').next().unwrap().to_owned()
    };
    let header = |file: &str| std::fs::read_to_string(out.join(file)).unwrap().lines().next().unwrap().to_owned();
    let figure = "circle_XY.G_bidirectional.p95_µm";
    assert_eq!(header("candidates.csv"), documented("candidates.csv").replace("FIGURE_UNIT", figure));
    assert_eq!(header("front.csv"), header("candidates.csv"));
    assert_eq!(header("sensitivity.csv"), documented("sensitivity.csv"));
    assert_eq!(header("figures.csv"), documented("figures.csv"));
    // The grid, and the descent's plans after it.
    let listed = std::fs::read_to_string(out.join("candidates.csv")).unwrap().lines().count() - 1;
    assert!(listed > grid(&MachineConfig::default()).len(), "{listed}");
    assert!(stdout.contains("more by a descent over the frame and spindle points"), "{stdout}");
    let sim = common::scratch("planning", "check");
    let (ok, _, err) = hexcal(&[
        "simulate",
        "--machine",
        out.join("plan.toml").to_str().unwrap(),
        "--seed",
        "9",
        "--trials",
        "3000",
        "--no-contributions",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(sim.join("acceptance.csv")).unwrap();
    let row = csv.lines().find(|l| l.starts_with("calibrated,circle_XY.G_bidirectional,")).unwrap();
    let p95: f64 = row.split(',').nth(11).unwrap().parse().unwrap();
    println!("the plan's XY G p95 with seed 9: {:.1} µm", p95 * 1e3);
    assert!(p95 <= 0.2, "{p95} mm");
}

#[test]
fn an_unreachable_target_is_reported_with_what_limits_it() {
    let out = common::scratch("planning", "unreachable");
    let (ok, stdout, err) = hexcal(&[
        "plan",
        "optimise",
        "--target",
        "axis_Z.A.p95<=1um",
        "--screen-trials",
        "100",
        "--confirm-trials",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("no plan in the search space meets axis_Z.A.p95<=1um"), "{err}");
    assert!(stdout.contains("the best screened is") && stdout.contains("% the instrument's"), "{stdout}");
    assert!(stdout.contains("What limits it most:") && out.join("sensitivity.csv").exists(), "{stdout}");
}

#[test]
fn the_screening_is_reproducible_for_a_seed_whatever_the_threads() {
    let config = MachineConfig::default();
    let target: Target = "circle_XY.G_cw.p95<=200um".parse().unwrap();
    let few: Vec<_> = grid(&config).into_iter().step_by(97).collect();
    let options = hexcal::planning::ScreenOptions { trials: 200, seed: 4, linear: false };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| hexcal::planning::screen(&config, &target, &few, &options, |_| {}))
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_group_target_is_the_largest_u_of_its_parameters() {
    use hexcal::procedure::budget::{ErrorModel, Sources};
    use hexcal::procedure::dataset::PerfectDataset;
    use hexcal::propagation::montecarlo::{Job, analyse, run_range};
    let config = MachineConfig::default();
    let target: Target = "u.initial_lengths<=1mm".parse().unwrap();
    let got = hexcal::planning::evaluate(&config, &target, 400, 3).unwrap();
    let data = PerfectDataset::build(&config).unwrap();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let job = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 3 };
    let analysis = analyse(&run_range(&job, 0..400, |_| {}), 0);
    let want = (36..42).map(|k| analysis.parameters[k].std).fold(0.0, f64::max);
    assert!((got.value - want).abs() < 1e-12, "{} vs {want}", got.value);
    assert!(got.numerical_u > 0.0 && got.numerical_u < 0.2 * got.value);
}

#[test]
fn the_linearised_screening_of_a_group_agrees_with_the_monte_carlo() {
    let config = MachineConfig::default();
    let target: Target = "u.base_joints<=1mm".parse().unwrap();
    let linear = hexcal::planning::linear_value(&config, &target).unwrap();
    let mc = hexcal::planning::evaluate(&config, &target, 4_000, 5).unwrap();
    println!(
        "largest base-joint u: linearised {:.1} µm, Monte Carlo {:.1} ± {:.1} µm",
        linear * 1e3,
        mc.value * 1e3,
        mc.numerical_u * 1e3
    );
    assert!((linear - mc.value).abs() < 0.1 * mc.value, "{linear} vs {}", mc.value);
    assert!(hexcal::planning::linear_value(&config, &"axis_X.A.p95<=1mm".parse().unwrap()).is_err());
}

#[test]
fn the_descent_improves_on_its_start_and_is_reproducible() {
    use hexcal::planning::space::Candidate;
    use hexcal::planning::{ScreenOptions, descend, screen_one, value};
    let config = MachineConfig::default();
    let target: Target = "u.base_joints<=1um".parse().unwrap();
    let options = ScreenOptions { trials: 100, seed: 2, linear: false };
    let start = screen_one(&config, &target, &Candidate::of(&config), &options);
    let run = || descend(&config, &target, std::slice::from_ref(&start), &[], &options, |_| {});
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    // Nothing the descent screened is the start itself, and its best is no worse.
    assert!(a.iter().all(|s| s.candidate != start.candidate));
    let best = a.iter().map(value).fold(f64::INFINITY, f64::min);
    println!("largest base-joint u: start {:.1} µm, descent's best {:.1} µm", value(&start) * 1e3, best * 1e3);
    assert!(best <= value(&start));
}

#[test]
fn the_linear_screening_of_a_figure_agrees_with_the_monte_carlo_screening() {
    use hexcal::planning::{ScreenOptions, screen, value};
    let config = MachineConfig::default();
    let target: Target = "circle_XY.G_bidirectional.p95<=100um".parse().unwrap();
    let few: Vec<_> = grid(&config).into_iter().step_by(211).collect();
    let mc = screen(&config, &target, &few, &ScreenOptions { trials: 2_000, seed: 3, linear: false }, |_| {});
    let linear = screen(&config, &target, &few, &ScreenOptions { trials: 1_000, seed: 3, linear: true }, |_| {});
    for (m, l) in mc.iter().zip(&linear) {
        println!("{:.1} µm Monte Carlo, {:.1} µm linear surrogate", value(m) * 1e3, value(l) * 1e3);
        assert!((value(m) - value(l)).abs() < 0.1 * value(m), "{m:?} vs {l:?}");
    }
}

#[test]
fn every_figure_is_predicted_for_both_plans() {
    let config = MachineConfig::default();
    let same = hexcal::planning::predicted_figures(&config, &config, 100, 5).unwrap();
    let mut tests = config.tests.clone();
    tests.map = None;
    assert_eq!(same.len(), hexcal::acceptance::figure_names(&tests).len());
    assert!(same.iter().all(|r| r.file_plan == r.chosen_plan && r.file_plan.trials == 100));
    let mut quick = config.clone();
    quick.plan.sweep_poses = 12;
    let t = std::time::Instant::now();
    let rows = hexcal::planning::predicted_figures(&config, &quick, 100, 5).unwrap();
    println!("two plans, 100 trials each, every figure: {:.2} s", t.elapsed().as_secs_f64());
    let xy = rows.iter().find(|r| r.figure == "circle_XY.G_bidirectional").unwrap();
    assert!(xy.chosen_plan.p95 != xy.file_plan.p95 && xy.chosen_plan.p95 > 0.0);
}
