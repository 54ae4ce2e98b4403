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
//! - [`hexapod`] and [`pose`]: the 47 kinematic parameters (one layout:
//!   [`hexapod::layout`]), the machine's assembly mode, and the tool pose.
//! - [`kinematics`]: inverse kinematics, the strut Jacobian, forward kinematics, and the
//!   pose tracker a servo loop runs it with ([`kinematics::PoseTracker`]).
//! - [`correction`]: the sensor displacement a controller commands, with thermal elongation,
//!   sensor offset and scale, and stroke limits.
//! - [`identification`]: the simultaneous identification of the joints and initial lengths
//!   from measured platform poses (the alternative to the sequential method).
//! - [`block`]: the calibrated parameter block, a fixed little-endian layout with a version
//!   and a CRC-32, written by the host and loaded by the controller.
//!
//! ## Quick start
//!
//! Build a machine (here a platform-above 6-6 layout, its assembly mode read off its home
//! pose), then make the calls a servo tick makes: inverse kinematics and the strut
//! correction for the commanded pose, and forward kinematics of the measured lengths warm
//! started from the previous tick's pose.
//!
//! ```
//! use hexcal_core::correction::{Stroke, StrutCorrection};
//! use hexcal_core::kinematics::{forward, inverse};
//! use hexcal_core::{AssemblyMode, Hexapod, Pose};
//! use nalgebra::{Point3, Vector3};
//!
//! # fn main() -> Result<(), Box<dyn core::error::Error>> {
//! // Base joints in M (mm), platform joints in S (mm): pairs on two circles.
//! let on_circle = |r: f64, z: f64, deg: [f64; 6]| {
//!     deg.map(|a: f64| Point3::new(r * a.to_radians().cos(), r * a.to_radians().sin(), z))
//! };
//! let base = on_circle(600.0, 0.0, [-50.0, 50.0, 70.0, 170.0, 190.0, 290.0]);
//! let platform = on_circle(250.0, 0.0, [-10.0, 10.0, 110.0, 130.0, 230.0, 250.0]);
//! let home = Pose::from_xyz_abc_deg(0.0, 0.0, 500.0, 0.0, 0.0, 0.0)?;
//! let assembly = AssemblyMode::at_pose(&base, &platform, &home)?;
//! assert_eq!(assembly, AssemblyMode::PlatformAboveBase);
//! let lengths_at_home =
//!     core::array::from_fn(|i| (home.transform_point(&platform[i]) - base[i]).norm());
//! // Spindle nose at PR's origin, axis along PR's z (here PR = S).
//! let hex = Hexapod::new(base, platform, lengths_at_home, Point3::origin(), Vector3::z(), assembly)?;
//!
//! // The commanded pose: inverse kinematics, then the sensor values to command.
//! let pose = Pose::from_xyz_abc_deg(20.0, -15.0, 520.0, 2.0, -1.0, 5.0)?;
//! let ik = inverse(&hex, &pose)?;
//! let correction = StrutCorrection::ideal([Stroke { min_mm: -200.0, max_mm: 200.0 }; 6])?;
//! let command = correction.command(&hex, &pose, &[20.0; 6])?;
//! assert!((command.lengths_mm[0] - ik.lengths_mm[0]).abs() < 1e-12);
//!
//! // The measured lengths back to a pose, warm started from the previous tick.
//! let lengths = correction.lengths_from_readings(&hex, &command.sensor_mm, &[20.0; 6])?;
//! let previous = Pose::from_xyz_abc_deg(19.9, -15.0, 520.0, 2.0, -1.0, 5.0)?;
//! let solution = forward(&hex, &lengths, &previous)?;
//! assert!(solution.pose.distance_to(&pose).0 < 1e-9);
//! assert!(solution.conditioning.hadamard_ratio > 0.01);
//! # Ok(())
//! # }
//! ```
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

pub mod block;
pub mod calibration;
pub mod correction;
pub mod fit;
pub mod frame;
pub mod hexapod;
pub mod identification;
pub mod kinematics;
pub mod linalg;
pub mod nominal;
pub mod pose;
pub mod real;

pub use hexapod::{AssemblyMode, Hexapod, HexapodError, STRUTS};
pub use pose::Pose;
pub use real::Real;
