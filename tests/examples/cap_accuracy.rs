//! How sphere-fit accuracy degrades with the cap angle (docs/FITS.md):
//! `cargo run --release -p hexcal-tests --example cap_accuracy`.
//!
//! 48 points on a golden-angle spiral over a cap of radius 400 mm (the gauge fixture's
//! distance from its base joint), normal noise of σ = 10 µm per coordinate, 2000 repetitions
//! per cap angle; RMS error of the fitted centre and radius, and the worst case.

use hexcal_core::fit::{fit_concentric_spheres, fit_sphere};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_pcg::Pcg64;

fn cap(rng: &mut Pcg64, r: f64, cap_deg: f64, n: usize, phase: f64, sigma: f64) -> Vec<Point3<f64>> {
    hexcal_tests::synthetic::cap_points(
        Point3::origin(),
        r,
        Vector3::new(0.2, 0.1, -1.0),
        cap_deg,
        n,
        phase,
        sigma,
        rng,
    )
}

fn main() {
    let sigma = 0.010;
    let reps = 2000;
    println!(
        "cap half-angle | sphere 48 pts: RMS centre, RMS radius, worst centre (µm) | 2×24 concentric, 2×24 separate (mean of the two centres): RMS centre (µm) | failures"
    );
    for cap_deg in [5.0, 10.0, 15.0, 20.0, 30.0, 45.0, 90.0] {
        let mut rng = Pcg64::seed_from_u64(cap_deg as u64);
        let (mut sc, mut sr, mut worst, mut cc, mut sep, mut failures) = (0.0, 0.0, 0.0_f64, 0.0, 0.0, 0);
        for _ in 0..reps {
            let pts = cap(&mut rng, 400.0, cap_deg, 48, 0.0, sigma);
            match fit_sphere(&pts) {
                Ok((s, _)) => {
                    let e = s.centre.coords.norm();
                    sc += e * e;
                    sr += (s.radius_mm - 400.0).powi(2);
                    worst = worst.max(e);
                }
                Err(_) => failures += 1,
            }
            let a = cap(&mut rng, 402.0, cap_deg, 24, 0.0, sigma);
            let b = cap(&mut rng, 398.0, cap_deg, 24, 1.3, sigma);
            match fit_concentric_spheres(&[&a[..], &b[..]]) {
                Ok((s, _)) => cc += s.centre.coords.norm_squared(),
                Err(_) => failures += 1,
            }
            match (fit_sphere(&a), fit_sphere(&b)) {
                (Ok((x, _)), Ok((y, _))) => sep += ((x.centre.coords + y.centre.coords) / 2.0).norm_squared(),
                _ => failures += 1,
            }
        }
        let n = f64::from(reps);
        println!(
            "{cap_deg:>5.0}° | {:>9.1} {:>9.1} {:>9.1} | {:>9.1} {:>9.1} | {failures}",
            (sc / n).sqrt() * 1e3,
            (sr / n).sqrt() * 1e3,
            worst * 1e3,
            (cc / n).sqrt() * 1e3,
            (sep / n).sqrt() * 1e3
        );
    }
}
