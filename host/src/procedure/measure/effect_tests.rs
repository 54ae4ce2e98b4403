//! The systematic effects (drift, a station's scale) reach the calibration as they should.
use super::*;
use crate::config::MachineConfig;
use crate::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::calibrate;

/// No random error; every strut grows at `rate` mm/s, station 1 reads `scale` long.
struct EffectsOnly {
    rate: f64,
    scale: f64,
}

impl Draw for EffectsOnly {
    fn tracker(&mut self, _: &Beam) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn base_half_mm(&mut self) -> f64 {
        0.0
    }
    fn platform_half_mm(&mut self) -> f64 {
        0.0
    }
    fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
        self.rate * elapsed_s
    }
    fn station_scale(&mut self, station: usize) -> f64 {
        if station == 1 { self.scale } else { 0.0 }
    }
}

#[test]
fn a_strut_drift_reaches_the_home_lengths_at_the_home_measurements_time() {
    let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
    let rate = 0.1 / 3600.0; // 100 µm/h
    let cal = calibrate(&data.input(&mut EffectsOnly { rate, scale: 0.0 })).unwrap();
    let truth = data.procedure.truth.hexapod.initial_lengths_mm();
    // Home repeats start after 144 sweep poses of 35 s and the spindle's 15 readings,
    // 35 s apart: their mean time is 5,040 + 75 + 4.5 · 35 s.
    let mean_s = 144.0 * 35.0 + 75.0 + 4.5 * 35.0;
    let errors: Vec<f64> = cal.hexapod.initial_lengths_mm().iter().zip(truth).map(|(a, b)| a - b).collect();
    println!(
        "100 µm/h drift: L0 errors {:?} µm, drift at the home time {:.1} µm",
        errors.iter().map(|e| (e * 1e3).round()).collect::<Vec<_>>(),
        rate * mean_s * 1e3
    );
    // The home lengths see the drift; the joint fits' own biases move them too, so only
    // the sign and order of magnitude are fixed.
    assert!(errors.iter().all(|e| *e > 0.3 * rate * mean_s && *e < 3.0 * rate * mean_s), "{errors:?}");
}

#[test]
fn a_scale_error_of_station_1_reaches_only_the_struts_it_measures() {
    let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
    let cal = calibrate(&data.input(&mut EffectsOnly { rate: 0.0, scale: 20e-6 })).unwrap();
    let got = cal.hexapod.to_parameters();
    let want = data.procedure.truth.hexapod.to_parameters();
    let base = |i: usize| (0..3).map(|k| (got[3 * i + k] - want[3 * i + k]).abs()).fold(0.0, f64::max);
    println!(
        "20 ppm on station 1: base-joint errors {:?} µm",
        (0..6).map(|i| (base(i) * 1e3).round()).collect::<Vec<_>>()
    );
    // Struts 0–2 are swept from station 0: untouched to rounding; 3–5 from station 1.
    assert!((0..3).all(|i| base(i) < 1e-9) && (3..6).all(|i| base(i) > 1e-3));
}
