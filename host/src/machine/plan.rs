//! The measurement plan's motions: the fixed-length strut sweeps (paper §3.2, Fig. 4).

use hexcal_core::Pose;
use hexcal_core::kinematics::IkError;
use hexcal_core::kinematics::{inverse, lengths_and_jacobian};
use hexcal_core::pose::PoseError;
use nalgebra::Vector3;

use crate::config::Plan;
use crate::machine::Machine;

/// One strut's sweep: the poses the controller commands (nominal model) to hold that strut
/// at its home length, and the cap of the sphere its gauge points cover.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The strut held at fixed length (0–5).
    pub strut: usize,
    /// The commanded poses (S in M, on the nominal model).
    pub commanded: Vec<Pose<f64>>,
    /// Half-angle of the cone swept by the strut about its base joint, degrees: the largest
    /// angle between a pose's strut direction and the mean direction.
    pub cap_half_angle_deg: f64,
}

/// A sweep that the plan cannot realise.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("sweep of strut {strut}, pose {pose}: {cause}")]
pub struct PlanError {
    /// The strut (0–5).
    pub strut: usize,
    /// The pose index within the sweep (from 0).
    pub pose: usize,
    /// Why.
    pub cause: PlanCause,
}

/// Why a sweep pose cannot be realised.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanCause {
    /// The target pose is not finite.
    #[error("{0}")]
    Pose(#[from] PoseError),
    /// The nominal model cannot command it (a strut of zero length).
    #[error("{0}")]
    Kinematics(#[from] IkError),
    /// The move along the strut that holds its length did not converge.
    #[error("holding the strut's length did not converge ({residual_mm:.3e} mm off)")]
    HoldNotConverged {
        /// The held strut's length error at the last iterate, mm.
        residual_mm: f64,
    },
    /// Even drawn in ten times by 20 %, some strut leaves its stroke.
    #[error("no excursion within stroke (strut {strut} displacement {displacement_mm:.1} mm)")]
    OutsideStroke {
        /// The first strut outside its stroke at the last attempt (0–5).
        strut: usize,
        /// Its displacement from home, mm.
        displacement_mm: f64,
    },
}

/// Tolerance on the held strut's length, mm (a few units in the last place of a 1 m strut).
const HOLD_TOLERANCE_MM: f64 = 1e-12;

/// Moves `pose` along strut `strut`'s direction until that strut has `length_mm` (Newton on
/// the one length: ∂l/∂t = n; quadratic, three or four steps from a sweep's excursion).
///
/// # Errors
/// [`PlanCause::HoldNotConverged`] when 12 steps do not bring the length within tolerance.
fn hold_length(machine: &Machine, mut pose: Pose<f64>, strut: usize, length_mm: f64) -> Result<Pose<f64>, PlanCause> {
    let tolerance_mm = HOLD_TOLERANCE_MM;
    let mut residual_mm = f64::INFINITY;
    for _ in 0..12 {
        let (l, j) = lengths_and_jacobian(&machine.hexapod, &pose);
        let error = length_mm - l[strut];
        residual_mm = error.abs();
        if residual_mm < tolerance_mm {
            return Ok(pose);
        }
        let n = Vector3::new(j[(strut, 0)], j[(strut, 1)], j[(strut, 2)]);
        pose = pose.displaced(&(n * error), &Vector3::zeros());
    }
    let (l, _) = lengths_and_jacobian(&machine.hexapod, &pose);
    residual_mm = residual_mm.min((length_mm - l[strut]).abs());
    if residual_mm < tolerance_mm { Ok(pose) } else { Err(PlanCause::HoldNotConverged { residual_mm }) }
}

fn within_stroke(machine: &Machine, pose: &Pose<f64>) -> Result<(), PlanCause> {
    let ik = inverse(&machine.hexapod, pose)?;
    for (strut, (d, s)) in ik.displacements_mm.iter().zip(&machine.stroke).enumerate() {
        if *d < s.min_mm || *d > s.max_mm {
            return Err(PlanCause::OutsideStroke { strut, displacement_mm: *d });
        }
    }
    Ok(())
}

/// The sweep poses of one strut: a golden-angle spiral of nose excursions up to
/// `plan.sweep_reach_mm` with tilts up to `plan.sweep_tilt_deg`, each moved along the strut
/// to hold it at its home length. A pose outside any strut's stroke is drawn in by 20 % at a
/// time, up to ten times.
///
/// # Errors
/// [`PlanError`] if a pose cannot be brought within stroke.
pub fn sweep(machine: &Machine, plan: &Plan, strut: usize) -> Result<Sweep, PlanError> {
    let length = machine.hexapod.initial_lengths_mm()[strut];
    let home = machine.home.position_mm();
    let n = plan.sweep_poses;
    let mut commanded = Vec::with_capacity(n);
    for k in 0..n {
        let frac = ((k as f64 + 0.5) / n as f64).sqrt();
        let phi = k as f64 * 2.399_963_229_728_653 + strut as f64;
        let mut scale = 1.0;
        let mut found = None;
        let mut last = PlanCause::OutsideStroke { strut, displacement_mm: f64::NAN };
        for _ in 0..10 {
            let r = plan.sweep_reach_mm * frac * scale;
            let tilt = plan.sweep_tilt_deg * frac * scale;
            let target = Pose::from_xyz_abc_deg(
                home.x + r * phi.cos(),
                home.y + r * phi.sin(),
                home.z,
                tilt * (phi + 1.0).sin(),
                tilt * (phi + 1.0).cos(),
                0.0,
            )
            .map_err(|e| PlanError { strut, pose: k, cause: e.into() })?;
            let pose =
                hold_length(machine, target, strut, length).map_err(|cause| PlanError { strut, pose: k, cause })?;
            match within_stroke(machine, &pose) {
                Ok(()) => {
                    found = Some(pose);
                    break;
                }
                Err(e @ PlanCause::OutsideStroke { .. }) => last = e,
                Err(cause) => return Err(PlanError { strut, pose: k, cause }),
            }
            scale *= 0.8;
        }
        let pose = found.ok_or(PlanError { strut, pose: k, cause: last })?;
        commanded.push(pose);
    }
    let cap_half_angle_deg = cap_half_angle(machine, strut, &commanded);
    Ok(Sweep { strut, commanded, cap_half_angle_deg })
}

fn cap_half_angle(machine: &Machine, strut: usize, poses: &[Pose<f64>]) -> f64 {
    let b = machine.hexapod.base_joints_m()[strut];
    let p = machine.hexapod.platform_joints_s()[strut];
    let dirs: Vec<Vector3<f64>> = poses.iter().map(|pose| (pose.transform_point(&p) - b).normalize()).collect();
    let mean = dirs.iter().fold(Vector3::zeros(), |a, d| a + d).normalize();
    dirs.iter().map(|d| d.dot(&mean).clamp(-1.0, 1.0).acos().to_degrees()).fold(0.0, f64::max)
}

/// All six sweeps.
///
/// # Errors
/// The first [`PlanError`].
pub fn sweeps(machine: &Machine, plan: &Plan) -> Result<Vec<Sweep>, PlanError> {
    (0..6).map(|strut| sweep(machine, plan, strut)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;

    #[test]
    fn default_sweeps_hold_their_strut_and_stay_in_stroke() {
        let config = MachineConfig::default();
        let m = Machine::nominal(&config.geometry).unwrap();
        for s in sweeps(&m, &config.plan).unwrap() {
            assert_eq!(s.commanded.len(), 24);
            for pose in &s.commanded {
                let l = hexcal_core::kinematics::strut_lengths_mm(&m.hexapod, pose);
                assert!((l[s.strut] - m.hexapod.initial_lengths_mm()[s.strut]).abs() < 1e-9);
                within_stroke(&m, pose).unwrap();
            }
            assert!(s.cap_half_angle_deg > 5.0, "strut {}: cap {}", s.strut, s.cap_half_angle_deg);
        }
    }

    #[test]
    fn a_sweep_outside_the_stroke_names_the_strut_and_displacement() {
        let mut config = MachineConfig::default();
        config.geometry.stroke_min_mm = -0.5;
        config.geometry.stroke_max_mm = 0.5;
        let m = Machine::nominal(&config.geometry).unwrap();
        let err = sweep(&m, &config.plan, 2).unwrap_err();
        assert_eq!((err.strut, err.pose), (2, 0));
        match err.cause {
            PlanCause::OutsideStroke { displacement_mm, .. } => assert!(displacement_mm.abs() > 0.5),
            other => panic!("{other:?}"),
        }
        assert!(err.to_string().starts_with("sweep of strut 2, pose 0: no excursion within stroke"), "{err}");
    }
}
