//! A segment's profile fitted to the struts' limits before its first tick: every tick of
//! the profile is computed (the strut sensor commands, by the caller's function), and the
//! largest strut speed and acceleration from tick to tick — the controller's own checks —
//! are compared with the limits. A segment that would exceed one is slowed as a whole (its
//! speed × c, acceleration × c², the same path in 1/c the time) until it is within both, and
//! the slowing is reported; the programmed path never changes.

use core::fmt;

use hexcal_core::Pose;
use hexcal_core::pose::PoseError;

use super::{Profile, pose_at, scaled_profile};
use crate::gcode::Segment;

/// The struts' limits a plan keeps to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest strut speed, mm/s of sensor travel.
    pub max_strut_speed_mm_s: f64,
    /// Largest strut acceleration, mm/s² of sensor travel.
    pub max_strut_acceleration_mm_s2: f64,
}

/// The part of a limit a plan fills at most, leaving the rest for the f32 controller's
/// rounding (its own checks fault at the full limit).
pub const PLANNED_FRACTION: f64 = 0.98;

/// Which limit slowed a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// A strut's speed.
    Speed {
        /// The strut (0–5).
        strut: usize,
    },
    /// A strut's acceleration.
    Acceleration {
        /// The strut (0–5).
        strut: usize,
    },
}

/// A segment's profile within the limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planned {
    /// The profile to run.
    pub profile: Profile,
    /// Its speed over the programmed one (1: as programmed).
    pub slowdown: f64,
    /// The limit that slowed it, if one did (the last one the slowing met).
    pub limited_by: Option<Limit>,
    /// Largest strut speed of the profile, mm/s.
    pub strut_speed_mm_s: f64,
    /// Largest strut acceleration of the profile, mm/s² (the stop after its last tick
    /// included).
    pub strut_acceleration_mm_s2: f64,
    /// The sensor commands of its last two ticks, last first: the next segment's start.
    pub history: [[f64; 6]; 2],
}

/// Why a segment could not be planned.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum PlanError<E> {
    /// The segment alone would take more than [`super::MAX_PROGRAM_TICKS`].
    TooLong {
        /// Its projected ticks.
        projected_ticks: f64,
    },
    /// A feed, acceleration or slowing that is not positive and finite.
    NoMotion,
    /// A target pose was not finite.
    Pose {
        /// The tick (from 1).
        tick: u64,
        /// Why.
        error: PoseError,
    },
    /// The caller's sensor commands refused a target (a stroke, an inverse kinematics).
    Command {
        /// The tick (from 1).
        tick: u64,
        /// The profile's ticks.
        ticks: u64,
        /// Why.
        error: E,
    },
    /// No slowing brought the segment within its limits (after eight tries).
    NotPlannable {
        /// The largest strut speed of the last try, mm/s.
        strut_speed_mm_s: f64,
        /// Its largest strut acceleration, mm/s².
        strut_acceleration_mm_s2: f64,
    },
}

impl<E: fmt::Display> fmt::Display for PlanError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooLong { projected_ticks } => write!(
                f,
                "would take {projected_ticks:.0} servo ticks, more than a program's bound of {} ticks",
                super::MAX_PROGRAM_TICKS
            ),
            Self::NoMotion => write!(f, "a move needs a positive, finite feed and acceleration"),
            Self::Pose { tick, error } => write!(f, "tick {tick}: {error}"),
            Self::Command { tick, ticks, error } => write!(f, "tick {tick} of {ticks} (planned): {error}"),
            Self::NotPlannable { strut_speed_mm_s, strut_acceleration_mm_s2 } => write!(
                f,
                "no slowing keeps the struts within their limits ({strut_speed_mm_s:.1} mm/s, \
                 {strut_acceleration_mm_s2:.0} mm/s² at the slowest tried)"
            ),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> core::error::Error for PlanError<E> {}

/// The largest strut speed and acceleration of a profile, and its last two commands.
struct Extremes {
    speed: (f64, usize),
    acceleration: (f64, usize),
    history: [[f64; 6]; 2],
}

