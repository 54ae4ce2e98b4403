//! The built-in nominal machine: a representative 1 m-class 6-6 hexapod milling machine.
//!
//! The paper calibrated a Hexel Tornado 2000; its geometry is not in the part of the paper we
//! have, so these numbers are the project's own, chosen to be of that class (see
//! `docs/MACHINE.md`): base joints on a 700 mm radius frame 1560 mm above the worktable, in
//! pairs 20° apart centred at 0°, 120° and 240°; platform joints on a 250 mm radius, 250 mm
//! above the spindle nose, in pairs 30° apart centred at 60°, 180° and 300°; strut i joins
//! base joint i to platform joint i, giving the classic crossed 6-6 layout. At home the
//! spindle nose is 400 mm above the table, S parallel to M, and every strut is 1045.895 mm
//! long. Over the workspace ([`WORKSPACE`]) the struts span 750–1492 mm, inside the stroke
//! ([`stroke`]), and the Jacobian (rotation columns scaled by 1/250 mm) has a condition
//! number below 8.

use nalgebra::{Point3, Vector3};

use crate::correction::Stroke;
use crate::hexapod::{AssemblyMode, Hexapod, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// Radius of the base-joint circle, mm.
pub const BASE_RADIUS_MM: f64 = 700.0;
/// Height of the base joints above the worktable (M's z), mm.
pub const BASE_HEIGHT_MM: f64 = 1560.0;
/// Angular positions of the six base joints about M's z, degrees.
pub const BASE_ANGLES_DEG: [f64; STRUTS] = [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0];
/// Radius of the platform-joint circle in S, mm.
pub const PLATFORM_RADIUS_MM: f64 = 250.0;
/// Height of the platform joints above the spindle nose (S's z), mm.
pub const PLATFORM_HEIGHT_MM: f64 = 250.0;
/// Angular positions of the six platform joints about S's z, degrees.
pub const PLATFORM_ANGLES_DEG: [f64; STRUTS] = [-45.0, 45.0, 75.0, 165.0, 195.0, 285.0];
/// Height of the spindle nose above the worktable at home, mm.
pub const HOME_HEIGHT_MM: f64 = 400.0;
/// Distance of the strut gauge fixture from its base joint along the strut, mm (paper §4.1).
pub const GAUGE_FIXTURE_MM: f64 = 400.0;
/// Lower stroke limit (actuator displacement from home), mm.
pub const STROKE_MIN_MM: f64 = -330.0;
/// Upper stroke limit (actuator displacement from home), mm.
pub const STROKE_MAX_MM: f64 = 480.0;

/// The documented workspace: spindle-nose position and genhexkins angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Workspace {
    /// |x| ≤ this, mm.
    pub half_x_mm: f64,
    /// |y| ≤ this, mm.
    pub half_y_mm: f64,
    /// Lowest nose height above the table, mm.
    pub z_min_mm: f64,
    /// Highest nose height above the table, mm.
    pub z_max_mm: f64,
    /// |A|, |B| ≤ this (tilt), degrees.
    pub tilt_deg: f64,
    /// |C| ≤ this (yaw), degrees.
    pub yaw_deg: f64,
}

/// The nominal machine's workspace: ±200 mm in X and Y, 300 mm in Z (250–550 mm above the
/// table), ±15° tilt, ±30° yaw.
pub const WORKSPACE: Workspace =
    Workspace { half_x_mm: 200.0, half_y_mm: 200.0, z_min_mm: 250.0, z_max_mm: 550.0, tilt_deg: 15.0, yaw_deg: 30.0 };

