//! Sphere and concentric-sphere fits (paper §3.2: joint centres from strut sweeps).

use nalgebra::{Point3, SVector};

use super::radial::{PointMap, fit_radial};
use super::{FitError, FitStats, check_points};
use crate::real::Real;

/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere<T: Real> {
    /// Centre, mm.
    pub centre: Point3<T>,
    /// Radius, mm.
    pub radius_mm: T,
}

/// K spheres about one centre, one radius each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConcentricSpheres<T: Real, const K: usize> {
    /// The common centre, mm.
    pub centre: Point3<T>,
    /// Radius of each set's sphere, mm, in the order of the sets.
    pub radii_mm: [T; K],
}

/// The orthogonal-distance least-squares sphere of `points` (≥ 4, not coplanar): algebraic
/// start, then Levenberg–Marquardt on the geometric distance.
///
/// Accurate on small caps: the geometric refinement removes the algebraic fit's bias, and
/// the solve is a 3×3 system in centred coordinates (see `docs/FITS.md` for the accuracy
/// against cap angle).
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewPoints`] (needed 4), [`FitError::Degenerate`]
/// for coplanar points (pivot ratio of the reduced algebraic system below 1000 ε), and
/// [`FitError::NotConverged`].
pub fn fit_sphere<T: Real>(points: &[Point3<T>]) -> Result<(Sphere<T>, FitStats<T>), FitError<T>> {
    let (fit, stats) = fit_concentric_spheres(&[points])?;
    let [radius_mm] = fit.radii_mm;
    Ok((Sphere { centre: fit.centre, radius_mm }, stats))
}

/// K concentric spheres: point sets that share one centre with one radius per set, fitted
/// together on orthogonal distance — the two gauge points on a strut trace two spheres about
/// the same joint, and fitting them together is better conditioned than each alone.
///
/// # Errors
/// [`FitError::NonFinite`] (index within its set), [`FitError::OutOfRange`] when the fit
/// fails and a coordinate exceeds [`super::max_coordinate_mm`] (the cause is then overflow),
/// [`FitError::TooFewPoints`] when a set is
/// empty or all sets together have fewer than 3 + K points (needed 3 + K, got the total),
/// [`FitError::Degenerate`] for coplanar points, [`FitError::NotConverged`].
pub fn fit_concentric_spheres<T: Real, const K: usize>(
    sets: &[&[Point3<T>]; K],
) -> Result<(ConcentricSpheres<T, K>, FitStats<T>), FitError<T>> {
    let mut total = 0;
    for set in sets {
        if set.is_empty() {
            return Err(FitError::TooFewPoints { needed: 1, got: 0 });
        }
        total += set.len();
    }
    if total < 3 + K || K == 0 {
        return Err(FitError::TooFewPoints { needed: 3 + K, got: total });
    }
    // Coordinates relative to the first point (within a cap's size of every other, which is
    // all the algebraic start's conditioning needs) spare a pass for the centroid. A NaN or
    // infinity anywhere makes the fit fail; only then are the points scanned for it.
    let origin = sets.first().and_then(|s| s.first()).map_or(nalgebra::Vector3::zeros(), |p| p.coords);
    let fit = match fit_radial(sets, &Centred { origin }) {
        Ok(fit) => fit,
        Err(e) => {
            for set in sets {
                check_points(set, 1)?;
            }
            return Err(e);
        }
    };
    let spheres = ConcentricSpheres { centre: Point3::from(fit.centre + origin), radii_mm: fit.radii_mm };
    Ok((spheres, fit.stats))
}

/// Points relative to an origin (the centroid, for the algebraic start's conditioning).
struct Centred<T: Real> {
    origin: SVector<T, 3>,
}

impl<T: Real> PointMap<T, 3> for Centred<T> {
    fn map(&self, p: &Point3<T>) -> SVector<T, 3> {
        p.coords - self.origin
    }
    fn shifted(&self, c: &SVector<T, 3>) -> Self {
        Self { origin: self.origin + c }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::fit::test_caps::cap;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;
    use std::vec::Vec;

    #[test]
    fn exact_sphere_on_small_cap_is_recovered() {
        let c = Point3::new(412.0, -233.0, 1560.0);
        for cap_deg in [10.0, 20.0, 90.0] {
            let pts = cap(c, 400.0, Vector3::new(0.2, 0.1, -1.0), cap_deg, 48);
            let (s, st) = fit_sphere(&pts).unwrap();
            assert!((s.centre - c).norm() < 1e-9, "cap {cap_deg}: {:e}", (s.centre - c).norm());
            assert_relative_eq!(s.radius_mm, 400.0, epsilon = 1e-9);
            assert!(st.max_mm < 1e-10);
        }
    }

    #[test]
    fn exact_concentric_spheres_are_recovered() {
        let c = Point3::new(-50.0, 80.0, 600.0);
        let a = cap(c, 402.0, Vector3::new(0.0, 0.3, -1.0), 15.0, 24);
        let b = cap(c, 398.0, Vector3::new(0.05, 0.3, -1.0), 15.0, 24);
        let (s, st) = fit_concentric_spheres(&[&a[..], &b[..]]).unwrap();
        assert!((s.centre - c).norm() < 1e-9);
        assert_relative_eq!(s.radii_mm[0], 402.0, epsilon = 1e-9);
        assert_relative_eq!(s.radii_mm[1], 398.0, epsilon = 1e-9);
        assert_eq!(st.points, 48);
    }

    /// The f32 fit of points rounded to f32 against the f64 fit of the same rounded points:
    /// centre difference in mm, and the f32 fit's iterations. A single set when the second is
    /// empty, else the concentric fit of both.
    fn f32_against_f64(sets: &[Vec<Point3<f64>>; 2]) -> (f64, u32) {
        let rounded = |v: &Vec<Point3<f64>>| -> (Vec<Point3<f32>>, Vec<Point3<f64>>) {
            let p32: Vec<Point3<f32>> = v.iter().map(|p| p.cast()).collect();
            let p64 = p32.iter().map(|p| p.cast()).collect();
            (p32, p64)
        };
        let ((a32, a64), (b32, b64)) = (rounded(&sets[0]), rounded(&sets[1]));
        if b32.is_empty() {
            let (s32, st) = fit_sphere(&a32).unwrap();
            let (s64, _) = fit_sphere(&a64).unwrap();
            return ((s32.centre.cast::<f64>() - s64.centre).norm(), st.iterations);
        }
        let (s32, st) = fit_concentric_spheres(&[&a32[..], &b32[..]]).unwrap();
        let (s64, _) = fit_concentric_spheres(&[&a64[..], &b64[..]]).unwrap();
        ((s32.centre.cast::<f64>() - s64.centre).norm(), st.iterations)
    }

    /// Uniform noise of σ = 10 µm (±17.3 µm) on every coordinate, from a fixed seed.
    fn noisy(points: Vec<Point3<f64>>, seed: u64) -> Vec<Point3<f64>> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let half = 0.010 * 3f64.sqrt();
        points.into_iter().map(|p| p + Vector3::from_fn(|_, _| rng.random_range(-half..=half))).collect()
    }

    #[test]
    fn f32_fits_converge_past_their_algebraic_start() {
        // Where a base joint of the built-in machine sits, so that f32 rounds coordinates of
        // the size a calibration sees. Over 100 caps each (turned about the axis, exact and
        // with σ = 10 µm noise), the f32 fit must come within 2.5 µm of the f64 fit of the same
        // rounded points: an iteration that stops at the algebraic start (or is stopped by
        // rounding noise in the cost) is up to 18 µm away on a ±10° cap (docs/FITS.md).
        let c = Point3::new(700.0, 0.0, 1560.0);
        let axis = Vector3::new(0.2, 0.1, -1.0);
        let turned = |k: u64, radius: f64, n: usize| {
            let a = axis + Vector3::new(0.01 * (k % 7) as f64, -0.01 * (k % 5) as f64, 0.0);
            cap(c, radius, a, 10.0, n)
        };
        let mut worst = [0.0_f64; 3];
        for k in 0..100 {
            let cases = [
                [turned(k, 400.0, 48), Vec::new()],
                [noisy(turned(k, 400.0, 48), k), Vec::new()],
                [noisy(turned(k, 402.0, 24), k), noisy(turned(k + 1, 398.0, 24), k + 500)],
            ];
            for (w, sets) in worst.iter_mut().zip(&cases) {
                *w = w.max(f32_against_f64(sets).0);
            }
        }
        std::println!(
            "±10° caps, f32 − f64 centre, largest of 100: exact {:.2} µm, noisy {:.2} µm, concentric noisy {:.2} µm",
            worst[0] * 1e3,
            worst[1] * 1e3,
            worst[2] * 1e3
        );
        for w in worst {
            assert!(w < 2.5e-3, "{w} mm");
        }
    }

    #[test]
    fn errors() {
        let c = Point3::new(0.0, 0.0, 0.0);
        let pts = cap(c, 100.0, Vector3::z(), 30.0, 10);
        assert_eq!(fit_sphere(&pts[..3]), Err(FitError::TooFewPoints { needed: 4, got: 3 }));
        let flat: Vec<_> = pts.iter().map(|p| Point3::new(p.x, p.y, 5.0)).collect();
        assert!(matches!(fit_sphere(&flat), Err(FitError::Degenerate { .. })));
        let mut bad = pts.clone();
        bad[7].x = f64::INFINITY;
        assert_eq!(fit_sphere(&bad), Err(FitError::NonFinite { index: 7 }));
        // Coordinates of 1e150 mm would overflow the sums (1e600): refused for what they are.
        let huge: Vec<_> = pts.iter().map(|p| p * 1e150).collect();
        assert!(matches!(fit_sphere(&huge), Err(FitError::OutOfRange { index: 0, .. })));
        assert!(matches!(crate::fit::fit_plane(&huge), Err(FitError::OutOfRange { index: 0, .. })));
        let empty: [Point3<f64>; 0] = [];
        assert_eq!(fit_concentric_spheres(&[&pts[..], &empty[..]]), Err(FitError::TooFewPoints { needed: 1, got: 0 }));
    }
}
