//! `hexcal plan optimise`: the cheapest sequential measurement plan that meets a target on an
//! acceptance figure (docs/PLANNING.md).
//!
//! Every candidate of a discrete grid ([`space::grid`]) is screened by a short Monte Carlo of
//! the calibration and the one acceptance test the target names (or by the linearised
//! propagation, for a parameter group's u); from each plan of the grid's Pareto front a
//! coordinate descent ([`descend`]) then varies the worktable, X-axis and spindle points and the
//! stations' placement. The cheapest candidates that pass are confirmed, in order of
//! measurement time, by a longer Monte Carlo with a fresh seed, and a plan is reported as
//! meeting the target only if its confirmation does.
//!
//! Why this search: the sweep choices interact strongly (reach and tilt set the cap together,
//! the station count changes every sweep's error) and take few values each, so their grid is
//! screened whole — the optimum on it is exact and reproducible for a seed. The frame and
//! spindle points and the station placement act mostly on their own step's errors, nearly
//! separably from the sweeps, so a descent one choice at a time from each front plan finds
//! their best at a fraction of the full product's cost (4 · 4 · 3 · 4 · 3 = 576 times the
//! grid). A genetic or Bayesian search would trade that exactness for coverage the space does
//! not need; every screened plan is in candidates.csv for the user to check.

pub mod error;
pub mod evaluation;
pub mod sensitivity;
pub mod space;
pub mod target;

use crate::acceptance::figure_names;
use crate::config::{MachineConfig, Tests};
pub use error::{PlanningError, TargetProblem};
pub use evaluation::{BLOCKS, Evaluation, FigureComparison, evaluate, evaluate_with, linear_value, predicted_figures};
use space::Candidate;
use target::Target;

/// One candidate's screening.
#[derive(Clone, Debug)]
pub struct Screened {
    /// The plan values.
    pub candidate: Candidate,
    /// Its measurement time, hours (`procedure::time`).
    pub hours: f64,
    /// The target statistic over the screening trials (figure's unit), or why the candidate
    /// could not be evaluated.
    pub value: Result<f64, PlanningError>,
    /// Trials of the screening that failed.
    pub failed: usize,
}

/// Two screenings are equal when their candidates, times, values (or the messages of the
/// errors that stopped them) and failure counts are.
impl PartialEq for Screened {
    fn eq(&self, other: &Self) -> bool {
        let value = |s: &Self| s.value.as_ref().copied().map_err(ToString::to_string);
        self.candidate == other.candidate
            && self.hours == other.hours
            && value(self) == value(other)
            && self.failed == other.failed
    }
}

/// The tests to run for `target`: the circle it names, or the axes, or the pose test; none of
/// the others, and no map.
///
/// # Errors
/// [`PlanningError::UnknownFigure`]: a figure that is not one of `tests`'s.
pub fn tests_for(tests: &Tests, target: &Target) -> Result<Tests, PlanningError> {
    if target.group.is_some() {
        return Ok(tests.clone());
    }
    if !figure_names(tests).contains(&target.figure) {
        return Err(PlanningError::UnknownFigure(target.figure.clone()));
    }
    let mut t = tests.clone();
    t.map = None;
    if target.figure.starts_with("circle_") {
        t.ball_bar.retain(|b| {
            format!("circle_{}", crate::acceptance::plane_name(b.plane))
                == target.figure.split('.').next().unwrap_or("")
        });
        t.pose_test = None;
    } else {
        t.ball_bar.clear();
        if !target.figure.starts_with("pose_") {
            t.pose_test = None;
        }
    }
    Ok(t)
}

/// The index of `target`'s figure among `tests`'s figures.
///
/// # Errors
/// [`PlanningError::UnknownFigure`].
pub(crate) fn figure_index(tests: &Tests, target: &Target) -> Result<usize, PlanningError> {
    figure_names(tests)
        .iter()
        .position(|n| *n == target.figure)
        .ok_or_else(|| PlanningError::UnknownFigure(target.figure.clone()))
}

/// How candidates are screened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScreenOptions {
    /// Monte Carlo trials, or surrogate samples, per candidate.
    pub trials: u64,
    /// The screening's seed.
    pub seed: u64,
    /// An acceptance figure by the linear surrogate ([`sensitivity::surrogate_value`]) rather
    /// than by a Monte Carlo.
    pub linear: bool,
}

/// Screens one candidate: a group's target by the linearised propagation ([`linear_value`]),
/// an acceptance figure by a short Monte Carlo or the linear surrogate; a candidate that
/// cannot be placed ([`Candidate::check`]) or simulated keeps the reason.
#[must_use]
pub fn screen_one(config: &MachineConfig, target: &Target, c: &Candidate, o: &ScreenOptions) -> Screened {
    let time = config.plan.time.unwrap_or_default();
    let plan = c.apply(config);
    let hours = crate::procedure::time::sequential(&plan).hours(&time);
    let exact = |value| Evaluation { value, numerical_u: 0.0, failed: 0 };
    let evaluated = c.check(config).and_then(|()| match target.group {
        Some(_) => linear_value(&plan, target).map(exact),
        None if o.linear => {
            let samples = usize::try_from(o.trials).unwrap_or(usize::MAX);
            sensitivity::surrogate_value(&plan, target, samples, o.seed).map(exact)
        }
        None => evaluate(&plan, target, o.trials, o.seed),
    });
    let failed = evaluated.as_ref().map_or(0, |e| e.failed);
    Screened { candidate: *c, hours, value: evaluated.map(|e| e.value), failed }
}

