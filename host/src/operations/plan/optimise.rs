//! The `plan optimise` operation: the cheapest sequential plan of the search grid that meets
//! a target, confirmed by a Monte Carlo of its own (docs/PLANNING.md). The grid is screened
//! whole, then a descent from its Pareto front refines it; the candidates passing the
//! screening are confirmed in order of time; the chosen plan (or, when none meets the
//! target, the best screened) gets its variance shares, its sensitivity and, when chosen, every
//! acceptance figure against the machine file's plan. Files in the request's directory:
//! `candidates.csv`, `front.csv`, `front.svg`, `sensitivity.csv`, and for a chosen plan
//! `plan.toml` and `figures.csv`.

use std::path::PathBuf;

use super::PlanOperationError;
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::output::candidates::records;
use crate::output::error::OutputError;
use crate::output::files::write_csv;
use crate::planning::sensitivity::Sensitivity;
use crate::planning::space::{Candidate, Dimension, grid};
use crate::planning::target::{Statistic, Target};
use crate::planning::{Evaluation, FigureComparison, ScreenOptions, Screened, descend, evaluate, pareto_front, screen};
use crate::planning::{predicted_figures, value};

/// Most candidates confirmed before the search gives up on the screening's order.
pub const MAX_CONFIRMATIONS: usize = 8;

/// A plan search: the target, the screening's and the confirmation's trials and seed, and the
/// output directory.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimiseRequest {
    /// The target, an acceptance figure's statistic or a parameter group's u, with its limit.
    pub target: Target,
    /// Monte Carlo trials (or, with `linear_screening`, surrogate samples) screening each
    /// candidate.
    pub screen_trials: u64,
    /// Screen an acceptance figure by the linear surrogate instead of a short Monte Carlo.
    pub linear_screening: bool,
    /// Monte Carlo trials confirming a candidate (seed + 1).
    pub confirm_trials: u64,
    /// Master seed of the screening.
    pub seed: u64,
    /// Samples of the linear surrogate for the sensitivity (seed + 3).
    pub sensitivity_samples: usize,
    /// The output directory.
    pub out: PathBuf,
    /// Replace an earlier search's files in `out`.
    pub force: bool,
}

/// The files a plan search writes into its output directory ([`run`]).
pub const SEARCH_FILES: [&str; 6] =
    ["candidates.csv", "front.csv", "front.svg", "plan.toml", "figures.csv", "sensitivity.csv"];

impl OptimiseRequest {
    /// Refuses an output directory holding an earlier search's files (or their partial
    /// files) unless `force`; with it, removes them, so that a search that then finds no
    /// plan leaves no earlier `plan.toml` beside its own files. Checked before any work.
    ///
    /// # Errors
    /// [`OutputError::DirectoryInUse`] naming the files held; [`OutputError`] for a file that
    /// cannot be removed.
    pub fn clear_earlier_search(&self) -> Result<(), PlanOperationError> {
        let files =
            SEARCH_FILES.iter().flat_map(|n| [self.out.join(n), crate::output::rundir::partial(&self.out.join(n))]);
        let held: Vec<PathBuf> = files.filter(|p| p.exists()).collect();
        if held.is_empty() {
            return Ok(());
        }
        if !self.force {
            let names: Vec<String> =
                held.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
            return Err(OutputError::DirectoryInUse {
                path: self.out.clone(),
                holds: format!("an earlier plan search ({})", names.join(", ")),
            }
            .into());
        }
        for path in held {
            std::fs::remove_file(&path).map_err(OutputError::io("removing", &path))?;
        }
        Ok(())
    }

    /// Refuses trial and sample counts out of their ranges.
    ///
    /// # Errors
    /// [`PlanOperationError::Usage`] naming the options.
    pub fn check(&self) -> Result<(), PlanOperationError> {
        if !(100..=1_000_000).contains(&self.screen_trials)
            || !(1_000..=1_000_000).contains(&self.confirm_trials)
            || !(100..=1_000_000).contains(&self.sensitivity_samples)
        {
            return Err(PlanOperationError::Usage(
                "--screen-trials and --sensitivity-samples must be 100–1000000, --confirm-trials 1000–1000000".into(),
            ));
        }
        Ok(())
    }

