//! The simultaneous alternative to steps 2 and 4 (docs/METHODS.md): the machine frame and the
//! spindle as in the sequential method, from the same measurements, and the joint centres and
//! initial lengths identified at once from measured platform poses
//! ([`crate::identification`]).

use core::fmt;

use heapless::Vec;
use nalgebra::Point3;

use super::input::CalibrationInput;
use super::steps::{Calibration, CalibrationError, Step, empty_diagnostics, machine_frame_in_r, spindle, tie_stations};
use crate::frame::to_quaternion_isometry;
use crate::hexapod::{Hexapod, HexapodError, STRUTS, spindle_frame_in_pr};
use crate::identification::{
    Identification, IdentificationError, IdentifyOptions, PoseReading, StrutParameters, identify,
};
use crate::real::Real;

/// One pose of the simultaneous identification as measured: the three platform gauge points
/// by one station and the six displacement readings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredPose<T: Real> {
    /// Station that measured the gauge points.
    pub station: u8,
    /// The platform gauge points r1, r2, r3 of PR, in the station's frame, mm.
    pub platform_points: [Point3<T>; 3],
    /// Each strut's displacement reading (length minus initial length), mm.
    pub displacements_mm: [T; STRUTS],
}

/// Why the simultaneous calibration failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimultaneousError<T> {
    /// A step shared with the sequential method (frames, spindle) or the recovered
    /// parameters.
    Calibration(CalibrationError<T>),
    /// The identification of the joints and lengths.
    Identification(IdentificationError<T>),
}

impl<T: Real + fmt::Display> fmt::Display for SimultaneousError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Calibration(e) => write!(f, "{e}"),
            Self::Identification(e) => write!(f, "simultaneous identification: {e}"),
        }
    }
}

impl<T: Real + fmt::Display> core::error::Error for SimultaneousError<T> {}

impl<T> From<CalibrationError<T>> for SimultaneousError<T> {
    fn from(e: CalibrationError<T>) -> Self {
        Self::Calibration(e)
    }
}

/// The result: the calibration and each strut's identification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimultaneousCalibration<T: Real> {
    /// The recovered model (its joint-fit and home diagnostics are zero: the
    /// identification's residuals are in `identification`).
    pub calibration: Calibration<T>,
    /// Per strut: the identified unknowns, iterations, RMS residual and singular values.
    pub identification: Identification<T>,
}

/// The start of the identification from a model: its joints (platform joints in PR) and
/// initial lengths.
#[must_use]
pub fn start_of<T: Real>(hex: &Hexapod<T>) -> [StrutParameters<T>; STRUTS] {
    let pr_t_s = hex.spindle_in_pr();
    core::array::from_fn(|i| StrutParameters {
        base_m: hex.base_joints_m().get(i).copied().unwrap_or_else(Point3::origin),
        platform_pr: pr_t_s * hex.platform_joints_s().get(i).copied().unwrap_or_else(Point3::origin),
        initial_length_mm: hex.initial_lengths_mm().get(i).copied().unwrap_or(T::zero()),
    })
}

/// Calibrates from `input`'s frame and spindle measurements (its sweeps and home repeats are
/// not used) and the measured `poses`, identifying the joints and initial lengths from
/// `start` (the nominal model or the sequential result, whose assembly mode the result
/// keeps). `P` is the capacity of the pose list.
///
/// # Errors
/// [`SimultaneousError`]: a shared step's error, a pose list longer than `P`, or the
/// identification's error.
pub fn calibrate_simultaneous<T: Real, const N: usize, const P: usize>(
    input: &CalibrationInput<T, N>,
    poses: &[MeasuredPose<T>],
    start: &Hexapod<T>,
    options: &IdentifyOptions<T>,
) -> Result<SimultaneousCalibration<T>, SimultaneousError<T>> {
    let stations = tie_stations(input)?;
    let (m_t_r, table_plane, x_axis) = machine_frame_in_r(input, &stations)?;
    let mut readings: Vec<PoseReading<T>, P> = Vec::new();
    for (j, pose) in poses.iter().enumerate() {
        let step = Step::Pose(u16::try_from(j).unwrap_or(u16::MAX));
        let m_t_pr = m_t_r * stations.platform_frame(step, pose.station, &pose.platform_points)?;
        readings
            .push(PoseReading { m_t_pr, displacements_mm: pose.displacements_mm })
            .map_err(|_| CalibrationError::CapacityExceeded { step, capacity: P })?;
    }
    let identification = identify(&readings, &start_of(start), options).map_err(SimultaneousError::Identification)?;
    let base_m = identification.struts.map(|s| s.parameters.base_m);
    let platform_pr = identification.struts.map(|s| s.parameters.platform_pr);
    let initial = identification.struts.map(|s| s.parameters.initial_length_mm);
    let mut diag = empty_diagnostics(table_plane, x_axis);
    let (nose_pr, axis_pr) = spindle(input, &stations, &platform_pr, &mut diag)?;
    let pr_t_s = spindle_frame_in_pr(&nose_pr, &axis_pr)
        .ok_or(CalibrationError::Parameters(HexapodError::DegenerateSpindleAxis))?;
    let s_t_pr = pr_t_s.inverse();
    let platform_s = platform_pr.map(|p| s_t_pr * p);
    let hexapod = Hexapod::new(base_m, platform_s, initial, nose_pr, axis_pr.into_inner(), start.assembly())
        .map_err(CalibrationError::Parameters)?;
    let calibration = Calibration { hexapod, m_t_r: to_quaternion_isometry(&m_t_r), diagnostics: diag };
    Ok(SimultaneousCalibration { calibration, identification })
}
