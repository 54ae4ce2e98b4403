//! Inverse kinematics, the strut Jacobian and forward kinematics of a 6-6 hexapod.
//!
//! Strut `i` runs from base joint bᵢ (in M) to platform joint pᵢ (in S). For a pose (R, t)
//! of S in M, the strut vector is vᵢ = R·pᵢ + t − bᵢ and its length lᵢ = |vᵢ|.

mod chebyshev_step;
mod forward;
mod inverse;
mod jacobian;
mod step_predictor;
mod tracking;

pub use forward::{Conditioning, DEFAULT_MIN_HADAMARD_RATIO, FkError, FkOptions, FkSolution, forward, forward_with};
pub use inverse::{
    IkError, StrutLengths, inverse, inverse_from_lengths, rotated_platform_mm, strut_lengths_mm,
    strut_lengths_turned_mm,
};
pub use jacobian::{StrutJacobian, jacobian, lengths_and_jacobian};
pub use tracking::{PoseTracker, TrackOptions, Tracked};
