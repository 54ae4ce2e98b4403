//! A loop of whole calibrations of one noisy input of the default plan, for profiling
//! (docs/BENCHMARKS.md). Prints the mean time per calibration;
//! `cargo run --release -p hexcal --example profile_calibration -- 50000`, or under
//! `valgrind --tool=callgrind target/release/examples/profile_calibration 2000` for
//! instruction counts.

use std::hint::black_box;
use std::process::ExitCode;

use hexcal::config::MachineConfig;
use hexcal::procedure::budget::{ErrorModel, Sampler, Sources};
use hexcal::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::calibrate;

fn main() -> ExitCode {
    let calibrations: u32 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: profile_calibration [CALIBRATIONS]");
            return ExitCode::FAILURE;
        }
    };
    let config = MachineConfig::default();
    let data = match PerfectDataset::build(&config) {
        Ok(data) => data,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut rng = hexcal::propagation::montecarlo::trial_rng(1, 1);
    let input = data.input(&mut Sampler { model: &model, rng: &mut rng });
    let start = std::time::Instant::now();
    for _ in 0..calibrations {
        if black_box(calibrate(black_box(&input))).is_err() {
            eprintln!("calibration failed");
            return ExitCode::FAILURE;
        }
    }
    println!("{:.2} µs per calibration", start.elapsed().as_nanos() as f64 / f64::from(calibrations) / 1000.0);
    ExitCode::SUCCESS
}
