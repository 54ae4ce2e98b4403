//! The simulated controller fed arbitrary target poses, temperatures and sensor readings: it
//! runs, refuses or faults — never panics.
#![no_main]

use hexcal_core::correction::StrutCorrection;
use hexcal_core::{Pose, nominal};
use hexcal_firmware_sim::{Controller, ParameterBlock};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(correction) = StrutCorrection::ideal(nominal::stroke()) else { return };
    let block = ParameterBlock { hexapod: nominal::hexapod::<f32>(), correction }.encode();
    let mut c: Controller<8> = Controller::new(nominal::home_pose());
    if c.load_parameters(&block).is_err() {
        return;
    }
    let v: Vec<f32> = data.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap_or([0; 4]))).collect();
    // Each 18 values: a target (x y z a b c), temperatures (6), sensor offsets from the
    // command (6).
    for step in v.chunks_exact(18) {
        if let Ok(p) = Pose::from_xyz_abc_rad(step[0], step[1], step[2], step[3], step[4], step[5]) {
            let _ = c.enqueue(p);
        }
        let temps: [f32; 6] = core::array::from_fn(|i| step[6 + i]);
        let noise: [f32; 6] = core::array::from_fn(|i| step[12 + i]);
        let _ = c.tick(&temps, |cmd| core::array::from_fn(|i| cmd.sensor_mm[i] + noise[i]));
    }
});
