//! Concrete `f32` entry points a controller calls, each annotated `#[no_panic]`: building the
//! `no-panic-check` binary in release links only if the optimiser proved that none of them
//! can panic (dtolnay's `no-panic`, as libm uses it). See docs/NO_STD.md for which pass.
#![allow(unsafe_code)] // the #[no_panic] expansion declares an extern symbol

use hexcal_core::correction::{CorrectionError, StrutCommand, StrutCorrection};
use hexcal_core::kinematics::{FkError, FkSolution, IkError, PoseTracker, StrutLengths, TrackOptions, Tracked};
use hexcal_core::{Hexapod, Pose};
use no_panic::no_panic;

use crate::block::{BlockError, ParameterBlock};
use crate::controller::{Controller, Fault, Tick};
use crate::gcode::{Block, Interpreter, ProgramError, Segment};
use crate::interpolate::{Limits, PlanError, Planned, Profile};

/// Strut lengths of a pose (no checks).
#[no_panic]
#[must_use]
pub fn strut_lengths_mm(hex: &Hexapod<f32>, pose: &Pose<f32>) -> [f32; 6] {
    hexcal_core::kinematics::strut_lengths_mm(hex, pose)
}

/// Inverse kinematics.
///
/// # Errors
/// As `hexcal_core::kinematics::inverse`.
#[no_panic]
pub fn inverse(hex: &Hexapod<f32>, pose: &Pose<f32>) -> Result<StrutLengths<f32>, IkError> {
    hexcal_core::kinematics::inverse(hex, pose)
}

/// Strut-length correction.
///
/// # Errors
/// As `StrutCorrection::command`.
#[no_panic]
pub fn command(
    c: &StrutCorrection<f32>,
    hex: &Hexapod<f32>,
    pose: &Pose<f32>,
    temperatures_c: &[f32; 6],
) -> Result<StrutCommand<f32>, CorrectionError<f32>> {
    c.command(hex, pose, temperatures_c)
}

/// Forward kinematics.
///
/// # Errors
/// As `hexcal_core::kinematics::forward`.
#[no_panic]
pub fn forward(hex: &Hexapod<f32>, lengths_mm: &[f32; 6], warm: &Pose<f32>) -> Result<FkSolution<f32>, FkError<f32>> {
    hexcal_core::kinematics::forward(hex, lengths_mm, warm)
}

/// The pose tracker started by a full forward solve.
///
/// # Errors
/// As `PoseTracker::start`.
#[no_panic]
pub fn track_start(
    hex: &Hexapod<f32>,
    lengths_mm: &[f32; 6],
    warm: &Pose<f32>,
) -> Result<(PoseTracker<f32>, FkSolution<f32>), FkError<f32>> {
    PoseTracker::start(hex, lengths_mm, warm, &TrackOptions::default())
}

/// One tick of the pose tracker.
///
/// # Errors
/// As `PoseTracker::track`.
#[no_panic]
pub fn track(
    tracker: &mut PoseTracker<f32>,
    hex: &Hexapod<f32>,
    lengths_mm: &[f32; 6],
) -> Result<Tracked<f32>, FkError<f32>> {
    tracker.track(hex, lengths_mm)
}

/// Parameter-block decoding.
///
/// # Errors
/// As `ParameterBlock::decode`.
#[no_panic]
pub fn decode(bytes: &[u8]) -> Result<ParameterBlock, BlockError> {
    ParameterBlock::decode(bytes)
}

/// Sensor readings to strut lengths.
///
/// # Errors
/// As `StrutCorrection::lengths_from_readings`.
#[no_panic]
pub fn lengths_from_readings(
    c: &StrutCorrection<f32>,
    hex: &Hexapod<f32>,
    readings_mm: &[f32; 6],
    temperatures_c: &[f32; 6],
) -> Result<[f32; 6], CorrectionError<f32>> {
    c.lengths_from_readings(hex, readings_mm, temperatures_c)
}

/// Parameter-block encoding.
#[no_panic]
#[must_use]
pub fn encode(block: &ParameterBlock) -> [u8; crate::block::BLOCK_LEN] {
    block.encode()
}

/// One servo tick of a 16-target controller with ideal servos (the readings are the
/// commanded sensor values): queue, correction, readings to lengths, forward kinematics.
///
/// # Errors
/// The controller's fault.
#[no_panic]
pub fn tick(c: &mut Controller<16>, temperatures_c: &[f32; 6]) -> Result<Tick, Fault> {
    c.tick(temperatures_c, |cmd| cmd.sensor_mm)
}

/// One program line read by the interpreter.
///
/// # Errors
/// As `Interpreter::read`.
#[no_panic]
pub fn read_line(i: &mut Interpreter, line: usize, text: &str) -> Result<Block, ProgramError> {
    i.read(line, text)
}

/// The target pose at tick `k` of a segment's profile, in f32.
///
/// # Errors
/// As `interpolate::pose_at`.
#[no_panic]
pub fn pose_at(seg: &Segment, profile: &Profile, k: u64) -> Result<Pose<f32>, hexcal_core::pose::PoseError> {
    crate::interpolate::pose_at::<f32>(seg, profile, k)
}

/// A segment's nominal profile at the controller's rate.
///
/// # Errors
/// As `interpolate::profile`.
#[no_panic]
pub fn profile(seg: &Segment) -> Result<Profile, PlanError<core::convert::Infallible>> {
    crate::interpolate::profile(seg, crate::controller::SERVO_RATE_HZ)
}

/// A segment planned within the struts' limits on the f64 model (strut lengths as the
/// sensor commands).
///
/// # Errors
/// As `interpolate::plan`.
#[no_panic]
pub fn plan(
    seg: &Segment,
    hex: &Hexapod<f64>,
    limits: &Limits,
    history: &[[f64; 6]; 2],
) -> Result<Planned, PlanError<()>> {
    crate::interpolate::plan(seg, crate::controller::SERVO_RATE_HZ, limits, history, |pose| {
        Ok(hexcal_core::kinematics::strut_lengths_mm(hex, pose))
    })
}