    /// How the candidates are screened.
    #[must_use]
    pub fn screen_options(&self) -> ScreenOptions {
        ScreenOptions { trials: self.screen_trials, seed: self.seed, linear: self.linear_screening }
    }
}

/// The machine file's own plan: the target statistic (the confirmation's trials and seed, the
/// figure's unit), its measurement time (hours) and its plan values.
#[derive(Clone, Debug, PartialEq)]
pub struct FilePlan {
    /// The target statistic.
    pub value: f64,
    /// The measurement time, hours.
    pub hours: f64,
    /// The plan values.
    pub candidate: Candidate,
}

/// Every screened plan: the grid's, then the descent's.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// Every screened plan, the grid's first.
    pub screened: Vec<Screened>,
    /// Plans of the grid.
    pub grid: usize,
    /// Plans the descent added.
    pub refined: usize,
    /// The grid's Pareto-front plans the descent started from.
    pub starts: usize,
}

impl Search {
    /// The Pareto front (time against the target figure) of every screened plan.
    #[must_use]
    pub fn front(&self) -> Vec<&Screened> {
        pareto_front(&self.screened)
    }
}

/// One candidate's confirmation.
#[derive(Clone, Debug, PartialEq)]
pub struct Confirmation {
    /// Its measurement time, hours.
    pub hours: f64,
    /// Its plan values.
    pub candidate: Candidate,
    /// The confirmation's statistic, its numerical u and the failed trials.
    pub evaluation: Evaluation,
}

/// What the search ends with.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// The cheapest plan whose confirmation meets the target.
    Chosen {
        /// Its machine file, written as `plan.toml`.
        path: PathBuf,
        /// Its measurement time, hours.
        hours: f64,
        /// Its confirmation.
        evaluation: Evaluation,
        /// The instrument's and the machine's shares of the target's variance.
        shares: Option<(f64, f64)>,
        /// The target's sensitivity to each group of error inputs.
        sensitivity: Sensitivity,
        /// Every acceptance figure at the machine file's plan and at the chosen one
        /// (`figures.csv`), over the confirmation's trials.
        figures: Vec<FigureComparison>,
    },
    /// No confirmed plan meets the target: the best screened one, when any could be simulated.
    Unmet(Option<Best>),
}

/// The best screened plan when none meets the target.
#[derive(Clone, Debug)]
pub struct Best {
    /// Its screening.
    pub screened: Screened,
    /// The instrument's and the machine's shares of the target's variance.
    pub shares: Option<(f64, f64)>,
    /// The target's sensitivity to each group of error inputs.
    pub sensitivity: Sensitivity,
}

/// What a plan search found.
#[derive(Clone, Debug)]
pub struct Optimised {
    /// The machine file's own plan.
    pub file_plan: FilePlan,
    /// Every screened plan.
    pub search: Search,
    /// The confirmations, in the order they were made.
    pub confirmations: Vec<Confirmation>,
    /// The chosen plan, or the best screened.
    pub outcome: Outcome,
}

/// Searches the plans of `config` for the request's target, writing its files.
///
/// # Errors
/// [`PlanOperationError::Usage`] for a refused request, [`PlanOperationError::Planning`] for
/// a target the tests cannot serve or a plan that cannot be evaluated,
/// [`PlanOperationError::Output`] for a file that cannot be written.
pub fn run(
    config: &MachineConfig,
    request: &OptimiseRequest,
    progress: &dyn Progress,
) -> Result<Optimised, PlanOperationError> {
    request.check()?;
    let target = &request.target;
    crate::planning::tests_for(&config.tests, target)?;
    request.clear_earlier_search()?;
    let now = evaluate(config, target, request.confirm_trials, request.seed + 1)?.value;
    let hours = crate::procedure::time::sequential(config).hours(&config.plan.time.unwrap_or_default());
    let file_plan = FilePlan { value: now, hours, candidate: Candidate::of(config) };
    let search = search(config, request, progress);
    write_search(request, &search)?;
    let (confirmations, chosen) = confirm(config, &search, request, progress)?;
    let outcome = match chosen {
        Some((plan, hours, evaluation)) => chosen_outcome(config, &plan, hours, evaluation, request)?,
        None => Outcome::Unmet(best(config, &search, request)?),
    };
    Ok(Optimised { file_plan, search, confirmations, outcome })
}

