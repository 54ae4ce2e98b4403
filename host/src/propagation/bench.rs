//! `hexcal bench`: Monte Carlo throughput, calibration trials only, on one thread and on
//! every core in the same run (so the speed-up is a ratio of one run's medians).

use std::time::Instant;

use crate::acceptance::{Acceptance, AcceptanceError};
use crate::config::MachineConfig;
use crate::procedure::budget::{ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::propagation::montecarlo::{Job, run_range};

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

/// Trials per second of `trials` calibration trials on `threads` threads, median of `repeat`.
fn rate(job: &Job<'_>, trials: u64, threads: usize, repeat: usize) -> Result<f64, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let mut rates: Vec<f64> = (0..repeat.max(1))
        .map(|k| {
            let start = Instant::now();
            let job = Job { seed: 1 + k as u64, ..*job };
            let results = pool.install(|| run_range(&job, 0..trials, |_| {}));
            let seconds = start.elapsed().as_secs_f64();
            std::hint::black_box(results);
            trials as f64 / seconds
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    Ok(rates[rates.len() / 2])
}

/// Runs the benchmark and prints the figures.
///
/// # Errors
/// [`BenchError`]: a dataset that cannot be built or a thread pool that cannot start.
pub fn run(config: &MachineConfig, trials: u64, repeat: usize) -> Result<(), BenchError> {
    let data = PerfectDataset::build(config)?;
    let model = ErrorModel::new(&config.budget, Sources::All);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let calibration = Job { data: &data, model: &model, acceptance: None, simultaneous: None, seed: 1 };
    report("calibration trials", &calibration, trials, cores, repeat)?;
    // Full trials: calibration plus the XY ball-bar test (2 × 360 points).
    let mut xy = config.tests.clone();
    xy.ball_bar.truncate(1);
    let acceptance = Acceptance::new(&xy, &data.procedure.truth)?;
    let circle_only = Acceptance::circles_only(acceptance);
    let full = Job { acceptance: Some(&circle_only), ..calibration };
    report("full trials (calibration + XY ball bar, 2 × 360 points)", &full, trials, cores, repeat)?;
    Ok(())
}

fn report(label: &str, job: &Job<'_>, trials: u64, cores: usize, repeat: usize) -> Result<(), BenchError> {
    let one = rate(job, trials, 1, repeat)?;
    let all = rate(job, trials, cores, repeat)?;
    println!("{label}, {trials} trials × {repeat} runs (median):");
    println!("  1 thread:   {one:>9.0} trials/s  ({:.1} µs per trial)", 1e6 / one);
    println!("  {cores} threads:  {all:>9.0} trials/s");
    println!("  speed-up:   {:.2}×", all / one);
    Ok(())
}