fn extremes<E>(
    seg: &Segment,
    profile: &Profile,
    rate_hz: u32,
    history: &[[f64; 6]; 2],
    sensor_mm: &mut impl FnMut(&Pose<f64>) -> Result<[f64; 6], E>,
) -> Result<Extremes, PlanError<E>> {
    let rate = f64::from(rate_hz);
    let [mut last, mut before] = *history;
    let mut out = Extremes { speed: (0.0, 0), acceleration: (0.0, 0), history: *history };
    let n = profile.ticks();
    // Tick n + 1 holds the end: the stop's deceleration is checked too.
    for k in 1..=n + 1 {
        let now = if k <= n {
            let pose = pose_at::<f64>(seg, profile, k).map_err(|error| PlanError::Pose { tick: k, error })?;
            sensor_mm(&pose).map_err(|error| PlanError::Command { tick: k, ticks: n, error })?
        } else {
            last
        };
        for (strut, ((s, l), b)) in now.iter().zip(&last).zip(&before).enumerate() {
            let speed = (s - l).abs() * rate;
            let acceleration = (s - 2.0 * l + b).abs() * rate * rate;
            if speed > out.speed.0 {
                out.speed = (speed, strut);
            }
            if acceleration > out.acceleration.0 {
                out.acceleration = (acceleration, strut);
            }
        }
        before = last;
        last = now;
        if k == n {
            out.history = [last, before];
        }
    }
    Ok(out)
}

/// Plans `seg` at `rate_hz` within `limits`, from the sensor commands `history` of the two
/// ticks before it (last first; both the start's command at rest). `sensor_mm` gives the
/// sensor command of a target pose (the controller's strut-length correction). Each try
/// computes every tick; a try beyond a limit slows the segment by the ratio of the limit's
/// [`PLANNED_FRACTION`] to what it reached (the square root of it for an acceleration).
///
/// # Errors
/// [`PlanError`]: too long, a target refused by `sensor_mm`, or no slowing within eight
/// tries.
pub fn plan<E>(
    seg: &Segment,
    rate_hz: u32,
    limits: &Limits,
    history: &[[f64; 6]; 2],
    mut sensor_mm: impl FnMut(&Pose<f64>) -> Result<[f64; 6], E>,
) -> Result<Planned, PlanError<E>> {
    let (speed_cap, acceleration_cap) =
        (limits.max_strut_speed_mm_s * PLANNED_FRACTION, limits.max_strut_acceleration_mm_s2 * PLANNED_FRACTION);
    if let Segment::Dwell { .. } = seg {
        // The pose held is the last segment's end: one command, at rest.
        let profile = scaled_profile(seg, rate_hz, 1.0)?;
        let pose = pose_at::<f64>(seg, &profile, 0).map_err(|error| PlanError::Pose { tick: 1, error })?;
        let held = sensor_mm(&pose).map_err(|error| PlanError::Command { tick: 1, ticks: profile.ticks(), error })?;
        return Ok(Planned {
            profile,
            slowdown: 1.0,
            limited_by: None,
            strut_speed_mm_s: 0.0,
            strut_acceleration_mm_s2: 0.0,
            history: if profile.ticks() > 0 { [held, held] } else { *history },
        });
    }
    let mut slowdown = 1.0;
    let mut limited_by = None;
    let mut last = (f64::NAN, f64::NAN);
    for _ in 0..8 {
        let profile = scaled_profile(seg, rate_hz, slowdown)?;
        let x = extremes(seg, &profile, rate_hz, history, &mut sensor_mm)?;
        let (speed, acceleration) = (x.speed.0, x.acceleration.0);
        if speed <= speed_cap && acceleration <= acceleration_cap {
            return Ok(Planned {
                profile,
                slowdown,
                limited_by,
                strut_speed_mm_s: speed,
                strut_acceleration_mm_s2: acceleration,
                history: x.history,
            });
        }
        let by_speed = speed_cap / speed;
        let by_acceleration = libm::sqrt(acceleration_cap / acceleration);
        limited_by = Some(if by_speed <= by_acceleration {
            Limit::Speed { strut: x.speed.1 }
        } else {
            Limit::Acceleration { strut: x.acceleration.1 }
        });
        slowdown *= 0.999 * by_speed.min(by_acceleration);
        last = (speed, acceleration);
    }
    Err(PlanError::NotPlannable { strut_speed_mm_s: last.0, strut_acceleration_mm_s2: last.1 })
}