#[cfg(test)]
impl Workspace {
    /// A pose drawn uniformly over the workspace box (tests only).
    pub(crate) fn random_pose<T: Real>(&self, rng: &mut impl rand::Rng) -> Pose<T> {
        let v = [
            rng.random_range(-self.half_x_mm..=self.half_x_mm),
            rng.random_range(-self.half_y_mm..=self.half_y_mm),
            rng.random_range(self.z_min_mm..=self.z_max_mm),
            rng.random_range(-self.tilt_deg..=self.tilt_deg),
            rng.random_range(-self.tilt_deg..=self.tilt_deg),
            rng.random_range(-self.yaw_deg..=self.yaw_deg),
        ]
        .map(T::lit);
        let [x, y, z, a, b, c] = v;
        Pose::from_xyz_abc_deg(x, y, z, a, b, c).expect("workspace poses are finite")
    }
}

/// The three platform (PR) gauge points in S, mm: r1, r2, r3 of the PR frame (paper eq. 1).
/// r2 − r1 has no y component in S, so PR's x projects onto S's x, as the frame convention requires (docs/ARCHITECTURE.md).
pub const PLATFORM_GAUGE_POINTS_S: [[f64; 3]; 3] =
    [[-150.0, -100.0, 150.0], [150.0, -100.0, 180.0], [0.0, 180.0, 160.0]];

fn circle<T: Real>(radius: f64, height: f64, angles_deg: &[f64; STRUTS]) -> [Point3<T>; STRUTS] {
    angles_deg.map(|a| {
        let a = T::lit(a.to_radians());
        Point3::new(T::lit(radius) * a.cos(), T::lit(radius) * a.sin(), T::lit(height))
    })
}

/// The home pose: nose at (0, 0, [`HOME_HEIGHT_MM`]) in M, S parallel to M.
#[must_use]
pub fn home_pose<T: Real>() -> Pose<T> {
    // A translation by finite constants: always a valid pose.
    Pose::new_unchecked(nalgebra::Isometry3::translation(T::zero(), T::zero(), T::lit(HOME_HEIGHT_MM)))
}

/// The PR frame in S built from [`PLATFORM_GAUGE_POINTS_S`] by paper eq. 1.
fn pr_in_s<T: Real>() -> nalgebra::Isometry3<T> {
    let [r1, r2, r3] = PLATFORM_GAUGE_POINTS_S.map(|p| Vector3::new(T::lit(p[0]), T::lit(p[1]), T::lit(p[2])));
    let x = (r2 - r1).normalize();
    let z = x.cross(&(r3 - r1)).normalize();
    let y = z.cross(&x);
    let rot = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
    nalgebra::Isometry3::from_parts(r1.into(), nalgebra::UnitQuaternion::from_rotation_matrix(&rot))
}

/// The nominal hexapod, with initial lengths equal to the strut lengths at [`home_pose`].
#[must_use]
pub fn hexapod<T: Real>() -> Hexapod<T> {
    let base = circle::<T>(BASE_RADIUS_MM, BASE_HEIGHT_MM, &BASE_ANGLES_DEG);
    let platform = circle::<T>(PLATFORM_RADIUS_MM, PLATFORM_HEIGHT_MM, &PLATFORM_ANGLES_DEG);
    let home = Vector3::new(T::zero(), T::zero(), T::lit(HOME_HEIGHT_MM));
    let mut lengths = [T::zero(); STRUTS];
    for ((l, b), p) in lengths.iter_mut().zip(&base).zip(&platform) {
        *l = (p.coords + home - b.coords).norm();
    }
    let s_in_pr = pr_in_s::<T>().inverse();
    let nose_pr = Point3::from(s_in_pr.translation.vector);
    let axis_pr = s_in_pr.rotation * Vector3::z();
    Hexapod::new_unchecked(base, platform, lengths, nose_pr, axis_pr, AssemblyMode::PlatformBelowBase)
}

/// The nominal stroke of every strut: [[`STROKE_MIN_MM`], [`STROKE_MAX_MM`]].
#[must_use]
pub fn stroke<T: Real>() -> [Stroke<T>; STRUTS] {
    [Stroke { min_mm: T::lit(STROKE_MIN_MM), max_mm: T::lit(STROKE_MAX_MM) }; STRUTS]
}
