//! The controller's computation in f64 against an independent one: at every servo tick of a
//! program spanning the workspace, the strut lengths the core's correction commands in f64
//! equal |t + Rz(C)·Ry(B)·Rx(A)·p − b| computed here from the interpolated X Y Z A B C alone,
//! to 1e-9 mm (the f32 controller's bound, 0.25 µm, is f32's rounding: docs/FIRMWARE.md).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal_core::correction::StrutCorrection;
use hexcal_core::nominal;
use hexcal_firmware_sim::gcode::Interpreter;
use hexcal_firmware_sim::interpolate::{pose_at, profile};

const PROGRAM: &str = "\
G21 G90 G17
G0 X0 Y0 Z400
G1 X150 F2000
G2 X150 Y0 I-150 J0
G18 G3 X150 Z450 I0 K25 F1000
G19 G2 Y0 Z400 J0 K-25
G17 G1 X200 Y200 Z550 A15 B-15 C30 F3000
G1 X-200 Y-200 Z250 A-15 B15 C-30
M30
";

/// Strut lengths from the pose's six numbers, written out independently of the core.
fn lengths(hex: &hexcal_core::Hexapod<f64>, v: [f64; 6]) -> [f64; 6] {
    let [a, b, c] = [v[3], v[4], v[5]].map(f64::to_radians);
    let (sa, ca, sb, cb, sc, cc) = (a.sin(), a.cos(), b.sin(), b.cos(), c.sin(), c.cos());
    let r = [
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ];
    core::array::from_fn(|i| {
        let p = hex.platform_joints_s()[i];
        let base = hex.base_joints_m()[i];
        let d: Vec<f64> = (0..3).map(|k| v[k] + r[k][0] * p.x + r[k][1] * p.y + r[k][2] * p.z - base[k]).collect();
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    })
}

#[test]
fn the_f64_tick_matches_an_independent_computation() {
    let hex = nominal::hexapod::<f64>();
    let correction = StrutCorrection::ideal(nominal::stroke::<f64>()).unwrap();
    let mut interpreter = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    let (mut worst, mut count) = (0.0_f64, 0u64);
    for (i, line) in PROGRAM.lines().enumerate() {
        let block = interpreter.read(i + 1, line).unwrap();
        for seg in block.segments() {
            let profile = profile(&seg, 1000).unwrap();
            for k in 1..=profile.ticks() {
                let pose = pose_at::<f64>(&seg, &profile, k).unwrap();
                let p = pose.position_mm();
                let (a, b, c) = pose.abc_rad();
                let want = lengths(&hex, [p.x, p.y, p.z, a.to_degrees(), b.to_degrees(), c.to_degrees()]);
                let got = correction.command(&hex, &pose, &[20.0; 6]).unwrap().lengths_mm;
                for (g, w) in got.iter().zip(&want) {
                    worst = worst.max((g - w).abs());
                }
                count += 1;
            }
        }
    }
    println!("{count} ticks: largest f64 difference {worst:e} mm");
    assert!(count > 30_000 && worst <= 1e-9, "{worst:e}");
}
