extern crate std;
use super::*;
use crate::gcode::Interpreter;

fn segments(lines: &[&str]) -> std::vec::Vec<Segment> {
    let mut i = Interpreter::new([100.0, 0.0, 400.0, 0.0, 0.0, 0.0]);
    let mut out = std::vec::Vec::new();
    for (k, l) in lines.iter().enumerate() {
        out.extend(i.read(k + 1, l).unwrap().segments());
    }
    out
}

fn last(lines: &[&str]) -> Segment {
    *segments(lines).last().unwrap()
}

fn ticks(seg: &Segment) -> u64 {
    profile(seg, 1000).unwrap().ticks()
}

/// ⌈(L/v + v/a)·1000⌉: the time at full feed plus one ramp's.
fn expected(length: f64, feed_per_min: f64, acceleration: f64) -> u64 {
    let v = feed_per_min / 60.0;
    ((length / v + v / acceleration) * 1000.0 - 1e-9).ceil() as u64
}

#[test]
fn a_full_circle_ends_where_it_starts_and_takes_its_length() {
    let seg = last(&["G3 X100 Y0 I-100 J0 F6000"]);
    // 2π · 100 mm at 100 mm/s, plus 0.1 s of ramps at 1000 mm/s².
    let n = ticks(&seg);
    assert_eq!(n, expected(200.0 * core::f64::consts::PI, 6000.0, PATH_ACCELERATION_MM_S2));
    assert_eq!(n, 6384);
    let p = profile(&seg, 1000).unwrap();
    let end = pose_at::<f64>(&seg, &p, n).unwrap().position_mm();
    assert!((end.x - 100.0).abs() < 1e-9 && end.y.abs() < 1e-9);
    // Half way round counter-clockwise is −X.
    let q = pose_at::<f64>(&seg, &p, n / 2).unwrap().position_mm();
    assert!(q.x < -99.9 && q.y.abs() < 0.2, "{q:?}");
    for k in 0..=n {
        let p = pose_at::<f64>(&seg, &p, k).unwrap().position_mm();
        assert!(((p.x * p.x + p.y * p.y).sqrt() - 100.0).abs() < 1e-9);
    }
    // The circle: G2 X10 Y0 I-10 J0 from (10, 0) at F1000: 2π·10 mm at 16.67 mm/s is
    // 3,769.9 ticks, and the ramps 16.7 more.
    let seg = last(&["G1 X10 Y0 F1000", "G2 X10 Y0 I-10 J0"]);
    assert_eq!(ticks(&seg), 3787);
}

#[test]
fn rotations_lines_and_dwells_take_their_time() {
    // A rotation alone at 1000 °/min: 60° in 3.6 s, plus 1000/60/200 s of ramps.
    let seg = last(&["G1 X100 Y0 Z400 F1000", "G1 A60"]);
    assert_eq!(ticks(&seg), expected(60.0, 1000.0, ROTATION_ACCELERATION_DEG_S2));
    assert_eq!(ticks(&seg), 3684);
    let p = profile(&seg, 1000).unwrap();
    let (a, _, _) = pose_at::<f64>(&seg, &p, p.ticks() / 2).unwrap().abc_rad();
    assert!((a.to_degrees() - 30.0).abs() < 1e-9);
    // With X moving too, F is along X: 10 mm at F1000.
    assert_eq!(ticks(&last(&["G1 X110 A60 F1000"])), expected(10.0, 1000.0, PATH_ACCELERATION_MM_S2));
    assert_eq!(ticks(&last(&["G4 P0.25"])), 250);
    // Shorter than its ramps: a triangle, 2·√(L/a).
    assert_eq!(ticks(&last(&["G1 X100.001 F600000"])), 2);
    assert_eq!(ticks(&last(&["G1 X200 F10000000"])), 633);
}

#[test]
fn the_profile_is_symmetric_and_exact_at_its_ends() {
    let seg = last(&["G1 X150 F3000"]);
    let p = profile(&seg, 1000).unwrap();
    let n = p.ticks();
    assert_eq!(p.fraction::<f64>(0), 0.0);
    assert_eq!(p.fraction::<f64>(n), 1.0);
    for k in 0..=n {
        let (f, g) = (p.fraction::<f64>(k), p.fraction::<f64>(n - k));
        assert!((f + g - 1.0).abs() < 1e-12);
        if k > 0 {
            assert!(f > p.fraction::<f64>(k - 1));
        }
    }
    // Full speed between the ramps: 50 mm/s is 1/1000 of the 50 mm path per tick.
    let step = p.fraction::<f64>(n / 2) - p.fraction::<f64>(n / 2 - 1);
    assert!((step * 50.0 - 0.05).abs() < 1e-4, "{step}");
}

#[test]
fn programs_beyond_the_bound_are_refused_with_their_length() {
    for (line, want) in [("G1 X101 F0.000001", 6.0e10), ("G4 P100000000", 1.0e11)] {
        match profile(&last(&[line]), 1000) {
            Err(PlanError::TooLong { projected_ticks }) => assert!((projected_ticks / want - 1.0).abs() < 1e-3),
            other => panic!("{line}: {other:?}"),
        }
    }
}

#[test]
fn a_segment_beyond_a_strut_limit_is_slowed_and_reported() {
    let hex = hexcal_core::nominal::hexapod::<f64>();
    let lengths = |pose: &Pose<f64>| Ok::<_, ()>(hexcal_core::kinematics::strut_lengths_mm(&hex, pose));
    let start = lengths(&Pose::from_xyz_abc_deg(100.0, 0.0, 400.0, 0.0, 0.0, 0.0).unwrap()).unwrap();
    let limits = Limits { max_strut_speed_mm_s: 50.0, max_strut_acceleration_mm_s2: 2000.0 };
    let seg = last(&["G1 X-100 F10000000"]);
    let p = plan(&seg, 1000, &limits, &[start, start], lengths).unwrap();
    assert!(p.slowdown < 1.0 && matches!(p.limited_by, Some(Limit::Speed { .. })), "{p:?}");
    assert!(p.strut_speed_mm_s <= 49.0 && p.strut_speed_mm_s > 45.0, "{p:?}");
    assert!(p.profile.ticks() > 4000);
    // A segment within the limits runs as programmed.
    let seg = last(&["G1 X90 F600"]);
    let p = plan(&seg, 1000, &limits, &[start, start], lengths).unwrap();
    assert_eq!((p.slowdown, p.limited_by, p.profile.ticks()), (1.0, None, ticks(&seg)));
}
