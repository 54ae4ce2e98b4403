#![allow(missing_docs, clippy::unwrap_used)] // criterion macros generate undocumented items
//! Benchmarks of the core's hot paths and the Monte Carlo trial (docs/BENCHMARKS.md):
//! `cargo bench -p hexcal-tests --bench core`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexcal::acceptance::{Acceptance, TestPath};
use hexcal::config::MachineConfig;
use hexcal::procedure::budget::{ErrorModel, NoErrors, Sources};
use hexcal::procedure::dataset::PerfectDataset;
use hexcal::propagation::montecarlo::{Job, trial};
use hexcal_core::calibration::calibrate;
use hexcal_core::fit::{fit_circle, fit_concentric_spheres, fit_sphere};
use hexcal_core::kinematics::{FkOptions, forward, forward_with, jacobian, strut_lengths_mm};
use hexcal_core::{Pose, nominal};
use nalgebra::{Point3, Vector3};

/// 10 µm of noise on a ±`cap_deg` cap, so the fits iterate as on real data.
fn cap(centre: Point3<f64>, r: f64, cap_deg: f64, n: usize, phase: f64) -> Vec<Point3<f64>> {
    let mut rng = hexcal::propagation::montecarlo::trial_rng(5, 0);
    hexcal_tests::synthetic::cap_points(centre, r, Vector3::new(0.2, 0.1, -1.0), cap_deg, n, phase, 0.01, &mut rng)
}

fn kinematics(c: &mut Criterion) {
    let hex = nominal::hexapod::<f64>();
    let hex32 = nominal::hexapod::<f32>();
    let pose = Pose::from_xyz_abc_deg(80.0, -120.0, 420.0, 7.0, -11.0, 25.0).unwrap();
    let pose32 = Pose::from_xyz_abc_deg(80.0f32, -120.0, 420.0, 7.0, -11.0, 25.0).unwrap();
    c.bench_function("ik_f64_isometry", |b| b.iter(|| strut_lengths_mm(black_box(&hex), black_box(&pose))));
    c.bench_function("ik_f32_isometry", |b| b.iter(|| strut_lengths_mm(black_box(&hex32), black_box(&pose32))));
    c.bench_function("ik_f64_xyzabc", |b| {
        b.iter(|| {
            let p = Pose::from_xyz_abc_deg(black_box(80.0), -120.0, 420.0, 7.0, -11.0, 25.0).unwrap();
            strut_lengths_mm(&hex, &p)
        })
    });
    c.bench_function("ik_f32_xyzabc", |b| {
        b.iter(|| {
            let p = Pose::from_xyz_abc_deg(black_box(80.0f32), -120.0, 420.0, 7.0, -11.0, 25.0).unwrap();
            strut_lengths_mm(&hex32, &p)
        })
    });
    c.bench_function("jacobian_f64", |b| b.iter(|| jacobian(black_box(&hex), black_box(&pose))));
    let lengths = strut_lengths_mm(&hex, &pose);
    for (name, dt, dr) in [("fk_f64_warm_1um", 1e-3, 1e-5), ("fk_f64_warm_1mm", 1.0, 1e-2)] {
        let warm =
            pose.displaced(&(Vector3::new(dt, -dt, dt) / 3f64.sqrt()), &(Vector3::new(dr, dr, -dr) / 3f64.sqrt()));
        let it = forward(&hex, &lengths, &warm).unwrap().iterations;
        println!("{name}: {it} iterations");
        c.bench_function(name, |b| b.iter(|| forward(black_box(&hex), black_box(&lengths), black_box(&warm))));
    }
    // Yaw 90° is near the rotational singularity (Hadamard ratio 6e-4): timed with the
    // conditioning threshold lowered below it, as a controller that must run there would.
    let near_singular = FkOptions { min_hadamard_ratio: 1e-4, ..FkOptions::default() };
    for yaw in [60.0, 90.0] {
        let p = Pose::from_xyz_abc_deg(30.0, -20.0, 420.0, 5.0, -4.0, yaw).unwrap();
        let l = strut_lengths_mm(&hex, &p);
        let warm = p.displaced(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 0.0, 0.01));
        let it = forward_with(&hex, &l, &warm, &near_singular).unwrap().iterations;
        println!("fk_f64_yaw{yaw}: {it} iterations");
        c.bench_function(&format!("fk_f64_yaw{yaw}_1mm"), |b| {
            b.iter(|| forward_with(black_box(&hex), black_box(&l), black_box(&warm), black_box(&near_singular)))
        });
    }
}

