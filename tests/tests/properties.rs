//! Invariants, over generated inputs (proptest): fits and frames follow a rigid motion of
//! their points, the calibration does not depend on where the tracker stands, IK → FK returns
//! the pose, and the parameter block decodes to what was encoded.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal::config::MachineConfig;
use hexcal::procedure::budget::NoErrors;
use hexcal::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::calibrate;
use hexcal_core::correction::StrutCorrection;
use hexcal_core::fit::{fit_circle, fit_plane, fit_sphere};
use hexcal_core::frame::frame_from_three_points;
use hexcal_core::kinematics::{forward, strut_lengths_mm};
use hexcal_core::{AssemblyMode, Hexapod, Pose, nominal};
use hexcal_firmware_sim::ParameterBlock;
use hexcal_tests::{cap_points, circle_points};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// A rigid motion: rotation by Euler angles (rad) and a translation up to ±2 m.
fn motion() -> impl Strategy<Value = Isometry3<f64>> {
    (-3.1..3.1f64, -1.5..1.5f64, -3.1..3.1f64, -2000.0..2000.0f64, -2000.0..2000.0f64, -2000.0..2000.0f64).prop_map(
        |(r, p, y, x, yy, z)| {
            Isometry3::from_parts(Translation3::new(x, yy, z), UnitQuaternion::from_euler_angles(r, p, y))
        },
    )
}

fn moved(points: &[Point3<f64>], m: &Isometry3<f64>) -> Vec<Point3<f64>> {
    points.iter().map(|p| m * p).collect()
}

