//! The controller's G-code intake on arbitrary text: every line is read by the interpreter
//! and every segment interpolated at its first, middle and last tick — refused with a
//! line-numbered error, or finite target poses; never a panic.
#![no_main]

use hexcal_firmware_sim::gcode::{Interpreter, Segment};
use hexcal_firmware_sim::interpolate::{pose_at, ticks};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut interpreter = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    for (i, line) in text.lines().enumerate() {
        let seg = match interpreter.read(i + 1, line) {
            Ok(Some(seg)) => seg,
            Ok(None) => continue,
            Err(e) => {
                assert_eq!(e.line, i + 1);
                return;
            }
        };
        if seg == Segment::End {
            return;
        }
        let n = ticks(&seg, 1000);
        for k in [1, n / 2, n] {
            if let Ok(p) = pose_at::<f32>(&seg, k, n) {
                assert!(p.position_mm().iter().all(|v| v.is_finite()));
            }
        }
    }
});