fn fits(c: &mut Criterion) {
    let centre = Point3::new(412.0, -233.0, 1560.0);
    let sphere = cap(centre, 400.0, 20.0, 48, 0.0);
    println!("sphere fit: {} iterations", fit_sphere(&sphere).unwrap().1.iterations);
    c.bench_function("fit_sphere_48_cap20", |b| b.iter(|| fit_sphere(black_box(&sphere))));
    let a = cap(centre, 402.0, 12.0, 24, 0.0);
    let bb = cap(centre, 398.0, 12.0, 24, 1.0);
    c.bench_function("fit_concentric_2x24", |b| b.iter(|| fit_concentric_spheres(black_box(&[&a[..], &bb[..]]))));
    let ring: Vec<Point3<f64>> = (0..12)
        .map(|k| {
            Point3::new(
                50.0 * (k as f64 * std::f64::consts::FRAC_PI_6).cos(),
                50.0 * (k as f64 * std::f64::consts::FRAC_PI_6).sin(),
                -100.0 + 0.001 * (k % 3) as f64,
            )
        })
        .collect();
    c.bench_function("fit_circle_12", |b| b.iter(|| fit_circle(black_box(&ring))));
}

fn calibration(c: &mut Criterion) {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut rng = hexcal::propagation::montecarlo::trial_rng(1, 1);
    let input = data.input(&mut hexcal::procedure::budget::Sampler { model: &model, rng: &mut rng });
    c.bench_function("calibration_default_plan", |b| b.iter(|| calibrate(black_box(&input))));
    let perfect = data.input(&mut NoErrors);
    c.bench_function("calibration_default_plan_perfect", |b| b.iter(|| calibrate(black_box(&perfect))));
    c.bench_function("corrupt_default_plan", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            let mut rng = hexcal::propagation::montecarlo::trial_rng(1, i);
            data.input(&mut hexcal::procedure::budget::Sampler { model: &model, rng: &mut rng })
        })
    });
    let job = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 1 };
    c.bench_function("monte_carlo_trial", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            trial(&job, i)
        })
    });
    let mut xy = config.tests.clone();
    xy.ball_bar.truncate(1);
    let acceptance = Acceptance::new(&xy, &data.procedure.truth).unwrap().circles_only();
    let full = Job { acceptance: Some(&acceptance), ..job };
    c.bench_function("monte_carlo_trial_with_xy_ballbar", |b| {
        let mut i = 0;
        b.iter(|| {
            i += 1;
            trial(&full, i)
        })
    });
    let path = TestPath::circle(&data.procedure.truth, &xy.ball_bar[0], 150.0, 360, false).unwrap();
    let point = &path.points[37];
    let model = hexcal_core::calibration::calibrate(&input).unwrap().hexapod;
    let correction = hexcal_core::correction::StrutCorrection::ideal(data.procedure.truth.stroke).unwrap();
    c.bench_function("ballbar_point_one_newton_step", |b| {
        b.iter(|| point.actual(&data.procedure.truth, black_box(&model), &correction, &mut NoErrors))
    });
    c.bench_function("ballbar_point_full_fk", |b| {
        b.iter(|| point.actual_exact(&data.procedure.truth, black_box(&model), &correction, &[0.0; 6]))
    });
}

criterion_group!(benches, kinematics, fits, calibration);
criterion_main!(benches, solve_benches);

#[allow(dead_code)]
fn solvers(c: &mut Criterion) {
    let hex = nominal::hexapod::<f64>();
    let pose = Pose::from_xyz_abc_deg(80.0, -120.0, 420.0, 7.0, -11.0, 25.0).unwrap();
    let j = jacobian(&hex, &pose);
    let b = nalgebra::Vector6::new(0.1, -0.2, 0.3, 0.05, 0.0, -0.1);
    c.bench_function("solve6_core", |bn| bn.iter(|| hexcal_core::linalg::lu_solve(black_box(j), black_box(b), 1e-12)));
    let rows = j.transpose().data.0;
    let rhs = b.data.0[0];
    c.bench_function("lu6_factor_solve", |bn| {
        bn.iter(|| hexcal_core::linalg::Lu6::factor(&black_box(rows), 1e-12).map(|lu| lu.solve(&black_box(rhs))))
    });
    c.bench_function("solve6_nalgebra_lu", |bn| bn.iter(|| black_box(j).lu().solve(&black_box(b))));
}
criterion_group!(solve_benches, solvers);
