//! The kinematics tests the built-in machine passes, on machines of the other assembly mode:
//! IK → FK round trips, cold starts, and forward kinematics that never returns another
//! branch as success near a singular configuration.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal_core::Pose;
use hexcal_core::hexapod::AssemblyMode;
use hexcal_core::kinematics::{FkError, FkOptions, forward, forward_with, strut_lengths_mm};
use hexcal_tests::machines::{TestMachine, built_in, genhexkins_style, turned_about_x};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn machines() -> [TestMachine; 3] {
    [built_in(), turned_about_x(), genhexkins_style()]
}

#[test]
fn assembly_modes_are_read_off_the_home_pose() {
    assert_eq!(built_in().hexapod.assembly(), AssemblyMode::PlatformBelowBase);
    assert_eq!(turned_about_x().hexapod.assembly(), AssemblyMode::PlatformAboveBase);
    assert_eq!(genhexkins_style().hexapod.assembly(), AssemblyMode::PlatformAboveBase);
}

/// Every workspace pose round-trips from a warm start 1 mm / 0.01 rad away, with no refusal.
#[test]
fn round_trip_over_ten_thousand_poses_on_every_machine() {
    for m in machines() {
        let mut rng = Pcg64::seed_from_u64(31);
        let (mut worst_p, mut worst_a, mut smallest_ratio, mut refusals) = (0.0_f64, 0.0_f64, 1.0_f64, 0);
        for _ in 0..10_000 {
            let pose = m.workspace.random_pose(&mut rng);
            let lengths = strut_lengths_mm(&m.hexapod, &pose);
            let warm = pose.displaced(&Vector3::new(0.6, -0.5, 0.6), &Vector3::new(0.006, 0.005, -0.006));
            match forward(&m.hexapod, &lengths, &warm) {
                Ok(sol) => {
                    let (dp, da) = sol.pose.distance_to(&pose);
                    worst_p = worst_p.max(dp);
                    worst_a = worst_a.max(da);
                    smallest_ratio = smallest_ratio.min(sol.conditioning.hadamard_ratio);
                    assert!(sol.iterations <= 3, "{}: {} iterations", m.name, sol.iterations);
                }
                Err(e) => {
                    refusals += 1;
                    println!("{}: refused {e:?}", m.name);
                }
            }
        }
        println!(
            "{}: position {worst_p:e} mm, orientation {worst_a:e} rad, smallest Hadamard ratio {smallest_ratio:.4}, {refusals} refusals of 10000",
            m.name
        );
        assert_eq!(refusals, 0, "{}", m.name);
        assert!(worst_p <= 1e-9 && worst_a <= 1e-12, "{}: {worst_p:e} mm, {worst_a:e} rad", m.name);
    }
}

/// From the home pose, every workspace pose is found (no warm start near it).
#[test]
fn cold_start_from_home_on_every_machine() {
    for m in machines() {
        let mut rng = Pcg64::seed_from_u64(32);
        let mut failures = 0;
        for _ in 0..2_000 {
            let pose = m.workspace.random_pose(&mut rng);
            match forward(&m.hexapod, &strut_lengths_mm(&m.hexapod, &pose), &m.home) {
                Ok(sol) => assert!(sol.pose.distance_to(&pose).0 < 1e-9, "{}", m.name),
                Err(_) => failures += 1,
            }
        }
        println!("{}: cold start failures {failures} of 2000", m.name);
        assert_eq!(failures, 0, "{}", m.name);
    }
}