/// Fixed seeds (a failure reproduces, and CI never sees a different sample) and no files of
/// persisted failures in the tree.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261216),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn a_sphere_fit_follows_a_rigid_motion(m in motion(), cap in 10.0..90.0f64, seed in 0..1000u64) {
        let points = cap_points(Point3::new(30.0, -20.0, 500.0), 400.0, Vector3::new(0.1, 0.2, -1.0), cap, 48, 0.01, seed);
        let (a, _) = fit_sphere(&points).unwrap();
        let (b, _) = fit_sphere(&moved(&points, &m)).unwrap();
        prop_assert!((m * a.centre - b.centre).norm() < 1e-8, "{}", (m * a.centre - b.centre).norm());
        prop_assert!((a.radius_mm - b.radius_mm).abs() < 1e-8);
    }

    #[test]
    fn plane_and_circle_fits_follow_a_rigid_motion(m in motion(), seed in 0..1000u64) {
        let points = circle_points(Point3::new(100.0, 50.0, 700.0), 60.0, Vector3::new(0.05, -0.02, 1.0), 12, 0.01, seed);
        let (pa, sa) = fit_plane(&points).unwrap();
        let (pb, sb) = fit_plane(&moved(&points, &m)).unwrap();
        let na = m.rotation * pa.normal.into_inner();
        prop_assert!(na.cross(&pb.normal).norm() < 1e-12);
        prop_assert!((sa.rms_mm - sb.rms_mm).abs() < 1e-12);
        let (ca, _) = fit_circle(&points).unwrap();
        let (cb, _) = fit_circle(&moved(&points, &m)).unwrap();
        prop_assert!((m * ca.centre - cb.centre).norm() < 1e-9);
        prop_assert!((ca.radius_mm - cb.radius_mm).abs() < 1e-9);
    }

    #[test]
    fn a_three_point_frame_follows_a_rigid_motion(m in motion(), dx in 100.0..900.0f64, dy in 100.0..900.0f64) {
        let (a, b, c) = (Point3::new(-dx, -300.0, 20.0), Point3::new(dx, -300.0, 20.0), Point3::new(0.0, dy, 20.0));
        let f = frame_from_three_points(&a, &b, &c).unwrap();
        let g = frame_from_three_points(&(m * a), &(m * b), &(m * c)).unwrap();
        let d = (m * f).inverse() * g;
        prop_assert!(d.translation.vector.norm() < 1e-9 && d.rotation.angle() < 1e-12);
    }

    #[test]
    fn ik_then_fk_returns_the_pose(
        x in -200.0..200.0f64, y in -200.0..200.0f64, z in 250.0..550.0f64,
        a in -15.0..15.0f64, b in -15.0..15.0f64, c in -30.0..30.0f64,
    ) {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(x, y, z, a, b, c).unwrap();
        let warm = pose.displaced(&Vector3::new(0.5, -0.5, 0.5), &Vector3::new(0.005, -0.005, 0.005));
        let sol = forward(&hex, &strut_lengths_mm(&hex, &pose), &warm).unwrap();
        let (dp, da) = sol.pose.distance_to(&pose);
        prop_assert!(dp < 1e-9 && da < 1e-12, "{dp:e} mm {da:e} rad");
    }

    #[test]
    fn the_parameter_block_decodes_to_what_was_encoded(
        deviations in proptest::collection::vec(-0.5..0.5f64, 45), tilt in (-0.01..0.01f64, -0.01..0.01f64), above in any::<bool>()
    ) {
        let mut values = nominal::hexapod::<f64>().to_parameters();
        for (v, d) in values.iter_mut().zip(&deviations) {
            *v += d;
        }
        values[45] += tilt.0;
        values[46] += tilt.1;
        let values32 = values.map(|v| v as f32);
        let mode = if above { AssemblyMode::PlatformAboveBase } else { AssemblyMode::PlatformBelowBase };
        let hexapod = Hexapod::from_parameters(&values32, mode).unwrap();
        let block = ParameterBlock { hexapod, correction: StrutCorrection::ideal(nominal::stroke()).unwrap() };
        let back = ParameterBlock::decode(&block.encode()).unwrap();
        prop_assert_eq!(back.hexapod.assembly(), mode);
        prop_assert_eq!(back.correction, block.correction);
        // f32 values and their unit axis re-derived from two direction cosines: equal to the
        // last bits of f32.
        for (a, b) in back.hexapod.to_parameters().iter().zip(&hexapod.to_parameters()) {
            prop_assert!((a - b).abs() <= 4.0 * f32::EPSILON * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}

/// Moving a tracker station (a rigid motion of everything it measured) leaves the
/// calibration as it is: each station is tied to R by its own measurement of the R gauge
/// points.
#[test]
fn the_calibration_does_not_depend_on_where_the_tracker_stands() {
    let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
    let input = data.input(&mut NoErrors);
    let reference = calibrate(&input).unwrap().hexapod.to_parameters();
    let mut runner = proptest::test_runner::TestRunner::new(config(24));
    runner
        .run(&(motion(), motion()), |(m0, m1)| {
            let mut moved_input = input.clone();
            let motion_of = |station: u8| if station == 0 { m0 } else { m1 };
            for (i, r) in moved_input.stations.iter_mut().enumerate() {
                let m = motion_of(i as u8);
                *r = r.map(|p| m * p);
            }
            for p in moved_input.table_points.iter_mut().chain(moved_input.x_axis_points.iter_mut()) {
                p.point = motion_of(p.station) * p.point;
            }
            if let Some(o) = moved_input.origin.as_mut() {
                o.point = motion_of(o.station) * o.point;
            }
            for sweep in moved_input.sweeps.iter_mut() {
                for pause in sweep.iter_mut() {
                    let m = motion_of(pause.station);
                    pause.strut_points = pause.strut_points.map(|p| m * p);
                    pause.platform_points = pause.platform_points.map(|p| m * p);
                }
            }
            if let Some(s) = moved_input.spindle.as_mut() {
                let m = motion_of(s.station);
                s.platform_points = s.platform_points.map(|p| m * p);
                for p in s.gauge_points.iter_mut() {
                    *p = m * *p;
                }
            }
            for h in moved_input.home.iter_mut() {
                h.platform_points = h.platform_points.map(|p| motion_of(h.station) * p);
            }
            let got = calibrate(&moved_input).unwrap().hexapod.to_parameters();
            for (k, (a, b)) in got.iter().zip(&reference).enumerate() {
                prop_assert!((a - b).abs() < 1e-9, "parameter {k}: {a} vs {b}");
            }
            Ok(())
        })
        .unwrap();
}
