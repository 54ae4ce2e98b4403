//! Why an acceptance test could not be planned or run.

use hexcal_core::correction::CorrectionError;
use hexcal_core::kinematics::FkError;
use hexcal_core::pose::PoseError;

/// Why an acceptance test could not be planned or run; the core's error is the source.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AcceptanceError {
    /// The true machine's Jacobian is singular at a point of a test path.
    #[error("singular true-machine Jacobian on a test path")]
    SingularPath,
    /// A path point is not a finite pose.
    #[error("{0}")]
    Pose(#[from] PoseError),
    /// The controller's command for a path point fails (outside the stroke, or the correction
    /// parameters are invalid).
    #[error("{0}")]
    Command(#[from] CorrectionError<f64>),
    /// Forward kinematics of the true machine failed at a path point.
    #[error("{0}")]
    Kinematics(#[from] FkError<f64>),
}
