//! The calibration on the default plan's perfect input with arbitrary readings overwritten:
//! an error naming the step, or 47 finite parameters — never a panic.
#![no_main]

use std::sync::OnceLock;

use hexcal::config::MachineConfig;
use hexcal::procedure::budget::NoErrors;
use hexcal::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::{DefaultCalibrationInput, calibrate};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fn perfect() -> &'static DefaultCalibrationInput<f64> {
    static INPUT: OnceLock<DefaultCalibrationInput<f64>> = OnceLock::new();
    INPUT.get_or_init(|| {
        let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
        data.input(&mut NoErrors)
    })
}

fuzz_target!(|data: &[u8]| {
    let mut input = perfect().clone();
    // Each 32 bytes: which reading (u64) and its new coordinates (3 × f64): a worktable
    // point, a sweep's strut or platform gauge point, or a home repeat's platform point.
    for chunk in data.chunks_exact(32) {
        let which = u64::from_le_bytes(chunk[..8].try_into().unwrap()) as usize;
        let v: Vec<f64> = common::f64s(&chunk[8..]).collect();
        let p = nalgebra::Point3::new(v[0], v[1], v[2]);
        let k = which / 4;
        match which % 4 {
            0 => {
                let n = input.table_points.len();
                if let Some(t) = input.table_points.get_mut(k % n.max(1)) {
                    t.point = p;
                }
            }
            1 | 2 => {
                let sweep = &mut input.sweeps[k % 6];
                let n = sweep.len();
                if let Some(pause) = sweep.get_mut((k / 6) % n.max(1)) {
                    if which % 4 == 1 {
                        pause.strut_points[k % 2] = p;
                    } else {
                        pause.platform_points[k % 3] = p;
                    }
                }
            }
            _ => {
                let n = input.home.len();
                if let Some(h) = input.home.get_mut(k % n.max(1)) {
                    h.platform_points[k % 3] = p;
                }
            }
        }
    }
    if let Ok(cal) = calibrate(&input) {
        assert!(cal.hexapod.to_parameters().iter().all(|v| v.is_finite()));
    }
});