/// The grid screened whole, then the descent from its front.
fn search(config: &MachineConfig, request: &OptimiseRequest, progress: &dyn Progress) -> Search {
    let (target, options) = (&request.target, request.screen_options());
    let candidates = grid(config);
    progress.start("candidate plans", candidates.len() as u64);
    let total = candidates.len() as u64;
    let mut screened = screen(config, target, &candidates, &options, |d| progress.advance(d as u64, total));
    progress.finish();
    let starts: Vec<Screened> = pareto_front(&screened).into_iter().cloned().collect();
    let per_pass: usize = Dimension::ALL.iter().map(|d| d.variants(&Candidate::of(config)).len()).sum();
    let total = (starts.len() * crate::planning::DESCENT_PASSES * per_pass) as u64;
    progress.start("candidate plans", total);
    let refined = descend(config, target, &starts, &screened, &options, |d| progress.advance(d as u64, total));
    progress.finish();
    let (grid, refined_count, starts) = (candidates.len(), refined.len(), starts.len());
    screened.extend(refined);
    Search { screened, grid, refined: refined_count, starts }
}

/// candidates.csv, front.csv and front.svg.
fn write_search(request: &OptimiseRequest, search: &Search) -> Result<(), PlanOperationError> {
    let (out, target) = (&request.out, &request.target);
    std::fs::create_dir_all(out).map_err(OutputError::io("creating", out))?;
    let all: Vec<&Screened> = search.screened.iter().collect();
    write_csv(&out.join("candidates.csv"), &records(&all, target))?;
    let front = search.front();
    write_csv(&out.join("front.csv"), &records(&front, target))?;
    let svg = out.join("front.svg");
    crate::output::planning::front_plot(&crate::output::rundir::partial(&svg), &search.screened, &front, target)
        .map_err(|source| OutputError::Plot { path: svg.clone(), source })?;
    Ok(crate::output::rundir::commit(&svg)?)
}

/// The chosen plan: its machine file, its time and its confirmation.
type Chosen = (MachineConfig, f64, Evaluation);

/// The first plan, by time then screened value, of those that pass the screening whose
/// confirmation meets the target (at most [`MAX_CONFIRMATIONS`] tried); every confirmation.
fn confirm(
    config: &MachineConfig,
    search: &Search,
    request: &OptimiseRequest,
    progress: &dyn Progress,
) -> Result<(Vec<Confirmation>, Option<Chosen>), PlanOperationError> {
    let target = &request.target;
    let mut passing: Vec<&Screened> = search.screened.iter().filter(|s| value(s) <= target.limit).collect();
    passing.sort_by(|x, y| x.hours.total_cmp(&y.hours).then(value(x).total_cmp(&value(y))));
    let mut confirmations = Vec::new();
    let tried = passing.len().min(MAX_CONFIRMATIONS) as u64;
    progress.start("confirmed plans", tried);
    for (k, s) in passing.into_iter().take(MAX_CONFIRMATIONS).enumerate() {
        let plan = s.candidate.apply(config);
        let evaluation = evaluate(&plan, target, request.confirm_trials, request.seed + 1)?;
        progress.advance(k as u64 + 1, tried);
        confirmations.push(Confirmation { hours: s.hours, candidate: s.candidate, evaluation });
        if evaluation.meets(target.limit) {
            progress.finish();
            return Ok((confirmations, Some((plan, s.hours, evaluation))));
        }
    }
    progress.finish();
    Ok((confirmations, None))
}

