//! The adaptive Monte Carlo procedure (GUM S1 §7.9): blocks of M trials until twice the
//! numerical standard uncertainty of every reported quantity is within its numerical
//! tolerance δ for `n_dig` significant digits, or the block cap is reached.
//!
//! What it covers is what hexcal reports: for each of the 47 parameters the mean, u and the
//! two ends of the probabilistically symmetric interval, and for each acceptance figure its
//! p95, whose δ comes from the figure's own spread (it is stated to the decimal place of
//! that spread). With `validation`, the parameters' interval ends must reach δ/5, the
//! Monte Carlo tolerance the GUM S1 §8.2 validation needs.

use serde::{Deserialize, Serialize};

use crate::propagation::montecarlo::{Analysis, Job, TrialResult, analyse, run_range};
use crate::propagation::stats::{Summary, mean_std, numerical_tolerance};
use crate::propagation::validation::TOLERANCE_RATIO;

/// Outcome of the adaptive procedure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adaptive {
    /// Blocks run (h).
    pub blocks: usize,
    /// Trials per block (M).
    pub block_size: usize,
    /// Whether every tolerance was met before the block cap.
    pub converged: bool,
    /// The largest ratio 2·s / δ over every covered quantity at the end.
    pub worst_ratio: f64,
    /// The quantity with that ratio, e.g. `base0.x symmetric_low` or `circle_XY.G_cw p95`.
    #[serde(default)]
    pub worst: String,
    /// The stopping rule, in words.
    #[serde(default)]
    pub criterion: String,
}

/// What the procedure must stabilise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Criterion {
    /// Significant digits behind δ.
    pub digits: u32,
    /// Whether the parameters' interval ends must reach δ/5 (for the §8 validation).
    pub validation: bool,
}

impl Criterion {
    /// The rule in words, as the outputs state it.
    #[must_use]
    pub fn text(&self) -> String {
        let ends = if self.validation {
            format!("the interval ends within δ/{TOLERANCE_RATIO} for the GUM S1 §8 validation")
        } else {
            "the interval ends within δ".into()
        };
        format!(
            "GUM S1 §7.9.4: 2·s ≤ δ, s the numerical standard uncertainty over the blocks, δ from {} significant digits of u, \
             for every parameter's mean, u and symmetric 95 % interval ends ({ends}) and every acceptance figure's p95 (δ from {} digits of its spread)",
            self.digits, self.digits
        )
    }
}

/// The block size of GUM S1 §7.9.2 for coverage probability `p`: M = max(J, 10⁴) with J the
/// smallest integer ≥ 100/(1 − p).
#[must_use]
pub fn adaptive_block_size(p: f64) -> usize {
    let j = (100.0 / (1.0 - p) - 1e-9).ceil() as usize;
    j.max(10_000)
}

/// The numerical standard uncertainty of one quantity over the blocks: the standard
/// deviation of the block estimates over √h.
fn block_u(summaries: &[&Summary], quantity: fn(&Summary) -> f64) -> f64 {
    let v: Vec<f64> = summaries.iter().map(|s| quantity(s)).collect();
    mean_std(&v).1 / (v.len() as f64).sqrt()
}

/// Tracks the worst 2·s/δ and where it sits.
struct Worst {
    ratio: f64,
    name: String,
}

impl Worst {
    fn see(&mut self, s: f64, delta: f64, name: impl FnOnce() -> String) {
        let ratio = if delta > 0.0 { 2.0 * s / delta } else { 0.0 };
        if ratio > self.ratio {
            self.ratio = ratio;
            self.name = name();
        }
    }
}

/// The largest 2·s/δ over every quantity `criterion` covers (GUM S1 §7.9.4), with its name;
/// `names` are the acceptance figures' names in the order of the blocks' figures.
#[must_use]
pub fn adaptive_ratio(blocks: &[Analysis], criterion: Criterion, names: &[String]) -> (f64, String) {
    let mut worst = Worst { ratio: 0.0, name: String::new() };
    let parameters = blocks.first().map_or(0, |b| b.parameters.len());
    for k in 0..parameters {
        let col: Vec<&Summary> = blocks.iter().filter_map(|b| b.parameters.get(k)).collect();
        let u = col.iter().map(|s| s.std).sum::<f64>() / col.len() as f64;
        let delta = numerical_tolerance(u, criterion.digits);
        let ends = if criterion.validation { delta / TOLERANCE_RATIO } else { delta };
        let name = |q: &str| format!("{} {q}", crate::machine::params::name(k));
        worst.see(block_u(&col, |s| s.mean), delta, || name("mean"));
        worst.see(block_u(&col, |s| s.std), delta, || name("u"));
        worst.see(block_u(&col, |s| s.symmetric_low), ends, || name("symmetric_low"));
        worst.see(block_u(&col, |s| s.symmetric_high), ends, || name("symmetric_high"));
    }
    let figures = blocks.first().map_or(0, |b| b.figures.len());
    for k in 0..figures {
        let col: Vec<&Summary> = blocks.iter().filter_map(|b| b.figures.get(k)).filter(|s| s.trials > 1).collect();
        if col.len() < 2 {
            continue;
        }
        let spread = col.iter().map(|s| s.std).sum::<f64>() / col.len() as f64;
        let delta = numerical_tolerance(spread, criterion.digits);
        let name = names.get(k).cloned().unwrap_or_else(|| format!("figure {k}"));
        worst.see(block_u(&col, |s| s.p95), delta, || format!("{name} p95"));
    }
    (worst.ratio, worst.name)
}

