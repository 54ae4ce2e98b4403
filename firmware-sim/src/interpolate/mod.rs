//! Servo-tick interpolation of a program segment: its motion profile in time (from rest to
//! rest, with a constant acceleration up to the feed and down from it) and the target pose
//! at each tick, in the controller's scalar (f32 on the controller, f64 for the host's
//! reference); [`plan`] fits the profile to the struts' speed and acceleration limits.

mod plan;

use core::convert::Infallible;

use hexcal_core::Pose;
use hexcal_core::pose::PoseError;
use hexcal_core::real::Real;

use crate::gcode::Segment;

pub use plan::{Limit, Limits, PLANNED_FRACTION, PlanError, Planned, plan};

/// Acceleration along the path of a move of X Y Z, mm/s² (up to the feed at a segment's
/// start, down to rest at its end).
pub const PATH_ACCELERATION_MM_S2: f64 = 1000.0;
/// Acceleration of a rotation alone, degrees per s² of the combined rotation.
pub const ROTATION_ACCELERATION_DEG_S2: f64 = 200.0;
/// The longest program the controller runs, servo ticks (2²⁴: 4 h 40 min at 1 kHz). Within
/// it, tick indices are exact in f32. Longer programs are refused before their first tick.
pub const MAX_PROGRAM_TICKS: u64 = 1 << 24;

fn at<const N: usize>(v: &[f64; N], k: usize) -> f64 {
    v.get(k).copied().unwrap_or(f64::NAN)
}

/// A segment's motion in servo ticks: from rest, a constant acceleration for `ramp` ticks,
/// a constant speed, the same deceleration for the last `ramp` ticks, at rest at tick
/// `ticks` (a triangle when the segment is too short to reach its feed). The fraction of
/// the path done at tick k is exact at the end (1 at k = `ticks`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    ticks: u64,
    /// Ticks of acceleration (and of deceleration); not an integer in general.
    ramp: f64,
    /// Fraction of the path per tick at full speed.
    cruise: f64,
}

impl Profile {
    /// The profile of a path of `length` (mm, or degrees) at `speed_per_s` and
    /// `acceleration_per_s2`, both slowed by `slowdown` (speed × slowdown, acceleration ×
    /// slowdown²: the same motion, `1/slowdown` times as long), at `rate_hz`: the time at
    /// full speed plus one ramp, rounded up to whole ticks (at least one).
    ///
    /// # Errors
    /// [`PlanError::TooLong`] with the projected ticks beyond [`MAX_PROGRAM_TICKS`];
    /// [`PlanError::NoMotion`] for a speed or acceleration that is not positive.
    pub fn new<E>(
        length: f64,
        speed_per_s: f64,
        acceleration_per_s2: f64,
        slowdown: f64,
        rate_hz: u32,
    ) -> Result<Self, PlanError<E>> {
        let (v, a) = (speed_per_s * slowdown, acceleration_per_s2 * slowdown * slowdown);
        if !(v > 0.0 && a > 0.0 && v.is_finite() && a.is_finite()) {
            return Err(PlanError::NoMotion);
        }
        if length.is_nan() || length <= 0.0 {
            return Ok(Self { ticks: 0, ramp: 0.0, cruise: 0.0 });
        }
        let (ramp_s, total_s) = if length >= v * v / a {
            (v / a, length / v + v / a)
        } else {
            let t = libm::sqrt(length / a);
            (t, 2.0 * t)
        };
        let n = Self::whole_ticks(total_s * f64::from(rate_hz))?;
        let ramp = (n as f64 * ramp_s / total_s).min(0.5 * n as f64);
        Ok(Self { ticks: n, ramp, cruise: 1.0 / (n as f64 - ramp) })
    }

    /// A dwell of `seconds` (rounded to whole ticks).
    ///
    /// # Errors
    /// [`PlanError::TooLong`] beyond [`MAX_PROGRAM_TICKS`].
    pub fn dwell<E>(seconds: f64, rate_hz: u32) -> Result<Self, PlanError<E>> {
        let projected = libm::round(seconds * f64::from(rate_hz));
        let n = if projected > 0.0 { Self::whole_ticks(projected)? } else { 0 };
        Ok(Self { ticks: n, ramp: 0.0, cruise: if n > 0 { 1.0 / n as f64 } else { 0.0 } })
    }

    fn whole_ticks<E>(projected: f64) -> Result<u64, PlanError<E>> {
        if projected.is_nan() || projected > MAX_PROGRAM_TICKS as f64 {
            return Err(PlanError::TooLong { projected_ticks: projected });
        }
        // Up to a part in 10⁹ of a tick's rounding above a whole number is that number.
        Ok(libm::ceil(projected - 1e-9 * projected.max(1.0)).max(1.0) as u64)
    }

