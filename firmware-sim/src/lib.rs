//! # hexcal-firmware-sim
//!
//! A hexapod controller built the way firmware is built, on `hexcal-core`: `#![no_std]`, no
//! allocation, storage owned by the caller, time given by the caller's servo ticks.
//!
//! - [`block`]: the calibrated parameter block (`hexcal_core::block`, the codec the host writes
//!   with): a corrupt or out-of-range block is refused and the controller keeps its last good
//!   parameters.
//! - [`controller`]: the servo loop at a fixed rate: a bounded queue of target poses, inverse
//!   kinematics and strut-length correction per tick, forward kinematics of the sensor
//!   readings warm-started from the previous tick, stroke limits and fault states.
//!
//! The runner binary `firmware-sim` drives it through a ball-bar circle and compares every
//! tick with the f64 model; `firmware-image` is the `no_std`/`no_main` proof build.
#![no_std]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

pub use hexcal_core::block;
#[cfg(feature = "no-panic-check")]
pub mod checked;
pub mod controller;
pub mod gcode;
pub mod interpolate;

pub use block::{BLOCK_LEN, BlockError, ParameterBlock};
pub use controller::{Controller, Fault, State, Tick};
