//! `hexcal plan optimise --target FIGURE.STAT<=VALUE --out DIR`: the arguments made into the
//! request of [`crate::operations::plan::optimise`] (the cheapest sequential plan of the
//! search grid that meets the target, confirmed by a Monte Carlo of its own;
//! docs/PLANNING.md), and what it found printed.

use std::path::PathBuf;

use super::error::PlanCommandError;
use crate::cli::{CliError, Terminal, load};
use crate::operations::plan::optimise::{self, Best, FilePlan, OptimiseRequest, Optimised, Outcome, Search};
use crate::output::candidates::describe;
use crate::output::planning::figure_scale;
use crate::planning::target::Target;
use crate::planning::{FigureComparison, value};

/// Arguments of `hexcal plan optimise`.
#[derive(Clone, Debug, clap::Args)]
pub struct OptimiseArgs {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// The target, FIGURE.STATISTIC<=VALUE UNIT: an acceptance figure's p95, mean or u,
    /// e.g. `circle_XY.G_bidirectional.p95<=150um`.
    #[arg(long)]
    pub target: String,
    /// Monte Carlo trials (or, with `--screening linear`, surrogate samples) screening each
    /// candidate.
    #[arg(long, default_value_t = 500)]
    pub screen_trials: u64,
    /// How an acceptance figure is screened: by a short Monte Carlo, or by the linear
    /// surrogate (the linearised propagation's parameter changes run through the test). A
    /// parameter group's u is always screened by the law of propagation.
    #[arg(long, value_enum, default_value_t = Screening::MonteCarlo)]
    pub screening: Screening,
    /// Monte Carlo trials confirming a candidate (with a fresh seed).
    #[arg(long, default_value_t = 5_000)]
    pub confirm_trials: u64,
    /// Master seed of the screening (the confirmation uses seed + 1).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Samples of the linear surrogate for the chosen plan's sensitivity to each group of
    /// error inputs (an acceptance figure's target).
    #[arg(long, default_value_t = crate::planning::sensitivity::DEFAULT_SAMPLES)]
    pub sensitivity_samples: usize,
    /// Output directory: plan.toml (the chosen plan's machine file), candidates.csv,
    /// front.csv, front.svg, sensitivity.csv and figures.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an earlier search's files in --out (they are removed before the search, so
    /// a search that finds no plan leaves no earlier plan.toml).
    #[arg(long)]
    pub force: bool,
}

/// How `plan optimise` screens an acceptance figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Screening {
    /// A Monte Carlo of the calibration and the named test.
    MonteCarlo,
    /// The linear surrogate (`planning::sensitivity`).
    Linear,
}

impl OptimiseArgs {
    /// The request these arguments ask for, with the target `target` they name.
    #[must_use]
    pub fn request(&self, target: Target) -> OptimiseRequest {
        OptimiseRequest {
            target,
            screen_trials: self.screen_trials,
            linear_screening: self.screening == Screening::Linear,
            confirm_trials: self.confirm_trials,
            seed: self.seed,
            sensitivity_samples: self.sensitivity_samples,
            out: self.out.clone(),
            force: self.force,
        }
    }
}

/// Runs the command: builds the request, runs the search and prints what it found.
///
/// # Errors
/// [`CliError`] from the machine file, the target, the plans or the files, and when no plan
/// meets the target.
pub fn run(a: &OptimiseArgs) -> Result<(), CliError> {
    let target: Target = a.target.parse().map_err(PlanCommandError::from)?;
    let request = a.request(target);
    request.check()?;
    crate::cli::paths::optimise(a.machine.as_deref(), &a.out)?;
    let config = load(a.machine.as_ref())?;
    let found = optimise::run(&config, &request, &Terminal::new())?;
    print_found(&found, &request);
    if let Outcome::Unmet(best) = &found.outcome {
        print_unmet(best.as_ref(), &request.target);
        return Err(PlanCommandError::NoPlanMeets(request.target.text.clone()).into());
    }
    Ok(())
}

