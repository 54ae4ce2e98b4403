//! Simultaneous identification (the literature's alternative to the paper's sequential
//! method; Zhuang, Masory and Wampler's inverse-kinematic formulation): from full-pose
//! measurements — the platform frame PR measured in M at N poses, and each strut's
//! displacement reading there — the joint centres and initial lengths that make the
//! inverse-kinematic residuals
//!
//! ```text
//! rᵢⱼ = |Rⱼ·pᵢ + tⱼ − bᵢ| − L0ᵢ − dᵢⱼ        (pose j: (Rⱼ, tⱼ) = M T PR; strut i)
//! ```
//!
//! smallest in least squares, by Levenberg–Marquardt.
//!
//! With the poses measured, strut i's residuals involve only its own seven unknowns (bᵢ in M,
//! pᵢ in PR, L0ᵢ): the 42-unknown problem separates into six 7-unknown problems, each with a
//! 7 × 7 normal matrix — fixed-size and allocation-free, so a controller that re-calibrates
//! itself can link it. The spindle (nose and axis in PR) does not enter the strut lengths and
//! is not identified here; M and the spindle come from the same measurements as in the
//! sequential method (docs/METHODS.md).
//!
//! Identifiability: before iterating, the Jacobian of each strut's residuals with its columns
//! scaled to unit length is examined through the eigen-decomposition of its normal matrix
//! ([`crate::linalg::symmetric_eigen`]); a pose set whose smallest scaled singular value is below
//! [`IdentifyOptions::min_singular_ratio`] times the largest is refused, naming the
//! unobservable combinations of the unknowns. All poses at one orientation, for example,
//! leave bᵢ − R·pᵢ's three directions unobservable: only the difference of the two joints is
//! seen.

mod strut;

pub use strut::{STRUT_UNKNOWNS, StrutIdentification, UNKNOWN_NAMES, identify_strut};

use core::fmt;

use nalgebra::{IsometryMatrix3, Point3};

use crate::hexapod::STRUTS;
use crate::real::Real;

/// One measured pose: the platform frame in M and the six displacement readings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseReading<T: Real> {
    /// M T PR: the platform reference frame in M, from the measured PR gauge points.
    pub m_t_pr: IsometryMatrix3<T>,
    /// Each strut's displacement reading (length minus initial length), mm.
    pub displacements_mm: [T; STRUTS],
}

/// One strut's unknowns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutParameters<T: Real> {
    /// Base joint centre in M, mm.
    pub base_m: Point3<T>,
    /// Platform joint centre in PR, mm.
    pub platform_pr: Point3<T>,
    /// Initial (home) strut length, mm.
    pub initial_length_mm: T,
}

/// Stopping rules and limits of the identification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifyOptions<T> {
    /// Smallest accepted ratio of the smallest to the largest singular value of the
    /// column-scaled Jacobian; below it the pose set is refused as unobservable.
    pub min_singular_ratio: T,
    /// Iteration cap per strut.
    pub max_iterations: u32,
}

impl<T: Real> Default for IdentifyOptions<T> {
    /// Singular-value ratio 100·√ε (f64: 1.5e-6; f32: 0.035): the normal matrix resolves
    /// singular values down to about √ε of the largest, and a ratio of 10⁻⁶ already
    /// magnifies the measurement noise a million times. 100 iterations.
    fn default() -> Self {
        Self { min_singular_ratio: T::eps().sqrt() * T::lit(100.0), max_iterations: 100 }
    }
}

