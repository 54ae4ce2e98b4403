//! The sequential identification of the kinematic parameters (paper §3, steps 1–4).
//!
//! 1. **Frames** (§3.1): each tracker station's frame is tied to the reference frame R by its
//!    own measurement of the three R gauge points (eq. 1); the machine frame M comes from the
//!    worktable plane, the X-axis line and the origin point (eq. 2).
//! 2. **Joint centres** (§3.2): for each strut held at a fixed length, the two strut gauge
//!    points lie on concentric spheres about the base joint (in M) and about the platform
//!    joint (in each pose's PR frame); one concentric fit for each.
//! 3. **Spindle** (§3.3): the gauge point turned in the spindle traces a circle in PR; its
//!    plane's normal is the spindle axis, and the nose is the circle centre moved along the
//!    axis by the fixture offset. Platform joints are then expressed in S.
//! 4. **Initial lengths** (§3.4): at home, the PR gauge points place the platform joints in
//!    M; the joint-to-joint distances, averaged over the repeats, are the initial lengths.
//!
//! Conventions the measurement plan must follow (and the simulation does): R's gauge points
//! are ordered so that R's z points up, away from the worktable; the X-axis points are listed
//! in the direction of +X; the spindle axis is oriented from the nose towards the platform
//! joints (S's z points away from the work).

mod input;
mod simultaneous;
mod steps;

pub use input::{
    CalibrationInput, DEFAULT_CAPACITY, DefaultCalibrationInput, HomeMeasurement, MAX_STATIONS, Measured,
    SpindleCircle, SweepPose,
};
pub use simultaneous::{MeasuredPose, SimultaneousCalibration, SimultaneousError, calibrate_simultaneous, start_of};
pub use steps::{
    Calibration, CalibrationError, CalibrationOptions, Diagnostics, JointFit, SharedCentres, Step, calibrate,
    calibrate_with,
};
