//! Shared helpers of the cross-crate tests: point sets on caps and circles, with noise.

use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

/// `n` points on a spherical cap of half-angle `cap_deg` about `axis`, on a golden-angle
/// spiral, each displaced by normal noise of standard deviation `sigma_mm` per coordinate.
#[must_use]
pub fn cap_points(
    centre: Point3<f64>,
    radius: f64,
    axis: Vector3<f64>,
    cap_deg: f64,
    n: usize,
    sigma_mm: f64,
    seed: u64,
) -> Vec<Point3<f64>> {
    let a = axis.normalize();
    let u = a.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
    let v = a.cross(&u);
    let mut rng = Pcg64::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma_mm.max(1e-300)).ok();
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            let polar = cap_deg.to_radians() * t.sqrt();
            let az = i as f64 * 2.399_963;
            let p = centre + (a * polar.cos() + (u * az.cos() + v * az.sin()) * polar.sin()) * radius;
            match (&noise, sigma_mm > 0.0) {
                (Some(d), true) => p + Vector3::new(d.sample(&mut rng), d.sample(&mut rng), d.sample(&mut rng)),
                _ => p,
            }
        })
        .collect()
}

/// `n` points on a circle of `radius` about `centre` in the plane normal to `normal`, with
/// normal noise per coordinate.
#[must_use]
pub fn circle_points(
    centre: Point3<f64>,
    radius: f64,
    normal: Vector3<f64>,
    n: usize,
    sigma_mm: f64,
    seed: u64,
) -> Vec<Point3<f64>> {
    let nn = normal.normalize();
    let u = nn.cross(&Vector3::new(1.0, 0.2, 0.1)).normalize();
    let v = nn.cross(&u);
    let mut rng = Pcg64::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma_mm.max(1e-300)).ok();
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let p = centre + (u * a.cos() + v * a.sin()) * radius;
            match (&noise, sigma_mm > 0.0) {
                (Some(d), true) => p + Vector3::new(d.sample(&mut rng), d.sample(&mut rng), d.sample(&mut rng)),
                _ => p,
            }
        })
        .collect()
}
