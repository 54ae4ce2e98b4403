//! The 6×6 Jacobian of the strut lengths with respect to a small pose change.

use nalgebra::{Matrix6, Vector6};

use crate::hexapod::{Hexapod, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// ∂l/∂x for a small motion x = (δt, δθ) of the spindle frame: δt the nose translation in M
/// (mm), δθ a rotation vector in M's axes about the nose (rad), as in [`Pose::displaced`].
///
/// Row i is (nᵢᵀ, ((R·pᵢ) × nᵢ)ᵀ) with nᵢ = vᵢ / lᵢ the unit strut vector: the first three
/// columns are dimensionless, the last three in mm/rad.
pub type StrutJacobian<T> = Matrix6<T>;

/// The strut lengths (mm) of `pose` and their Jacobian, in one pass.
///
/// A strut of zero length has no direction; its row is left zero, which makes the Jacobian
/// singular, as the geometry is.
#[must_use]
pub fn lengths_and_jacobian<T: Real>(hex: &Hexapod<T>, pose: &Pose<T>) -> (Vector6<T>, StrutJacobian<T>) {
    let r = pose.rotation_matrix();
    let t = pose.position_mm();
    let mut lengths = [T::zero(); STRUTS];
    // Column-major storage, as nalgebra keeps it: cols[c][strut].
    let mut cols = [[T::zero(); STRUTS]; 6];
    let struts = hex.base_joints_m().iter().zip(hex.platform_joints_s()).zip(lengths.iter_mut());
    for (i, ((b, p), length)) in struts.enumerate() {
        let rp = r * p.coords;
        let v = rp + t - b.coords;
        let l = v.norm();
        *length = l;
        if l > T::zero() {
            let n = v * (T::one() / l);
            let m = rp.cross(&n);
            for (col, value) in cols.iter_mut().zip([n.x, n.y, n.z, m.x, m.y, m.z]) {
                if let Some(slot) = col.get_mut(i) {
                    *slot = value;
                }
            }
        }
    }
    (Vector6::from_data(nalgebra::ArrayStorage([lengths])), Matrix6::from_data(nalgebra::ArrayStorage(cols)))
}

/// The 6×6 strut Jacobian at `pose` (see [`StrutJacobian`]).
#[must_use]
pub fn jacobian<T: Real>(hex: &Hexapod<T>, pose: &Pose<T>) -> StrutJacobian<T> {
    lengths_and_jacobian(hex, pose).1
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::kinematics::strut_lengths_mm;
    use crate::nominal;
    use nalgebra::Vector3;

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(80.0, -120.0, 420.0, 7.0, -11.0, 35.0).unwrap();
        let jac = jacobian(&hex, &pose);
        let h = 1e-5;
        for k in 0..6 {
            let mut d = Vector6::zeros();
            d[k] = h;
            let dt = Vector3::new(d[0], d[1], d[2]);
            let dr = Vector3::new(d[3], d[4], d[5]);
            let plus = strut_lengths_mm(&hex, &pose.displaced(&dt, &dr));
            let minus = strut_lengths_mm(&hex, &pose.displaced(&-dt, &-dr));
            for i in 0..6 {
                let fd = (plus[i] - minus[i]) / (2.0 * h);
                assert!(
                    (fd - jac[(i, k)]).abs() < 1e-6 * (1.0 + jac[(i, k)].abs()),
                    "row {i} col {k}: fd {fd} analytic {}",
                    jac[(i, k)]
                );
            }
        }
    }
}
