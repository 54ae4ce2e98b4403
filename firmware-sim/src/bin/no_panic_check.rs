//! Links the `#[no_panic]` entry points of `hexcal_firmware_sim::checked`; the link fails if
//! any of them kept a panic path. Build in release:
//! `cargo build --release -p hexcal-firmware-sim --features no-panic-check --bin no-panic-check`.

use std::hint::black_box;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::nominal;
use hexcal_firmware_sim::ParameterBlock;
use hexcal_firmware_sim::checked;

fn main() {
    let hex = black_box(nominal::hexapod::<f32>());
    let pose = black_box(nominal::home_pose::<f32>());
    let lengths = checked::strut_lengths_mm(&hex, &pose);
    let ik = checked::inverse(&hex, &pose);
    let Ok(correction) = StrutCorrection::ideal(nominal::stroke()) else {
        return;
    };
    let cmd = checked::command(&correction, &hex, &pose, &[20.0; 6]);
    let fk = checked::forward(&hex, &lengths, &pose);
    let block = ParameterBlock { hexapod: hex, correction }.encode();
    let decoded = checked::decode(black_box(&block));
    println!(
        "no-panic entry points linked: IK {:?}, correction {:?}, FK {:?}, decode {:?}",
        ik.is_ok(),
        cmd.is_ok(),
        fk.map(|s| s.iterations),
        decoded.is_ok()
    );
}
