//! The simultaneous identification's measurement (docs/METHODS.md): a pose set over the
//! workspace, commanded with the nominal model and executed on the physical machine; at each
//! pose station 0 measures the three platform gauge points and the controller reads the six
//! displacements. In a trial every pose gets fresh strut errors (both half-strut budgets),
//! which move the platform by J⁻¹·δL while the readings stay the commanded displacements,
//! and every gauge point a fresh tracker error, as the sequential plan's home measurement.

use hexcal_core::Pose;
use hexcal_core::calibration::MeasuredPose;
use hexcal_core::kinematics::inverse;
use hexcal_core::nominal::WORKSPACE;
use nalgebra::{Matrix6, Point3, SMatrix, SVector, Vector3};
use rand::{Rng, SeedableRng};

use crate::config::{PoseDesign, SimultaneousPlan};
use crate::machine::Machine;
use crate::procedure::budget::{Beam, Clock, Draw};
use crate::procedure::physical::{PhysicalProcedure, PlanPose, ProcedureError, execute, pose_per_length};
use crate::procedure::strut_state::{JointAxes, StrutAt};

type Row = SVector<f64, 7>;
type Info = SMatrix<f64, 7, 7>;

/// Candidate commanded poses, in draw order (docs/METHODS.md, "The pose set"): a
/// `rand_pcg::Pcg64` seeded by `SeedableRng::seed_from_u64(plan.seed)`; each draw takes six
/// `random_range(lo..=hi)` values in the order x, y, z (mm), A, B, C (degrees) over
/// [`WORKSPACE`], and the pose is kept when the nominal inverse kinematics puts every strut
/// within its stroke; at most 20 draws per candidate.
fn candidates(nominal: &Machine, plan: &SimultaneousPlan) -> Vec<Pose<f64>> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(plan.seed);
    let w = WORKSPACE;
    let mut out = Vec::with_capacity(plan.candidates);
    let mut tries = 0;
    while out.len() < plan.candidates && tries < 20 * plan.candidates {
        tries += 1;
        let v = [
            rng.random_range(-w.half_x_mm..=w.half_x_mm),
            rng.random_range(-w.half_y_mm..=w.half_y_mm),
            rng.random_range(w.z_min_mm..=w.z_max_mm),
            rng.random_range(-w.tilt_deg..=w.tilt_deg),
            rng.random_range(-w.tilt_deg..=w.tilt_deg),
            rng.random_range(-w.yaw_deg..=w.yaw_deg),
        ];
        let Ok(pose) = Pose::from_xyz_abc_deg(v[0], v[1], v[2], v[3], v[4], v[5]) else { continue };
        let within = inverse(&nominal.hexapod, &pose).is_ok_and(|ik| {
            ik.displacements_mm.iter().zip(&nominal.stroke).all(|(d, s)| *d >= s.min_mm && *d <= s.max_mm)
        });
        if within {
            out.push(pose);
        }
    }
    out
}

/// Each strut's row of the identification Jacobian at `pose` on `model` (the core's
/// residual: ∂r/∂b = −u, ∂r/∂p = Rᵀu in PR, ∂r/∂L0 = −1).
fn rows(model: &Machine, pose: &Pose<f64>) -> [Row; 6] {
    let hex = &model.hexapod;
    let m_t_pr = pose.isometry() * hex.spindle_in_pr().inverse();
    core::array::from_fn(|i| {
        let p = pose.transform_point(&hex.platform_joints_s()[i]);
        let u = (p - hex.base_joints_m()[i]).normalize();
        let up = m_t_pr.rotation.inverse_transform_vector(&u);
        Row::from([-u.x, -u.y, -u.z, up.x, up.y, up.z, -1.0])
    })
}

