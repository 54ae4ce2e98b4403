//! Concrete `f32` entry points a controller calls, each annotated `#[no_panic]`: building the
//! `no-panic-check` binary in release links only if the optimiser proved that none of them
//! can panic (dtolnay's `no-panic`, as libm uses it). See docs/NO_STD.md for which pass.
#![allow(unsafe_code)] // the #[no_panic] expansion declares an extern symbol

use hexcal_core::correction::{CorrectionError, StrutCommand, StrutCorrection};
use hexcal_core::kinematics::{FkError, FkSolution, IkError, StrutLengths};
use hexcal_core::{Hexapod, Pose};
use no_panic::no_panic;

use crate::block::{BlockError, ParameterBlock};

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

/// Parameter-block decoding.
///
/// # Errors
/// As `ParameterBlock::decode`.
#[no_panic]
pub fn decode(bytes: &[u8]) -> Result<ParameterBlock, BlockError> {
    ParameterBlock::decode(bytes)
}
