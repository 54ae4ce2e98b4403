//! The no_std, no_main firmware image: links hexcal-core with no std and no allocator.
//!
//! If std or alloc reached hexcal-core's dependency tree this binary would not link:
//! std brings a second `panic_impl` lang item ("duplicate lang item"), and alloc needs a
//! global allocator ("no global memory allocator found"). It runs a short circle through the
//! controller (IK, strut-length correction, FK) and exits 0 when every tick succeeded.
#![no_std]
#![no_main]
// The image has to export C symbols for the host's C runtime; no other unsafe code.
#![allow(unsafe_code)]

use core::panic::PanicInfo;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::{Pose, nominal};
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

fn run() -> Option<()> {
    let block = ParameterBlock {
        hexapod: nominal::hexapod::<f32>(),
        correction: StrutCorrection::ideal(nominal::stroke()).ok()?,
    };
    let bytes = block.encode();
    let mut controller: Controller<16> = Controller::new(nominal::home_pose());
    controller.load_parameters(&bytes).ok()?;
    for k in 0..360 {
        let a = (k as f32).to_radians();
        let target = Pose::from_xyz_abc_deg(150.0 * libm::cosf(a), 150.0 * libm::sinf(a), 400.0, 0.0, 0.0, 0.0).ok()?;
        controller.enqueue(target).ok()?;
        controller.tick(&[20.0; 6], |cmd| cmd.sensor_mm).ok()?;
    }
    Some(())
}

/// C entry point.
#[unsafe(no_mangle)]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    match run() {
        Some(()) => 0,
        None => 1,
    }
}