    /// Servo ticks.
    #[must_use]
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Ticks of acceleration at the start (and of deceleration at the end).
    #[must_use]
    pub fn ramp_ticks(&self) -> f64 {
        self.ramp
    }

    /// The fraction of the path done at tick `k` (0 at 0, 1 at [`Self::ticks`]), in `T`.
    #[must_use]
    pub fn fraction<T: Real>(&self, k: u64) -> T {
        let (from_end, f) = self.fraction_from_nearer_end::<T>(k);
        if from_end { T::one() - f } else { f }
    }

    /// The fraction of the path from the nearer end at tick `k`: `(false, done)` in the
    /// first half, `(true, still to go)` in the second (the profile is symmetric). Each is
    /// at most ½ and computed directly, so its rounding in f32 is that of a number ≤ ½, not
    /// of 1 − a small one.
    #[must_use]
    pub fn fraction_from_nearer_end<T: Real>(&self, k: u64) -> (bool, T) {
        let k = k.min(self.ticks);
        let rest = self.ticks - k;
        let (from_end, j) = if rest < k { (true, rest) } else { (false, k) };
        let (j, ramp, u) = (T::lit(j as f64), T::lit(self.ramp), T::lit(self.cruise));
        let f = if j <= ramp { u * j * j / (ramp + ramp) } else { u * (j - ramp * T::lit(0.5)) };
        (from_end, f)
    }
}

/// The nominal profile of a segment at its feed, before any strut limit slows it, at
/// `rate_hz`.
///
/// # Errors
/// As [`Profile::new`].
pub fn profile(seg: &Segment, rate_hz: u32) -> Result<Profile, PlanError<Infallible>> {
    scaled_profile(seg, rate_hz, 1.0)
}

fn scaled_profile<E>(seg: &Segment, rate_hz: u32, slowdown: f64) -> Result<Profile, PlanError<E>> {
    match *seg {
        Segment::Dwell { seconds, .. } => Profile::dwell(seconds, rate_hz),
        Segment::Line { length, rotary, feed_per_min, .. } => {
            let acceleration = if rotary { ROTATION_ACCELERATION_DEG_S2 } else { PATH_ACCELERATION_MM_S2 };
            Profile::new(length, feed_per_min / 60.0, acceleration, slowdown, rate_hz)
        }
        Segment::Arc { length, feed_per_min, .. } => {
            Profile::new(length, feed_per_min / 60.0, PATH_ACCELERATION_MM_S2, slowdown, rate_hz)
        }
    }
}

/// The target pose at tick `k` of the segment's `profile` (its end at the last tick),
/// computed in `T` from the segment's values rounded to `T`.
///
/// # Errors
/// [`PoseError`] for a non-finite pose.
pub fn pose_at<T: Real>(seg: &Segment, profile: &Profile, k: u64) -> Result<Pose<T>, PoseError> {
    let (from_end, f) = profile.fraction_from_nearer_end::<T>(k);
    // From the nearer end: a + (b − a)·f in the first half, b − (b − a)·f in the second.
    let toward = |a: T, b: T| if from_end { b - (b - a) * f } else { a + (b - a) * f };
    let lerp = |from: &[f64; 6], to: &[f64; 6], i: usize| toward(T::lit(at(from, i)), T::lit(at(to, i)));
    let mut v = [T::zero(); 6];
    match seg {
        Segment::Line { from, to, .. } => {
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = lerp(from, to, i);
            }
        }
        Segment::Arc { from, to, centre, plane, sweep_rad, .. } => {
            // The radius goes linearly from the start's to the end's (they differ by at most
            // the end's tolerance), so that the last tick is the programmed end.
            let (a, b, _) = plane.axes();
            let (ca, cb) = (T::lit(at(centre, a)), T::lit(at(centre, b)));
            let (fa, fb) = (T::lit(at(from, a)) - ca, T::lit(at(from, b)) - cb);
            let r0 = fa.hypot(fb);
            let r1 = (T::lit(at(to, a)) - ca).hypot(T::lit(at(to, b)) - cb);
            let t0 = fb.atan2(fa);
            let theta = toward(t0, t0 + T::lit(*sweep_rad));
            let r = toward(r0, r1);
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = lerp(from, to, i);
            }
            if let Some(x) = v.get_mut(a) {
                *x = ca + r * theta.cos();
            }
            if let Some(y) = v.get_mut(b) {
                *y = cb + r * theta.sin();
            }
        }
        Segment::Dwell { at: p, .. } => {
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = T::lit(at(p, i));
            }
        }
    }
    let [x, y, z, a, b, c] = v;
    Pose::from_xyz_abc_deg(x, y, z, a, b, c)
}

#[cfg(test)]
mod tests;
