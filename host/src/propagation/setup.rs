//! What a run's trials are made of, assembled in one place: the perfect dataset, the error
//! model drawn from a budget, the acceptance tests each recovered model runs, and the pose
//! set of the simultaneous identification. A [`TrialSetup`] owns them and lends them to a
//! [`Job`] for each seed.

use crate::acceptance::{Acceptance, AcceptanceError};
use crate::config::{Budget, Tests};
use crate::procedure::budget::physical::ConeError;
use crate::procedure::budget::{Effects, ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::poseset::PoseSet;
use crate::propagation::montecarlo::Job;

/// The dataset, the error model, the acceptance tests and the pose set of a run's trials.
#[derive(Clone, Debug)]
pub struct TrialSetup<'a> {
    /// The perfect dataset of the plan executed on the physical machine.
    pub data: &'a PerfectDataset,
    /// The error sources of each trial.
    pub model: ErrorModel,
    /// The acceptance tests run with each recovered model, when the run has them.
    pub acceptance: Option<Acceptance>,
    /// The pose set the trials identify the machine from, for the simultaneous method.
    pub pose_set: Option<PoseSet>,
}

impl<'a> TrialSetup<'a> {
    /// The trials of `data` with `budget`'s errors from `sources`, and `tests` planned on the
    /// physical machine when given; no systematic effects and no pose set.
    ///
    /// # Errors
    /// [`AcceptanceError`] when the tests cannot be planned.
    pub fn new(
        data: &'a PerfectDataset,
        budget: &Budget,
        sources: Sources,
        tests: Option<&Tests>,
    ) -> Result<Self, AcceptanceError> {
        let acceptance = tests.map(|t| Acceptance::new(t, &data.procedure.truth)).transpose()?;
        let setup = Self::without_tests(data, budget, sources);
        Ok(Self { acceptance: acceptance.map(|a| a.formed_for(&setup.model)), ..setup })
    }

    /// The trials of `data` with `budget`'s errors from `sources`, without acceptance tests.
    #[must_use]
    pub fn without_tests(data: &'a PerfectDataset, budget: &Budget, sources: Sources) -> Self {
        Self { data, model: ErrorModel::new(budget, sources), acceptance: None, pose_set: None }
    }

    /// The same trials with the systematic `effects` on the calibration measurement.
    #[must_use]
    pub fn with_effects(mut self, effects: Effects) -> Self {
        self.model.effects = effects;
        self
    }

    /// The same trials identified by the simultaneous method from `pose_set`, when given.
    #[must_use]
    pub fn with_pose_set(mut self, pose_set: Option<PoseSet>) -> Self {
        self.pose_set = pose_set;
        self
    }

    /// Refuses a physical error model whose working cone does not cover the calibration's
    /// and the acceptance tests' joint states.
    ///
    /// # Errors
    /// [`ConeError`] naming the joint states outside the cone.
    pub fn check_cone(&self) -> Result<(), ConeError> {
        if let Some(c) = self.model.characters() {
            c.check_cone(self.data.measurements.strut_states(), "the calibration")?;
            if let Some(a) = &self.acceptance {
                c.check_cone(a.strut_states(), "the acceptance tests and the map")?;
            }
        }
        Ok(())
    }

    /// The acceptance figures each trial gives (0 without acceptance tests).
    #[must_use]
    pub fn figure_count(&self) -> usize {
        self.acceptance.as_ref().map_or(0, Acceptance::figure_count)
    }

    /// The trials of master seed `seed`.
    #[must_use]
    pub fn job(&self, seed: u64) -> Job<'_> {
        Job {
            data: self.data,
            model: &self.model,
            acceptance: self.acceptance.as_ref(),
            simultaneous: self.pose_set.as_ref(),
            seed,
        }
    }
}
