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
        let job = crate::propagation::montecarlo::Job {
            data: &data,
            model: &model,
            acceptance: Some(&acceptance),
            simultaneous: None,
            seed: 3,
        };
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

/// The true machine's strut lengths at `pose` displaced by the twist (dt, dθ).
fn lengths_at(truth: &Machine, pose: &hexcal_core::Pose<f64>, twist: &[f64; 6]) -> nalgebra::Vector6<f64> {
    let p = pose.displaced(&Vector3::new(twist[0], twist[1], twist[2]), &Vector3::new(twist[3], twist[4], twist[5]));
    nalgebra::Vector6::from(hexcal_core::kinematics::inverse(&truth.hexapod, &p).unwrap().lengths_mm)
}

/// The tool's error (position mm, rotation rad) the Jacobian predicts at `pose` when the
/// controller's model has base joint `strut` displaced by `delta_mm`: the model commands
/// lengths shorter by u·δ (u the unit strut vector from the base joint), and the true machine
/// moves by J⁻¹ of that, J by central differences of the true inverse kinematics.
fn predicted_error(truth: &Machine, pose: &hexcal_core::Pose<f64>, strut: usize, delta_mm: &Vector3<f64>) -> [f64; 6] {
    let steps = [1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6];
    let mut j = nalgebra::Matrix6::zeros();
    for (k, h) in steps.iter().enumerate() {
        let mut twist = [0.0; 6];
        twist[k] = *h;
        let plus = lengths_at(truth, pose, &twist);
        twist[k] = -h;
        let minus = lengths_at(truth, pose, &twist);
        j.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    let platform = pose.transform_point(&truth.hexapod.platform_joints_s()[strut]);
    let u = (platform - truth.hexapod.base_joints_m()[strut]).normalize();
    let mut dl = nalgebra::Vector6::zeros();
    dl[strut] = -u.dot(delta_mm);
    let e = j.lu().solve(&dl).unwrap();
    [e[0], e[1], e[2], e[3], e[4], e[5]]
}

#[test]
fn a_displaced_base_joint_gives_the_error_field_the_jacobian_predicts() {
    let (_, data, acc) = setup();
    let truth = &data.procedure.truth;
    let grid = acc.map.as_ref().expect("the default machine maps its workspace");
    let mut p = truth.hexapod.to_parameters();
    p[1] += 0.1; // base joint 0, along y
    let model = Hexapod::from_parameters(&p, truth.hexapod.assembly()).unwrap();
    let errors = grid.errors(truth, &model, &acc.correction, &mut NoErrors);
    assert_eq!(errors.len(), 900);
    let (mut worst_mm, mut worst_rad, mut largest_mm): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (g, e) in grid.poses().zip(&errors) {
        let [x, y, z] = g.position_mm;
        let [a, b, c] = g.orientation_deg;
        let pose = hexcal_core::Pose::from_xyz_abc_deg(x, y, z, a, b, c).unwrap();
        let want = predicted_error(truth, &pose, 0, &Vector3::new(0.0, 0.1, 0.0));
        let got = e.expect("every grid pose is within the stroke");
        let d = |o: usize| ((0..3).map(|k| (got[o + k] - want[o + k]).powi(2)).sum::<f64>()).sqrt();
        worst_mm = worst_mm.max(d(0));
        worst_rad = worst_rad.max(d(3));
        largest_mm = largest_mm.max((0..3).map(|k| got[k] * got[k]).sum::<f64>().sqrt());
    }
    println!(
        "map vs Jacobian: largest difference {worst_mm:.2e} mm, {worst_rad:.2e} rad (largest error {largest_mm:.3} mm)"
    );
    // The map's strut-length error is the exact difference of lengths; the prediction is its
    // first-order term: they differ by δ²/(2l) ≈ (0.1 mm)²/(2 m), amplified by J⁻¹.
    assert!(largest_mm > 0.02, "{largest_mm} mm: the displaced joint must show");
    assert!(worst_mm < 2e-5 && worst_rad < 1e-7, "{worst_mm:e} mm, {worst_rad:e} rad");
}

#[test]
fn the_turned_model_commands_bit_for_bit_as_the_correction_does_and_refuses_the_same_poses() {
    let (config, data, acc) = setup();
    let model = noisy_model(&config, &data, 4);
    let temperatures = [acc.correction.reference_temperature_c(); 6];
    let mut turned = TurnedModel::new(&model);
    let paths = acc.circles.iter().map(|(_, _, p)| p).chain(acc.axes.iter().map(|(_, p)| p));
    let mut poses: Vec<hexcal_core::Pose<f64>> = paths.flat_map(|p| p.points.iter().map(|q| q.pose)).collect();
    // Other orientations in between (the cache is formed again), and a pose outside the stroke.
    poses.push(hexcal_core::Pose::from_xyz_abc_deg(10.0, -20.0, 420.0, 7.0, -11.0, 25.0).unwrap());
    poses.push(hexcal_core::Pose::from_xyz_abc_deg(0.0, 0.0, 400.0, 0.0, 0.0, 0.0).unwrap());
    poses.push(hexcal_core::Pose::from_xyz_abc_deg(0.0, 0.0, 4000.0, 0.0, 0.0, 0.0).unwrap());
    // Platform joint 2 moved onto its base joint: refused (a zero length, or the stroke).
    let home = model.base_joints_m()[2].coords - model.platform_joints_s()[2].coords;
    poses.push(hexcal_core::Pose::from_xyz_abc_rad(home.x, home.y, home.z, 0.0, 0.0, 0.0).unwrap());
    let mut refused = 0;
    for pose in &poses {
        let want = acc.correction.command(&model, pose, &temperatures);
        let displacements = turned.displacements_mm(pose, &acc.correction);
        match (&displacements, &want) {
            (Ok(got), Ok(want)) => assert_eq!(got.map(f64::to_bits), want.displacements_mm.map(f64::to_bits)),
            (Err(got), Err(want)) => assert_eq!(*got, AcceptanceError::Command(*want)),
            (got, want) => panic!("{got:?} against {want:?}"),
        }
        match (turned.command(pose, &acc.correction), want) {
            (Ok(got), Ok(want)) => {
                assert_eq!(got.lengths_mm.map(f64::to_bits), want.lengths_mm.map(f64::to_bits));
                assert_eq!(got.displacements_mm.map(f64::to_bits), want.displacements_mm.map(f64::to_bits));
                assert_eq!(got.sensor_mm.map(f64::to_bits), want.sensor_mm.map(f64::to_bits));
            }
            (Err(got), Err(want)) => {
                assert_eq!(got, AcceptanceError::Command(want));
                refused += 1;
            }
            (got, want) => panic!("{got:?} against {want:?}"),
        }
    }
    assert_eq!(refused, 2);
}