/// The machine file's plan, the search, its front, the confirmations and the chosen plan.
fn print_found(found: &Optimised, request: &OptimiseRequest) {
    let target = &request.target;
    let (k, u) = target.display_unit();
    print_file_plan(&found.file_plan, target);
    print_search(&found.search, request);
    for c in &found.confirmations {
        let e = &c.evaluation;
        outln!(
            "confirming {:.2} h ({}): {:.1} ± {:.1} {u} (numerical u) over {} trials ({} failed)",
            c.hours,
            describe(&c.candidate),
            e.value * k,
            e.numerical_u * k,
            request.confirm_trials,
            e.failed
        );
    }
    if let Outcome::Chosen { path, hours, evaluation, shares, sensitivity, figures } = &found.outcome {
        outln!(
            "The cheapest plan that meets {}: {:.2} h, {:.1} {u} (confirmed with a margin of twice its numerical uncertainty); machine file {}",
            target.text,
            hours,
            evaluation.value * k,
            path.display()
        );
        if let Some((i, m)) = shares {
            outln!(
                "Its variance: {:.0} % from the instrument (tracker, test instruments), {:.0} % from the machine",
                100.0 * i,
                100.0 * m
            );
        }
        out!("{}", crate::output::sensitivity::render(sensitivity, target));
        print_figures(figures, request.confirm_trials);
    }
}

/// The machine file's own plan: its figure and time.
fn print_file_plan(plan: &FilePlan, target: &Target) {
    let (k, u) = target.display_unit();
    outln!(
        "The machine file's plan: {} = {:.1} {u}, {:.2} h ({})",
        target.figure_text(),
        plan.value * k,
        plan.hours,
        describe(&plan.candidate)
    );
}

/// How many plans were screened and how, and the Pareto front.
fn print_search(search: &Search, request: &OptimiseRequest) {
    let target = &request.target;
    outln!(
        "Screened the grid's {} plans, then {} more by a descent over the frame and spindle points and the stations' placement from its {} Pareto-front plans.",
        search.grid,
        search.refined,
        search.starts
    );
    let (k, u) = target.display_unit();
    let skipped = search.screened.iter().filter(|s| s.value.is_err()).count();
    let how = if target.group.is_some() {
        "by the linearised propagation".to_string()
    } else if request.linear_screening {
        format!("by {} samples of the linear surrogate each", request.screen_trials)
    } else {
        format!("by {} Monte Carlo trials each", request.screen_trials)
    };
    outln!(
        "Screened {} candidate plans {how} ({skipped} could not be placed or simulated, candidates.csv says why). Pareto front (time against the target figure):",
        search.screened.len()
    );
    for s in search.front() {
        outln!("  {:.2} h  {:>8.1} {u}  {}", s.hours, value(s) * k, describe(&s.candidate));
    }
}

/// No plan met the target: the best screened, its shares and its sensitivity.
fn print_unmet(best: Option<&Best>, target: &Target) {
    let (k, u) = target.display_unit();
    let Some(b) = best else {
        outln!("No candidate plan could be simulated (candidates.csv says why)");
        return;
    };
    let limit = b.shares.map_or(String::new(), |(i, m)| {
        format!("; its variance is {:.0} % the instrument's and {:.0} % the machine's", 100.0 * i, 100.0 * m)
    });
    outln!(
        "No plan in the search space meets {} (confirmed): the best screened is {:.1} {u} at {:.2} h ({}){limit}",
        target.text,
        value(&b.screened) * k,
        b.screened.hours,
        describe(&b.screened.candidate)
    );
    out!("{}", crate::output::sensitivity::render(&b.sensitivity, target));
}

/// Every acceptance figure's p95 at the machine file's plan against the chosen plan's: how
/// many are better, the worse ones, the largest gain.
fn print_figures(rows: &[FigureComparison], trials: u64) {
    // A change of p95 within 2 % is of the order of its numerical uncertainty at these trials.
    let ratio = |r: &FigureComparison| r.chosen_plan.p95 / r.file_plan.p95;
    let worse: Vec<&FigureComparison> = rows.iter().filter(|r| ratio(r) > 1.02).collect();
    let better = rows.iter().filter(|r| ratio(r) < 0.98).count();
    outln!(
        "Every acceptance figure at the chosen plan against the machine file's ({trials} trials each, figures.csv): {better} of {} better by more than 2 % at p95, {} worse:",
        rows.len(),
        worse.len()
    );
    let show = |what: &str, r: &FigureComparison| {
        let (k, u) = figure_scale(&r.figure);
        outln!("  {what:<16} {:<34} {:>9.1} → {:>9.1} {u}", r.figure, r.file_plan.p95 * k, r.chosen_plan.p95 * k);
    };
    for r in &worse {
        show("worse", r);
    }
    if let Some(best) = rows.iter().min_by(|x, y| ratio(x).total_cmp(&ratio(y))) {
        show("the largest gain", best);
    }
}
