//! The core's simultaneous identification against the host's independent reference
//! (`reference::strut_identification`: Gauss–Newton, central differences, SVD) on noisy data
//! of the built-in machine: the same least-squares solution within 1e-9 mm.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal_core::identification::{IdentifyOptions, PoseReading, StrutParameters, identify};
use hexcal_core::nominal;
use hexcal_tests::reference;
use nalgebra::{IsometryMatrix3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

#[test]
fn simultaneous_identification_agrees_with_the_reference_on_noisy_poses() {
    let hex = nominal::hexapod::<f64>();
    let machine = hexcal_tests::machines::built_in();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
    let pr_t_s = hex.spindle_in_pr();
    let mut readings = Vec::new();
    for _ in 0..50 {
        let pose = machine.workspace.random_pose(&mut rng);
        // The platform measured with a tracker-like error: 20 µm and 40 µrad, and readings
        // with 10 µm noise.
        let dt =
            Vector3::new(rng.random_range(-0.02..0.02), rng.random_range(-0.02..0.02), rng.random_range(-0.02..0.02));
        let dr =
            Vector3::new(rng.random_range(-4e-5..4e-5), rng.random_range(-4e-5..4e-5), rng.random_range(-4e-5..4e-5));
        let true_m_t_pr = pose.isometry() * pr_t_s.inverse();
        let measured = Translation3::from(dt) * UnitQuaternion::from_scaled_axis(dr) * true_m_t_pr;
        let displacements_mm = core::array::from_fn(|i| {
            let p = pose.transform_point(&hex.platform_joints_s()[i]);
            (p - hex.base_joints_m()[i]).norm() - hex.initial_lengths_mm()[i] + rng.random_range(-0.01..0.01)
        });
        let m_t_pr = IsometryMatrix3::from_parts(measured.translation, measured.rotation.to_rotation_matrix());
        readings.push(PoseReading { m_t_pr, displacements_mm });
    }
    let start: [StrutParameters<f64>; 6] = hexcal_core::calibration::start_of(&hex);
    let got = identify(&readings, &start, &IdentifyOptions::default()).unwrap();
    let poses: Vec<IsometryMatrix3<f64>> = readings.iter().map(|r| r.m_t_pr).collect();
    let mut worst: f64 = 0.0;
    for (i, (s, st)) in got.struts.iter().zip(&start).enumerate() {
        let d: Vec<f64> = readings.iter().map(|r| r.displacements_mm[i]).collect();
        let x0 = [
            st.base_m.x,
            st.base_m.y,
            st.base_m.z,
            st.platform_pr.x,
            st.platform_pr.y,
            st.platform_pr.z,
            st.initial_length_mm,
        ];
        let want = reference::strut_identification(&poses, &d, &x0);
        let p = &s.parameters;
        let have = [
            p.base_m.x,
            p.base_m.y,
            p.base_m.z,
            p.platform_pr.x,
            p.platform_pr.y,
            p.platform_pr.z,
            p.initial_length_mm,
        ];
        for (a, b) in have.iter().zip(&want) {
            worst = worst.max((a - b).abs());
        }
        let g = |x: &[f64; 7]| reference::strut_gradient(&poses, &d, x);
        println!(
            "strut {i}: iterations {}, |grad| core {:.2e}, reference {:.2e}, diff {:.2e}",
            s.iterations,
            g(&have),
            g(&want),
            have.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
        );
        assert!(s.rms_mm > 1e-3 && s.rms_mm < 0.05, "strut {i}: RMS {} mm", s.rms_mm);
    }
    println!("simultaneous identification vs reference, noisy data: largest difference {worst:.1e} mm");
    assert!(worst <= 1e-9, "{worst:e} mm");
}
