//! What a plan's target figure owes to each group of error inputs (docs/PLANNING.md): the
//! tracker's error along the beam and across it, each station, each step of the procedure
//! (frames, each strut's sweep, spindle, home), each component of the machine's budget, and the
//! acceptance test's own machine and instrument errors.
//!
//! From the linearised coefficients: [`crate::propagation::linear::contributions`] gives each
//! calibration input's column cᵢ·u(xᵢ) of parameter changes. A group's effect is the target
//! figure with the group's errors removed:
//!
//! - for a parameter group's u (`u.GROUP`), exactly by the law of propagation: the largest
//!   √Σᵢ (1 − wᵢ)·(cₖᵢ·u(xᵢ))² over the group's parameters k, wᵢ the fraction of input i's
//!   variance the group holds (1 for its own inputs; u²(component)/u²(half) for one
//!   component of a half-strut budget, whose components enter every pause alike);
//! - for an acceptance figure, whose band or percentile is not linear in anything, by a Monte
//!   Carlo of a linear surrogate: each sample draws the inputs zᵢ (unit variance, the tracker's
//!   distribution for its readings, normal for the half-strut sums), sets the recovered model
//!   to the truth plus Σᵢ √(1 − wᵢ)·cᵢ·u(xᵢ)·zᵢ, and runs the acceptance test on it with the
//!   test's own draws (the machine's repeatability during the test and the test instrument).
//!   The same draws of the calibration's inputs serve every group, and the same test draws
//!   every group that leaves the test's errors as they are (common random numbers), so the
//!   differences between those rows are not sampling noise. The surrogate with nothing
//!   removed heads the table; `plan optimise` prints it after the confirmation's Monte Carlo
//!   figure, and their agreement is the check that the linearisation holds.
//!
//! The `share` of a group is 1 − (without / with)²: for a u, exactly the group's share of the
//! variance; for a p95 or a mean, the same ratio read as if the figure were a spread. Groups
//! overlap across categories (a sweep's tracker readings are in "station", "step" and
//! "instrument" alike); within a category they partition the inputs, so their shares of a u
//! sum to 1.

use hexcal_core::Hexapod;
use hexcal_core::hexapod::PARAMETER_COUNT;
use rand_pcg::Pcg64;
use rayon::prelude::*;
use serde::Serialize;

use crate::acceptance::Acceptance;
use crate::config::{Budget, Distribution, MachineConfig};
use crate::planning::target::Target;
use crate::planning::{PlanningError, figure_index, tests_for};
use crate::procedure::budget::{ErrorModel, Phase, Sampler, Sources, sample, u_of};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::linear::{Contributions, InputKind, InputLabel, contributions};
use crate::propagation::montecarlo::trial_rng;
use crate::propagation::stats::summarise;

/// Which way a group cuts the inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// The tracker's error terms, and the test instrument.
    Instrument,
    /// The machine's half-strut budget components, and its repeatability during the test.
    Machine,
    /// The readings of one tracker station.
    Station,
    /// One step of the procedure.
    Step,
}

impl Category {
    /// The category's name in tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Instrument => "instrument",
            Self::Machine => "machine",
            Self::Station => "station",
            Self::Step => "step",
        }
    }
}

/// A group of error inputs.
#[derive(Clone, Debug)]
struct InputGroup {
    name: String,
    category: Category,
    /// (calibration input, fraction of its variance the group holds).
    weights: Vec<(usize, f64)>,
    /// The acceptance test's draws without the group, when it has some there.
    test_model: Option<ErrorModel>,
}

/// One group's effect on the target figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupEffect {
    /// The group.
    pub group: String,
    /// How it cuts the inputs.
    pub category: Category,
    /// Calibration inputs it holds (all or part of their variance).
    pub inputs: usize,
    /// Whether it also holds errors of the acceptance test itself.
    pub in_test: bool,
    /// The target figure with the group's errors removed (the figure's unit).
    pub without: f64,
    /// 1 − (without / with)² (module docs).
    pub share: f64,
}

/// How the effects were computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The law of propagation, exactly (a parameter group's u).
    Linear,
    /// A Monte Carlo of the linear surrogate (an acceptance figure).
    Surrogate,
}

