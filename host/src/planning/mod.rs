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
pub mod sensitivity;
pub mod space;
pub mod target;

use crate::acceptance::{Acceptance, figure_names};
use crate::config::{MachineConfig, Tests};
use crate::procedure::budget::{ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::montecarlo::{Job, analyse, run_range};
use crate::propagation::stats::{Summary, mean_std, summarise};
pub use error::{PlanningError, TargetProblem};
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

/// Blocks of the numerical standard uncertainty of an evaluated statistic (GUM S1 §7.9.4).
pub const BLOCKS: usize = 10;

/// A plan's evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// The target statistic over the trials (the figure's unit).
    pub value: f64,
    /// Its numerical standard uncertainty: the standard deviation of the statistic over
    /// [`BLOCKS`] consecutive blocks of the trials, over √BLOCKS.
    pub numerical_u: f64,
    /// Trials that failed.
    pub failed: usize,
}

impl Evaluation {
    /// Whether the value meets `limit` with a margin of twice its numerical uncertainty: a
    /// plan that meets it so is still meeting it with another seed.
    #[must_use]
    pub fn meets(&self, limit: f64) -> bool {
        self.value + 2.0 * self.numerical_u <= limit
    }
}

/// A statistic of a set of trials' outcomes.
type OutcomeStatistic<'a> = Box<dyn Fn(&[&crate::propagation::montecarlo::Outcome]) -> f64 + 'a>;

/// The target statistic of `config`'s plan over `trials` trials of `seed`.
///
/// # Errors
/// [`PlanningError`]: why the plan cannot be simulated (the procedure's or the tests' error),
/// or a figure the tests do not have.
pub fn evaluate(config: &MachineConfig, target: &Target, trials: u64, seed: u64) -> Result<Evaluation, PlanningError> {
    evaluate_with(config, target, trials, seed, Sources::All)
}

/// [`evaluate`] with only `sources` on (the instrument's or the machine's share).
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_with(
    config: &MachineConfig,
    target: &Target,
    trials: u64,
    seed: u64,
    sources: Sources,
) -> Result<Evaluation, PlanningError> {
    let tests = tests_for(&config.tests, target)?;
    let data = PerfectDataset::build(config)?;
    let model = ErrorModel::new(&config.budget, sources);
    let acceptance = match target.group {
        Some(_) => None,
        None => Some(Acceptance::new(&tests, &data.procedure.truth)?),
    };
    let job = Job { data: &data, model: &model, acceptance: acceptance.as_ref(), simultaneous: None, seed };
    let results = run_range(&job, 0..trials, |_| {});
    let outcomes: Vec<&crate::propagation::montecarlo::Outcome> =
        results.iter().filter_map(|r| r.as_ref().ok()).collect();
    let statistic: OutcomeStatistic<'_> = match &target.group {
        // The largest standard deviation of the group's parameter errors.
        Some(group) => {
            let range = group.range();
            Box::new(move |rows| {
                range
                    .clone()
                    .map(|k| mean_std(&rows.iter().map(|o| o.params[k]).collect::<Vec<_>>()).1)
                    .fold(0.0, f64::max)
            })
        }
        None => {
            let k = figure_index(&tests, target)?;
            Box::new(move |rows| {
                let mut v: Vec<f64> =
                    rows.iter().filter_map(|o| o.figures.get(k).copied()).filter(|v| !v.is_nan()).collect();
                target.of(&summarise(&mut v))
            })
        }
    };
    let n = outcomes.len() / BLOCKS;
    let blocks: Vec<f64> =
        if n >= 20 { outcomes.chunks_exact(n).take(BLOCKS).map(&statistic).collect() } else { Vec::new() };
    let numerical_u = if blocks.len() == BLOCKS { mean_std(&blocks).1 / (BLOCKS as f64).sqrt() } else { f64::INFINITY };
    let failed = analyse(&results, 0).failures.len();
    Ok(Evaluation { value: statistic(&outcomes), numerical_u, failed })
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

/// One acceptance figure predicted for two plans.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureComparison {
    /// The figure's name (`figure_names`' order).
    pub figure: String,
    /// Its statistics over the machine file's plan's trials (mm, or rad for `_rad`).
    pub file_plan: Summary,
    /// The same over the chosen plan's trials.
    pub chosen_plan: Summary,
}

/// Every acceptance figure of `config`'s tests (without the workspace map) at the machine
/// file's plan and at `chosen`, each over `trials` Monte Carlo trials of `seed`: what the
/// chosen plan does to the figures it was not chosen for.
///
/// # Errors
/// [`PlanningError`]: why either plan cannot be simulated.
pub fn predicted_figures(
    config: &MachineConfig,
    chosen: &MachineConfig,
    trials: u64,
    seed: u64,
) -> Result<Vec<FigureComparison>, PlanningError> {
    let mut tests = config.tests.clone();
    tests.map = None;
    let names = figure_names(&tests);
    let summaries = |plan: &MachineConfig| -> Result<Vec<Summary>, PlanningError> {
        let data = PerfectDataset::build(plan)?;
        let model = ErrorModel::new(&plan.budget, Sources::All);
        let acceptance = Acceptance::new(&tests, &data.procedure.truth)?;
        let job = Job { data: &data, model: &model, acceptance: Some(&acceptance), simultaneous: None, seed };
        let results = run_range(&job, 0..trials, |_| {});
        let outcomes: Vec<_> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
        Ok((0..names.len())
            .map(|k| {
                let mut v: Vec<f64> =
                    outcomes.iter().filter_map(|o| o.figures.get(k).copied()).filter(|v| !v.is_nan()).collect();
                summarise(&mut v)
            })
            .collect())
    };
    let (file, chosen) = (summaries(config)?, summaries(chosen)?);
    Ok(names
        .into_iter()
        .zip(file.into_iter().zip(chosen))
        .map(|(figure, (file_plan, chosen_plan))| FigureComparison { figure, file_plan, chosen_plan })
        .collect())
}

/// A parameter group's target by the linearised propagation (GUM's law of propagation, the
/// host's `propagation::linear`, checked against the Monte Carlo by GUM S1 §8): the largest
/// linearised u of the group. For screening only: a fraction of a Monte Carlo's time.
///
/// # Errors
/// [`PlanningError`]: why the plan cannot be simulated, or a target that is not a group's.
pub fn linear_value(config: &MachineConfig, target: &Target) -> Result<f64, PlanningError> {
    let group = target.group.ok_or(PlanningError::NotAGroupTarget)?;
    let u = sensitivity::Linearised::new(config)?.contributions.u();
    Ok(group.range().filter_map(|k| u.get(k).copied()).fold(0.0, f64::max))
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
