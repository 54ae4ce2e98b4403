//! A loop of forward-kinematics solves for profiling (docs/BENCHMARKS.md): the benchmark's
//! case, from 1 mm / 0.01 rad away. Prints the mean time per solve;
//! `cargo run --release -p hexcal --example profile_fk -- 2000000`, or under
//! `valgrind --tool=callgrind target/release/examples/profile_fk 10000` for instruction
//! counts.

use std::hint::black_box;
use std::process::ExitCode;

use hexcal_core::kinematics::{forward, strut_lengths_mm};
use hexcal_core::{Pose, nominal};
use nalgebra::Vector3;

fn main() -> ExitCode {
    let solves: u32 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 1_000_000,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: profile_fk [SOLVES]");
            return ExitCode::FAILURE;
        }
    };
    let hex = nominal::hexapod::<f64>();
    let Ok(pose) = Pose::from_xyz_abc_deg(80.0, -120.0, 420.0, 7.0, -11.0, 25.0) else {
        return ExitCode::FAILURE;
    };
    let lengths = strut_lengths_mm(&hex, &pose);
    let (dt, dr) = (1.0 / 3f64.sqrt(), 1e-2 / 3f64.sqrt());
    let warm = pose.displaced(&Vector3::new(dt, -dt, dt), &Vector3::new(dr, dr, -dr));
    let start = std::time::Instant::now();
    for _ in 0..solves {
        if black_box(forward(black_box(&hex), black_box(&lengths), black_box(&warm))).is_err() {
            eprintln!("forward kinematics failed");
            return ExitCode::FAILURE;
        }
    }
    println!("{:.1} ns per solve", start.elapsed().as_nanos() as f64 / f64::from(solves));
    ExitCode::SUCCESS
}
