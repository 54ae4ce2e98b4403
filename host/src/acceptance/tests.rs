use super::*;
use crate::config::MachineConfig;
use crate::procedure::budget::{ErrorModel, NoErrors, Sampler, Sources};
use crate::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::calibrate;

fn setup() -> (MachineConfig, PerfectDataset, Acceptance) {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let acc = Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
    (config, data, acc)
}

fn noisy_model(config: &MachineConfig, data: &PerfectDataset, seed: u64) -> Hexapod<f64> {
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut rng = crate::propagation::montecarlo::trial_rng(seed, 0);
    calibrate(&data.input(&mut Sampler { model: &model, rng: &mut rng })).unwrap().hexapod
}

#[test]
fn one_newton_step_matches_full_forward_kinematics() {
    let (config, data, acc) = setup();
    let mut worst: f64 = 0.0;
    for seed in 0..3 {
        let model = noisy_model(&config, &data, seed);
        for (_, _, path) in &acc.circles {
            for p in &path.points {
                let one = p.actual(&data.procedure.truth, &model, &acc.correction, &mut NoErrors).unwrap();
                let exact = p.actual_exact(&data.procedure.truth, &model, &acc.correction, &[0.0; 6]).unwrap();
                worst = worst.max((one - exact).norm());
            }
        }
    }
    println!("one Newton step vs full FK on the ball-bar paths: largest difference {:.3e} mm", worst);
    assert!(worst < 1e-3, "{worst:e} mm");
}

#[test]
fn the_true_model_with_no_errors_passes_every_test_perfectly() {
    let (_, data, acc) = setup();
    let (figures, traces) = acc.run(&data.procedure.truth, &data.procedure.truth.hexapod, &mut NoErrors, true);
    assert_eq!(figures.len(), acc.figure_count());
    assert_eq!(figures.len(), figure_names(&acc.config).len());
    for (name, f) in figure_names(&acc.config).iter().zip(&figures) {
        assert!(f.abs() < 1e-9, "{name} = {f:e}");
    }
    assert_eq!(traces.unwrap().len(), 6);
}

#[test]
fn calibration_beats_the_nominal_model() {
    let (config, data, acc) = setup();
    let calibrated = noisy_model(&config, &data, 1);
    let (cal, _) = acc.run(&data.procedure.truth, &calibrated, &mut NoErrors, false);
    let (nom, _) = acc.run(&data.procedure.truth, &data.procedure.nominal.hexapod, &mut NoErrors, false);
    // G of the XY circle, clockwise.
    assert!(cal[0] < nom[0], "calibrated G {} mm, nominal {} mm", cal[0], nom[0]);
}

#[test]
fn circle_figures_of_a_known_trace() {
    let n = 360;
    let theta: Vec<f64> = (0..n).map(|k| std::f64::consts::TAU * k as f64 / n as f64).collect();
    let angles: Vec<(f64, f64)> = theta.iter().map(|t| (t.cos(), t.sin())).collect();
    // 150 mm bar, centre offset (3, −4) µm, 2 µm of ovality, radius 5 µm long.
    let r: Vec<f64> =
        theta.iter().map(|t| 150.005 + 0.003 * t.cos() - 0.004 * t.sin() + 0.001 * (2.0 * t).cos()).collect();
    let f = circle_figures(&angles, &r, &angles, &r, 150.0);
    assert!((f.g_cw_mm - 0.002).abs() < 1e-12 && (f.g_bidirectional_mm - 0.002).abs() < 1e-12);
    assert!((f.centre_offset_mm - 0.005).abs() < 1e-12);
    assert!((f.mean_radial_deviation_mm - 0.005).abs() < 1e-12);
}

#[test]
fn axis_figures_of_a_known_cycle() {
    // 3 targets, 2 runs; up errors +1 µm, down −1 µm everywhere: B = 2 µm, E = 2 µm, M = 0.
    let targets = [0.0, 100.0, 200.0];
    let mut t = Vec::new();
    let mut m = Vec::new();
    for _ in 0..2 {
        for x in targets {
            t.push(x);
            m.push(x + 0.001);
        }
        for x in targets.iter().rev() {
            t.push(*x);
            m.push(x - 0.001);
        }
    }
    let f = axis_figures(&t, &m, 3, 2);
    assert!((f.reversal_mm - 0.002).abs() < 1e-12);
    assert!((f.systematic_mm - 0.002).abs() < 1e-12);
    assert!(f.mean_error_range_mm.abs() < 1e-12);
    assert!((f.repeatability_mm - 0.002).abs() < 1e-12);
    assert!((f.accuracy_mm - 0.002).abs() < 1e-12);
}

/// A ball bar the machine cannot reach (340 mm radius: the YZ and ZX circles leave the
/// stroke) is reported per test and leaves the parameter statistics as they are: the
/// calibrations are valid samples whether or not a test could run afterwards.
#[test]
fn an_unreachable_test_is_reported_and_does_not_bias_the_parameters() {
    use crate::propagation::montecarlo::{analyse, run_range};
    let reachable = MachineConfig::default();
    let mut unreachable = reachable.clone();
    unreachable.tests.ball_bar_radius_mm = 340.0;
    let mut runs = Vec::new();
    for config in [&reachable, &unreachable] {
        let data = PerfectDataset::build(config).unwrap();
        let model = ErrorModel::new(&config.budget, Sources::All);
        let acceptance = Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
        let job =
            crate::propagation::montecarlo::Job { data: &data, model: &model, acceptance: Some(&acceptance), seed: 3 };
        let results = run_range(&job, 0..60, |_| {});
        runs.push(analyse(&results, 0));
    }
    let (good, bad) = (&runs[0], &runs[1]);
    assert!(bad.failures.is_empty(), "{:?}", bad.failures);
    assert_eq!(good.parameters, bad.parameters, "the parameter statistics must not depend on the tests");
    let not_run = crate::acceptance::test_starts(&unreachable.tests);
    let yz = not_run.iter().find(|(n, _)| n == "circle_YZ").unwrap().1;
    assert_eq!(bad.figures_not_run[yz], 60);
    let xy = not_run.iter().find(|(n, _)| n == "circle_XY").unwrap().1;
    assert_eq!(bad.figures_not_run[xy], 0);
    assert!(bad.figures[xy].trials == 60 && bad.figures[xy].mean.is_finite());
}
