//! The controller's G-code intake on arbitrary text: every line is read by the interpreter
//! and every segment timed and interpolated at its first, middle and last tick — refused
//! with a line-numbered error or as too long, or finite target poses; never a panic.
#![no_main]

use hexcal_firmware_sim::gcode::Interpreter;
use hexcal_firmware_sim::interpolate::{pose_at, profile};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut interpreter = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    for (i, line) in text.lines().enumerate() {
        let block = match interpreter.read(i + 1, line) {
            Ok(block) => block,
            Err(e) => {
                assert_eq!(e.line, i + 1);
                return;
            }
        };
        for seg in block.segments() {
            // A segment is timed (or refused as too long), never a panic; its first, middle
            // and last ticks are finite poses or refused.
            let Ok(p) = profile(&seg, 1000) else { continue };
            let n = p.ticks();
            assert!(n <= hexcal_firmware_sim::interpolate::MAX_PROGRAM_TICKS);
            for k in [1, n / 2, n] {
                if let Ok(pose) = pose_at::<f32>(&seg, &p, k) {
                    assert!(pose.position_mm().iter().all(|v| v.is_finite()));
                }
            }
        }
        if block.ends {
            return;
        }
    }
});
