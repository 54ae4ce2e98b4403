//! Synthetic point sets for tests, benchmarks and the cap-accuracy study: points on spherical
//! caps and circles, with normal noise.

use nalgebra::{Point3, Vector3};
use rand_core::RngCore;
use rand_distr::{Distribution, Normal};

fn noisy(p: Point3<f64>, sigma_mm: f64, rng: &mut impl RngCore) -> Point3<f64> {
    match Normal::new(0.0, sigma_mm) {
        Ok(d) if sigma_mm > 0.0 => p + Vector3::new(d.sample(rng), d.sample(rng), d.sample(rng)),
        _ => p,
    }
}

/// `n` points on a spherical cap of half-angle `cap_deg` about `axis` (a golden-angle spiral
/// turned by `phase_rad`), each displaced by normal noise of `sigma_mm` per coordinate.
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn cap_points(
    centre: Point3<f64>,
    radius_mm: f64,
    axis: Vector3<f64>,
    cap_deg: f64,
    n: usize,
    phase_rad: f64,
    sigma_mm: f64,
    rng: &mut impl RngCore,
) -> Vec<Point3<f64>> {
    let a = axis.normalize();
    let u = a.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
    let v = a.cross(&u);
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            let polar = cap_deg.to_radians() * t.sqrt();
            let az = i as f64 * 2.399_963 + phase_rad;
            let p = centre + (a * polar.cos() + (u * az.cos() + v * az.sin()) * polar.sin()) * radius_mm;
            noisy(p, sigma_mm, rng)
        })
        .collect()
}

/// `n` points equally spaced on a circle of `radius_mm` about `centre` in the plane normal to
/// `normal`, each displaced by normal noise of `sigma_mm` per coordinate.
#[must_use]
pub fn circle_points(
    centre: Point3<f64>,
    radius_mm: f64,
    normal: Vector3<f64>,
    n: usize,
    sigma_mm: f64,
    rng: &mut impl RngCore,
) -> Vec<Point3<f64>> {
    let nn = normal.normalize();
    let u = nn.cross(&Vector3::new(1.0, 0.2, 0.1)).normalize();
    let v = nn.cross(&u);
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            noisy(centre + (u * a.cos() + v * a.sin()) * radius_mm, sigma_mm, rng)
        })
        .collect()
}
