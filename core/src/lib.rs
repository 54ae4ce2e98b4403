//! # hexcal-core
//!
//! The part of hexcal that runs on a hexapod machine tool's controller: the kinematic model of
//! a 6-6 Stewart platform, inverse and forward kinematics, strut-length correction, and the
//! geometric fits and sequential identification that calibrate the model from laser-tracker
//! measurements (Jokiel, Ziegert, Bieg, *Precision Engineering* 25 (2001) 48–55, section 3).
//!
//! ## Architecture
//!
//! The crate is `#![no_std]` and never allocates: every input is a slice or a fixed-capacity
//! [`heapless::Vec`] the caller owns, every output a fixed-size value. It never reads a clock,
//! holds no global state and draws no random numbers, so the same inputs give the same bits on
//! the controller and in every Monte Carlo trial on the host.
//!
//! Data flows through the modules in the order of the paper's procedure:
//!
//! - [`frame`]: frames from three gauge points (paper eq. 1) and from a plane, an axis and an
//!   origin (paper eq. 2).
//! - [`fit`]: plane, sphere, concentric spheres and 3-D circle fits on orthogonal distance.
//! - [`calibration`]: the four sequential steps, producing a [`Hexapod`].
//! - [`hexapod`] and [`pose`]: the 47 kinematic parameters and the tool pose.
//! - [`kinematics`]: inverse kinematics, the strut Jacobian and forward kinematics.
//! - [`correction`]: the sensor displacement a controller commands, with thermal elongation,
//!   sensor offset and scale, and stroke limits.
//!
//! ## Frames and units
//!
//! Millimetres, radians and degrees Celsius throughout; names carry the unit where a
//! quantity has one (`length_mm`, `angle_rad`). **M** is the machine frame (z normal to the
//! worktable), **S** the spindle frame (origin at the spindle nose, z along the spindle axis
//! pointing away from the work), **PR** the platform reference frame of the three platform
//! gauge points. A [`Pose`] is S expressed in M.
//!
//! ## Panic contract
//!
//! No function in this crate panics. Fallible operations return a small `Copy` error enum
//! specific to the operation, carrying diagnostics (`NotConverged { iterations, residual_mm }`).
//! Clippy's `unwrap_used`, `expect_used`, `panic`, `indexing_slicing`, `unreachable`, `todo`
//! and `unimplemented` are denied outside tests. Indexing that remains (in `linalg`) is
//! into fixed-size arrays and matrices with loop counters bounded by their const dimension; the
//! `no-panic-check` binary of `hexcal-firmware-sim` proves at link time that the entry points
//! a controller calls contain no panic path (see `docs/NO_STD.md`).
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]
// `!(x > 0)` is deliberate throughout: a NaN must fail every check, and `x <= 0` would let it
// through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod calibration;
pub mod correction;
pub mod fit;
pub mod frame;
pub mod hexapod;
pub mod kinematics;
pub mod linalg;
pub mod nominal;
pub mod pose;
pub mod real;

pub use hexapod::{AssemblyMode, Hexapod, HexapodError, STRUTS};
pub use pose::Pose;
pub use real::Real;
