//! Profiling probe: repeated calibrations of one corrupted default-plan input.
use hexcal::budget::{ErrorModel, Sampler, Sources};
use hexcal::config::MachineConfig;
use hexcal::dataset::PerfectDataset;
fn main() {
    let config = MachineConfig::default();
    let data = PerfectDataset::build(&config).unwrap_or_else(|e| panic!("{e}"));
    let model = ErrorModel::new(&config.budget, Sources::All);
    let mut rng = hexcal::montecarlo::trial_rng(1, 1);
    let input = data.input(&mut Sampler { model: &model, rng: &mut rng });
    if let Ok(c) = hexcal_core::calibration::calibrate(&input) {
        println!(
            "iterations {:?} {:?}",
            c.diagnostics.base_joints.map(|s| s.iterations),
            c.diagnostics.platform_joints.map(|s| s.iterations)
        );
    }
    let mut acc = 0.0;
    for _ in 0..2000 {
        acc += hexcal_core::calibration::calibrate(std::hint::black_box(&input))
            .map(|c| c.hexapod.to_parameters()[0])
            .unwrap_or(0.0);
    }
    println!("{acc}");
}
