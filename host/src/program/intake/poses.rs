//! The pose set's measurements matched to the program: for every pose stop, its three
//! platform gauge points (means of their readings, as every point) and the stop's commanded
//! strut displacements, the controller's readings (docs/MEASUREMENTS.md).

use std::collections::BTreeSet;
use std::path::Path;

use hexcal_core::Pose;
use hexcal_core::calibration::MeasuredPose;

use super::{Assembled, IntakeError, Reading};
use crate::program::{Program, Role};

/// Fewest poses the identification is run on: 7 unknowns per strut and one redundant pose
/// (the machine file's own minimum, `plan.simultaneous.poses`).
pub const MIN_POSES: usize = 8;

/// The measured pose set.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredPoses {
    /// The poses kept, as the identification takes them.
    pub poses: Vec<MeasuredPose<f64>>,
    /// The program's index (from 0) of each kept pose.
    pub kept: Vec<usize>,
    /// The commanded pose of each kept pose (nominal model).
    pub commanded: Vec<Pose<f64>>,
}

/// The readings of `readings` whose names are points of `program`, after checking that
/// every name is a point of `union` (the program of both methods): a point measured for the
/// other method is set aside, a name of neither is an error. Returns the readings kept and
/// how many were set aside.
///
/// # Errors
/// [`IntakeError::UnknownName`] naming the reading.
pub fn for_program(
    path: &Path,
    union: &Program,
    program: &Program,
    readings: Vec<Reading>,
) -> Result<(Vec<Reading>, usize), IntakeError> {
    let all: BTreeSet<&str> = union.points().map(|(_, p)| p.name.as_str()).collect();
    let ours: BTreeSet<&str> = program.points().map(|(_, p)| p.name.as_str()).collect();
    let mut kept = Vec::with_capacity(readings.len());
    let mut aside = 0;
    for r in readings {
        if ours.contains(r.name.as_str()) {
            kept.push(r);
        } else if all.contains(r.name.as_str()) {
            aside += 1;
        } else {
            return Err(IntakeError::UnknownName { path: path.into(), at: r.at.clone(), name: r.name.clone() });
        }
    }
    Ok((kept, aside))
}

/// How many names [`unused_note`] shows before `and N more`.
const NAMES_SHOWN: usize = 5;

/// The distinct names of `readings` (in the order read) that `program`, one method's
/// program, has no point of: the points only the other method uses.
#[must_use]
pub fn unused_names(program: &Program, readings: &[Reading]) -> Vec<String> {
    let ours: BTreeSet<&str> = program.points().map(|(_, p)| p.name.as_str()).collect();
    let mut seen = BTreeSet::new();
    readings
        .iter()
        .filter(|r| !ours.contains(r.name.as_str()) && seen.insert(r.name.as_str()))
        .map(|r| r.name.clone())
        .collect()
}

/// The `left out` line of `names` (from [`unused_names`]), points of `what` the method
/// does not use: their count and the first `NAMES_SHOWN` names (`180 points of the pose
/// set (POSE00.PR1, …, and 175 more): …`).
#[must_use]
pub fn unused_note(names: &[String], what: &str, why: &str) -> String {
    let shown = names.iter().take(NAMES_SHOWN).map(String::as_str).collect::<Vec<_>>().join(", ");
    let more = names.len().saturating_sub(NAMES_SHOWN);
    let more = if more > 0 { format!(", and {more} more") } else { String::new() };
    format!("{} points of {what} ({shown}{more}): {why}", names.len())
}

/// The pose set of `assembled` (matched to `program`, with `excluded` the `--exclude` names
/// it applied): a pose none of whose points was measured is left out and noted in
/// `assembled.left_out`; one with some of them is an error.
///
/// # Errors
/// [`IntakeError::Incomplete`] naming the missing points, [`IntakeError::TooFew`] below
/// [`MIN_POSES`].
pub fn measured_poses(
    path: &Path,
    program: &Program,
    assembled: &mut Assembled,
    excluded: &[String],
) -> Result<MeasuredPoses, IntakeError> {
    let excluded_poses: BTreeSet<usize> = program
        .points()
        .filter(|(_, p)| excluded.contains(&p.name))
        .filter_map(|(_, p)| match p.role {
            Role::PosePlatform { pose, .. } => Some(pose),
            _ => None,
        })
        .collect();
    let mut out = MeasuredPoses { poses: Vec::new(), kept: Vec::new(), commanded: Vec::new() };
    let stops = program.stops.iter().filter_map(|s| {
        let pose = s.points.iter().find_map(|p| match p.role {
            Role::PosePlatform { pose, .. } => Some(pose),
            _ => None,
        })?;
        Some((pose, s.motion.as_ref()?))
    });
    for (pose, motion) in stops {
        let roles: Vec<Role> = (0..3).map(|point| Role::PosePlatform { pose, point }).collect();
        let found: Vec<_> = roles.iter().map(|r| assembled.points.get(r)).collect();
        let what = format!("pose {} of the pose set", pose + 1);
        if found.iter().all(Option::is_none) {
            if !excluded_poses.contains(&pose) {
                assembled.left_out.push(format!("{what}: not measured"));
            }
            continue;
        }
        let missing: Vec<String> =
            roles.iter().zip(&found).filter(|(_, p)| p.is_none()).map(|(r, _)| r.name()).collect();
        let [Some(a), Some(b), Some(c)] = [found[0], found[1], found[2]] else {
            return Err(IntakeError::Incomplete { path: path.into(), what, missing });
        };
        out.poses.push(MeasuredPose {
            station: a.station as u8,
            platform_points: [a.point, b.point, c.point],
            displacements_mm: motion.displacements_mm,
        });
        out.kept.push(pose);
        out.commanded.push(motion.pose);
    }
    if out.poses.len() < MIN_POSES {
        return Err(IntakeError::TooFew {
            path: path.into(),
            step: "pose set (poses)".into(),
            found: out.poses.len(),
            needed: MIN_POSES,
        });
    }
    Ok(out)
}

/// Refuses a dataset whose displacement readings (`stated`, per pose of its pose set) are not
/// the program's commanded displacements of the kept poses (`poses`): the dataset's platform
/// points would be identified against another pose set's displacements. Nothing is checked
/// for a tracker CSV (`stated` empty), whose displacement readings are the program's.
///
/// # Errors
/// [`IntakeError::Displacements`] naming the first pose that differs by more than
/// [`DISPLACEMENT_AGREEMENT_MM`], [`IntakeError::TooFew`] for a dataset with fewer poses.
pub fn check_displacements(path: &Path, poses: &MeasuredPoses, stated: &[[f64; 6]]) -> Result<(), IntakeError> {
    if stated.is_empty() {
        return Ok(());
    }
    for (pose, measured) in poses.kept.iter().zip(&poses.poses) {
        let Some(d) = stated.get(*pose) else {
            return Err(IntakeError::TooFew {
                path: path.into(),
                step: "pose set (displacement readings)".into(),
                found: stated.len(),
                needed: pose + 1,
            });
        };
        let difference_mm = d.iter().zip(&measured.displacements_mm).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if difference_mm > DISPLACEMENT_AGREEMENT_MM {
            return Err(IntakeError::Displacements { path: path.into(), pose: *pose, difference_mm });
        }
    }
    Ok(())
}

/// Largest difference between a dataset's displacement reading and the program's commanded
/// displacement it accepts, mm: both are the same nominal inverse kinematics, written with
/// every digit, so they agree exactly for the dataset's own machine file.
pub const DISPLACEMENT_AGREEMENT_MM: f64 = 1e-9;