/// The sensitivity analysis of one plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    /// The target figure with every error on, by the same method.
    pub with_all: f64,
    /// The method.
    pub method: Method,
    /// Surrogate samples (0 for the linear method).
    pub samples: usize,
    /// Calibration inputs in all.
    pub inputs: usize,
    /// Every group's effect, largest share first within each category.
    pub effects: Vec<GroupEffect>,
}

impl Sensitivity {
    /// The group with the largest share: what limits the figure most.
    #[must_use]
    pub fn largest(&self) -> Option<&GroupEffect> {
        self.effects.iter().max_by(|a, b| a.share.total_cmp(&b.share))
    }
}

fn where_of(label: &InputLabel) -> (usize, Option<usize>) {
    match label.phase {
        Phase::Frame { station } => (station, None),
        Phase::Sweep { strut, station } => (station, Some(strut)),
        Phase::Worktable | Phase::Spindle | Phase::Home => (0, None),
    }
}

fn is_tracker(kind: InputKind) -> bool {
    matches!(kind, InputKind::TrackerAlong | InputKind::TrackerTransverse)
}

fn group(
    name: String,
    category: Category,
    labels: &[InputLabel],
    weight: impl Fn(&InputLabel) -> f64,
    test_model: Option<ErrorModel>,
) -> InputGroup {
    let weights = labels.iter().enumerate().map(|(i, l)| (i, weight(l))).filter(|(_, w)| *w > 0.0).collect();
    InputGroup { name, category, weights, test_model }
}

/// `budget` with one component of one half zeroed.
fn without_component(budget: &Budget, base: bool, j: usize) -> Budget {
    let mut b = budget.clone();
    let half = if base { &mut b.base_half } else { &mut b.platform_half };
    if let Some(c) = half.get_mut(j) {
        c.bound_mm = 0.0;
    }
    b
}

/// The machine budget's component groups of one half.
fn component_groups(budget: &Budget, labels: &[InputLabel], base: bool, in_test: bool) -> Vec<InputGroup> {
    let (half, kind, side) = if base {
        (&budget.base_half, InputKind::BaseHalf, "base-joint half")
    } else {
        (&budget.platform_half, InputKind::PlatformHalf, "platform-joint half")
    };
    let var: f64 = half.iter().map(|c| u_of(c.bound_mm, c.distribution).powi(2)).sum();
    half.iter()
        .enumerate()
        .filter(|(_, c)| c.bound_mm > 0.0)
        .map(|(j, c)| {
            let w = u_of(c.bound_mm, c.distribution).powi(2) / var;
            let test = in_test.then(|| ErrorModel::new(&without_component(budget, base, j), Sources::All));
            group(
                format!("{side}: {}", c.name),
                Category::Machine,
                labels,
                |l| if l.kind == kind { w } else { 0.0 },
                test,
            )
        })
        .collect()
}

/// Every group of `labels`' inputs; `in_test` adds the acceptance test's own errors.
fn groups(budget: &Budget, labels: &[InputLabel], in_test: bool) -> Vec<InputGroup> {
    let one = |b: bool| if b { 1.0 } else { 0.0 };
    let mut out = vec![
        group(
            "tracker, along the beam".into(),
            Category::Instrument,
            labels,
            |l| one(l.kind == InputKind::TrackerAlong),
            None,
        ),
        group(
            "tracker, across the beam".into(),
            Category::Instrument,
            labels,
            |l| one(l.kind == InputKind::TrackerTransverse),
            None,
        ),
    ];
    if in_test {
        let test = Some(ErrorModel::new(budget, Sources::MachineOnly));
        out.push(group(
            "test instrument (ball bar, interferometer)".into(),
            Category::Instrument,
            labels,
            |_| 0.0,
            test,
        ));
    }
    out.extend(component_groups(budget, labels, true, in_test));
    out.extend(component_groups(budget, labels, false, in_test));
    let stations = labels.iter().map(|l| where_of(l).0).max().unwrap_or(0) + 1;
    for s in 0..stations {
        let name = format!("station {s}'s readings");
        out.push(group(name, Category::Station, labels, |l| one(is_tracker(l.kind) && where_of(l).0 == s), None));
    }
    let step =
        |name: &str, f: &dyn Fn(&InputLabel) -> bool| group(name.into(), Category::Step, labels, |l| one(f(l)), None);
    out.push(step("frames: R gauge points of every station", &|l| matches!(l.phase, Phase::Frame { .. })));
    out.push(step("frames: worktable, X axis and origin", &|l| l.phase == Phase::Worktable));
    for strut in 0..6 {
        out.push(step(&format!("strut {strut}'s sweep"), &|l| where_of(l).1 == Some(strut)));
    }
    out.push(step("spindle circle", &|l| l.phase == Phase::Spindle));
    out.push(step("home repeats", &|l| l.phase == Phase::Home));
    if in_test {
        let test = Some(ErrorModel::new(budget, Sources::InstrumentOnly));
        out.push(group("machine repeatability during the test".into(), Category::Machine, labels, |_| 0.0, test));
    }
    out
}

