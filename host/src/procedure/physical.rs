//! The calibration procedure executed on the physical machine (paper step 4): physics first.
//!
//! The controller commands each pose of the plan with the nominal model; the physical machine
//! turns the commanded displacements into its own strut lengths (its true initial lengths
//! plus the displacements) and its platform goes where its true geometry puts it (forward
//! kinematics). The gauge points are where the physical struts and platform carry them; the
//! tracker measures them afterwards ([`super::measure`]). Each pose also keeps its
//! sensitivity to the strut lengths, J⁻¹, through which a trial's strut errors move it.

use hexcal_core::kinematics::{FkError, IkError, forward, inverse, lengths_and_jacobian};
use hexcal_core::{Hexapod, Pose};
use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector6};

use crate::config::{MachineConfig, Plan};
use crate::machine::Machine;
use crate::machine::plan::{PlanError, sweeps};

/// One physical sweep pose.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSample {
    /// Where the platform physically is (S in M).
    pub pose: Pose<f64>,
    /// ∂pose/∂L of the swept strut: (δt mm, δθ rad) per mm of strut length.
    pub pose_per_length: Vector6<f64>,
}

/// The plan executed on the physical machine: where everything the plan measures physically
/// is, free of error, and the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalProcedure {
    /// The physical machine (the truth the calibration should recover).
    pub truth: Machine,
    /// The nominal machine the controller commands with.
    pub nominal: Machine,
    /// Each station's frame in M (M T Meas).
    pub stations: Vec<Isometry3<f64>>,
    /// The R gauge points in M, mm.
    pub r_points_m: [Point3<f64>; 3],
    /// Worktable points in M, mm.
    pub table_m: Vec<Point3<f64>>,
    /// X-axis points in M, in the direction of +X, mm.
    pub x_axis_m: Vec<Point3<f64>>,
    /// The machine origin in M (on the table), mm.
    pub origin_m: Point3<f64>,
    /// The physical sweep poses of each strut.
    pub sweeps: Vec<Vec<SweepSample>>,
    /// The commanded (nominal-model) sweep poses of each strut.
    pub commanded_sweeps: Vec<Vec<Pose<f64>>>,
    /// Station measuring each strut's sweep.
    pub sweep_station: [usize; 6],
    /// Half-angle of each sweep's cap, degrees.
    pub cap_half_angle_deg: [f64; 6],
    /// Spindle gauge-point stops, in S, mm.
    pub spindle_s: Vec<Point3<f64>>,
    /// The physical home pose.
    pub home: Pose<f64>,
    /// ∂pose/∂L at home (J⁻¹).
    pub home_pose_per_length: Matrix6<f64>,
    /// Home repeats.
    pub home_repeats: usize,
    /// Fixture distance from the base joint, mm.
    pub gauge_fixture_mm: f64,
    /// Strut gauge-point offset from the strut axis, mm.
    pub strut_gauge_offset_mm: f64,
    /// Spindle fixture offset, mm.
    pub fixture_offset_mm: f64,
}

/// A pose of the plan, for naming where the procedure failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanPose {
    /// Pose `pose` of strut `strut`'s sweep (both from 0).
    Sweep {
        /// The swept strut (0–5).
        strut: usize,
        /// The pose within the sweep (from 0).
        pose: usize,
    },
    /// The home pose.
    Home,
    /// Pose `0` of the simultaneous identification's pose set (from 0).
    PoseSet(usize),
}

impl std::fmt::Display for PlanPose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Sweep { strut, pose } => write!(f, "sweep of strut {strut}, pose {pose}"),
            Self::Home => write!(f, "home pose"),
            Self::PoseSet(j) => write!(f, "pose {j} of the simultaneous pose set"),
        }
    }
}

/// Why the plan could not be executed on the physical machine; the core's error is the
/// source.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProcedureError {
    /// The machine description is invalid.
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// The nominal or physical geometry is not a hexapod.
    #[error("machine geometry: {0}")]
    Machine(#[from] crate::machine::MachineError),
    /// A sweep could not be planned.
    #[error("measurement plan: {0}")]
    Plan(#[from] PlanError),
    /// The nominal model cannot command a plan pose (a strut of zero length).
    #[error("physical machine: {at}: {source}")]
    Command {
        /// The pose.
        at: PlanPose,
        /// The core's error.
        #[source]
        source: IkError,
    },
    /// The physical machine does not reach a commanded pose (its forward kinematics fails).
    #[error("physical machine: {at}: {source}")]
    Reach {
        /// The pose.
        at: PlanPose,
        /// The core's error.
        #[source]
        source: FkError<f64>,
    },
    /// The physical machine's Jacobian is singular at a plan pose.
    #[error("physical machine: {at}: singular Jacobian")]
    Singular {
        /// The pose.
        at: PlanPose,
    },
    /// `plan.shared_joint_centres` is true, but no two joints of the machine share a centre.
    #[error(
        "measurement plan: plan.shared_joint_centres = true, but no two joints of the nominal machine share a centre"
    )]
    NoSharedCentre,
    /// The plan measures more of something than the calibration input holds.
    #[error("measurement plan: {count} {what}, the calibration input holds {capacity}")]
    Capacity {
        /// What is measured.
        what: &'static str,
        /// How many.
        count: usize,
        /// The capacity of the calibration input.
        capacity: usize,
    },
}

