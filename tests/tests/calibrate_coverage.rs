//! The Monte Carlo around a measured machine covers its truth: over many simulated
//! measurements of the default machine (each with its own errors), the 95 % interval that
//! `hexcal calibrate` gives each parameter holds the true value in about 95 % of cases.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal::config::MachineConfig;
use hexcal::judge::machine::{gauge_points_pr, kinematics, measured_config};
use hexcal::procedure::budget::{ErrorModel, Sampler, Sources};
use hexcal::procedure::dataset::PerfectDataset;
use hexcal::propagation::montecarlo::{Job, run_range, trial_rng};
use hexcal::propagation::stats::quantile_nearest_rank;
use hexcal_core::calibration::calibrate;

#[test]
fn the_intervals_around_measured_machines_cover_the_truth() {
    const MEASUREMENTS: u64 = 100;
    const TRIALS: u64 = 400;
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap();
    let truth = data.procedure.truth.hexapod.to_parameters();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let (mut inside, mut total) = (0usize, 0usize);
    for m in 0..MEASUREMENTS {
        // One measurement of the true machine, with errors the Monte Carlo never draws.
        let mut rng = trial_rng(0x6d65_6173, m);
        let input = data.input(&mut Sampler { model: &model, rng: &mut rng });
        let cal = calibrate(&input).unwrap();
        let estimate = cal.hexapod.to_parameters();
        let measured = measured_config(&config, &kinematics(&cal, gauge_points_pr(&input)), &cal, &input);
        let around = PerfectDataset::build(&measured).unwrap();
        let job = Job { data: &around, model: &model, acceptance: None, simultaneous: None, seed: m + 1 };
        let errors: Vec<[f64; 47]> =
            run_range(&job, 0..TRIALS, |_| {}).into_iter().map(|r| r.unwrap().params).collect();
        for j in 0..47 {
            let mut e: Vec<f64> = errors.iter().map(|p| p[j]).collect();
            e.sort_by(f64::total_cmp);
            let (lo, hi) = (quantile_nearest_rank(&e, 0.025), quantile_nearest_rank(&e, 0.975));
            // e = recovered − true, so the truth lies in [x − hi, x − lo].
            if estimate[j] - hi <= truth[j] && truth[j] <= estimate[j] - lo {
                inside += 1;
            }
            total += 1;
        }
    }
    let coverage = inside as f64 / total as f64;
    println!("coverage of the 95 % intervals: {inside} of {total} = {:.3}", coverage);
    assert!((0.92..=0.975).contains(&coverage), "coverage {coverage}");
}
