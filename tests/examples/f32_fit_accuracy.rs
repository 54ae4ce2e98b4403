//! How far the f32 fits are from the f64 fits of the same points, against cap angle
//! (docs/FITS.md): `cargo run --release -p hexcal-tests --example f32_fit_accuracy`.
//!
//! 48 points on a golden-angle spiral over a cap of a 400 mm sphere centred where a base joint
//! of the built-in machine sits ((700, 0, 1560) mm, so that f32 rounds coordinates of the size
//! a calibration sees), exact or with normal noise of σ = 10 µm per coordinate, 200
//! repetitions per cap angle (the exact cap turned about its axis each time). The points are
//! rounded to f32 once; the f64 fit of those same rounded points is the reference. Also the
//! concentric fit of 2 × 24 points and the circle fit of 12 points on a 60 mm circle.

use hexcal_core::fit::{fit_circle, fit_concentric_spheres, fit_sphere};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_pcg::Pcg64;

fn to_f32(points: &[Point3<f64>]) -> (Vec<Point3<f32>>, Vec<Point3<f64>>) {
    let p32: Vec<Point3<f32>> = points.iter().map(|p| p.cast::<f32>()).collect();
    let back = p32.iter().map(|p| p.cast::<f64>()).collect();
    (p32, back)
}

/// Largest and RMS f32 − f64 centre difference (µm) over the repetitions, and f32 failures.
fn sphere_row(centre: Point3<f64>, cap_deg: f64, sigma: f64, reps: u32) -> (f64, f64, f64, f64, u32) {
    let mut rng = Pcg64::seed_from_u64(1000 + cap_deg as u64);
    let axis = Vector3::new(0.2, 0.1, -1.0);
    let (mut worst, mut sum2, mut worst_cc, mut sum2_cc, mut failures) = (0.0_f64, 0.0, 0.0_f64, 0.0, 0);
    for k in 0..reps {
        let phase = f64::from(k) * 0.37;
        let pts = hexcal_tests::synthetic::cap_points(centre, 400.0, axis, cap_deg, 48, phase, sigma, &mut rng);
        let (p32, p64) = to_f32(&pts);
        match (fit_sphere(&p32), fit_sphere(&p64)) {
            (Ok((a, _)), Ok((b, _))) => {
                let d = (a.centre.cast::<f64>() - b.centre).norm() * 1e3;
                worst = worst.max(d);
                sum2 += d * d;
            }
            _ => failures += 1,
        }
        let a = hexcal_tests::synthetic::cap_points(centre, 402.0, axis, cap_deg, 24, phase, sigma, &mut rng);
        let b = hexcal_tests::synthetic::cap_points(centre, 398.0, axis, cap_deg, 24, phase + 1.3, sigma, &mut rng);
        let ((a32, a64), (b32, b64)) = (to_f32(&a), to_f32(&b));
        match (fit_concentric_spheres(&[&a32[..], &b32[..]]), fit_concentric_spheres(&[&a64[..], &b64[..]])) {
            (Ok((x, _)), Ok((y, _))) => {
                let d = (x.centre.cast::<f64>() - y.centre).norm() * 1e3;
                worst_cc = worst_cc.max(d);
                sum2_cc += d * d;
            }
            _ => failures += 1,
        }
    }
    let n = f64::from(reps);
    (worst, (sum2 / n).sqrt(), worst_cc, (sum2_cc / n).sqrt(), failures)
}

fn main() {
    let centre = Point3::new(700.0, 0.0, 1560.0);
    let reps = 200;
    println!("f32 fit minus f64 fit of the same f32 points, centre difference in µm (largest / RMS over {reps})");
    println!("cap | exact: sphere 48, concentric 2×24 | σ = 10 µm: sphere 48, concentric 2×24 | failures");
    for cap_deg in [5.0, 10.0, 15.0, 20.0, 30.0, 45.0, 90.0] {
        let exact = sphere_row(centre, cap_deg, 0.0, reps);
        let noisy = sphere_row(centre, cap_deg, 0.010, reps);
        println!(
            "±{cap_deg:>2.0}° | {:>6.2} / {:>5.2}  {:>6.2} / {:>5.2} | {:>6.2} / {:>5.2}  {:>6.2} / {:>5.2} | {}",
            exact.0,
            exact.1,
            exact.2,
            exact.3,
            noisy.0,
            noisy.1,
            noisy.2,
            noisy.3,
            exact.4 + noisy.4
        );
    }
    let mut rng = Pcg64::seed_from_u64(7);
    let (mut worst, mut failures) = (0.0_f64, 0);
    for _ in 0..reps {
        let pts = hexcal_tests::synthetic::circle_points(
            Point3::new(120.0, -80.0, 650.0),
            60.0,
            Vector3::new(0.05, -0.02, 1.0),
            12,
            0.010,
            &mut rng,
        );
        let (p32, p64) = to_f32(&pts);
        match (fit_circle(&p32), fit_circle(&p64)) {
            (Ok((a, _)), Ok((b, _))) => worst = worst.max((a.centre.cast::<f64>() - b.centre).norm() * 1e3),
            _ => failures += 1,
        }
    }
    println!("circle, 12 points on 60 mm, σ = 10 µm: largest centre difference {worst:.3} µm, {failures} failures");
}
