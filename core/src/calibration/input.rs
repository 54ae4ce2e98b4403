//! The measurements a calibration takes, in fixed-capacity containers.

use heapless::Vec;
use nalgebra::Point3;

use crate::hexapod::STRUTS;
use crate::real::Real;

/// Most tracker stations one calibration can use.
pub const MAX_STATIONS: usize = 4;

/// Capacity of each measurement list in [`DefaultCalibrationInput`]: room for the default
/// plan's 24 sweep poses per strut, 12 spindle-circle points and 10 home repeats.
pub const DEFAULT_CAPACITY: usize = 32;

/// One point as measured by one tracker station, in that station's frame (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured<T: Real> {
    /// Index of the station into [`CalibrationInput::stations`].
    pub station: u8,
    /// The measured coordinates in the station's frame, mm.
    pub point: Point3<T>,
}

/// One pause of a fixed-length strut sweep (paper §3.2): the two strut gauge points and the
/// three platform (PR) gauge points, all measured by one station while the machine is still.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepPose<T: Real> {
    /// Station that measured this pose.
    pub station: u8,
    /// The two gauge points on the swept strut, mm.
    pub strut_points: [Point3<T>; 2],
    /// The three platform gauge points r1, r2, r3 of PR, mm.
    pub platform_points: [Point3<T>; 3],
}

/// The spindle circle (paper §3.3): the gauge point in a tool holder turned by hand, measured
/// at several angles, with the platform held still.
#[derive(Clone, Debug, PartialEq)]
pub struct SpindleCircle<T: Real, const N: usize> {
    /// Station that measured the circle.
    pub station: u8,
    /// The platform gauge points while the spindle was turned, mm.
    pub platform_points: [Point3<T>; 3],
    /// The gauge point at each stop, mm.
    pub gauge_points: Vec<Point3<T>, N>,
    /// Distance from the gauge point's circle to the spindle nose along the axis, mm.
    pub fixture_offset_mm: T,
}

/// One home measurement (paper §3.4): the platform gauge points with the machine at home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HomeMeasurement<T: Real> {
    /// Station that measured it.
    pub station: u8,
    /// The platform gauge points r1, r2, r3, mm.
    pub platform_points: [Point3<T>; 3],
}

/// Everything a sequential calibration needs, each list holding up to `N` entries.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationInput<T: Real, const N: usize> {
    /// The three R gauge points as each station measured them (station i at index i), mm.
    pub stations: Vec<[Point3<T>; 3], MAX_STATIONS>,
    /// Points on the worktable surface (step 1).
    pub table_points: Vec<Measured<T>, N>,
    /// Points along the machine's X axis, in the direction of +X (step 1).
    pub x_axis_points: Vec<Measured<T>, N>,
    /// The machine origin (step 1); `None` until measured.
    pub origin: Option<Measured<T>>,
    /// The fixed-length sweep of each strut (step 2).
    pub sweeps: [Vec<SweepPose<T>, N>; STRUTS],
    /// The spindle circle (step 3); `None` until measured.
    pub spindle: Option<SpindleCircle<T, N>>,
    /// The repeated home measurements (step 4).
    pub home: Vec<HomeMeasurement<T>, N>,
}

/// A calibration input sized for the default measurement plan.
pub type DefaultCalibrationInput<T> = CalibrationInput<T, DEFAULT_CAPACITY>;

impl<T: Real, const N: usize> Default for CalibrationInput<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> CalibrationInput<T, N> {
    /// An empty input, to be filled step by step.
    #[must_use]
    pub fn new() -> Self {
        Self {
            stations: Vec::new(),
            table_points: Vec::new(),
            x_axis_points: Vec::new(),
            origin: None,
            sweeps: core::array::from_fn(|_| Vec::new()),
            spindle: None,
            home: Vec::new(),
        }
    }
}
