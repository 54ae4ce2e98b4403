//! The no_std, no_main firmware image: links hexcal-core with no std and no allocator.
//!
//! If std or alloc reached hexcal-core's dependency tree this binary would not link:
//! std brings a second `panic_impl` lang item ("duplicate lang item"), and alloc needs a
//! global allocator ("no global memory allocator found"). It runs a built-in G-code program
//! from a built-in parameter block through the controller (interpreter, interpolation, IK,
//! strut-length correction, FK) and exits 0 when the program reached its end.
#![no_std]
#![no_main]
// The image has to export C symbols for the host's C runtime; no other unsafe code.
#![allow(unsafe_code)]

use core::panic::PanicInfo;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::nominal;
use hexcal_firmware_sim::controller::SERVO_RATE_HZ;
use hexcal_firmware_sim::gcode::Interpreter;
use hexcal_firmware_sim::interpolate::{pose_at, profile};
use hexcal_firmware_sim::{Controller, ParameterBlock};

#[link(name = "c")]
unsafe extern "C" {}

#[panic_handler]
fn panic(_: &PanicInfo<'_>) -> ! {
    loop {}
}

/// The host's prebuilt libcore was compiled with unwinding; nothing here unwinds.
#[unsafe(no_mangle)]
pub extern "C" fn rust_eh_personality() {}

/// The built-in program: a move out, a full 150 mm circle, an orientation change, a dwell and
/// home again (the G-code subset of `hexcal_firmware_sim::gcode`), at feeds within the
/// struts' limits (the image runs the nominal profiles).
const PROGRAM: &str = "\
G21 G90 G17 (built-in program)
G0 X0 Y0 Z400
G1 X150 F6000
G2 X150 Y0 I-150 J0
G1 A5 B-5 C10 F3000
G4 P0.05
G0 X0 Y0 Z400 A0 B0 C0
M2
";

fn run() -> Option<()> {
    let block = ParameterBlock {
        hexapod: nominal::hexapod::<f32>(),
        correction: StrutCorrection::ideal(nominal::stroke()).ok()?,
    };
    let bytes = block.encode();
    let mut controller: Controller<16> = Controller::new(nominal::home_pose());
    controller.load_parameters(&bytes).ok()?;
    let mut interpreter = Interpreter::new([0.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    for (i, line) in PROGRAM.lines().enumerate() {
        let block = interpreter.read(i + 1, line).ok()?;
        for seg in block.segments() {
            let profile = profile(&seg, SERVO_RATE_HZ).ok()?;
            for k in 1..=profile.ticks() {
                controller.enqueue(pose_at::<f32>(&seg, &profile, k).ok()?).ok()?;
                controller.tick(&[20.0; 6], |cmd| cmd.sensor_mm).ok()?;
            }
        }
        if block.ends {
            return Some(());
        }
    }
    None
}

/// C entry point.
#[unsafe(no_mangle)]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    match run() {
        Some(()) => 0,
        None => 1,
    }
}
