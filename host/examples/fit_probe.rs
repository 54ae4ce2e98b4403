//! Profiling probe: repeated sphere fits of a 48-point ±20° cap.
use nalgebra::{Point3, Vector3};
fn main() {
    let a = Vector3::new(0.2, 0.1, -1.0).normalize();
    let u = a.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
    let v = a.cross(&u);
    let pts: Vec<Point3<f64>> = (0..48)
        .map(|i| {
            let t = (i as f64 + 0.5) / 48.0;
            let polar = 20f64.to_radians() * t.sqrt();
            let az = i as f64 * 2.399_963;
            let wiggle = 0.01 * ((i * 7919) % 13) as f64 / 13.0;
            Point3::new(412.0, -233.0, 1560.0)
                + (a * polar.cos() + (u * az.cos() + v * az.sin()) * polar.sin()) * (400.0 + wiggle)
        })
        .collect();
    let mut acc = 0.0;
    for _ in 0..10_000 {
        acc += hexcal_core::fit::fit_sphere(std::hint::black_box(&pts)).map(|s| s.0.radius_mm).unwrap_or(0.0);
    }
    println!("{acc}");
}