/// Runs blocks of M trials until [`adaptive_ratio`] is at most 1, or `max_blocks` is reached.
/// With `keep`, all h·M trials are returned, in index order (else none: a run with an output
/// directory reads them back from its files); `on_block` sees each block as it completes (to
/// stream it to disk). `names` are the acceptance figures' names.
///
/// # Errors
/// The first error `on_block` returns.
pub fn run_adaptive<E>(
    job: &Job<'_>,
    criterion: Criterion,
    max_blocks: usize,
    keep: bool,
    mut progress: impl FnMut(u64),
    mut on_block: impl FnMut(&[TrialResult]) -> Result<(), E>,
) -> Result<(Vec<TrialResult>, Adaptive), E> {
    let m = adaptive_block_size(crate::propagation::stats::COVERAGE) as u64;
    let names = job.acceptance.map(crate::acceptance::Acceptance::names).unwrap_or_default();
    let mut all = Vec::new();
    let mut blocks = Vec::new();
    let (mut worst, mut worst_name) = (f64::INFINITY, String::new());
    let mut converged = false;
    let mut start = 0;
    while blocks.len() < max_blocks {
        let block = run_range(job, start..start + m, |d| progress(start + d));
        on_block(&block)?;
        blocks.push(analyse(&block, start));
        start += m;
        if keep {
            all.extend(block);
        }
        if blocks.len() >= 2 {
            (worst, worst_name) = adaptive_ratio(&blocks, criterion, &names);
            if worst <= 1.0 {
                converged = true;
                break;
            }
        }
    }
    let info = Adaptive {
        blocks: blocks.len(),
        block_size: m as usize,
        converged,
        worst_ratio: worst,
        worst: worst_name,
        criterion: criterion.text(),
    };
    Ok((all, info))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::{ErrorModel, Sources};
    use crate::procedure::dataset::PerfectDataset;
    use crate::propagation::stats::summarise;

    fn analysis_of(params: Vec<Summary>, figures: Vec<Summary>) -> Analysis {
        Analysis {
            trials: 1000,
            failures: Vec::new(),
            parameters: params,
            parameter_ends: Vec::new(),
            figures,
            figures_not_run: Vec::new(),
            residuals: Vec::new(),
            first_figures: Vec::new(),
        }
    }

    #[test]
    fn adaptive_runs_whole_blocks_and_reports_its_ratio() {
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let model = ErrorModel::new(&config.budget, Sources::All);
        let job = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 3 };
        let criterion = Criterion { digits: 1, validation: false };
        let (results, info) = run_adaptive(&job, criterion, 2, true, |_| {}, |_| Ok::<(), ()>(())).unwrap();
        assert_eq!(info.block_size, 10_000);
        assert_eq!(results.len(), info.blocks * 10_000);
        assert!(info.worst_ratio.is_finite() && info.worst_ratio > 0.0);
        assert!(!info.worst.is_empty() && info.criterion.contains("1 significant digits"));
        assert_eq!(info.converged, info.worst_ratio <= 1.0);
    }

    #[test]
    fn adaptive_ratio_of_identical_blocks_is_zero() {
        let s = summarise(&mut (0..1000).map(f64::from).collect::<Vec<_>>());
        let block = analysis_of(vec![s; 47], vec![s; 3]);
        let criterion = Criterion { digits: 2, validation: true };
        assert_eq!(adaptive_ratio(&[block.clone(), block], criterion, &[]).0, 0.0);
    }

    #[test]
    fn an_unstable_figure_p95_holds_the_procedure() {
        // Parameters identical in both blocks; one figure's p95 moves by 10 with a spread of
        // about 289 (two digits: δ = 5): the figure's p95 is the worst quantity.
        let a = summarise(&mut (0..1000).map(f64::from).collect::<Vec<_>>());
        let b = summarise(&mut (10..1010).map(f64::from).collect::<Vec<_>>());
        let names = vec!["circle_XY.G_cw".to_string()];
        let criterion = Criterion { digits: 2, validation: false };
        let blocks = [analysis_of(vec![a; 47], vec![a]), analysis_of(vec![a; 47], vec![b])];
        let (ratio, name) = adaptive_ratio(&blocks, criterion, &names);
        assert_eq!(name, "circle_XY.G_cw p95");
        // s = std(p95 estimates)/√2 = (10/√2)/√2 = 5, so 2·s/δ = 2.
        assert!((ratio - 2.0).abs() < 1e-9, "{ratio}");
    }

    #[test]
    fn the_validation_tightens_the_interval_ends_fivefold() {
        let a = summarise(&mut (0..1000).map(f64::from).collect::<Vec<_>>());
        let b = summarise(&mut (1..1001).map(f64::from).collect::<Vec<_>>());
        let blocks = [analysis_of(vec![a; 47], Vec::new()), analysis_of(vec![b; 47], Vec::new())];
        let plain = adaptive_ratio(&blocks, Criterion { digits: 2, validation: false }, &[]);
        let strict = adaptive_ratio(&blocks, Criterion { digits: 2, validation: true }, &[]);
        assert!(strict.1.ends_with("symmetric_low") || strict.1.ends_with("symmetric_high"), "{}", strict.1);
        assert!((strict.0 / plain.0 - 5.0).abs() < 1e-9, "{strict:?} {plain:?}");
    }

    #[test]
    fn adaptive_block_size_is_ten_thousand_at_95_percent() {
        assert_eq!(adaptive_block_size(0.95), 10_000);
        assert_eq!(adaptive_block_size(0.999), 100_000);
    }
}
