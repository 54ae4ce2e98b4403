#![allow(missing_docs, clippy::unwrap_used)] // criterion macros generate undocumented items
//! One benchmark per stage of a Monte Carlo trial on the default machine (docs/BENCHMARKS.md,
//! "Acceptance tests and full trials"): the measurement's fill, each fit of the calibration,
//! the frames, the whole calibration, and each acceptance test with one trial's recovered
//! model and errors. `cargo bench -p hexcal-tests --bench stages`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexcal::acceptance::pose::PoseTestPath;
use hexcal::acceptance::{Acceptance, TestClock};
use hexcal::config::MachineConfig;
use hexcal::procedure::budget::{ErrorModel, Sampler, Sources};
use hexcal::procedure::dataset::PerfectDataset;
use hexcal::propagation::montecarlo::trial_rng;
use hexcal_core::calibration::{DefaultCalibrationInput, calibrate};
use hexcal_core::fit::{fit_circle, fit_concentric_spheres, fit_line, fit_plane, fit_sphere};
use hexcal_core::frame::frame_matrix_from_three_points;
use nalgebra::{Point3, Vector3};

/// 10 µm of noise on a ±`cap_deg` cap, so the fits iterate as on real data.
fn cap(centre: Point3<f64>, r: f64, cap_deg: f64, n: usize, phase: f64) -> Vec<Point3<f64>> {
    let mut rng = trial_rng(5, 0);
    hexcal_tests::synthetic::cap_points(centre, r, Vector3::new(0.2, 0.1, -1.0), cap_deg, n, phase, 0.01, &mut rng)
}

/// The measurement's fill and the calibration's stages.
fn calibration_stages(c: &mut Criterion) {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut input = DefaultCalibrationInput::new();
    c.bench_function("stage_measurement_fill", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            let mut rng = trial_rng(1, i);
            data.measurements.fill(&mut input, &mut Sampler { model: &model, rng: &mut rng });
            black_box(&input);
        })
    });
    let mut rng = trial_rng(1, 1);
    let noisy = data.input(&mut Sampler { model: &model, rng: &mut rng });
    c.bench_function("stage_calibration", |b| b.iter(|| calibrate(black_box(&noisy))));
    let centre = Point3::new(412.0, -233.0, 1560.0);
    let sphere = cap(centre, 400.0, 20.0, 48, 0.0);
    c.bench_function("stage_fit_sphere_48", |b| b.iter(|| fit_sphere(black_box(&sphere))));
    let (a, bb) = (cap(centre, 402.0, 12.0, 24, 0.0), cap(centre, 398.0, 12.0, 24, 1.0));
    c.bench_function("stage_fit_joint_concentric_2x24", |b| {
        b.iter(|| fit_concentric_spheres(black_box(&[&a[..], &bb[..]])))
    });
    let ring: Vec<Point3<f64>> = (0..12)
        .map(|k| {
            let t = k as f64 * std::f64::consts::FRAC_PI_6;
            Point3::new(50.0 * t.cos(), 50.0 * t.sin(), -100.0 + 0.001 * (k % 3) as f64)
        })
        .collect();
    c.bench_function("stage_fit_spindle_circle_12", |b| b.iter(|| fit_circle(black_box(&ring))));
    let table: Vec<Point3<f64>> =
        (0..9).map(|k| Point3::new(100.0 * (k % 3) as f64, 100.0 * (k / 3) as f64, 0.001 * (k % 2) as f64)).collect();
    c.bench_function("stage_fit_table_plane_9", |b| b.iter(|| fit_plane(black_box(&table))));
    let line: Vec<Point3<f64>> = (0..9).map(|k| Point3::new(50.0 * k as f64, 0.001 * (k % 3) as f64, 0.002)).collect();
    c.bench_function("stage_fit_x_axis_line_9", |b| b.iter(|| fit_line(black_box(&line))));
    let (p1, p2, p3) = (Point3::new(10.0, 20.0, 30.0), Point3::new(310.0, 25.0, 28.0), Point3::new(40.0, 290.0, 35.0));
    c.bench_function("stage_frame_from_three_points", |b| {
        b.iter(|| frame_matrix_from_three_points(black_box(&p1), black_box(&p2), black_box(&p3)))
    });
}

/// Each acceptance test with one trial's recovered model, its errors drawn afresh per run.
fn acceptance_stages(c: &mut Criterion) {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let truth = &data.procedure.truth;
    let mut rng = trial_rng(1, 1);
    let recovered = calibrate(&data.input(&mut Sampler { model: &model, rng: &mut rng })).unwrap().hexapod;
    let all = Acceptance::new(&config.tests, truth).unwrap();
    let mut xy = config.tests.clone();
    xy.ball_bar.truncate(1);
    let ball_bar = Acceptance::new(&xy, truth).unwrap().circles_only();
    let axes = all.clone().axes_only();
    let mut run = |name: &str, tests: &Acceptance| {
        c.bench_function(name, |b| {
            let mut i = 0;
            b.iter(|| {
                i += 1;
                let mut rng = trial_rng(2, i);
                tests.run(truth, &recovered, &mut Sampler { model: &model, rng: &mut rng }, false)
            })
        });
    };
    run("stage_ball_bar_xy_2x360", &ball_bar);
    run("stage_interferometer_3_axes", &axes);
    let pose = PoseTestPath::new(truth, config.tests.pose_test.as_ref().unwrap()).unwrap();
    c.bench_function("stage_pose_test_iso9283", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            let mut rng = trial_rng(3, i);
            let draw = &mut Sampler { model: &model, rng: &mut rng };
            pose.readings(truth, &recovered, all.correction(), draw, &mut TestClock::default())
        })
    });
    let grid = all.map().unwrap();
    c.bench_function("stage_map_grid_one_model", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            let mut rng = trial_rng(4, i);
            grid.errors(truth, &recovered, all.correction(), &mut Sampler { model: &model, rng: &mut rng })
        })
    });
}

criterion_group!(stages, calibration_stages, acceptance_stages);
criterion_main!(stages);
