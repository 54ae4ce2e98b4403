//! Servo-tick interpolation of a program segment: the target pose at each tick, in the
//! controller's scalar (f32 on the controller, f64 for the host's reference).

use hexcal_core::Pose;
use hexcal_core::pose::PoseError;
use hexcal_core::real::Real;

use crate::gcode::{Plane, Segment};

fn at<const N: usize>(v: &[f64; N], k: usize) -> f64 {
    v.get(k).copied().unwrap_or(f64::NAN)
}

/// The angle an arc sweeps, radians: positive counter-clockwise, a full turn when the end is
/// the start.
fn sweep(from: &[f64; 6], to: &[f64; 6], centre: &[f64; 3], plane: Plane, clockwise: bool) -> f64 {
    let (a, b, _) = plane.axes();
    let t0 = libm::atan2(at(from, b) - at(centre, b), at(from, a) - at(centre, a));
    let t1 = libm::atan2(at(to, b) - at(centre, b), at(to, a) - at(centre, a));
    let tau = core::f64::consts::TAU;
    let d = t1 - t0;
    let ccw = d - tau * libm::floor(d / tau);
    let ccw = if ccw < 1e-12 { tau } else { ccw };
    if clockwise { ccw - tau } else { ccw }.clamp(-tau, tau)
}

/// The path length of a segment, mm (degrees for a pure rotation), and its feed per minute.
fn length_and_feed(seg: &Segment) -> (f64, f64) {
    match seg {
        Segment::Line { from, to, feed_mm_per_min } => {
            let d = |k: usize| at(to, k) - at(from, k);
            let l = libm::sqrt(d(0) * d(0) + d(1) * d(1) + d(2) * d(2));
            if l > 0.0 {
                (l, *feed_mm_per_min)
            } else {
                ((3..6).map(|k| d(k).abs()).fold(0.0, f64::max), *feed_mm_per_min)
            }
        }
        Segment::Arc { from, to, centre, plane, clockwise, feed_mm_per_min } => {
            let (a, b, n) = plane.axes();
            let r = libm::hypot(at(from, a) - at(centre, a), at(from, b) - at(centre, b));
            let arc = r * sweep(from, to, centre, *plane, *clockwise).abs();
            let dz = at(to, n) - at(from, n);
            (libm::sqrt(arc * arc + dz * dz), *feed_mm_per_min)
        }
        Segment::Dwell { .. } | Segment::End => (0.0, 1.0),
    }
}

/// Servo ticks a segment takes at `rate_hz`: its length over the distance one tick covers at
/// its feed, rounded up (at least one for a move); a dwell's seconds times the rate.
#[must_use]
pub fn ticks(seg: &Segment, rate_hz: u32) -> u64 {
    let rate = f64::from(rate_hz);
    match seg {
        Segment::Dwell { seconds, .. } => libm::round(seconds * rate) as u64,
        Segment::End => 0,
        _ => {
            let (l, feed) = length_and_feed(seg);
            let per_tick = feed / 60.0 / rate;
            if l > 0.0 && per_tick > 0.0 { libm::ceil(l / per_tick).max(1.0) as u64 } else { 0 }
        }
    }
}

/// The target pose at tick `k` of `n` of the segment (k = n is its end), computed in `T`
/// from the segment's values rounded to `T`.
///
/// # Errors
/// [`PoseError`] for a non-finite pose.
pub fn pose_at<T: Real>(seg: &Segment, k: u64, n: u64) -> Result<Pose<T>, PoseError> {
    let s = if n == 0 { T::one() } else { T::lit(k as f64) / T::lit(n as f64) };
    let lerp = |from: &[f64; 6], to: &[f64; 6], i: usize| {
        let (a, b) = (T::lit(at(from, i)), T::lit(at(to, i)));
        a + (b - a) * s
    };
    let mut v = [T::zero(); 6];
    match seg {
        Segment::Line { from, to, .. } => {
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = lerp(from, to, i);
            }
        }
        Segment::Arc { from, to, centre, plane, clockwise, .. } => {
            let (a, b, normal) = plane.axes();
            let (ca, cb) = (T::lit(at(centre, a)), T::lit(at(centre, b)));
            let (fa, fb) = (T::lit(at(from, a)), T::lit(at(from, b)));
            let r = (fa - ca).hypot(fb - cb);
            let t0 = (fb - cb).atan2(fa - ca);
            let theta = t0 + T::lit(sweep(from, to, centre, *plane, *clockwise)) * s;
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = lerp(from, to, i);
            }
            if let Some(x) = v.get_mut(a) {
                *x = ca + r * theta.cos();
            }
            if let Some(y) = v.get_mut(b) {
                *y = cb + r * theta.sin();
            }
            let _ = normal;
        }
        Segment::Dwell { at: p, .. } => {
            for (i, slot) in v.iter_mut().enumerate() {
                *slot = T::lit(at(p, i));
            }
        }
        Segment::End => return Err(PoseError::NonFinite),
    }
    let [x, y, z, a, b, c] = v;
    Pose::from_xyz_abc_deg(x, y, z, a, b, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcode::Interpreter;

    fn segment(line: &str) -> Segment {
        let mut i = Interpreter::new([100.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
        i.read(1, line).ok().flatten().unwrap_or(Segment::End)
    }

    #[test]
    fn a_full_circle_ends_where_it_starts_and_takes_its_length() {
        let seg = segment("G3 X100 Y0 I-100 J0 F6000");
        // 2π · 100 mm at 0.1 mm per tick.
        assert_eq!(ticks(&seg, 1000), 6284);
        let n = ticks(&seg, 1000);
        let end = pose_at::<f64>(&seg, n, n).unwrap().position_mm();
        assert!((end.x - 100.0).abs() < 1e-9 && end.y.abs() < 1e-9);
        // A quarter of the way round counter-clockwise is +Y.
        let q = pose_at::<f64>(&seg, n / 4, n).unwrap().position_mm();
        assert!(q.y > 99.9 && q.x.abs() < 0.2, "{q:?}");
        // Every point is on the circle.
        for k in 0..=n {
            let p = pose_at::<f64>(&seg, k, n).unwrap().position_mm();
            assert!(((p.x * p.x + p.y * p.y).sqrt() - 100.0).abs() < 1e-9);
        }
    }

    #[test]
    fn clockwise_arcs_turn_the_other_way_and_lines_interpolate_orientation() {
        let seg = segment("G2 X0 Y-100 I-100 J0 F6000");
        let n = ticks(&seg, 1000);
        // A quarter turn clockwise: π/2 · 100 mm.
        assert_eq!(n, 1571);
        let mid = pose_at::<f64>(&seg, n / 2, n).unwrap().position_mm();
        assert!(mid.x > 0.0 && mid.y < 0.0);
        let seg = segment("G1 A10 F600");
        // A pure rotation at 600 °/min: 10° in 1 s.
        assert_eq!(ticks(&seg, 1000), 1000);
        let (a, _, _) = pose_at::<f64>(&seg, 500, 1000).unwrap().abc_rad();
        assert!((a.to_degrees() - 5.0).abs() < 1e-9);
        assert_eq!(ticks(&segment("G4 P0.25"), 1000), 250);
    }
}