/// Screens every candidate (`progress` after each), by [`screen_one`].
#[must_use]
pub fn screen(
    config: &MachineConfig,
    target: &Target,
    candidates: &[Candidate],
    options: &ScreenOptions,
    mut progress: impl FnMut(usize),
) -> Vec<Screened> {
    candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let s = screen_one(config, target, c, options);
            progress(i + 1);
            s
        })
        .collect()
}

/// Passes of the coordinate descent over [`space::Dimension::ALL`] (a pass that changes nothing
/// ends it sooner).
pub const DESCENT_PASSES: usize = 2;

/// Which of two screened plans the descent prefers for `limit`: one that meets it over one
/// that does not; of two that meet it the faster (then the better); of two that do not the
/// better (then the faster). Unevaluated plans come last.
fn better(a: &Screened, b: &Screened, limit: f64) -> bool {
    let key = |s: &Screened| match &s.value {
        Ok(v) if *v <= limit => (0, s.hours, *v),
        Ok(v) => (1, *v, s.hours),
        Err(_) => (2, f64::INFINITY, f64::INFINITY),
    };
    let (ka, kb) = (key(a), key(b));
    (ka.0, ka.1, ka.2) < (kb.0, kb.1, kb.2)
}

/// The coordinate descent from each of `starts` over the frame and spindle points and the
/// stations' placement: each dimension in turn set to its best value for the target (a plan
/// that meets it first, then the faster, then the better), the others held, for up to
/// [`DESCENT_PASSES`] passes. Returns every plan it screened that neither `known` nor `starts`
/// holds, in the order screened (`progress` after each).
#[must_use]
pub fn descend(
    config: &MachineConfig,
    target: &Target,
    starts: &[Screened],
    known: &[Screened],
    options: &ScreenOptions,
    mut progress: impl FnMut(usize),
) -> Vec<Screened> {
    let mut seen: Vec<Screened> = known.iter().chain(starts).cloned().collect();
    let mut new = Vec::new();
    for start in starts {
        let mut best = start.clone();
        for _ in 0..DESCENT_PASSES {
            let before = best.candidate;
            for dim in space::Dimension::ALL {
                for c in dim.variants(&best.candidate) {
                    let s = match seen.iter().find(|s| s.candidate == c) {
                        Some(s) => s.clone(),
                        None => {
                            let s = screen_one(config, target, &c, options);
                            seen.push(s.clone());
                            new.push(s.clone());
                            progress(new.len());
                            s
                        }
                    };
                    if better(&s, &best, target.limit) {
                        best = s;
                    }
                }
            }
            if best.candidate == before {
                break;
            }
        }
    }
    new
}

/// The Pareto front of `screened`: the candidates no other is both faster and better than,
/// by increasing time.
#[must_use]
pub fn pareto_front(screened: &[Screened]) -> Vec<&Screened> {
    let mut ok: Vec<&Screened> = screened.iter().filter(|s| s.value.is_ok()).collect();
    ok.sort_by(|a, b| a.hours.total_cmp(&b.hours).then(value(a).total_cmp(&value(b))));
    let mut front: Vec<&Screened> = Vec::new();
    for s in ok {
        if front.last().is_none_or(|f| value(s) < value(f)) {
            front.push(s);
        }
    }
    front
}

/// The screened value (NaN for a candidate that could not be evaluated).
#[must_use]
pub fn value(s: &Screened) -> f64 {
    s.value.as_ref().copied().unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screened(hours: f64, v: f64) -> Screened {
        Screened { candidate: Candidate::of(&MachineConfig::default()), hours, value: Ok(v), failed: 0 }
    }

    #[test]
    fn the_front_keeps_only_plans_no_other_beats_on_both() {
        let all =
            [screened(1.0, 0.30), screened(2.0, 0.20), screened(1.5, 0.35), screened(3.0, 0.25), screened(4.0, 0.10)];
        let front: Vec<(f64, f64)> = pareto_front(&all).iter().map(|s| (s.hours, value(s))).collect();
        assert_eq!(front, vec![(1.0, 0.30), (2.0, 0.20), (4.0, 0.10)]);
    }

    #[test]
    fn the_descent_prefers_a_plan_that_meets_then_the_faster_then_the_better() {
        let limit = 0.2;
        let (meets_slow, meets_fast, misses_close, misses_far) =
            (screened(2.0, 0.15), screened(1.0, 0.19), screened(0.5, 0.21), screened(0.5, 0.40));
        assert!(better(&meets_fast, &meets_slow, limit) && !better(&meets_slow, &meets_fast, limit));
        assert!(better(&meets_slow, &misses_close, limit));
        assert!(better(&misses_close, &misses_far, limit));
        let failed = Screened { value: Err(PlanningError::GroupTarget), ..screened(0.1, 0.0) };
        assert!(better(&misses_far, &failed, limit) && !better(&failed, &misses_far, limit));
    }

    #[test]
    fn the_tests_are_cut_to_the_one_the_target_names() {
        let tests = MachineConfig::default().tests;
        let t: Target = "circle_YZ.G_cw.p95<=100um".parse().unwrap();
        let cut = tests_for(&tests, &t).unwrap();
        assert_eq!(cut.ball_bar.len(), 1);
        assert!(cut.map.is_none() && cut.pose_test.is_none());
        assert!(figure_names(&cut).contains(&t.figure));
        let bad: Target = "circle_XX.G_cw.p95<=100um".parse().unwrap();
        assert_eq!(
            tests_for(&tests, &bad).unwrap_err().to_string(),
            "circle_XX.G_cw is not an acceptance figure of this machine file (hexcal simulate prints their names)"
        );
    }
}
