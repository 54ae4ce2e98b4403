//! The `[plan.simultaneous]` table: the pose set of the simultaneous identification
//! (docs/METHODS.md).

use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// How the pose set is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PoseDesign {
    /// Poses drawn uniformly over the workspace box (positions and orientations).
    Random,
    /// From the random candidates, the poses chosen one at a time to maximise the product of
    /// the six struts' information-matrix determinants (greedy D-optimal design).
    Optimal,
}

/// The simultaneous identification's measurement plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimultaneousPlan {
    /// Poses measured (each: the three platform gauge points and the six displacement
    /// readings).
    pub poses: usize,
    /// How they are chosen.
    pub design: PoseDesign,
    /// Random candidates the design draws from (and the random design's pool).
    pub candidates: usize,
    /// Seed of the candidates.
    pub seed: u64,
}

/// Most poses of the set: the core's capacity for one identification.
pub const MAX_SIMULTANEOUS_POSES: usize = 256;
/// Most candidates of the design.
pub const MAX_CANDIDATES: usize = 100_000;

impl Default for SimultaneousPlan {
    /// 60 poses, the optimal design from 2,000 candidates.
    fn default() -> Self {
        Self { poses: 60, design: PoseDesign::Optimal, candidates: 2_000, seed: 1 }
    }
}

impl SimultaneousPlan {
    /// Checks the table's values.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(8..=MAX_SIMULTANEOUS_POSES).contains(&self.poses) {
            return Err(invalid(
                "plan.simultaneous.poses",
                format!("is {}; between 8 and {MAX_SIMULTANEOUS_POSES}", self.poses),
            ));
        }
        if !(self.poses..=MAX_CANDIDATES).contains(&self.candidates) {
            return Err(invalid(
                "plan.simultaneous.candidates",
                format!("is {}; between the pose count and {MAX_CANDIDATES}", self.candidates),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key_of(plan: &SimultaneousPlan) -> String {
        match plan.validate() {
            Err(ConfigError::Invalid { key, .. }) => key.to_string(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn pose_sets_out_of_range_are_refused_with_their_key() {
        SimultaneousPlan::default().validate().unwrap();
        let mut p = SimultaneousPlan { poses: 7, ..SimultaneousPlan::default() };
        assert_eq!(key_of(&p), "plan.simultaneous.poses");
        p.poses = MAX_SIMULTANEOUS_POSES + 1;
        assert_eq!(key_of(&p), "plan.simultaneous.poses");
        p.poses = 60;
        p.candidates = 59;
        assert_eq!(key_of(&p), "plan.simultaneous.candidates");
        p.candidates = MAX_CANDIDATES + 1;
        assert_eq!(key_of(&p), "plan.simultaneous.candidates");
    }
}