/// The `n` poses of the greedy D-optimal design: the first is `start` (the home pose), then
/// each pick from `pool` maximises Σᵢ log det(Aᵢ + rᵢrᵢᵀ) = Σᵢ log det Aᵢ + log(1 + rᵢᵀAᵢ⁻¹rᵢ),
/// with Aᵢ started at 10⁻⁶·I so that the early picks are defined. Of candidates whose gains
/// are equal (as f64 values) the one drawn first is taken.
fn optimal(model: &Machine, start: &Pose<f64>, pool: &[Pose<f64>], n: usize) -> Vec<Pose<f64>> {
    let all_rows: Vec<[Row; 6]> = pool.iter().map(|p| rows(model, p)).collect();
    let mut info = [Info::identity() * 1e-6; 6];
    let mut taken = vec![false; pool.len()];
    let mut out = Vec::with_capacity(n);
    let add = |info: &mut [Info; 6], r: &[Row; 6]| {
        for (a, r) in info.iter_mut().zip(r) {
            *a += r * r.transpose();
        }
    };
    if n > 0 {
        add(&mut info, &rows(model, start));
        out.push(*start);
    }
    while out.len() < n {
        let inverses: Vec<Info> = info.iter().map(|a| a.try_inverse().unwrap_or_else(Info::zeros)).collect();
        let gain = |k: usize| -> f64 {
            all_rows[k].iter().zip(&inverses).map(|(r, inv)| (1.0 + (r.transpose() * inv * r)[(0, 0)]).ln()).sum()
        };
        // The first of equal gains: a later candidate replaces the best only when strictly
        // greater.
        let mut best: Option<(usize, f64)> = None;
        for k in (0..pool.len()).filter(|k| !taken[*k]) {
            let g = gain(k);
            if best.is_none_or(|(_, b)| g.total_cmp(&b).is_gt()) {
                best = Some((k, g));
            }
        }
        let Some((k, _)) = best else { break };
        taken[k] = true;
        add(&mut info, &all_rows[k]);
        out.push(pool[k]);
    }
    out
}

/// Per strut, the singular values (ascending) of the column-scaled identification Jacobian
/// of `poses` on `model`, and the right singular vector of the smallest (in the order of
/// `hexcal_core::identification::UNKNOWN_NAMES`).
#[must_use]
pub fn identifiability(model: &Machine, poses: &[Pose<f64>]) -> [([f64; 7], [f64; 7]); 6] {
    let mut info = [Info::zeros(); 6];
    for p in poses {
        for (a, r) in info.iter_mut().zip(rows(model, p)) {
            *a += r * r.transpose();
        }
    }
    info.map(|a| {
        let d = Row::from_fn(|k, _| if a[(k, k)] > 0.0 { 1.0 / a[(k, k)].sqrt() } else { 0.0 });
        let scaled = Info::from_fn(|i, j| a[(i, j)] * d[i] * d[j]);
        let (values, vectors) = hexcal_core::linalg::symmetric_eigen(&scaled);
        (values.map(|v| v.max(0.0).sqrt()), core::array::from_fn(|r| vectors[(r, 0)]))
    })
}

/// The identifiability as the terminal lines: per strut the smallest and largest scaled
/// singular value and the combination of unknowns least determined.
#[must_use]
pub fn render_identifiability(report: &[([f64; 7], [f64; 7]); 6]) -> String {
    use std::fmt::Write as _;
    let mut out = String::from(
        "Identifiability of the pose set (singular values of the column-scaled Jacobian, smallest / largest; the least determined combination):\n",
    );
    for (strut, (sigma, weakest)) in report.iter().enumerate() {
        let terms: Vec<String> = hexcal_core::identification::UNKNOWN_NAMES
            .iter()
            .zip(weakest)
            .filter(|(_, c)| c.abs() >= 0.2)
            .map(|(n, c)| format!("{c:+.2}·{n}"))
            .collect();
        let _ = writeln!(out, "  strut {strut}: {:.4} / {:.3}   {}", sigma[0], sigma[6], terms.join(" "));
    }
    out
}