/// The largest u over `range` of the parameters with `weights` of each input's variance
/// removed.
fn group_u(c: &Contributions, range: &std::ops::Range<usize>, weights: &[(usize, f64)]) -> f64 {
    let mut keep = vec![1.0; c.columns.len()];
    for (i, w) in weights {
        if let Some(k) = keep.get_mut(*i) {
            *k = 1.0 - w;
        }
    }
    range
        .clone()
        .map(|p| c.columns.iter().zip(&keep).map(|(col, k)| k * col.get(p).map_or(0.0, |x| x * x)).sum::<f64>().sqrt())
        .fold(0.0, f64::max)
}

fn effect(g: &InputGroup, without: f64, with_all: f64) -> GroupEffect {
    let share = if with_all > 0.0 { 1.0 - (without / with_all).powi(2) } else { 0.0 };
    GroupEffect {
        group: g.name.clone(),
        category: g.category,
        inputs: g.weights.len(),
        in_test: g.test_model.is_some(),
        without,
        share,
    }
}

/// The sensitivity of `target` at `config`'s plan: exactly for a parameter group's u, by
/// `samples` samples of the linear surrogate (seed `seed`) for an acceptance figure.
///
/// # Errors
/// [`PlanningError`]: why the plan cannot be simulated or linearised, or the target's figure
/// is not one of the machine's.
pub fn analyse(
    config: &MachineConfig,
    target: &Target,
    samples: usize,
    seed: u64,
) -> Result<Sensitivity, PlanningError> {
    let plan = Linearised::new(config)?;
    let c = &plan.contributions;
    if let Some(group) = target.group {
        let range = &group.range();
        let list = groups(&config.budget, &c.labels, false);
        let with_all = group_u(c, range, &[]);
        let effects = list.iter().map(|g| effect(g, group_u(c, range, &g.weights), with_all)).collect();
        return Ok(sorted(Sensitivity {
            with_all,
            method: Method::Linear,
            samples: 0,
            inputs: c.labels.len(),
            effects,
        }));
    }
    let list = groups(&config.budget, &c.labels, true);
    let mut columns = plan.surrogate(config, target, &list, samples, seed)?.into_iter();
    let with_all = columns.next().map_or(f64::NAN, |v| statistic(target, v));
    let effects = list.iter().zip(columns).map(|(g, v)| effect(g, statistic(target, v), with_all)).collect();
    Ok(sorted(Sensitivity { with_all, method: Method::Surrogate, samples, inputs: c.labels.len(), effects }))
}

/// The target's statistic of the surrogate's figures (the tests that could not run left out).
fn statistic(target: &Target, mut values: Vec<f64>) -> f64 {
    values.retain(|x| !x.is_nan());
    target.of(&summarise(&mut values))
}

/// A plan's perfect dataset, error model and linearised contributions.
pub(crate) struct Linearised {
    data: PerfectDataset,
    model: ErrorModel,
    /// Every input's column of parameter changes.
    pub(crate) contributions: Contributions,
}

