//! Core forward kinematics against the host's independent Euler-angle Newton solver.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal_core::kinematics::{forward, strut_lengths_mm};
use hexcal_core::{Pose, nominal};
use hexcal_tests::reference;

#[test]
fn forward_kinematics_agrees_with_reference() {
    let hex = nominal::hexapod::<f64>();
    let home = nominal::home_pose::<f64>();
    for (i, (x, y, z, a, b, c)) in [
        (0.0, 0.0, 400.0, 0.0, 0.0, 0.0),
        (150.0, -120.0, 300.0, 10.0, -8.0, 25.0),
        (-190.0, 180.0, 540.0, -14.0, 14.0, -29.0),
    ]
    .into_iter()
    .enumerate()
    {
        let truth = Pose::from_xyz_abc_deg(x, y, z, a, b, c).unwrap();
        let lengths = strut_lengths_mm(&hex, &truth);
        let core = forward(&hex, &lengths, &home).unwrap().pose;
        let refr = reference::forward(&hex, &lengths, &home).unwrap();
        let (dp, da) = core.distance_to(&refr);
        assert!(dp < 1e-9 && da < 1e-12, "pose {i}: {dp:e} mm, {da:e} rad");
    }
}
