//! Why a `hexcal plan` command failed: the error `plan`, `plan optimise` and `plan
//! sensitivity` share.

use crate::cli::CliError;
use crate::output::error::OutputError;
use crate::procedure::physical::ProcedureError;

/// Why `hexcal plan` failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanCommandError {
    /// The options are out of range.
    #[error("{0}")]
    Usage(String),
    /// The program cannot be made.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// A file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The target cannot be read, or a plan cannot be evaluated.
    #[error(transparent)]
    Planning(#[from] crate::planning::PlanningError),
}

impl From<PlanCommandError> for CliError {
    fn from(e: PlanCommandError) -> Self {
        Self::Plan(Box::new(e))
    }
}