/// plan.toml, the chosen plan's shares, sensitivity (sensitivity.csv) and figures
/// (figures.csv).
fn chosen_outcome(
    config: &MachineConfig,
    plan: &MachineConfig,
    hours: f64,
    evaluation: Evaluation,
    request: &OptimiseRequest,
) -> Result<Outcome, PlanOperationError> {
    let path = request.out.join("plan.toml");
    crate::output::merge::write_machine_file_to(&path, plan)?;
    let shares = shares(plan, &request.target, request.confirm_trials.min(5_000), request.seed + 2);
    let sensitivity = sensitivity(plan, request)?;
    let figures = predicted_figures(config, plan, request.confirm_trials, request.seed + 4)?;
    write_csv(&request.out.join("figures.csv"), &crate::output::planning::figures_records(&figures))?;
    Ok(Outcome::Chosen { path, hours, evaluation, shares, sensitivity, figures })
}

/// The best screened plan, its shares and its sensitivity (sensitivity.csv); `None` when no
/// candidate could be simulated.
fn best(
    config: &MachineConfig,
    search: &Search,
    request: &OptimiseRequest,
) -> Result<Option<Best>, PlanOperationError> {
    let best = search.screened.iter().filter(|s| s.value.is_ok()).min_by(|x, y| value(x).total_cmp(&value(y)));
    let Some(b) = best else { return Ok(None) };
    let plan = b.candidate.apply(config);
    let shares = shares(&plan, &request.target, 5_000, request.seed + 2);
    let sensitivity = sensitivity(&plan, request)?;
    Ok(Some(Best { screened: b.clone(), shares, sensitivity }))
}

/// The sensitivity of the target at `plan`, written to sensitivity.csv.
fn sensitivity(plan: &MachineConfig, request: &OptimiseRequest) -> Result<Sensitivity, PlanOperationError> {
    let target = &request.target;
    let s = crate::planning::sensitivity::analyse(plan, target, request.sensitivity_samples, request.seed + 3)?;
    write_csv(&request.out.join("sensitivity.csv"), &crate::output::sensitivity::records(&s, target))?;
    Ok(s)
}

/// The instrument's and the machine's share of the target figure's variance at `config`'s
/// plan: each source alone, `trials` trials (for a group's u, the share of its square).
fn shares(config: &MachineConfig, target: &Target, trials: u64, seed: u64) -> Option<(f64, f64)> {
    use crate::procedure::budget::Sources;
    let u = |sources: Sources| -> Option<f64> {
        let mut spread = target.clone();
        spread.statistic = Statistic::U;
        crate::planning::evaluate_with(config, &spread, trials, seed, sources).ok().map(|e| e.value)
    };
    let (i, m) = (u(Sources::InstrumentOnly)?, u(Sources::MachineOnly)?);
    let total = i * i + m * m;
    (total > 0.0).then(|| (i * i / total, m * m / total))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code: failures should stop loudly
    use super::*;

    fn request(out: PathBuf, force: bool) -> OptimiseRequest {
        OptimiseRequest {
            target: "circle_XY.G_bidirectional.p95<=121um".parse().unwrap(),
            screen_trials: 100,
            linear_screening: false,
            confirm_trials: 1_000,
            seed: 1,
            sensitivity_samples: 100,
            out,
            force,
        }
    }

    /// An earlier search's plan.toml is refused without --force and removed with it, so a
    /// search that then finds no plan cannot leave it beside its own files.
    #[test]
    fn an_earlier_search_is_refused_or_removed() {
        let dir = std::env::temp_dir().join(format!("hexcal-optimise-clear-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("plan.toml"), "name = \"earlier\"\n").unwrap();
        std::fs::write(dir.join("notes.txt"), "the lab's own").unwrap();
        let refused = request(dir.clone(), false).clear_earlier_search().unwrap_err().to_string();
        assert!(refused.contains("plan.toml") && refused.contains("--force"), "{refused}");
        assert!(dir.join("plan.toml").exists());
        request(dir.clone(), true).clear_earlier_search().unwrap();
        assert!(!dir.join("plan.toml").exists());
        assert!(dir.join("notes.txt").exists(), "only the search's own files are removed");
        request(dir.clone(), false).clear_earlier_search().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
