//! `hexcal bench`: Monte Carlo throughput of calibration trials, full trials (calibration and
//! the XY ball bar) and workspace-map trials, on one thread and on every core in the same run
//! (so the speed-up is a ratio of one run's medians), under both error models (so the
//! physical model's cost is a ratio of one run's medians too).

use std::time::Instant;

use crate::acceptance::{Acceptance, AcceptanceError};
use crate::config::{MachineConfig, Preset};
use crate::procedure::budget::Sources;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::propagation::montecarlo::{Job, run_range};
use crate::propagation::setup::TrialSetup;

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// The perfect dataset cannot be built.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The XY ball-bar test cannot be planned.
    #[error(transparent)]
    Acceptance(#[from] AcceptanceError),
    /// A thread pool cannot start.
    #[error("starting a thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
}

/// The trials the benchmark measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrialKind {
    /// A calibration trial: the measurement's errors drawn, the sequential calibration.
    Calibration,
    /// A calibration trial and the XY ball-bar test (2 × 360 points) with its model.
    Full,
    /// A workspace-map trial: a calibration, then the machine file's map grid under the
    /// recovered model and under the nominal one.
    Map,
}

impl TrialKind {
    /// Every kind, in the order the benchmark reports them.
    pub const ALL: [Self; 3] = [Self::Calibration, Self::Full, Self::Map];

    /// `calibration`, `full` or `map`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Calibration => "calibration",
            Self::Full => "full",
            Self::Map => "map",
        }
    }

    /// The kind [`TrialKind::name`] names.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    fn label(self) -> &'static str {
        match self {
            Self::Calibration => "calibration trials",
            Self::Full => "full trials (calibration + XY ball bar, 2 × 360 points)",
            Self::Map => "map trials (calibration + the map grid, recovered and nominal model)",
        }
    }
}

/// Most map trials a measurement runs: the map holds every trial's pose errors until it is
/// summarised (48 bytes per pose and trial), so its trials are capped to bound the memory.
pub const MAX_BENCH_MAP_TRIALS: u64 = 2_000;

/// The trials of one error model, planned once: the calibration, the XY ball bar and, when
/// the machine file asks for one, the workspace map.
struct Bench<'a> {
    setup: TrialSetup<'a>,
    map: Option<Acceptance>,
}

impl<'a> Bench<'a> {
    fn new(config: &MachineConfig, data: &'a PerfectDataset, preset: Preset) -> Result<Self, BenchError> {
        let mut budget = config.budget.clone();
        budget.error_model = preset;
        let mut xy = config.tests.clone();
        xy.ball_bar.truncate(1);
        let mut setup = TrialSetup::new(data, &budget, Sources::All, Some(&xy))?;
        setup.acceptance = setup.acceptance.map(Acceptance::circles_only);
        let mut tests = config.tests.clone();
        let map = match tests.map.as_mut() {
            Some(grid) => {
                grid.trials = MAX_BENCH_MAP_TRIALS as usize;
                Some(Acceptance::new(&tests, &data.procedure.truth)?)
            }
            None => None,
        };
        Ok(Self { setup, map })
    }

    /// Runs `trials` trials of `kind` with `seed` on the current thread pool; false when the
    /// kind cannot run (no map in the machine file).
    fn run(&self, kind: TrialKind, trials: u64, seed: u64) -> bool {
        let full = self.setup.job(seed);
        match kind {
            TrialKind::Calibration => {
                std::hint::black_box(run_range(&Job { acceptance: None, ..full }, 0..trials, |_| {}));
            }
            TrialKind::Full => {
                std::hint::black_box(run_range(&full, 0..trials, |_| {}));
            }
            TrialKind::Map => {
                let Some(map) = &self.map else { return false };
                let job = Job { acceptance: Some(map), ..full };
                std::hint::black_box(crate::propagation::map::workspace_map(&job, map, trials));
            }
        }
        true
    }
}

/// The trials a measurement of `kind` runs when `trials` are asked for.
#[must_use]
pub fn trials_of(kind: TrialKind, trials: u64) -> u64 {
    match kind {
        TrialKind::Map => trials.clamp(crate::config::MIN_MAP_TRIALS as u64, MAX_BENCH_MAP_TRIALS),
        _ => trials,
    }
}

/// Trials per second of `trials` trials of `kind` with `seed` on `pool`; `None` when the kind
/// cannot run.
fn timed(bench: &Bench<'_>, pool: &rayon::ThreadPool, kind: TrialKind, trials: u64, seed: u64) -> Option<f64> {
    let start = Instant::now();
    pool.install(|| bench.run(kind, trials, seed)).then(|| trials as f64 / start.elapsed().as_secs_f64())
}

