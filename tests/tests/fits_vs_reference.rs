//! Every core fit against the host's independent dynamic-size reference, on the same noisy
//! data: agreement within 1e-9 mm (f64).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal_core::fit::{fit_circle, fit_concentric_spheres, fit_plane, fit_sphere};
use hexcal_tests::reference;
use hexcal_tests::{cap_points, circle_points};
use nalgebra::{Point3, Vector3};

const AGREE_MM: f64 = 1e-9;

#[test]
fn plane_agrees_with_svd() {
    for seed in 0..20 {
        let pts = circle_points(Point3::new(10.0, 20.0, 30.0), 400.0, Vector3::new(0.05, -0.02, 1.0), 16, 0.01, seed);
        let (plane, _) = fit_plane(&pts).unwrap();
        let (c, n) = reference::plane(&pts);
        assert!((plane.point - c).norm() < AGREE_MM);
        assert!(1.0 - plane.normal.dot(&n).abs() < 1e-15, "normal differs: {}", 1.0 - plane.normal.dot(&n).abs());
    }
}

#[test]
fn sphere_agrees_on_small_noisy_caps() {
    let mut worst: f64 = 0.0;
    for (seed, cap) in [10.0, 15.0, 20.0, 45.0, 90.0].iter().enumerate() {
        let c = Point3::new(412.0, -233.0, 1560.0);
        let pts = cap_points(c, 400.0, Vector3::new(0.3, -0.2, -1.0), *cap, 48, 0.01, seed as u64);
        let (s, _) = fit_sphere(&pts).unwrap();
        let (rc, rr) = reference::sphere(&pts);
        let d = (s.centre - rc).norm();
        worst = worst.max(d);
        assert!(d < AGREE_MM, "cap {cap}°: centres differ by {d:e} mm");
        assert!((s.radius_mm - rr).abs() < AGREE_MM, "cap {cap}°: radii differ");
    }
    println!("sphere vs reference: largest centre difference {worst:e} mm");
}

#[test]
fn concentric_spheres_agree() {
    let mut worst: f64 = 0.0;
    for seed in 0..10 {
        let c = Point3::new(-50.0, 80.0, 600.0);
        let a = cap_points(c, 402.0, Vector3::new(0.0, 0.3, -1.0), 12.0, 24, 0.02, seed);
        let b = cap_points(c, 398.0, Vector3::new(0.05, 0.3, -1.0), 12.0, 24, 0.02, seed + 100);
        let (s, _) = fit_concentric_spheres(&[&a[..], &b[..]]).unwrap();
        let to_vec = |v: &[Point3<f64>]| v.iter().map(|p| vec![p.x, p.y, p.z]).collect::<Vec<_>>();
        let (rc, rr) = reference::concentric(&[to_vec(&a), to_vec(&b)]);
        let d = (s.centre - Point3::new(rc[0], rc[1], rc[2])).norm();
        worst = worst.max(d);
        assert!(d < AGREE_MM, "centres differ by {d:e} mm");
        assert!((s.radii_mm[0] - rr[0]).abs() < AGREE_MM && (s.radii_mm[1] - rr[1]).abs() < AGREE_MM);
    }
    println!("concentric vs reference: largest centre difference {worst:e} mm");
}

#[test]
fn circle_agrees() {
    for seed in 0..20 {
        let pts = circle_points(Point3::new(5.0, -7.0, -100.0), 50.0, Vector3::new(0.01, 0.02, 1.0), 12, 0.005, seed);
        let (c, _) = fit_circle(&pts).unwrap();
        let (rc, rr, _) = reference::circle(&pts);
        assert!((c.centre - rc).norm() < AGREE_MM, "{:e}", (c.centre - rc).norm());
        assert!((c.radius_mm - rr).abs() < AGREE_MM);
    }
}
