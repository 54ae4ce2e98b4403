//! Machines other than the built-in one, with their workspaces, for the tests that every
//! hexapod must pass.
//!
//! - [`genhexkins_style`]: the sample geometry of LinuxCNC's generalized hexapod kinematics
//!   (its `kinematics.hal`, inches) converted to mm, the platform *above* the base. The sample
//!   puts the two base joints of each pair at one point; here each pair is split ±15 mm
//!   tangentially to the base circle, each joint towards its own platform joint's side
//!   ([`genhexkins_sample`] keeps them shared).
//! - [`genhexkins_sample`], [`built_in_paired`]: machines whose joints share centres in pairs
//!   (3-6, 6-3, 3-3).
//! - [`turned_about_x`]: the built-in machine turned 180° about M's X: the same struts, the
//!   platform now above its base.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test support: failures stop loudly

use hexcal_core::hexapod::AssemblyMode;
use hexcal_core::{Hexapod, Pose, nominal};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rand::Rng;

/// A box of poses: nose position ranges (mm) and angle ranges (degrees, genhexkins A B C),
/// composed with `frame` (poses are `frame * (box pose)`).
#[derive(Clone, Copy, Debug)]
pub struct PoseBox {
    /// The frame the box is expressed in.
    pub frame: Isometry3<f64>,
    /// Centre of the nose positions in the box frame, mm.
    pub centre_mm: [f64; 3],
    /// Half-ranges of x, y, z, mm.
    pub half_mm: [f64; 3],
    /// |A|, |B| ≤ this, degrees.
    pub tilt_deg: f64,
    /// |C| ≤ this, degrees, about `yaw_centre_deg`.
    pub yaw_deg: f64,
    /// Centre of the yaw range, degrees.
    pub yaw_centre_deg: f64,
}

impl PoseBox {
    /// A pose drawn uniformly over the box.
    pub fn random_pose(&self, rng: &mut impl Rng) -> Pose<f64> {
        let mut u = |half: f64| if half > 0.0 { rng.random_range(-half..=half) } else { 0.0 };
        let [cx, cy, cz] = self.centre_mm;
        let [hx, hy, hz] = self.half_mm;
        let local = Pose::from_xyz_abc_deg(
            cx + u(hx),
            cy + u(hy),
            cz + u(hz),
            u(self.tilt_deg),
            u(self.tilt_deg),
            self.yaw_centre_deg + u(self.yaw_deg),
        )
        .unwrap();
        Pose::new_unchecked(self.frame * local.isometry())
    }
}

/// A machine under test: its model, home pose and documented workspace.
#[derive(Clone, Copy, Debug)]
pub struct TestMachine {
    /// What the machine is.
    pub name: &'static str,
    /// The kinematic model.
    pub hexapod: Hexapod<f64>,
    /// The home pose.
    pub home: Pose<f64>,
    /// The workspace the machine is documented for.
    pub workspace: PoseBox,
}

const INCH_MM: f64 = 25.4;

/// The genhexkins sample layout in mm with split base pairs (module docs): base joints in
/// the plane z = 0 of M, platform joints in the plane z = 0 of S, home with the platform
/// 20 in (508 mm) above the base and S parallel to M; initial lengths are the home lengths
/// (about 755.6 mm, the sample's 29.7466 in with the split). Workspace: ±100 mm in x and y,
/// 420–600 mm in z, ±10° tilt, ±20° yaw.
#[must_use]
pub fn genhexkins_style() -> TestMachine {
    let base_in =
        [(-22.950, 13.250), (22.950, 13.250), (22.950, 13.250), (0.0, -26.5), (0.0, -26.5), (-22.950, 13.250)];
    let platform_in =
        [(-1.0, 11.5), (1.0, 11.5), (10.459, -4.884), (9.459, -6.616), (-9.459, -6.616), (-10.459, -4.884)];
    // Along the direction of increasing angle about z: strut 0's platform joint (95°) is on
    // the decreasing side of its base pair (150°), strut 1's (85°) on the increasing side of
    // its pair (30°), and so on round.
    let split_mm = [-15.0, 15.0, -15.0, 15.0, -15.0, 15.0];
    let base: [Point3<f64>; 6] = core::array::from_fn(|i| {
        let (x, y) = base_in[i];
        let p = Vector3::new(x, y, 0.0) * INCH_MM;
        let tangent = Vector3::new(-p.y, p.x, 0.0).normalize();
        Point3::from(p + tangent * split_mm[i])
    });
    let platform = platform_in.map(|(x, y)| Point3::new(x * INCH_MM, y * INCH_MM, 0.0));
    let home = Pose::from_xyz_abc_deg(0.0, 0.0, 20.0 * INCH_MM, 0.0, 0.0, 0.0).unwrap();
    let lengths = home_lengths(&base, &platform, &home);
    let assembly = AssemblyMode::at_pose(&base, &platform, &home).unwrap();
    let hexapod = Hexapod::new(base, platform, lengths, Point3::origin(), Vector3::z(), assembly).unwrap();
    let workspace = PoseBox {
        frame: Isometry3::identity(),
        centre_mm: [0.0, 0.0, 510.0],
        half_mm: [100.0, 100.0, 90.0],
        tilt_deg: 10.0,
        yaw_deg: 20.0,
        yaw_centre_deg: 0.0,
    };
    TestMachine { name: "genhexkins-style (platform above)", hexapod, home, workspace }
}