/// Why the identification failed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum IdentificationError<T> {
    /// Fewer poses than unknowns per strut.
    TooFewPoses {
        /// Poses given.
        poses: usize,
        /// Poses needed (at least [`STRUT_UNKNOWNS`]).
        needed: usize,
    },
    /// A reading or the start is NaN or infinite.
    NonFinite,
    /// The pose set leaves combinations of a strut's unknowns unobservable.
    Unobservable {
        /// The strut (0–5).
        strut: usize,
        /// Smallest over largest scaled singular value.
        ratio: T,
        /// How many directions are below the limit (the first `count` of `directions`).
        count: usize,
        /// The unobservable directions, in the scaled unknowns, [`UNKNOWN_NAMES`] order.
        directions: [[T; STRUT_UNKNOWNS]; STRUT_UNKNOWNS],
    },
    /// The iteration cap was reached.
    NotConverged {
        /// The strut (0–5).
        strut: usize,
        /// RMS residual at the last iterate, mm.
        rms_mm: T,
    },
}

/// Writes `direction` as a combination of the named unknowns (coefficients ≥ 0.1).
fn write_combination<T: Real>(f: &mut fmt::Formatter<'_>, direction: &[T; STRUT_UNKNOWNS]) -> fmt::Result {
    let mut first = true;
    for (name, c) in UNKNOWN_NAMES.iter().zip(direction) {
        let c = c.to_f64();
        if c.abs() >= 0.1 {
            let sign = if c < 0.0 {
                "−"
            } else if first {
                ""
            } else {
                "+"
            };
            write!(f, "{}{sign}{:.2}·{name}", if first { "" } else { " " }, c.abs())?;
            first = false;
        }
    }
    Ok(())
}

impl<T: Real + fmt::Display> fmt::Display for IdentificationError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewPoses { poses, needed } => {
                write!(f, "{poses} poses; the identification needs at least {needed}")
            }
            Self::NonFinite => write!(f, "a pose reading or the start is not finite"),
            Self::Unobservable { strut, ratio, count, directions } => {
                write!(
                    f,
                    "strut {strut}: the pose set leaves {count} direction(s) unobservable (singular value ratio {:.1e}):",
                    ratio.to_f64()
                )?;
                for d in directions.iter().take(*count) {
                    write!(f, " [")?;
                    write_combination(f, d)?;
                    write!(f, "]")?;
                }
                Ok(())
            }
            Self::NotConverged { strut, rms_mm } => {
                write!(f, "strut {strut}: the identification did not converge (RMS residual {rms_mm} mm)")
            }
        }
    }
}

impl<T: Real + fmt::Display> core::error::Error for IdentificationError<T> {}

/// All six struts' identification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Identification<T: Real> {
    /// Per strut.
    pub struts: [StrutIdentification<T>; STRUTS],
}

