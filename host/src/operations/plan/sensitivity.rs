//! The `plan sensitivity` operation: what a target figure of the machine file's plan owes to
//! each group of error inputs (`planning::sensitivity`, docs/PLANNING.md), the table written
//! as CSV when asked for.

use std::path::PathBuf;

use super::PlanOperationError;
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::output::sensitivity::records;
use crate::planning::sensitivity::{Sensitivity, analyse};
use crate::planning::target::Target;

/// Fewest and most samples of the linear surrogate.
pub const SAMPLES: std::ops::RangeInclusive<usize> = 100..=1_000_000;

/// A sensitivity analysis: the figure, the surrogate's samples and seed, and the CSV to write.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityRequest {
    /// The target figure (its limit is printed beside it).
    pub target: Target,
    /// Samples of the linear surrogate for an acceptance figure.
    pub samples: usize,
    /// Seed of the surrogate's draws.
    pub seed: u64,
    /// Where to write the table as CSV, if anywhere.
    pub out: Option<PathBuf>,
}

impl SensitivityRequest {
    /// Refuses a sample count out of [`SAMPLES`].
    ///
    /// # Errors
    /// [`PlanOperationError::Usage`] naming the option.
    pub fn check(&self) -> Result<(), PlanOperationError> {
        if !SAMPLES.contains(&self.samples) {
            return Err(PlanOperationError::Usage("--samples must be 100–1000000".into()));
        }
        Ok(())
    }
}

/// The sensitivity of the request's target at `config`'s plan, written to the request's CSV.
/// One analysis without stages: `progress` is given nothing to show.
///
/// # Errors
/// [`PlanOperationError::Usage`] for a refused request, [`PlanOperationError::Planning`] when
/// the figure cannot be analysed, [`PlanOperationError::Output`] when the CSV cannot be
/// written.
pub fn run(
    config: &MachineConfig,
    request: &SensitivityRequest,
    _progress: &dyn Progress,
) -> Result<Sensitivity, PlanOperationError> {
    request.check()?;
    let s = analyse(config, &request.target, request.samples, request.seed)?;
    if let Some(path) = &request.out {
        crate::output::files::write_csv(path, &records(&s, &request.target))?;
    }
    Ok(s)
}
