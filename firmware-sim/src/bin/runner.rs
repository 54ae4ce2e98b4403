//! The host runner: drives the simulated f32 controller through a ball-bar circle (radius
//! 150 mm in the XY plane at the home height, 2000 mm/min, one target per 1 kHz servo tick)
//! and compares every tick with the f64 model: the commanded strut lengths, and the pose the
//! controller's forward kinematics recovers from ideal sensor readings.

use std::process::ExitCode;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::kinematics::strut_lengths_mm;
use hexcal_core::{Pose, nominal};
use hexcal_firmware_sim::controller::SERVO_RATE_HZ;
use hexcal_firmware_sim::{Controller, ParameterBlock};

const RADIUS_MM: f64 = 150.0;
const FEED_MM_PER_MIN: f64 = 2000.0;

const USAGE: &str = "\
firmware-sim: drives the simulated f32 controller around a 150 mm ball-bar circle (XY plane,
home height, 2000 mm/min, 1 kHz servo ticks) on the built-in machine and compares every tick
with the f64 model; prints the largest strut-length and pose differences.

usage: firmware-sim [--help]";

/// `Ok(true)` to run, `Ok(false)` after printing the help, `Err` naming an argument it does
/// not take.
fn parse_args(args: impl Iterator<Item = String>) -> Result<bool, String> {
    let mut run = true;
    for arg in args {
        match arg.as_str() {
            "-h" | "--help" => run = false,
            other => return Err(format!("firmware-sim: unknown argument `{other}`; it takes none but --help")),
        }
    }
    Ok(run)
}

fn main() -> ExitCode {
    match parse_args(std::env::args().skip(1)) {
        Ok(true) => {}
        Ok(false) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    }
    let hex64 = nominal::hexapod::<f64>();
    let home = nominal::home_pose::<f64>().position_mm();
    let Ok(correction) = StrutCorrection::ideal(nominal::stroke()) else {
        return ExitCode::FAILURE;
    };
    let block = ParameterBlock { hexapod: nominal::hexapod::<f32>(), correction }.encode();
    let mut controller: Controller<32> = Controller::new(nominal::home_pose());
    if let Err(e) = controller.load_parameters(&block) {
        eprintln!("firmware-sim: {e}");
        return ExitCode::FAILURE;
    }
    let step_mm = FEED_MM_PER_MIN / 60.0 / f64::from(SERVO_RATE_HZ);
    let ticks = (std::f64::consts::TAU * RADIUS_MM / step_mm).ceil() as u64;
    let (mut worst_length, mut worst_pose, mut worst_iterations) = (0.0_f64, 0.0_f64, 0);
    for k in 0..=ticks {
        let a = std::f64::consts::TAU * k as f64 / ticks as f64;
        let Ok(target64) = Pose::from_xyz_abc_deg(RADIUS_MM * a.cos(), RADIUS_MM * a.sin(), home.z, 0.0, 0.0, 0.0)
        else {
            return ExitCode::FAILURE;
        };
        let Ok(target32) = Pose::from_xyz_abc_deg(
            (RADIUS_MM * a.cos()) as f32,
            (RADIUS_MM * a.sin()) as f32,
            home.z as f32,
            0.0,
            0.0,
            0.0,
        ) else {
            return ExitCode::FAILURE;
        };
        if controller.enqueue(target32).is_err() {
            eprintln!("firmware-sim: command queue full at tick {k}");
            return ExitCode::FAILURE;
        }
        let tick = match controller.tick(&[20.0; 6], |cmd| cmd.sensor_mm) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("firmware-sim: tick {k}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let reference = strut_lengths_mm(&hex64, &target64);
        for (l32, l64) in tick.command.lengths_mm.iter().zip(&reference) {
            worst_length = worst_length.max((f64::from(*l32) - l64).abs());
        }
        let p = tick.measured.position_mm();
        let t = target64.position_mm();
        let d =
            ((f64::from(p.x) - t.x).powi(2) + (f64::from(p.y) - t.y).powi(2) + (f64::from(p.z) - t.z).powi(2)).sqrt();
        worst_pose = worst_pose.max(d);
        if k > 0 {
            // Tick 0 starts from home, 150 mm from the circle.
            worst_iterations = worst_iterations.max(tick.fk_iterations);
        }
    }
    println!(
        "ball-bar circle: {} ticks at {SERVO_RATE_HZ} Hz, radius {RADIUS_MM} mm, {FEED_MM_PER_MIN} mm/min",
        ticks + 1
    );
    println!("largest f32 − f64 commanded strut length: {:.3} µm", worst_length * 1e3);
    println!("largest f32 forward-kinematics pose − f64 target: {:.3} µm", worst_pose * 1e3);
    println!("largest forward-kinematics iterations per tick after the first (warm start): {worst_iterations}");
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_checked() {
        let args = |a: &[&str]| parse_args(a.iter().map(|s| s.to_string()));
        assert_eq!(args(&[]), Ok(true));
        assert_eq!(args(&["--help"]), Ok(false));
        assert!(args(&["--block", "x.blk"]).unwrap_err().contains("unknown argument `--block`"));
    }
}