/// The mirror image of a machine's pose (through its base plane) is refused for that machine,
/// whichever its mode.
#[test]
fn each_machine_refuses_its_own_mirror() {
    for m in machines() {
        let lengths = strut_lengths_mm(&m.hexapod, &m.home);
        // All three machines have their base joints in one horizontal plane z_b and, at home,
        // their platform joints in one horizontal plane z_j: the mirror solution through the
        // base plane has the same orientation with the joints' plane at 2 z_b − z_j.
        let zb = m.hexapod.base_joints_m()[0].z;
        let iso = m.home.isometry();
        let (t, r) = (iso.translation.vector, iso.rotation);
        let zj = m.home.transform_point(&m.hexapod.platform_joints_s()[0]).z;
        let warm_t = Vector3::new(t.x + 0.5, t.y - 0.5, t.z + 2.0 * (zb - zj) + 0.5);
        let warm = Pose::new(nalgebra::Isometry3::from_parts(warm_t.into(), r)).unwrap();
        let got = forward(&m.hexapod, &lengths, &warm);
        assert_eq!(got.map(|s| s.iterations), Err(FkError::MirrorAssembly), "{}", m.name);
    }
}

/// Near a singular configuration (yaw ±90° on the genhexkins-style machine), forward
/// kinematics from a start 1 mm / 0.01 rad away either returns the pose the lengths came
/// from, or an error: never another exact solution as success.
#[test]
fn no_branch_change_is_returned_as_success_near_singularities() {
    let m = genhexkins_style();
    let mut rng = Pcg64::seed_from_u64(33);
    let (mut ok, mut branch, mut ill, mut other, mut wrong) = (0, 0, 0, 0, 0_u32);
    let mut smallest_ok = 1.0_f64;
    let (mut lax_wrong, mut largest_lax_wrong_ratio) = (0, 0.0_f64);
    for k in 0..400 {
        let yaw = if k % 2 == 0 { 90.0 } else { -90.0 };
        let pose = Pose::from_xyz_abc_deg(
            rng.random_range(-50.0..50.0),
            rng.random_range(-50.0..50.0),
            rng.random_range(450.0..560.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            yaw + rng.random_range(-3.0..3.0),
        )
        .unwrap();
        let lengths = strut_lengths_mm(&m.hexapod, &pose);
        let dir = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let rot = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let warm = pose.displaced(&(dir.normalize() * 1.0), &(rot.normalize() * 0.01));
        match forward(&m.hexapod, &lengths, &warm) {
            Ok(sol) => {
                let (dp, da) = sol.pose.distance_to(&pose);
                if dp > 1e-6 || da > 1e-9 {
                    wrong += 1;
                    println!("wrong solution {dp:e} mm {da:e} rad, {:?}", sol.conditioning);
                } else {
                    ok += 1;
                    smallest_ok = smallest_ok.min(sol.conditioning.hadamard_ratio);
                }
            }
            Err(FkError::BranchChange { .. }) => branch += 1,
            Err(FkError::IllConditioned { .. }) => ill += 1,
            Err(e) => {
                other += 1;
                println!("{e:?}");
            }
        }
        // Without the conditioning threshold, what the sign test alone lets through: another
        // exact solution on the warm start's side (the warm start crossed the surface).
        let lax = FkOptions { min_hadamard_ratio: 0.0, ..FkOptions::default() };
        if let Ok(sol) = forward_with(&m.hexapod, &lengths, &warm, &lax)
            && sol.pose.distance_to(&pose).0 > 1e-6
        {
            lax_wrong += 1;
            largest_lax_wrong_ratio = largest_lax_wrong_ratio.max(sol.conditioning.hadamard_ratio);
        }
    }
    println!(
        "yaw ±90°: {ok} correct, {branch} branch changes, {ill} ill-conditioned, {other} other errors, {wrong} wrong; \
         smallest ratio accepted {smallest_ok:.2e}; without the threshold {lax_wrong} other solutions, ratios up to {largest_lax_wrong_ratio:.2e}"
    );
    assert_eq!(wrong, 0);
    // The threshold keeps a margin over every other solution the sign test let through.
    assert!(largest_lax_wrong_ratio < 0.5 * hexcal_core::kinematics::DEFAULT_MIN_HADAMARD_RATIO);
}

/// The Jacobian's conditioning at `pose`, from a solve that starts there.
fn conditioning_at(m: &TestMachine, pose: &Pose<f64>) -> hexcal_core::kinematics::Conditioning<f64> {
    let lax = FkOptions { min_hadamard_ratio: 0.0, ..FkOptions::default() };
    forward_with(&m.hexapod, &strut_lengths_mm(&m.hexapod, pose), pose, &lax).unwrap().conditioning
}

/// Constructed cases on both sides of the singular surface at yaw 90° of the genhexkins-style
/// machine (at x = y = 0, z = 508 mm, no tilt the Jacobian is singular exactly at C = 90°, its
/// determinant negative below and positive above; the Hadamard ratio grows by about 0.0125
/// a degree away from it).
#[test]
fn both_sides_of_a_singular_surface() {
    let m = genhexkins_style();
    let at = |yaw: f64| Pose::from_xyz_abc_deg(0.0, 0.0, 508.0, 0.0, 0.0, yaw).unwrap();
    let (below, above) = (conditioning_at(&m, &at(89.0)), conditioning_at(&m, &at(91.0)));
    assert!(!below.determinant_positive && above.determinant_positive, "{below:?} {above:?}");
    let lax = FkOptions { min_hadamard_ratio: 0.0, ..FkOptions::default() };
    let nudge = Vector3::new(0.5, -0.5, 0.5);
    // Warm starts within 0.57° (0.01 rad) of the truth, on the other side of the surface. (At
    // x = y = 0 without tilt, yaw 90° + δ and 90° − δ have the same strut lengths: a warm start
    // as far from the surface as the truth on the other side *is* at the other solution, and
    // no solver can tell them apart.)
    for (truth_yaw, warm_yaw) in [(90.3, 89.7), (89.7, 90.3), (90.5, 89.95), (89.6, 90.1), (90.05, 89.9)] {
        let truth = at(truth_yaw);
        let lengths = strut_lengths_mm(&m.hexapod, &truth);
        let warm = at(warm_yaw).displaced(&nudge, &Vector3::zeros());
        // Default options: never a pose other than the truth.
        match forward(&m.hexapod, &lengths, &warm) {
            Ok(sol) => panic!("truth {truth_yaw}°, warm {warm_yaw}°: accepted {:?}", sol.pose.abc_rad()),
            Err(e) => {
                println!("truth {truth_yaw}°, warm {warm_yaw}°: {e}");
                assert!(matches!(e, FkError::BranchChange { .. } | FkError::IllConditioned { .. }), "{e:?}");
            }
        }
        // Without the conditioning threshold the sign test alone still refuses the crossing:
        // a solution is either on the warm start's side or refused as a branch change.
        let warm_positive = conditioning_at(&m, &at(warm_yaw)).determinant_positive;
        match forward_with(&m.hexapod, &lengths, &warm, &lax) {
            Ok(sol) => {
                println!(
                    "  without the threshold: the warm start's side, yaw {:.3}°",
                    sol.pose.abc_rad().2.to_degrees()
                );
                assert_eq!(sol.conditioning.determinant_positive, warm_positive);
            }
            Err(e) => {
                println!("  without the threshold: {e}");
                assert!(matches!(e, FkError::BranchChange { .. }), "{e:?}");
            }
        }
    }
    // Away from the surface on either side, the same solves succeed from a nearby start.
    for yaw in [87.0, 93.0] {
        let truth = at(yaw);
        let warm = truth.displaced(&nudge, &Vector3::new(0.0, 0.0, 0.002));
        let sol = forward(&m.hexapod, &strut_lengths_mm(&m.hexapod, &truth), &warm).unwrap();
        assert!(sol.pose.distance_to(&truth).0 < 1e-9);
    }
}

/// A Newton iteration that jumps the singular surface: from a warm start at yaw 88.79°
/// (determinant negative) the lengths of yaw 93.3° (positive, Hadamard ratio 0.04, well
/// conditioned) are solved by the yaw-93.3° pose itself. That pose is exact, but on the other
/// branch than the warm start; it is refused. (Found by scanning truths 90.2°–94.1° against
/// warm starts 88.0°–90.0°: 51 of 1,600 pairs cross like this; the rest stay on the warm
/// start's side.)
#[test]
fn a_jump_across_the_singular_surface_is_a_branch_change() {
    let m = genhexkins_style();
    let at = |yaw: f64| Pose::from_xyz_abc_deg(0.0, 0.0, 508.0, 0.0, 0.0, yaw).unwrap();
    let truth = at(93.3);
    let warm = at(88.79).displaced(&Vector3::new(0.3, 0.2, -0.1), &Vector3::zeros());
    let lengths = strut_lengths_mm(&m.hexapod, &truth);
    let err = forward(&m.hexapod, &lengths, &warm).unwrap_err();
    match err {
        FkError::BranchChange { hadamard_ratio, .. } => {
            assert!(hadamard_ratio > hexcal_core::kinematics::DEFAULT_MIN_HADAMARD_RATIO, "{hadamard_ratio}");
        }
        other => panic!("{other:?}"),
    }
    // From the truth's own side the same lengths solve.
    let sol = forward(&m.hexapod, &lengths, &at(93.0)).unwrap();
    assert!(sol.pose.distance_to(&truth).0 < 1e-9 && sol.conditioning.determinant_positive);
}

/// Machines whose joints share centres in pairs (3-6, 6-3, 3-3): forward kinematics keeps its
/// branch and conditioning guards, and the conditioning over the workspace is measured
/// against the 6-6 machines' (docs/ACCURACY.md).
#[test]
fn machines_with_shared_joint_centres_round_trip_with_their_guards() {
    use hexcal_tests::machines::{built_in_paired, genhexkins_sample};
    for m in [built_in(), built_in_paired(false), built_in_paired(true), genhexkins_style(), genhexkins_sample()] {
        let mut rng = Pcg64::seed_from_u64(34);
        let (mut ratios, mut refusals, mut worst_p) = (Vec::new(), 0, 0.0_f64);
        for _ in 0..2_000 {
            let pose = m.workspace.random_pose(&mut rng);
            let lengths = strut_lengths_mm(&m.hexapod, &pose);
            let warm = pose.displaced(&Vector3::new(0.6, -0.5, 0.6), &Vector3::new(0.006, 0.005, -0.006));
            match forward(&m.hexapod, &lengths, &warm) {
                Ok(sol) => {
                    worst_p = worst_p.max(sol.pose.distance_to(&pose).0);
                    ratios.push(sol.conditioning.hadamard_ratio);
                }
                Err(FkError::IllConditioned { .. }) => refusals += 1,
                Err(e) => panic!("{}: {e:?}", m.name),
            }
        }
        ratios.sort_by(f64::total_cmp);
        let at_home = forward(&m.hexapod, &strut_lengths_mm(&m.hexapod, &m.home), &m.home).unwrap();
        println!(
            "{}: Hadamard ratio at home {:.3}, over 2000 workspace poses smallest {:.4}, median {:.3}; {refusals} ill-conditioned; position {worst_p:e} mm",
            m.name,
            at_home.conditioning.hadamard_ratio,
            ratios.first().copied().unwrap_or(f64::NAN),
            ratios.get(ratios.len() / 2).copied().unwrap_or(f64::NAN),
        );
        assert!(worst_p <= 1e-9, "{}: {worst_p:e}", m.name);
        assert_eq!(refusals, 0, "{}", m.name);
        // The mirror solution is still refused.
        let lengths = strut_lengths_mm(&m.hexapod, &m.home);
        let zb = m.hexapod.base_joints_m()[0].z;
        let iso = m.home.isometry();
        let zj = m.home.transform_point(&m.hexapod.platform_joints_s()[0]).z;
        let t = iso.translation.vector;
        let warm_t = Vector3::new(t.x + 0.5, t.y - 0.5, t.z + 2.0 * (zb - zj) + 0.5);
        let warm = Pose::new(nalgebra::Isometry3::from_parts(warm_t.into(), iso.rotation)).unwrap();
        assert_eq!(
            forward(&m.hexapod, &lengths, &warm).map(|s| s.iterations),
            Err(FkError::MirrorAssembly),
            "{}",
            m.name
        );
    }
}
