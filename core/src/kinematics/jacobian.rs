//! The 6×6 Jacobian of the strut lengths with respect to a small pose change.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::hexapod::{Hexapod, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// ∂l/∂x for a small motion x = (δt, δθ) of the spindle frame: δt the nose translation in M
/// (mm), δθ a rotation vector in M's axes about the nose (rad), as in [`Pose::displaced`].
///
/// Row i is (nᵢᵀ, ((R·pᵢ) × nᵢ)ᵀ) with nᵢ = vᵢ / lᵢ the unit strut vector: the first three
/// columns are dimensionless, the last three in mm/rad.
pub type StrutJacobian<T> = Matrix6<T>;

/// The strut vectors of one pose, from which both the lengths and the Jacobian follow:
/// forward kinematics computes these once per iterate and forms the Jacobian only when the
/// iterate has not yet converged.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StrutGeometry<T> {
    /// R·pᵢ: platform joint i relative to the nose, in M's axes, mm.
    arms_mm: [Vector3<T>; STRUTS],
    /// vᵢ = R·pᵢ + t − bᵢ, mm.
    struts_mm: [Vector3<T>; STRUTS],
    /// lᵢ² = |vᵢ|², mm²: forward kinematics iterates on these, without square roots.
    pub(crate) squared_lengths_mm2: [T; STRUTS],
}

impl<T: Real> StrutGeometry<T> {
    /// The strut vectors of `pose`.
    #[inline]
    pub(crate) fn new(hex: &Hexapod<T>, pose: &Pose<T>) -> Self {
        let mut out = Self::zeros();
        out.update(hex, pose);
        out
    }

    /// All zeros, to be filled by [`StrutGeometry::update`].
    pub(crate) fn zeros() -> Self {
        let zero = Vector3::zeros();
        Self { arms_mm: [zero; STRUTS], struts_mm: [zero; STRUTS], squared_lengths_mm2: [T::zero(); STRUTS] }
    }

    /// Recomputes the strut vectors in place for `pose`.
    #[inline]
    pub(crate) fn update(&mut self, hex: &Hexapod<T>, pose: &Pose<T>) {
        let (r, t_mm): (Matrix3<T>, _) = (pose.rotation_matrix(), pose.position_mm());
        let slots = self.arms_mm.iter_mut().zip(self.struts_mm.iter_mut()).zip(self.squared_lengths_mm2.iter_mut());
        for (((arm, strut), length2), (b, p)) in slots.zip(hex.base_joints_m().iter().zip(hex.platform_joints_s())) {
            *arm = r * p.coords;
            *strut = *arm + t_mm - b.coords;
            *length2 = strut.norm_squared();
        }
    }

    /// lᵢ = |vᵢ|, mm.
    pub(crate) fn lengths_mm(&self) -> [T; STRUTS] {
        self.squared_lengths_mm2.map(|l2| l2.sqrt())
    }

    /// `true` when these strut vectors put the platform on the other side of the base joints
    /// than `hex`'s assembly mode ([`crate::hexapod::AssemblyMode::is_mirrored_by`]).
    pub(crate) fn is_mirror_assembly(&self, hex: &Hexapod<T>) -> bool {
        hex.assembly().is_mirrored_by(&self.struts_mm)
    }

    /// The Hadamard ratio of the Jacobian made unit-free, given the determinant of the
    /// length-scaled rows (mm⁹): |det J'| / Π |rowᵢ'| ∈ [0, 1], 0 exactly at a singular
    /// configuration and 1 for orthogonal rows.
    ///
    /// J' is the Jacobian with the rotation taken about the platform joints' centroid c and
    /// its columns scaled by ρ, the RMS distance of the platform joints from c: row i is
    /// (nᵢ, ((R·pᵢ − c) × nᵢ)/ρ). Moving the rotation's reference point adds multiples of the
    /// translation columns to the rotation columns, which leaves the determinant as it is;
    /// so det J' = det J / ρ³, and the ratio depends on the geometry alone, not on where the
    /// spindle nose is or the unit of length. It bounds the condition number both ways:
    /// κ(J') ≤ 6³/ratio for the row-normalised matrix, and ratio ≥ κ⁻⁶ (Hadamard's
    /// inequality with σ_max ≤ √6 of unit rows).
    pub(crate) fn hadamard_ratio(&self, length_scaled_determinant: T) -> T {
        let sixth = T::one() / T::lit(STRUTS as f64);
        let centroid = self.arms_mm.iter().fold(Vector3::zeros(), |a, r| a + r) * sixth;
        let rho2 = self.arms_mm.iter().fold(T::zero(), |a, r| a + (r - centroid).norm_squared()) * sixth;
        let inv_rho2 = T::one() / rho2;
        // Rows and determinant divided by the mean squared strut length, so that the product
        // of six squared row norms stays far from f32's overflow.
        let inv_l2 = T::one() / (self.squared_lengths_mm2.iter().fold(T::zero(), |a, l2| a + *l2) * sixth);
        let mut rows2 = T::one();
        for (arm, strut) in self.arms_mm.iter().zip(&self.struts_mm) {
            let moment = (arm - centroid).cross(strut);
            rows2 *= (strut.norm_squared() + moment.norm_squared() * inv_rho2) * inv_l2;
        }
        let det = length_scaled_determinant.abs() * inv_l2 * inv_l2 * inv_l2 * inv_rho2 * (T::one() / rho2.sqrt());
        det / rows2.sqrt()
    }