/// Identifies every strut's joints and initial length from `readings`, starting from
/// `start` (the nominal model, or the sequential result).
///
/// # Errors
/// [`IdentificationError`] of the first strut that fails.
pub fn identify<T: Real>(
    readings: &[PoseReading<T>],
    start: &[StrutParameters<T>; STRUTS],
    options: &IdentifyOptions<T>,
) -> Result<Identification<T>, IdentificationError<T>> {
    let mut struts = [StrutIdentification::zero(); STRUTS];
    for (strut, (slot, s)) in struts.iter_mut().zip(start).enumerate() {
        *slot = identify_strut(readings, strut, s, options)?;
    }
    Ok(Identification { struts })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::hexapod::Hexapod;
    use crate::nominal::{self, WORKSPACE};
    use crate::pose::Pose;
    use nalgebra::{Rotation3, Translation3, Vector3};
    use rand::SeedableRng;

    /// The exact readings of `hex` at `poses`, and its struts' true unknowns.
    pub(crate) fn readings_of(
        hex: &Hexapod<f64>,
        poses: &[Pose<f64>],
    ) -> (std::vec::Vec<PoseReading<f64>>, [StrutParameters<f64>; STRUTS]) {
        let pr_t_s = hex.spindle_in_pr();
        let s_t_pr = pr_t_s.inverse();
        let to_matrix = |iso: nalgebra::Isometry3<f64>| {
            IsometryMatrix3::from_parts(iso.translation, iso.rotation.to_rotation_matrix())
        };
        let readings = poses
            .iter()
            .map(|pose| {
                let m_t_pr = to_matrix(pose.isometry() * s_t_pr);
                let displacements_mm = core::array::from_fn(|i| {
                    let p = pose.transform_point(&hex.platform_joints_s()[i]);
                    (p - hex.base_joints_m()[i]).norm() - hex.initial_lengths_mm()[i]
                });
                PoseReading { m_t_pr, displacements_mm }
            })
            .collect();
        let truth = core::array::from_fn(|i| StrutParameters {
            base_m: hex.base_joints_m()[i],
            platform_pr: pr_t_s * hex.platform_joints_s()[i],
            initial_length_mm: hex.initial_lengths_mm()[i],
        });
        (readings, truth)
    }

    fn workspace_poses(n: usize, seed: u64) -> std::vec::Vec<Pose<f64>> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n).map(|_| WORKSPACE.random_pose::<f64>(&mut rng)).collect()
    }

    /// 1 mm off on every coordinate and length, and the platform joints turned by 0.01 rad
    /// about PR's z (up to 2.5 mm more).
    fn start_off(truth: &[StrutParameters<f64>; STRUTS]) -> [StrutParameters<f64>; STRUTS] {
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.01);
        truth.map(|s| StrutParameters {
            base_m: s.base_m + Vector3::new(1.0, -1.0, 1.0),
            platform_pr: Translation3::new(-1.0, 1.0, 1.0) * (turn * s.platform_pr),
            initial_length_mm: s.initial_length_mm + 1.0,
        })
    }

    #[test]
    fn perfect_data_returns_every_joint_and_length_from_a_start_well_off() {
        let hex = nominal::hexapod::<f64>();
        let (readings, truth) = readings_of(&hex, &workspace_poses(40, 1));
        let got = identify(&readings, &start_off(&truth), &IdentifyOptions::default()).unwrap();
        let mut worst: f64 = 0.0;
        for (g, t) in got.struts.iter().zip(&truth) {
            worst = worst.max((g.parameters.base_m - t.base_m).amax());
            worst = worst.max((g.parameters.platform_pr - t.platform_pr).amax());
            worst = worst.max((g.parameters.initial_length_mm - t.initial_length_mm).abs());
            assert!(g.iterations < 20, "{} iterations", g.iterations);
        }
        std::println!(
            "simultaneous, perfect data: largest parameter error {worst:.1e} mm; singular values of strut 0 {:?}",
            got.struts[0].singular_values
        );
        assert!(worst <= 1e-9, "{worst:e} mm");
    }

    #[test]
    fn a_pose_set_at_one_orientation_is_refused_naming_what_it_cannot_see() {
        let hex = nominal::hexapod::<f64>();
        let poses: std::vec::Vec<Pose<f64>> = workspace_poses(30, 2)
            .iter()
            .map(|p| {
                let t = p.position_mm();
                Pose::from_xyz_abc_deg(t.x, t.y, t.z, 0.0, 0.0, 0.0).unwrap()
            })
            .collect();
        let (readings, truth) = readings_of(&hex, &poses);
        let err = identify(&readings, &truth, &IdentifyOptions::default()).unwrap_err();
        let IdentificationError::Unobservable { strut, count, .. } = err else { panic!("{err:?}") };
        assert_eq!((strut, count), (0, 3));
        let text = std::format!("{err}");
        std::println!("{text}");
        assert!(
            text.contains("base.x") && text.contains("platform.x") && text.contains("3 direction(s) unobservable"),
            "{text}"
        );
    }

    #[test]
    fn too_few_poses_and_non_finite_readings_are_refused() {
        let hex = nominal::hexapod::<f64>();
        let (mut readings, truth) = readings_of(&hex, &workspace_poses(8, 3));
        assert_eq!(
            identify(&readings[..6], &truth, &IdentifyOptions::default()),
            Err(IdentificationError::TooFewPoses { poses: 6, needed: 7 })
        );
        readings[3].displacements_mm[0] = f64::NAN;
        assert_eq!(identify(&readings, &truth, &IdentifyOptions::default()), Err(IdentificationError::NonFinite));
    }
}