fn station_frame(s: &crate::config::Station) -> Isometry3<f64> {
    let [x, y, z] = s.position_mm;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, s.yaw_deg.to_radians()),
    )
}

/// Where the physical machine goes for pose `at` commanded on the nominal model.
pub(crate) fn execute(
    nominal: &Machine,
    truth: &Machine,
    commanded: &Pose<f64>,
    at: PlanPose,
) -> Result<Pose<f64>, ProcedureError> {
    let ik = inverse(&nominal.hexapod, commanded).map_err(|source| ProcedureError::Command { at, source })?;
    let mut lengths = *truth.hexapod.initial_lengths_mm();
    for (l, d) in lengths.iter_mut().zip(&ik.displacements_mm) {
        *l += d;
    }
    forward(&truth.hexapod, &lengths, commanded).map(|s| s.pose).map_err(|source| ProcedureError::Reach { at, source })
}

pub(crate) fn pose_per_length(
    hex: &Hexapod<f64>,
    pose: &Pose<f64>,
    at: PlanPose,
) -> Result<Matrix6<f64>, ProcedureError> {
    let (_, j) = lengths_and_jacobian(hex, pose);
    j.try_inverse().ok_or(ProcedureError::Singular { at })
}

/// The worktable points of `plan` in M: a square grid on the table (z = 0), mm.
pub(crate) fn table_points(plan: &Plan) -> Vec<Point3<f64>> {
    let n = plan.table_grid;
    let h = plan.table_half_size_mm;
    let step = if n > 1 { 2.0 * h / (n - 1) as f64 } else { 0.0 };
    let mut out = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            out.push(Point3::new(-h + step * i as f64, -h + step * j as f64, 0.0));
        }
    }
    out
}

/// The spindle gauge point's stops in S, mm: equally spaced on a circle of
/// `plan.spindle_radius_mm` about the axis, `plan.fixture_offset_mm` from the nose.
pub(crate) fn spindle_points_s(plan: &Plan) -> Vec<Point3<f64>> {
    (0..plan.spindle_points)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / plan.spindle_points as f64;
            Point3::new(plan.spindle_radius_mm * a.cos(), plan.spindle_radius_mm * a.sin(), -plan.fixture_offset_mm)
        })
        .collect()
}

/// The X-axis points in M, in the direction of +X: `plan.x_axis_points` equally spaced over
/// `plan.x_axis_length_mm` on the table at y = −350 mm.
pub(crate) fn x_axis_points(plan: &Plan) -> Vec<Point3<f64>> {
    (0..plan.x_axis_points)
        .map(|k| {
            Point3::new(
                -plan.x_axis_length_mm / 2.0 + plan.x_axis_length_mm * k as f64 / (plan.x_axis_points - 1) as f64,
                -350.0,
                0.0,
            )
        })
        .collect()
}

/// Each station's frame in M (M T Meas) of `plan`.
pub(crate) fn station_frames(plan: &Plan) -> Vec<Isometry3<f64>> {
    plan.stations.iter().map(station_frame).collect()
}

impl PhysicalProcedure {
    /// Simulates the whole plan of `config` on its physical machine.
    ///
    /// # Errors
    /// [`ProcedureError`]: an invalid machine description, a plan that cannot be made, or a
    /// plan pose the physical machine does not reach.
    pub fn build(config: &MachineConfig) -> Result<Self, ProcedureError> {
        config.validate()?;
        let nominal = Machine::controller(config)?;
        let truth = Machine::physical(config)?;
        let plan = &config.plan;
        let planned = sweeps(&nominal, plan)?;
        let mut all = Vec::with_capacity(6);
        let mut caps = [0.0; 6];
        for (s, cap) in planned.iter().zip(caps.iter_mut()) {
            *cap = s.cap_half_angle_deg;
            let mut samples = Vec::with_capacity(s.commanded.len());
            for (k, c) in s.commanded.iter().enumerate() {
                let at = PlanPose::Sweep { strut: s.strut, pose: k };
                let pose = execute(&nominal, &truth, c, at)?;
                let column = pose_per_length(&truth.hexapod, &pose, at)?.column(s.strut).into_owned();
                samples.push(SweepSample { pose, pose_per_length: column });
            }
            all.push(samples);
        }
        let home = execute(&nominal, &truth, &nominal.home, PlanPose::Home)?;
        let home_pose_per_length = pose_per_length(&truth.hexapod, &home, PlanPose::Home)?;
        let spindle_s = spindle_points_s(plan);
        let x_axis_m = x_axis_points(plan);
        Ok(Self {
            stations: station_frames(plan),
            r_points_m: plan.r_gauge_points_mm.map(|p| Point3::new(p[0], p[1], p[2])),
            table_m: table_points(plan),
            x_axis_m,
            origin_m: Point3::origin(),
            sweeps: all,
            commanded_sweeps: planned.into_iter().map(|s| s.commanded).collect(),
            sweep_station: plan.sweep_station,
            cap_half_angle_deg: caps,
            spindle_s,
            home,
            home_pose_per_length,
            home_repeats: plan.home_repeats,
            gauge_fixture_mm: plan.gauge_fixture_mm,
            strut_gauge_offset_mm: plan.strut_gauge_offset_mm,
            fixture_offset_mm: plan.fixture_offset_mm,
            truth,
            nominal,
        })
    }
}