    /// The Jacobian's rows each multiplied by its strut's length, (vᵢᵀ, ((R·pᵢ) × vᵢ)ᵀ): the
    /// gradient of ½lᵢ², formed without a square root or a division.
    #[inline]
    pub(crate) fn length_scaled_rows(&self) -> [[T; 6]; STRUTS] {
        let mut rows = [[T::zero(); 6]; STRUTS];
        for (row, (arm, strut)) in rows.iter_mut().zip(self.arms_mm.iter().zip(&self.struts_mm)) {
            let m = arm.cross(strut);
            *row = [strut.x, strut.y, strut.z, m.x, m.y, m.z];
        }
        rows
    }

    /// The second-order term of the half squared lengths along a step δ = (δt, δθ):
    /// ½lᵢ²(x ⊕ δ) = ½lᵢ² + rowᵢ·δ + cᵢ + O(|δ|³) with
    /// cᵢ = ½vᵢ·(δθ × (δθ × aᵢ)) + ½|δt + δθ × aᵢ|², aᵢ = R·pᵢ (the Cayley and the exponential
    /// rotation agree to this order).
    #[inline]
    pub(crate) fn second_order(&self, step: &[T; 6]) -> [T; STRUTS] {
        let [tx, ty, tz, rx, ry, rz] = *step;
        let (dt, dr) = (Vector3::new(tx, ty, tz), Vector3::new(rx, ry, rz));
        let half = T::lit(0.5);
        let mut c = [T::zero(); STRUTS];
        for (ci, (arm, strut)) in c.iter_mut().zip(self.arms_mm.iter().zip(&self.struts_mm)) {
            let turn = dr.cross(arm);
            let first = dt + turn;
            *ci = (strut.dot(&dr.cross(&turn)) + first.norm_squared()) * half;
        }
        c
    }

    /// The Jacobian's rows (see [`StrutJacobian`]). A strut of zero length has no direction;
    /// its row is left zero, which makes the Jacobian singular, as the geometry is.
    #[cfg(test)]
    pub(crate) fn jacobian_rows(&self) -> [[T; 6]; STRUTS] {
        self.jacobian_rows_with(&self.lengths_mm())
    }

    /// [`StrutGeometry::jacobian_rows`] with the lengths already at hand: the length-scaled
    /// rows over the lengths.
    #[inline]
    pub(crate) fn jacobian_rows_with(&self, lengths_mm: &[T; STRUTS]) -> [[T; 6]; STRUTS] {
        let mut rows = self.length_scaled_rows();
        for (row, l) in rows.iter_mut().zip(lengths_mm) {
            let inverse = if *l > T::zero() { T::one() / *l } else { T::zero() };
            for v in row.iter_mut() {
                *v *= inverse;
            }
        }
        rows
    }
}

/// The strut lengths (mm) of `pose` and their Jacobian, in one pass.
///
/// A strut of zero length has no direction; its row is left zero, which makes the Jacobian
/// singular, as the geometry is.
#[must_use]
pub fn lengths_and_jacobian<T: Real>(hex: &Hexapod<T>, pose: &Pose<T>) -> (Vector6<T>, StrutJacobian<T>) {
    let geometry = StrutGeometry::new(hex, pose);
    let lengths_mm = geometry.lengths_mm();
    let rows = Matrix6::from_data(nalgebra::ArrayStorage(geometry.jacobian_rows_with(&lengths_mm)));
    (Vector6::from_data(nalgebra::ArrayStorage([lengths_mm])), rows.transpose())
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

    #[test]
    fn lengths_agree_with_inverse_kinematics() {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(-60.0, 140.0, 300.0, -9.0, 4.0, -20.0).unwrap();
        let (l, _) = lengths_and_jacobian(&hex, &pose);
        assert_eq!(l.data.0[0], strut_lengths_mm(&hex, &pose));
    }
}
