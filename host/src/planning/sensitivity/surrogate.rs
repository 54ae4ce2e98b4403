//! The linear surrogate of a plan's acceptance test (the sensitivity's Monte Carlo for an
//! acceptance figure): each sample sets the recovered model to the truth plus the linearised
//! parameter changes of unit-variance input draws, with each group's share removed in turn,
//! and runs the test on it with the test's own draws.

use hexcal_core::Hexapod;
use hexcal_core::hexapod::PARAMETER_COUNT;
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::groups::{InputGroup, is_tracker};
use crate::acceptance::Acceptance;
use crate::config::Distribution;
use crate::procedure::budget::{ErrorModel, Sampler, sample};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::linear::Contributions;
use crate::propagation::montecarlo::trial_rng;

/// The linear surrogate of a plan's acceptance test.
pub(super) struct Surrogate<'a> {
    pub(super) data: &'a PerfectDataset,
    pub(super) c: &'a Contributions,
    pub(super) acceptance: &'a Acceptance,
    pub(super) model: &'a ErrorModel,
    pub(super) figure: usize,
    /// The tracker's error distribution, which its readings' draws follow.
    pub(super) tracker_distribution: Distribution,
    pub(super) seed: u64,
}

impl Surrogate<'_> {
    /// The figure per sample, with every error on and then without each group in turn:
    /// (1 + groups) columns of `samples` values, in sample order.
    pub(super) fn run(&self, list: &[InputGroup], samples: usize) -> Vec<Vec<f64>> {
        let rows: Vec<Vec<f64>> = (0..samples as u64).into_par_iter().map(|s| self.sample(list, s)).collect();
        (0..=list.len()).map(|g| rows.iter().map(|r| r.get(g).copied().unwrap_or(f64::NAN)).collect()).collect()
    }

    /// One sample's figure for every group (NaN where the test could not run).
    fn sample(&self, list: &[InputGroup], index: u64) -> Vec<f64> {
        let mut rng = trial_rng(self.seed, index);
        // Unit variance: a uniform draw within ±√3, a normal one whose 2σ bound is 2.
        let z: Vec<f64> = self
            .c
            .labels
            .iter()
            .map(|l| match self.tracker_distribution {
                Distribution::Uniform if is_tracker(l.kind) => sample(3f64.sqrt(), Distribution::Uniform, &mut rng),
                _ => sample(2.0, Distribution::Normal, &mut rng),
            })
            .collect();
        let mut all = [0.0; PARAMETER_COUNT];
        for (col, zi) in self.c.columns.iter().zip(&z) {
            for (a, x) in all.iter_mut().zip(col) {
                *a += x * zi;
            }
        }
        let mut out = Vec::with_capacity(list.len() + 1);
        out.push(self.figure_at(&all, self.model, rng.clone()));
        for g in list {
            let mut dp = all;
            for (i, w) in &g.weights {
                let (Some(col), Some(zi)) = (self.c.columns.get(*i), z.get(*i)) else { continue };
                let cut = 1.0 - (1.0 - w).max(0.0).sqrt();
                for (a, x) in dp.iter_mut().zip(col) {
                    *a -= cut * x * zi;
                }
            }
            out.push(self.figure_at(&dp, g.test_model.as_ref().unwrap_or(self.model), rng.clone()));
        }
        out
    }

    /// The figure when the controller runs the truth displaced by `dp`, the test's errors
    /// from `test_model` and `rng`.
    fn figure_at(&self, dp: &[f64; PARAMETER_COUNT], test_model: &ErrorModel, mut rng: Pcg64) -> f64 {
        let truth = &self.data.procedure.truth;
        let mut p = truth.hexapod.to_parameters();
        for (v, d) in p.iter_mut().zip(dp) {
            *v += d;
        }
        let Ok(model) = Hexapod::from_parameters(&p, truth.hexapod.assembly()) else { return f64::NAN };
        let mut draw = Sampler { model: test_model, rng: &mut rng };
        let (figures, _) = self.acceptance.run(truth, &model, &mut draw, false);
        figures.get(self.figure).copied().unwrap_or(f64::NAN)
    }
}