/// The commanded poses of `plan` on the controller's model: the random design's first
/// `plan.poses` candidates, or the optimal design started from the controller's home pose.
#[must_use]
pub fn design(nominal: &Machine, plan: &SimultaneousPlan) -> Vec<Pose<f64>> {
    let pool = candidates(nominal, plan);
    match plan.design {
        PoseDesign::Random => pool.into_iter().take(plan.poses).collect(),
        PoseDesign::Optimal => optimal(nominal, &nominal.home, &pool, plan.poses),
    }
}

/// One executed pose: the gauge points in station 0's frame, their motion per mm of each
/// strut, their beams, and the readings.
#[derive(Clone, Debug, PartialEq)]
struct SetPose {
    gauge_meas: [Vector3<f64>; 3],
    gauge_per_mm: [[Vector3<f64>; 6]; 3],
    beams: [Beam; 3],
    displacements_mm: [f64; 6],
    struts: [StrutAt; 6],
}

/// The pose set's measurement geometry, precomputed for the trials.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseSet {
    /// The commanded poses (nominal model).
    pub commanded: Vec<Pose<f64>>,
    /// The poses the physical machine takes at the commanded displacements (S in M).
    pub physical: Vec<Pose<f64>>,
    /// Per pose, ∂pose/∂L of the physical machine: rows δt (mm) then δθ (rad, a rotation
    /// vector in M), one column per strut, per mm of strut length.
    pub per_length: Vec<Matrix6<f64>>,
    poses: Vec<SetPose>,
}

impl PoseSet {
    /// Executes `commanded` on the physical machine of `procedure`.
    ///
    /// # Errors
    /// [`ProcedureError`] naming the pose the machine cannot command or reach.
    pub fn build(procedure: &PhysicalProcedure, commanded: Vec<Pose<f64>>) -> Result<Self, ProcedureError> {
        let (nominal, truth) = (&procedure.nominal, &procedure.truth);
        let station = procedure.stations.first().ok_or(ProcedureError::Capacity {
            what: "tracker stations",
            count: 0,
            capacity: hexcal_core::calibration::MAX_STATIONS,
        })?;
        let to_meas = |p: &Point3<f64>| station.inverse_transform_point(p).coords;
        let gauge_s = truth.platform_gauge_s;
        let axes = JointAxes::of(truth);
        let mut poses = Vec::with_capacity(commanded.len());
        let (mut physical, mut per_lengths) = (Vec::new(), Vec::new());
        for (j, c) in commanded.iter().enumerate() {
            let at = PlanPose::PoseSet(j);
            let ik = inverse(&nominal.hexapod, c).map_err(|source| ProcedureError::Command { at, source })?;
            let pose = execute(nominal, truth, c, at)?;
            let per_length: Matrix6<f64> = pose_per_length(&truth.hexapod, &pose, at)?;
            let gauge_m = gauge_s.map(|g| pose.transform_point(&g));
            let rot = station.rotation.inverse();
            let gauge_per_mm = gauge_s.map(|g| {
                let arm = pose.rotation_matrix() * g.coords;
                core::array::from_fn(|i| {
                    let c = per_length.column(i);
                    rot * (Vector3::new(c[0], c[1], c[2]) + Vector3::new(c[3], c[4], c[5]).cross(&arm))
                })
            });
            let gauge_meas = gauge_m.map(|g| to_meas(&g));
            physical.push(pose);
            per_lengths.push(per_length);
            poses.push(SetPose {
                beams: gauge_meas.map(|g| Beam::to(&g)),
                gauge_meas,
                gauge_per_mm,
                displacements_mm: ik.displacements_mm,
                struts: core::array::from_fn(|i| axes.at(&truth.hexapod, &pose, i, -per_length[(2, i)])),
            });
        }
        Ok(Self { commanded, physical, per_length: per_lengths, poses })
    }