/// The median of `values` (the upper one of an even count); NaN when empty.
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Trials per second of `trials` trials of `kind` on one thread and on `threads` threads and
/// the speed-up, each the median of `repeat`; `None` when the kind cannot run.
///
/// Each pool first runs an untimed warm-up (a tenth of the trials, at least one), so the
/// first timed run does not pay for the pages and caches the later ones find ready; the
/// one-thread and the many-thread runs then alternate, each pair with the same seed, so a
/// change in the host's load between them moves both alike, and the speed-up is the median
/// of the pairs' ratios.
fn rates(
    bench: &Bench<'_>,
    kind: TrialKind,
    trials: u64,
    threads: usize,
    repeat: usize,
) -> Result<Option<Pair>, BenchError> {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let many = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let warm_up = (trials / 10).max(1);
    for pool in [&one, &many] {
        if timed(bench, pool, kind, warm_up, 0).is_none() {
            return Ok(None);
        }
    }
    let (mut ones, mut manys, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..repeat.max(1) {
        let seed = 1 + k as u64;
        let (Some(a), Some(b)) = (timed(bench, &one, kind, trials, seed), timed(bench, &many, kind, trials, seed))
        else {
            return Ok(None);
        };
        ones.push(a);
        manys.push(b);
        ratios.push(b / a);
    }
    Ok(Some(Pair { one_thread: median(ones), all_cores: median(manys), speed_up: median(ratios) }))
}

/// One kind's medians: trials per second on one thread and on every core, and the median of
/// the paired speed-ups.
struct Pair {
    one_thread: f64,
    all_cores: f64,
    speed_up: f64,
}

/// One measured rate: trials per second on one thread and on `cores` threads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// The trials.
    pub kind: TrialKind,
    /// The error model.
    pub preset: Preset,
    /// Trials per measurement.
    pub trials: u64,
    /// Trials per second on one thread.
    pub one_thread: f64,
    /// Trials per second on every core.
    pub all_cores: f64,
    /// The cores.
    pub cores: usize,
    /// The median over the repetitions of the ratio of the every-core rate to the one-thread
    /// rate of the same repetition (the pairs run one after the other with the same seed).
    pub speed_up: f64,
}

/// Measures every kind under both error models (the paper's, then the physical one), `trials`
/// trials per measurement ([`trials_of`]), the median of `repeat`; a kind that cannot run
/// (no map in the machine file) is left out.
///
/// # Errors
/// [`BenchError`]: a dataset that cannot be built or a thread pool that cannot start.
pub fn measure(config: &MachineConfig, trials: u64, repeat: usize) -> Result<Vec<Rates>, BenchError> {
    let data = PerfectDataset::build(config)?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut out = Vec::new();
    for preset in [Preset::Paper, Preset::Physical] {
        let bench = Bench::new(config, &data, preset)?;
        for kind in TrialKind::ALL {
            let n = trials_of(kind, trials);
            let Some(Pair { one_thread, all_cores, speed_up }) = rates(&bench, kind, n, cores, repeat)? else {
                continue;
            };
            outln!("{} ({} model), {n} trials × {repeat} runs (median):", kind.label(), preset.name());
            outln!("  1 thread:   {one_thread:>9.0} trials/s  ({:.1} µs per trial)", 1e6 / one_thread);
            outln!(
                "  {cores} threads:  {all_cores:>9.0} trials/s  (speed-up {speed_up:.2}×, the median of the runs' ratios)"
            );
            out.push(Rates { kind, preset, trials: n, one_thread, all_cores, cores, speed_up });
        }
    }
    for kind in TrialKind::ALL {
        let one = |p: Preset| out.iter().find(|r| r.kind == kind && r.preset == p).map(|r| r.one_thread);
        if let (Some(paper), Some(physical)) = (one(Preset::Paper), one(Preset::Physical)) {
            outln!("physical against paper, 1 thread, {}: {:+.1} %", kind.label(), 100.0 * (paper / physical - 1.0));
        }
    }
    Ok(out)
}

/// Runs `trials` trials ([`trials_of`]) of `kind` under `preset` on one thread, untimed: what
/// `hexcal bench --instructions` counts under callgrind; false when the kind cannot run.
///
/// # Errors
/// [`BenchError`]: a dataset that cannot be built or a thread pool that cannot start.
pub fn run_once(config: &MachineConfig, kind: TrialKind, preset: Preset, trials: u64) -> Result<bool, BenchError> {
    let data = PerfectDataset::build(config)?;
    let bench = Bench::new(config, &data, preset)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    Ok(pool.install(|| bench.run(kind, trials_of(kind, trials), 1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_are_named_and_map_trials_are_bounded() {
        for kind in TrialKind::ALL {
            assert_eq!(TrialKind::from_name(kind.name()), Some(kind));
        }
        assert_eq!(TrialKind::from_name("ballbar"), None);
        assert_eq!(trials_of(TrialKind::Map, 5), 100);
        assert_eq!(trials_of(TrialKind::Map, 50_000), MAX_BENCH_MAP_TRIALS);
        assert_eq!(trials_of(TrialKind::Full, 5), 5);
    }

    #[test]
    fn a_machine_file_without_a_map_runs_no_map_trials() {
        let mut config = MachineConfig::default();
        config.tests.map = None;
        assert!(run_once(&config, TrialKind::Full, Preset::Paper, 2).unwrap());
        assert!(!run_once(&config, TrialKind::Map, Preset::Paper, 2).unwrap());
    }
}