/// The built-in machine turned 180° about M's X (module docs); its workspace is the built-in
/// workspace turned with it.
#[must_use]
pub fn turned_about_x() -> TestMachine {
    let turn = Isometry3::from_parts(
        Default::default(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 180f64.to_radians()),
    );
    let hex = nominal::hexapod::<f64>();
    let base = hex.base_joints_m().map(|b| turn * b);
    let home = Pose::new_unchecked(turn * nominal::home_pose::<f64>().isometry());
    let assembly = AssemblyMode::at_pose(&base, hex.platform_joints_s(), &home).unwrap();
    let hexapod = Hexapod::new(
        base,
        *hex.platform_joints_s(),
        *hex.initial_lengths_mm(),
        hex.spindle_nose_pr(),
        hex.spindle_axis_pr().into_inner(),
        assembly,
    )
    .unwrap();
    let w = nominal::WORKSPACE;
    let workspace = PoseBox {
        frame: turn,
        centre_mm: [0.0, 0.0, 0.5 * (w.z_min_mm + w.z_max_mm)],
        half_mm: [w.half_x_mm, w.half_y_mm, 0.5 * (w.z_max_mm - w.z_min_mm)],
        tilt_deg: w.tilt_deg,
        yaw_deg: w.yaw_deg,
        yaw_centre_deg: 0.0,
    };
    TestMachine { name: "built-in machine turned 180° about X (platform above)", hexapod, home, workspace }
}

/// The built-in machine with its documented workspace, for the same tests.
#[must_use]
pub fn built_in() -> TestMachine {
    let w = nominal::WORKSPACE;
    let workspace = PoseBox {
        frame: Isometry3::identity(),
        centre_mm: [0.0, 0.0, 0.5 * (w.z_min_mm + w.z_max_mm)],
        half_mm: [w.half_x_mm, w.half_y_mm, 0.5 * (w.z_max_mm - w.z_min_mm)],
        tilt_deg: w.tilt_deg,
        yaw_deg: w.yaw_deg,
        yaw_centre_deg: 0.0,
    };
    TestMachine {
        name: "built-in (platform below)",
        hexapod: nominal::hexapod(),
        home: nominal::home_pose(),
        workspace,
    }
}

fn home_lengths(base: &[Point3<f64>; 6], platform: &[Point3<f64>; 6], home: &Pose<f64>) -> [f64; 6] {
    core::array::from_fn(|i| (home.transform_point(&platform[i]) - base[i]).norm())
}

/// LinuxCNC's genhexkins sample exactly as published (its `kinematics.hal` in inches,
/// converted to mm): base joints 1 and 2, 3 and 4, 5 and 0 share a centre (a 3-6 layout),
/// platform above, home 20 in above the base with S parallel to M. Same workspace as
/// [`genhexkins_style`].
#[must_use]
pub fn genhexkins_sample() -> TestMachine {
    let base_in =
        [(-22.950, 13.250), (22.950, 13.250), (22.950, 13.250), (0.0, -26.5), (0.0, -26.5), (-22.950, 13.250)];
    let platform_in =
        [(-1.0, 11.5), (1.0, 11.5), (10.459, -4.884), (9.459, -6.616), (-9.459, -6.616), (-10.459, -4.884)];
    let base = base_in.map(|(x, y)| Point3::new(x * INCH_MM, y * INCH_MM, 0.0));
    let platform = platform_in.map(|(x, y)| Point3::new(x * INCH_MM, y * INCH_MM, 0.0));
    let home = Pose::from_xyz_abc_deg(0.0, 0.0, 20.0 * INCH_MM, 0.0, 0.0, 0.0).unwrap();
    let lengths = home_lengths(&base, &platform, &home);
    let assembly = AssemblyMode::at_pose(&base, &platform, &home).unwrap();
    let hexapod = Hexapod::new(base, platform, lengths, Point3::origin(), Vector3::z(), assembly).unwrap();
    TestMachine { name: "genhexkins sample (3-6, as published)", hexapod, home, ..genhexkins_style() }
}

/// The built-in machine with its platform joints merged in pairs at the pairs' mean angle
/// (struts 1 and 2 at 60°, 3 and 4 at 180°, 5 and 0 at 300°): a 6-3 layout. With `base_pairs`
/// its base joints are merged too (struts 0 and 1 at 0°, 2 and 3 at 120°, 4 and 5 at 240°):
/// the 3-3 octahedral layout. Home and workspace as the built-in machine's.
#[must_use]
pub fn built_in_paired(base_pairs: bool) -> TestMachine {
    let at = |r: f64, h: f64, deg: f64| Point3::new(r * deg.to_radians().cos(), r * deg.to_radians().sin(), h);
    let p = |deg| at(nominal::PLATFORM_RADIUS_MM, nominal::PLATFORM_HEIGHT_MM, deg);
    let platform = [p(300.0), p(60.0), p(60.0), p(180.0), p(180.0), p(300.0)];
    let built = built_in();
    let base = if base_pairs {
        let b = |deg| at(nominal::BASE_RADIUS_MM, nominal::BASE_HEIGHT_MM, deg);
        [b(0.0), b(0.0), b(120.0), b(120.0), b(240.0), b(240.0)]
    } else {
        *built.hexapod.base_joints_m()
    };
    let lengths = home_lengths(&base, &platform, &built.home);
    let assembly = AssemblyMode::at_pose(&base, &platform, &built.home).unwrap();
    let hexapod = Hexapod::new(base, platform, lengths, Point3::origin(), Vector3::z(), assembly).unwrap();
    let name = if base_pairs { "built-in as 3-3 (octahedral)" } else { "built-in as 6-3" };
    TestMachine { name, hexapod, ..built }
}