    /// Number of poses.
    #[must_use]
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether the set is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// One trial's readings into `out`, the errors drawn from `draw` in a fixed order: per
    /// pose the six strut errors, then the three gauge points' tracker errors; with the
    /// error model's effects, every strut drifted to the pose's time and station 0's scale.
    pub fn fill(&self, out: &mut Vec<MeasuredPose<f64>>, draw: &mut impl Draw) {
        out.clear();
        // A move and three readings a pose (`procedure::time`), from the start of the poses.
        let per_pose = crate::procedure::time::default_seconds(1, crate::procedure::time::POSE_SET_POINTS);
        let scale = 1.0 + draw.station_scale(0);
        for (j, p) in self.poses.iter().enumerate() {
            let clock = j as f64 * per_pose;
            draw.set_clock(Clock::Calibration(clock));
            let drift = draw.drift_mm(clock);
            let dl: [f64; 6] = core::array::from_fn(|i| draw.measured_strut_mm(&p.struts[i]) + drift);
            let platform_points = core::array::from_fn(|k| {
                let moved = p.gauge_per_mm[k].iter().zip(&dl).fold(p.gauge_meas[k] * scale, |a, (d, l)| a + d * *l);
                Point3::from(moved + draw.tracker_at(&p.beams[k], 0))
            });
            out.push(MeasuredPose { station: 0, platform_points, displacements_mm: p.displacements_mm });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::NoErrors;
    use crate::procedure::dataset::PerfectDataset;
    use hexcal_core::calibration::{DEFAULT_CAPACITY, calibrate_simultaneous};
    use hexcal_core::identification::IdentifyOptions;

    fn set_of(config: &MachineConfig, design_kind: PoseDesign) -> (PerfectDataset, PoseSet) {
        let data = PerfectDataset::build(config).unwrap();
        let mut plan = config.plan.simultaneous.clone().unwrap();
        plan.design = design_kind;
        let set = PoseSet::build(&data.procedure, design(&data.procedure.nominal, &plan)).unwrap();
        (data, set)
    }

    /// The simultaneous calibration of `set` and `data`'s frames and spindle without errors.
    fn perfect_calibration(
        data: &PerfectDataset,
        set: &PoseSet,
    ) -> hexcal_core::calibration::SimultaneousCalibration<f64> {
        let input = data.input(&mut NoErrors);
        let mut poses = Vec::new();
        set.fill(&mut poses, &mut NoErrors);
        let start = &data.procedure.nominal.hexapod;
        calibrate_simultaneous::<f64, DEFAULT_CAPACITY, 256>(&input, &poses, start, &IdentifyOptions::default())
            .unwrap()
    }

    #[test]
    fn perfect_data_returns_the_true_parameters_by_simultaneous_identification() {
        let config = MachineConfig::default();
        let (data, set) = set_of(&config, PoseDesign::Optimal);
        assert_eq!(set.len(), 60);
        assert_eq!(set.commanded[0], data.procedure.nominal.home, "the optimal design starts at home");
        let got = perfect_calibration(&data, &set);
        let want = data.procedure.truth.hexapod.to_parameters();
        let worst =
            got.calibration.hexapod.to_parameters().iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("simultaneous on the default machine, perfect data: largest parameter error {worst:.1e}");
        assert!(worst <= 1e-9, "{worst:e}");
    }

    #[test]
    fn the_optimal_design_is_better_conditioned_than_the_random_one() {
        let config = MachineConfig::default();
        let smallest = |set: &PoseSet, data: &PerfectDataset| {
            perfect_calibration(data, set)
                .identification
                .struts
                .iter()
                .map(|s| s.singular_values[0])
                .fold(f64::INFINITY, f64::min)
        };
        let (data, optimal) = set_of(&config, PoseDesign::Optimal);
        let (_, random) = set_of(&config, PoseDesign::Random);
        let (o, r) = (smallest(&optimal, &data), smallest(&random, &data));
        println!("smallest scaled singular value: optimal design {o:.4}, random {r:.4}");
        assert!(o > r, "{o} vs {r}");
    }
}