impl Linearised {
    /// The linearised propagation of `config`'s plan with every error source on.
    pub(crate) fn new(config: &MachineConfig) -> Result<Self, PlanningError> {
        let data = PerfectDataset::build(config)?;
        let model = ErrorModel::new(&config.budget, Sources::All);
        let contributions = contributions(&data, &model)?;
        Ok(Self { data, model, contributions })
    }

    /// The acceptance figure of `target` from `samples` samples of the linear surrogate, with
    /// every error on and then without each of `list` ([`Surrogate::run`]).
    fn surrogate(
        &self,
        config: &MachineConfig,
        target: &Target,
        list: &[InputGroup],
        samples: usize,
        seed: u64,
    ) -> Result<Vec<Vec<f64>>, PlanningError> {
        let tests = tests_for(&config.tests, target)?;
        let acceptance = Acceptance::new(&tests, &self.data.procedure.truth)?;
        let figure = figure_index(&tests, target)?;
        let surrogate = Surrogate {
            data: &self.data,
            c: &self.contributions,
            acceptance: &acceptance,
            model: &self.model,
            figure,
            tracker_distribution: config.budget.tracker.distribution,
            seed,
        };
        Ok(surrogate.run(list, samples))
    }
}

/// The linear surrogate's value of an acceptance-figure `target` at `config`'s plan, with every
/// error on, over `samples` samples: the linearised screening of `plan optimise --screening
/// linear`.
///
/// # Errors
/// As [`analyse`]; [`PlanningError::GroupTarget`] for a parameter group's target (screened by
/// the law of propagation instead).
pub fn surrogate_value(
    config: &MachineConfig,
    target: &Target,
    samples: usize,
    seed: u64,
) -> Result<f64, PlanningError> {
    if target.group.is_some() {
        return Err(PlanningError::GroupTarget);
    }
    let columns = Linearised::new(config)?.surrogate(config, target, &[], samples, seed)?;
    Ok(columns.into_iter().next().map_or(f64::NAN, |v| statistic(target, v)))
}

fn sorted(mut s: Sensitivity) -> Sensitivity {
    s.effects.sort_by(|a, b| a.category.name().cmp(b.category.name()).then(b.share.total_cmp(&a.share)));
    s
}

/// The linear surrogate of a plan's acceptance test.
struct Surrogate<'a> {
    data: &'a PerfectDataset,
    c: &'a Contributions,
    acceptance: &'a Acceptance,
    model: &'a ErrorModel,
    figure: usize,
    /// The tracker's error distribution, which its readings' draws follow.
    tracker_distribution: Distribution,
    seed: u64,
}

impl Surrogate<'_> {
    /// The figure per sample, with every error on and then without each group in turn:
    /// (1 + groups) columns of `samples` values, in sample order.
    fn run(&self, list: &[InputGroup], samples: usize) -> Vec<Vec<f64>> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_category_shares_a_parameters_variance_out_in_full() {
        // One parameter (base joint 0's x): the largest u over a one-parameter range is that
        // parameter's u, so the shares of a partition sum to 1.
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let c = contributions(&data, &ErrorModel::new(&config.budget, Sources::All)).unwrap();
        let list = groups(&config.budget, &c.labels, false);
        let with = group_u(&c, &(0..1), &[]);
        let share = |g: &InputGroup| 1.0 - (group_u(&c, &(0..1), &g.weights) / with).powi(2);
        let sum = |cats: &[Category]| list.iter().filter(|g| cats.contains(&g.category)).map(share).sum::<f64>();
        // Instrument and machine together hold every input; so do the steps.
        assert!((sum(&[Category::Instrument, Category::Machine]) - 1.0).abs() < 1e-9);
        assert!((sum(&[Category::Step]) - 1.0).abs() < 1e-9);
        // The stations split the tracker's readings.
        let tracker = sum(&[Category::Instrument]);
        assert!((sum(&[Category::Station]) - tracker).abs() < 1e-9, "{tracker}");
        // Without any error the u is zero.
        let everything: Vec<(usize, f64)> = (0..c.labels.len()).map(|i| (i, 1.0)).collect();
        assert!(group_u(&c, &(0..1), &everything) == 0.0);
        // Every input is labelled with its station: two stations on the default plan.
        assert_eq!(list.iter().filter(|g| g.category == Category::Station).count(), 2);
    }
}
