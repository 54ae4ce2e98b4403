//! The measurement plan's motions: the fixed-length strut sweeps (paper §3.2, Fig. 4).

use std::fmt;

use hexcal_core::Pose;
use hexcal_core::kinematics::{inverse, lengths_and_jacobian};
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
#[derive(Clone, Debug, PartialEq)]
pub struct PlanError {
    /// The strut.
    pub strut: usize,
    /// The pose index within the sweep.
    pub pose: usize,
    /// Why.
    pub reason: String,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sweep of strut {}, pose {}: {}", self.strut, self.pose, self.reason)
    }
}

impl std::error::Error for PlanError {}

/// Moves `pose` along strut `strut`'s direction until that strut has `length_mm` (Newton on
/// the one length: ∂l/∂t = n).
fn hold_length(machine: &Machine, mut pose: Pose<f64>, strut: usize, length_mm: f64) -> Pose<f64> {
    for _ in 0..12 {
        let (l, j) = lengths_and_jacobian(&machine.hexapod, &pose);
        let error = length_mm - l[strut];
        if error.abs() < 1e-12 {
            break;
        }
        let n = Vector3::new(j[(strut, 0)], j[(strut, 1)], j[(strut, 2)]);
        pose = pose.displaced(&(n * error), &Vector3::zeros());
    }
    pose
}

fn within_stroke(machine: &Machine, pose: &Pose<f64>) -> Result<(), String> {
    let ik = inverse(&machine.hexapod, pose).map_err(|e| e.to_string())?;
    for (i, (d, s)) in ik.displacements_mm.iter().zip(&machine.stroke).enumerate() {
        if *d < s.min_mm || *d > s.max_mm {
            return Err(format!("strut {i} displacement {d:.1} mm outside stroke"));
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
            .map_err(|e| PlanError { strut, pose: k, reason: e.to_string() })?;
            let pose = hold_length(machine, target, strut, length);
            if within_stroke(machine, &pose).is_ok() {
                found = Some(pose);
                break;
            }
            scale *= 0.8;
        }
        let pose = found.ok_or_else(|| PlanError { strut, pose: k, reason: "no excursion within stroke".into() })?;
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
}
