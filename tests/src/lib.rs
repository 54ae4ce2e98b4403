//! Shared helpers of the cross-crate tests, benchmarks and accuracy studies: the independent
//! reference solvers (test oracles, not part of `hexcal`'s API), seeded point sets on caps and
//! circles, and machines other than the built-in one.

use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_pcg::Pcg64;

/// `n` points on a cap of half-angle `cap_deg` about `axis`, with normal noise of `sigma_mm`
/// per coordinate from `seed` ([`crate::synthetic::cap_points`]).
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
    crate::synthetic::cap_points(centre, radius, axis, cap_deg, n, 0.0, sigma_mm, &mut Pcg64::seed_from_u64(seed))
}

/// `n` points on a circle, with normal noise from `seed` ([`crate::synthetic::circle_points`]).
#[must_use]
pub fn circle_points(
    centre: Point3<f64>,
    radius: f64,
    normal: Vector3<f64>,
    n: usize,
    sigma_mm: f64,
    seed: u64,
) -> Vec<Point3<f64>> {
    crate::synthetic::circle_points(centre, radius, normal, n, sigma_mm, &mut Pcg64::seed_from_u64(seed))
}

pub mod machines;
pub mod reference;
pub mod synthetic;
