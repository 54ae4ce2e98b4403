//! Links the `#[no_panic]` entry points of `hexcal_firmware_sim::checked`; the link fails if
//! any of them kept a panic path. Build in release:
//! `cargo build --release -p hexcal-firmware-sim --features no-panic-check --bin no-panic-check`.

use std::hint::black_box;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::nominal;
use hexcal_firmware_sim::checked;
use hexcal_firmware_sim::gcode::Interpreter;
use hexcal_firmware_sim::interpolate::Limits;
use hexcal_firmware_sim::{Controller, ParameterBlock};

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
    let tracked = match checked::track_start(&hex, &lengths, &pose) {
        Ok((mut tracker, _)) => checked::track(&mut tracker, &hex, black_box(&lengths)).map(|t| t.steps).ok(),
        Err(_) => None,
    };
    let readings = checked::lengths_from_readings(&correction, &hex, &[0.0; 6], &[20.0; 6]);
    let params = ParameterBlock { hexapod: hex, correction };
    let block = checked::encode(black_box(&params));
    let decoded = checked::decode(black_box(&block));
    let mut controller: Controller<16> = Controller::new(pose);
    let loaded = controller.load_parameters(&block).is_ok();
    let ticked = checked::tick(&mut controller, &[20.0; 6]);
    let mut interpreter = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    let line = checked::read_line(&mut interpreter, 1, black_box("G1 X10 A5 F1000"));
    let hex64 = nominal::hexapod::<f64>();
    let limits = Limits { max_strut_speed_mm_s: 200.0, max_strut_acceleration_mm_s2: 2000.0 };
    let start = hexcal_core::kinematics::strut_lengths_mm(&hex64, &nominal::home_pose());
    let target = match line.map(|b| b.motion) {
        Ok(Some(seg)) => {
            let planned = checked::plan(&seg, &hex64, black_box(&limits), &[start, start]).is_ok();
            match checked::profile(&seg) {
                Ok(p) => planned && checked::pose_at(&seg, &p, 1).is_ok(),
                Err(_) => false,
            }
        }
        _ => false,
    };
    println!(
        "no-panic entry points linked: IK {:?}, correction {:?}, FK {:?}, tracker {:?}, readings {:?}, decode {:?}, tick {:?}, program {:?}",
        ik.is_ok(),
        cmd.is_ok(),
        fk.map(|s| s.iterations),
        tracked,
        readings.is_ok(),
        decoded.is_ok(),
        loaded && ticked.is_ok(),
        target
    );
}
