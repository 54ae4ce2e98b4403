//! The simultaneous identification's part of the measurement program: one stop per pose of
//! the pose set (`[plan.simultaneous]`, docs/METHODS.md), at which station 0 measures the
//! three platform gauge points and the controller reads the six strut displacements (the
//! commanded ones, `d0`–`d5` of the stop).

use hexcal_core::Pose;

use super::{Builder, Program, Role, build};
use crate::config::{ConfigError, MachineConfig};
use crate::machine::Machine;
use crate::procedure::physical::{PlanPose, ProcedureError};
use crate::procedure::poseset::design;

/// The calibration method a program, a measurement or a run serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The paper's sequential method.
    Sequential,
    /// Simultaneous identification from measured platform poses.
    Simultaneous,
    /// Both, compared.
    Both,
}

impl Method {
    /// Whether the method uses the sequential plan (sweeps, home repeats, every station).
    #[must_use]
    pub fn sequential(self) -> bool {
        self != Self::Simultaneous
    }

    /// Whether the method uses the pose set.
    #[must_use]
    pub fn simultaneous(self) -> bool {
        self != Self::Sequential
    }
}

/// The commanded poses of `config`'s pose set on the controller's model.
///
/// # Errors
/// [`ProcedureError::Config`] naming `plan.simultaneous` when the machine file has none.
pub fn pose_set_commanded(config: &MachineConfig) -> Result<Vec<Pose<f64>>, ProcedureError> {
    let plan = config.plan.simultaneous.as_ref().ok_or_else(|| {
        ProcedureError::Config(ConfigError::Invalid {
            key: "plan.simultaneous",
            reason:
                "is missing: the simultaneous identification needs the pose set (hexcal machine prints the default)"
                    .into(),
            line: None,
            table: None,
        })
    })?;
    config.validate()?;
    Ok(design(&Machine::controller(config)?, plan))
}

/// The measurement program of `config` for `method`: the sequential program; or station 0's
/// R points, step 1, the pose set and the spindle circle; or, for both, the sequential
/// program with the pose set after station 0's sweeps, the frames and spindle shared.
///
/// # Errors
/// [`ProcedureError`] for a machine file that is invalid, whose plan cannot be made, or
/// that has no pose set when the method needs one.
pub fn program_for(config: &MachineConfig, method: Method) -> Result<Program, ProcedureError> {
    let poses = if method.simultaneous() { Some(pose_set_commanded(config)?) } else { None };
    build(config, method.sequential(), poses.as_deref())
}

/// The program that names every point `config` can be measured at: both methods' when the
/// machine file has a pose set, else the sequential program (what `calibrate` reads a
/// measurement file against, whichever method then calibrates it).
///
/// # Errors
/// As [`program_for`].
pub fn program_union(config: &MachineConfig) -> Result<Program, ProcedureError> {
    let method = if config.plan.simultaneous.is_some() { Method::Both } else { Method::Sequential };
    program_for(config, method)
}

/// One stop per commanded pose: the move, and the three platform gauge points.
pub(super) fn pose_stops(b: &mut Builder<'_>, poses: &[Pose<f64>]) -> Result<(), ProcedureError> {
    for (pose, commanded) in poses.iter().enumerate() {
        let motion = b.motion(commanded, None, PlanPose::PoseSet(pose))?;
        let g = b.gauge_m(commanded);
        let pts = (0..3).map(|point| (Role::PosePlatform { pose, point }, g[point])).collect();
        let action = format!("pose set, pose {} of {}: read the six strut displacements", pose + 1, poses.len());
        b.stop(action, 0, Some(motion), pts);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::Motion;

    #[test]
    fn the_both_program_is_the_sequential_one_with_the_pose_set_after_station_0s_sweeps() {
        let config = MachineConfig::default();
        let seq = program_for(&config, Method::Sequential).unwrap();
        let sim = program_for(&config, Method::Simultaneous).unwrap();
        let both = program_for(&config, Method::Both).unwrap();
        assert_eq!(seq, super::super::program(&config).unwrap());
        // R 3 + table, axis, origin 22 + 60 poses × 3 + spindle 3 + 12.
        assert_eq!(sim.points().count(), 3 + 22 + 180 + 15);
        assert_eq!(sim.stops.iter().filter(|s| s.motion.is_some()).count(), 61);
        assert_eq!(both.points().count(), seq.points().count() + 180);
        assert!(sim.stops.iter().all(|s| s.station == 0));
        let poses: Vec<&Motion> = both
            .stops
            .iter()
            .filter(|s| s.points.iter().any(|p| matches!(p.role, Role::PosePlatform { .. })))
            .filter_map(|s| s.motion.as_ref())
            .collect();
        let commanded = pose_set_commanded(&config).unwrap();
        assert_eq!(poses.len(), 60);
        for (m, c) in poses.iter().zip(&commanded) {
            assert_eq!(m.pose, *c);
            assert!(m.held.is_none());
        }
        let names: std::collections::BTreeSet<String> = both.points().map(|(_, p)| p.name.clone()).collect();
        assert_eq!(names.len(), both.points().count());
        assert!(names.contains("POSE.01.PR1") && names.contains("POSE.60.PR3"));
        let mut bare = config.clone();
        bare.plan.simultaneous = None;
        let err = program_for(&bare, Method::Both).unwrap_err().to_string();
        assert!(err.contains("`plan.simultaneous` is missing"), "{err}");
        assert_eq!(program_union(&bare).unwrap(), seq);
    }
}
