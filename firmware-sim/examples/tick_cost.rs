//! Instructions per servo tick, for callgrind: `tick_cost f32|f64 TICKS` runs TICKS ticks of
//! a 150 mm circle at 2000 mm/min (one target per tick). f32 runs the controller itself
//! (queue, strut-length correction, sensor-to-length conversion, one tick of the pose
//! tracker); f64 runs the same core calls in f64. The cost per tick is the difference of two
//! runs' instruction counts over their difference in ticks; `--toggle-collect` counts the
//! tick alone (`controller_tick`, `core_tick_f64`), without the example's own making of the
//! target poses (docs/BENCHMARKS.md):
//!
//! ```sh
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/tick_cost f32 1000
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/tick_cost f32 11000
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect='tick_cost::controller_tick' \
//!     target/release/examples/tick_cost f32 11000
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a measuring tool: stop loudly

use std::hint::black_box;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::kinematics::{PoseTracker, TrackOptions};
use hexcal_core::{Pose, nominal};
use hexcal_firmware_sim::{Controller, ParameterBlock};

fn target<T: hexcal_core::real::Real>(k: u64) -> Pose<T> {
    // 2000 mm/min at 1 kHz: 1/30 mm per tick on a 150 mm circle.
    let a = T::lit(k as f64 / 30.0 / 150.0);
    let r = T::lit(150.0);
    Pose::from_xyz_abc_deg(r * a.cos(), r * a.sin(), T::lit(400.0), T::zero(), T::zero(), T::zero()).unwrap()
}

fn run_f32(ticks: u64) -> f32 {
    let block = ParameterBlock {
        hexapod: nominal::hexapod::<f32>(),
        correction: StrutCorrection::ideal(nominal::stroke()).unwrap(),
    };
    let mut c: Controller<16> = Controller::new(target(0));
    c.load_parameters(&block.encode()).unwrap();
    let mut sum = 0.0;
    for k in 0..ticks {
        sum += controller_tick(&mut c, black_box(target(k)));
    }
    sum
}

/// One controller tick: the target queued, the command, the sensors read back, the pose.
#[inline(never)]
fn controller_tick(c: &mut Controller<16>, target: Pose<f32>) -> f32 {
    c.enqueue(target).unwrap();
    c.tick(&[20.0; 6], |cmd| cmd.sensor_mm).unwrap().measured.position_mm().x
}

/// The same core calls in f64: the command, the lengths from the readings, the tracker.
#[inline(never)]
fn core_tick_f64(
    hex: &hexcal_core::Hexapod<f64>,
    correction: &StrutCorrection<f64>,
    tracker: &mut PoseTracker<f64>,
    target: &Pose<f64>,
) -> f64 {
    let cmd = correction.command(hex, target, &[20.0; 6]).unwrap();
    let lengths = correction.lengths_from_readings(hex, &cmd.sensor_mm, &[20.0; 6]).unwrap();
    tracker.track(hex, &lengths).unwrap().pose.position_mm().x
}

fn run_f64(ticks: u64) -> f64 {
    let hex = nominal::hexapod::<f64>();
    let correction = StrutCorrection::ideal(nominal::stroke::<f64>()).unwrap();
    let start = target::<f64>(0);
    let lengths = hexcal_core::kinematics::strut_lengths_mm(&hex, &start);
    let (mut tracker, _) = PoseTracker::start(&hex, &lengths, &start, &TrackOptions::default()).unwrap();
    let mut sum = 0.0;
    for k in 0..ticks {
        sum += core_tick_f64(&hex, &correction, &mut tracker, &black_box(target::<f64>(k)));
    }
    sum
}

fn main() {
    let mut args = std::env::args().skip(1);
    let scalar = args.next().unwrap_or_else(|| "f32".into());
    let ticks: u64 = args.next().and_then(|t| t.parse().ok()).unwrap_or(1000);
    match scalar.as_str() {
        "f32" => println!("{}", run_f32(ticks)),
        "f64" => println!("{}", run_f64(ticks)),
        other => panic!("tick_cost f32|f64 TICKS, not `{other}`"),
    }
}
