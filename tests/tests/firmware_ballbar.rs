//! A ball-bar circle run on the firmware simulator's f32 controller, from the f32 parameter
//! block of a calibrated model, on the true machine, gives the circular deviations the host's
//! acceptance simulation gives for the same parameters (no measurement errors), to the f32
//! bound.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal::acceptance::{Acceptance, TestPath, circle_figures, figure_names};
use hexcal::config::MachineConfig;
use hexcal::procedure::budget::{ErrorModel, NoErrors, Sampler, Sources};
use hexcal::procedure::dataset::PerfectDataset;
use hexcal::propagation::montecarlo::trial_rng;
use hexcal_core::Hexapod;
use hexcal_core::calibration::calibrate;
use hexcal_core::correction::{Stroke, StrutCorrection};
use hexcal_core::kinematics::forward;
use hexcal_firmware_sim::{Controller, ParameterBlock};
use nalgebra::Vector3;

#[test]
fn the_firmware_ball_bar_matches_the_host_acceptance_simulation() {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let truth = &data.procedure.truth;
    // A model calibrated from noisy data, rounded to the controller's f32 block.
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut rng = trial_rng(5, 0);
    let recovered = calibrate(&data.input(&mut Sampler { model: &model, rng: &mut rng })).unwrap().hexapod;
    let hex32 =
        Hexapod::<f32>::from_parameters(&recovered.to_parameters().map(|v| v as f32), recovered.assembly()).unwrap();
    let stroke32 = truth.stroke.map(|s| Stroke { min_mm: s.min_mm as f32, max_mm: s.max_mm as f32 });
    let block = ParameterBlock { hexapod: hex32, correction: StrutCorrection::ideal(stroke32).unwrap() };
    // The host's simulation with the same parameters (the block widened to f64, exactly).
    let hex64 = Hexapod::<f64>::from_parameters(&hex32.to_parameters().map(f64::from), hex32.assembly()).unwrap();
    let acceptance = Acceptance::new(&config.tests, truth).unwrap();
    let (figures, _) = acceptance.run(truth, &hex64, &mut NoErrors, false);
    let names = figure_names(&config.tests);
    let host = |name: &str| figures[names.iter().position(|n| n == name).unwrap()];
    // The firmware: every commanded stop of the XY test through the controller; the true
    // machine goes where its own geometry puts it for the commanded displacements.
    let test = &config.tests.ball_bar[0];
    let (r0, n) = (config.tests.ball_bar_radius_mm, config.tests.ball_bar_points);
    let centre = Vector3::from(test.centre_mm);
    let mut controller: Controller<16> = Controller::new(hexcal_core::nominal::home_pose());
    controller.load_parameters(&block.encode()).unwrap();
    let mut truth_pose = truth.home;
    let mut run = |clockwise: bool| -> (Vec<(f64, f64)>, Vec<f64>) {
        let path = TestPath::circle(truth, test, r0, n, clockwise).unwrap();
        let mut r = Vec::with_capacity(n);
        for p in &path.points {
            let [x, y, z] = [p.pose.position_mm().x, p.pose.position_mm().y, p.pose.position_mm().z].map(|v| v as f32);
            controller.enqueue(hexcal_core::Pose::from_xyz_abc_deg(x, y, z, 0.0, 0.0, 0.0).unwrap()).unwrap();
            let tick = controller.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap();
            let lengths: [f64; 6] = core::array::from_fn(|i| {
                truth.hexapod.initial_lengths_mm()[i] + f64::from(tick.command.displacements_mm[i])
            });
            truth_pose = forward(&truth.hexapod, &lengths, &truth_pose).unwrap().pose;
            r.push((truth_pose.position_mm() - centre).norm());
        }
        (path.cos_sin, r)
    };
    let (a_cw, r_cw) = run(true);
    let (a_ccw, r_ccw) = run(false);
    let fw = circle_figures(&a_cw, &r_cw, &a_ccw, &r_ccw, r0);
    let pairs = [
        ("circle_XY.G_cw", fw.g_cw_mm),
        ("circle_XY.G_ccw", fw.g_ccw_mm),
        ("circle_XY.G_bidirectional", fw.g_bidirectional_mm),
        ("circle_XY.mean_radial_deviation", fw.mean_radial_deviation_mm),
    ];
    let mut worst = 0.0_f64;
    for (name, f) in pairs {
        let h = host(name);
        println!("{name}: firmware {:.4} µm, host {:.4} µm", f * 1e3, h * 1e3);
        worst = worst.max((f - h).abs());
    }
    println!("largest difference {:.3} µm", worst * 1e3);
    // The f32 bound on the strut commands.
    assert!(worst <= 0.25e-3, "{worst:e} mm");
}
