//! Forward kinematics of the built-in machine from arbitrary lengths and warm starts: an
//! error, or a pose whose lengths are the ones given — never a panic or a wrong success.
#![no_main]

use hexcal_core::kinematics::{forward, strut_lengths_mm};
use hexcal_core::{Pose, nominal};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let v: Vec<f64> = common::f64s(data).collect();
    if v.len() < 12 {
        return;
    }
    let hex = nominal::hexapod::<f64>();
    let lengths: [f64; 6] = core::array::from_fn(|i| v[i]);
    let Ok(warm) = Pose::from_xyz_abc_rad(v[6], v[7], v[8], v[9], v[10], v[11]) else { return };
    if let Ok(sol) = forward(&hex, &lengths, &warm) {
        let got = strut_lengths_mm(&hex, &sol.pose);
        let longest = lengths.iter().fold(0.0_f64, |a, l| a.max(*l));
        for (g, l) in got.iter().zip(&lengths) {
            assert!((g - l).abs() <= 1e-12 * longest.max(1.0) + 1e-9, "{g} vs {l}");
        }
        assert!(sol.conditioning.hadamard_ratio.is_finite());
    }
});
