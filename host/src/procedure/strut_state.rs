//! Where a strut is, as the repeatable errors of the physical error model see it
//! (docs/ERROR_MODEL.md): its direction at each joint, in that joint's own frame (the base
//! joint's in M, the platform joint's in S, which turns with the platform), and its static
//! load. Computed once per pose from the true machine, so a trial only evaluates its
//! realisation there.

use hexcal_core::kinematics::lengths_and_jacobian;
use hexcal_core::{Hexapod, Pose};
use nalgebra::{Matrix3, Vector3};

use crate::machine::Machine;

/// One strut at one pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrutAt {
    /// The strut, 0–5.
    pub strut: usize,
    /// The strut's direction at its base joint: its components along the two axes across
    /// the direction at home (sin θ cos φ, sin θ sin φ, θ the angle from the home direction).
    pub base_dir: [f64; 2],
    /// The same at the platform joint, in the platform's frame S.
    pub platform_dir: [f64; 2],
    /// The strut's static load under the platform's weight, as a multiple of the six struts'
    /// mean load at home (sign: compression positive for a platform hanging below the base
    /// or standing on it alike, the sign of ∂z/∂L).
    pub load: f64,
}

/// The two axes across each joint's home direction, and the mean load at home.
#[derive(Clone, Debug, PartialEq)]
pub struct JointAxes {
    base: [[Vector3<f64>; 2]; 6],
    platform: [[Vector3<f64>; 2]; 6],
    mean_home_load: f64,
}

/// Two unit vectors across `a` (unit), right-handed with it: a × ẑ normalised (a × x̂ when a
/// is within about 26° of vertical), then a × that.
fn across(a: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let helper = if a.z.abs() < 0.9 { Vector3::z() } else { Vector3::x() };
    let e1 = a.cross(&helper).normalize();
    [e1, a.cross(&e1)]
}

/// The strut's unit direction, base joint to platform joint, in M at `pose`.
fn direction(hex: &Hexapod<f64>, pose: &Pose<f64>, strut: usize) -> Vector3<f64> {
    (pose.transform_point(&hex.platform_joints_s()[strut]) - hex.base_joints_m()[strut]).normalize()
}

/// The platform's weight carried by each strut per unit weight at `pose` (virtual work:
/// f = J⁻ᵀ·w with w = −ẑ, so fᵢ = −(J⁻¹)₂ᵢ); zero for a singular Jacobian.
#[must_use]
pub fn loads(hex: &Hexapod<f64>, pose: &Pose<f64>) -> [f64; 6] {
    let (_, j) = lengths_and_jacobian(hex, pose);
    j.try_inverse().map_or([0.0; 6], |inv| core::array::from_fn(|i| -inv[(2, i)]))
}

impl JointAxes {
    /// The axes of `truth` at its home pose.
    #[must_use]
    pub fn of(truth: &Machine) -> Self {
        let hex = &truth.hexapod;
        let r_home: Matrix3<f64> = truth.home.rotation_matrix();
        let base = core::array::from_fn(|i| across(&direction(hex, &truth.home, i)));
        let platform = core::array::from_fn(|i| across(&(r_home.transpose() * direction(hex, &truth.home, i))));
        let home = loads(hex, &truth.home);
        let mean = home.iter().map(|f| f.abs()).sum::<f64>() / 6.0;
        Self { base, platform, mean_home_load: if mean > 0.0 { mean } else { 1.0 } }
    }

    /// Strut `strut` at `pose` of `hex` (the true machine these axes are of), carrying
    /// `load` (from [`loads`]) of the platform's weight.
    #[must_use]
    pub fn at(&self, hex: &Hexapod<f64>, pose: &Pose<f64>, strut: usize, load: f64) -> StrutAt {
        let n = direction(hex, pose, strut);
        let n_s = pose.rotation_matrix().transpose() * n;
        let [b1, b2] = &self.base[strut];
        let [p1, p2] = &self.platform[strut];
        StrutAt {
            strut,
            base_dir: [n.dot(b1), n.dot(b2)],
            platform_dir: [n_s.dot(p1), n_s.dot(p2)],
            load: load / self.mean_home_load,
        }
    }

    /// All six struts at `pose`.
    #[must_use]
    pub fn all_at(&self, hex: &Hexapod<f64>, pose: &Pose<f64>) -> [StrutAt; 6] {
        let f = loads(hex, pose);
        core::array::from_fn(|i| self.at(hex, pose, i, f[i]))
    }
}

impl StrutAt {
    /// The larger of the angles between the strut's direction and its home direction at its
    /// two joints, degrees.
    #[must_use]
    pub fn largest_angle_deg(&self) -> f64 {
        let s = |d: [f64; 2]| (d[0] * d[0] + d[1] * d[1]).sqrt().min(1.0).asin().to_degrees();
        s(self.base_dir).max(s(self.platform_dir))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;

    #[test]
    fn at_home_every_strut_points_along_its_axis_and_the_loads_average_one() {
        let truth = Machine::physical(&MachineConfig::default()).unwrap();
        let axes = JointAxes::of(&truth);
        let at = axes.all_at(&truth.hexapod, &truth.home);
        for a in &at {
            assert!(a.largest_angle_deg() < 1e-6, "{a:?}");
        }
        let mean = at.iter().map(|a| a.load.abs()).sum::<f64>() / 6.0;
        assert!((mean - 1.0).abs() < 1e-12, "{mean}");
        // A platform tilted by 10° about x turns every strut at its platform joint.
        let tilted =
            Pose::from_xyz_abc_rad(0.0, 0.0, truth.home.position_mm().z, 10f64.to_radians(), 0.0, 0.0).unwrap();
        let moved = axes.all_at(&truth.hexapod, &tilted);
        assert!(moved.iter().all(|a| a.largest_angle_deg() > 1.0), "{moved:?}");
    }
}
