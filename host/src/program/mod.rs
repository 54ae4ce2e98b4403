//! The measurement program: every stop of the calibration procedure in the order the operator
//! runs it, the pose the machine is commanded to (nominal model), and every point measured
//! there with its name and nominal position. The names are the contract between
//! `hexcal plan export` and `hexcal calibrate` (docs/MEASUREMENTS.md).
//!
//! Names (struts 0–5, counts from 01):
//!
//! | name | what |
//! |---|---|
//! | `ST{k}.R1` … `R3` | the R gauge points as station k measures them |
//! | `TABLE.{nn}` | worktable points |
//! | `XAXIS.{nn}` | X-axis points, in the direction of +X |
//! | `ORIGIN` | the machine origin |
//! | `SWEEP{s}.{pp}.G1`, `G2` | the two strut gauge points of strut s at sweep pose pp |
//! | `SWEEP{s}.{pp}.PR1` … `PR3` | the platform gauge points at that pose |
//! | `SPINDLE.PR1` … `PR3` | the platform gauge points while the spindle is turned |
//! | `SPINDLE.{nn}` | the spindle gauge point at stop nn |
//! | `HOME.{nn}.PR1` … `PR3` | the platform gauge points at home repeat nn |
//! | `POSE.{nn}.PR1` … `PR3` | the platform gauge points at pose nn of the pose set |

pub mod intake;
pub mod poses;

pub use poses::{Method, program_for, program_union};

use hexcal_core::Pose;
use hexcal_core::calibration::{DefaultCalibrationInput, Measured};
use hexcal_core::kinematics::inverse;
use nalgebra::Point3;

use crate::config::MachineConfig;
use crate::machine::Machine;
use crate::machine::plan::sweeps;
use crate::procedure::measure::strut_points;
use crate::procedure::physical::{PlanPose, ProcedureError, spindle_points_s, table_points, x_axis_points};

/// What one measured point is, in the calibration's terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// R gauge point `point` (0–2) as station `station` measures it.
    RGauge {
        /// The station.
        station: usize,
        /// The point (0–2).
        point: usize,
    },
    /// Worktable point `0` (from 0).
    Table(usize),
    /// X-axis point (from 0).
    XAxis(usize),
    /// The machine origin.
    Origin,
    /// Strut gauge point `gauge` (0–1) of `strut`'s sweep pose `pose` (from 0).
    StrutGauge {
        /// The swept strut.
        strut: usize,
        /// The pose within the sweep.
        pose: usize,
        /// The gauge point (0–1).
        gauge: usize,
    },
    /// Platform gauge point `point` (0–2) at `strut`'s sweep pose `pose`.
    SweepPlatform {
        /// The swept strut.
        strut: usize,
        /// The pose within the sweep.
        pose: usize,
        /// The platform gauge point (0–2).
        point: usize,
    },
    /// Platform gauge point (0–2) while the spindle is turned.
    SpindlePlatform(usize),
    /// The spindle gauge point at stop (from 0).
    Spindle(usize),
    /// Platform gauge point `point` (0–2) at home repeat `repeat` (from 0).
    Home {
        /// The repeat.
        repeat: usize,
        /// The platform gauge point (0–2).
        point: usize,
    },
    /// Platform gauge point `point` (0–2) at pose `pose` (from 0) of the simultaneous
    /// identification's pose set.
    PosePlatform {
        /// The pose of the set.
        pose: usize,
        /// The platform gauge point (0–2).
        point: usize,
    },
}

impl Role {
    /// The point's name in the program and in measurement files.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Self::RGauge { station, point } => format!("ST{station}.R{}", point + 1),
            Self::Table(i) => format!("TABLE.{:02}", i + 1),
            Self::XAxis(i) => format!("XAXIS.{:02}", i + 1),
            Self::Origin => "ORIGIN".into(),
            Self::StrutGauge { strut, pose, gauge } => format!("SWEEP{strut}.{:02}.G{}", pose + 1, gauge + 1),
            Self::SweepPlatform { strut, pose, point } => format!("SWEEP{strut}.{:02}.PR{}", pose + 1, point + 1),
            Self::SpindlePlatform(k) => format!("SPINDLE.PR{}", k + 1),
            Self::Spindle(i) => format!("SPINDLE.{:02}", i + 1),
            Self::Home { repeat, point } => format!("HOME.{:02}.PR{}", repeat + 1, point + 1),
            Self::PosePlatform { pose, point } => format!("POSE.{:02}.PR{}", pose + 1, point + 1),
        }
    }

    /// The group of points that is measured together and used together: a sweep pose, a
    /// home repeat, a station's R points; every other point is its own group.
    #[must_use]
    pub fn group(&self) -> Role {
        match *self {
            Self::RGauge { station, .. } => Self::RGauge { station, point: 0 },
            Self::StrutGauge { strut, pose, .. } | Self::SweepPlatform { strut, pose, .. } => {
                Self::SweepPlatform { strut, pose, point: 0 }
            }
            Self::SpindlePlatform(_) => Self::SpindlePlatform(0),
            Self::Home { repeat, .. } => Self::Home { repeat, point: 0 },
            Self::PosePlatform { pose, .. } => Self::PosePlatform { pose, point: 0 },
            other => other,
        }
    }
}

/// One point to measure at a stop.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedPoint {
    /// What the point is.
    pub role: Role,
    /// Its name ([`Role::name`]).
    pub name: String,
    /// Where it is on the nominal machine, in M, mm (to aim the tracker and spot a wrong
    /// target; the calibration uses only the measured values).
    pub nominal_m: Point3<f64>,
}

/// What the machine does at a stop.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The commanded pose (S in M on the nominal model: nose position, genhexkins angles).
    pub pose: Pose<f64>,
    /// The commanded strut displacements from home (nominal inverse kinematics), mm.
    pub displacements_mm: [f64; 6],
    /// The strut held at fixed length, and its commanded length (mm), for a sweep pose.
    pub held: Option<(usize, f64)>,
}

/// One stop of the program.
#[derive(Clone, Debug, PartialEq)]
pub struct Stop {
    /// Stop number, from 1, in program order.
    pub number: usize,
    /// What the operator does (one line).
    pub action: String,
    /// The station measuring at this stop.
    pub station: usize,
    /// The machine's move before the stop; `None` when it does not move.
    pub motion: Option<Motion>,
    /// The points measured at the stop.
    pub points: Vec<PlannedPoint>,
}

/// The whole measurement program of a machine file.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The stops in order.
    pub stops: Vec<Stop>,
}

impl Program {
    /// Every point of the program, in order.
    pub fn points(&self) -> impl Iterator<Item = (&Stop, &PlannedPoint)> {
        self.stops.iter().flat_map(|s| s.points.iter().map(move |p| (s, p)))
    }
}

struct Builder<'a> {
    nominal: &'a Machine,
    stops: Vec<Stop>,
}

impl Builder<'_> {
    fn stop(&mut self, action: String, station: usize, motion: Option<Motion>, points: Vec<(Role, Point3<f64>)>) {
        let points = points.into_iter().map(|(role, nominal_m)| PlannedPoint { role, name: role.name(), nominal_m });
        let number = self.stops.len() + 1;
        self.stops.push(Stop { number, action, station, motion, points: points.collect() });
    }

    fn motion(&self, pose: &Pose<f64>, held: Option<(usize, f64)>, at: PlanPose) -> Result<Motion, ProcedureError> {
        let ik = inverse(&self.nominal.hexapod, pose).map_err(|source| ProcedureError::Command { at, source })?;
        Ok(Motion { pose: *pose, displacements_mm: ik.displacements_mm, held })
    }

    fn gauge_m(&self, pose: &Pose<f64>) -> [Point3<f64>; 3] {
        self.nominal.platform_gauge_s.map(|g| pose.transform_point(&g))
    }
}

/// The measurement program of `config`: station 0 first (its R points, step 1, the sweeps it
/// measures, the spindle, the home repeats), then each further station (its R points and its
/// sweeps), so that the tracker moves once per station.
///
/// # Errors
/// [`ProcedureError`] for a machine file that is invalid or whose sweeps cannot be planned.
pub fn program(config: &MachineConfig) -> Result<Program, ProcedureError> {
    build(config, true, None)
}

/// The program with the sequential plan's sweeps, home repeats and further stations when
/// `sequential`, and the pose set's stops `poses` (commanded on the nominal model) after
/// station 0's sweeps; the frames and the spindle serve both.
fn build(config: &MachineConfig, sequential: bool, poses: Option<&[Pose<f64>]>) -> Result<Program, ProcedureError> {
    config.validate()?;
    let nominal = Machine::controller(config)?;
    let plan = &config.plan;
    let planned = if sequential { sweeps(&nominal, plan)? } else { Vec::new() };
    let mut b = Builder { nominal: &nominal, stops: Vec::new() };
    let r_m = plan.r_gauge_points_mm.map(|p| Point3::new(p[0], p[1], p[2]));
    let home = nominal.home;
    let stations = if sequential { plan.stations.len() } else { 1 };
    for station in 0..stations {
        let r = (0..3).map(|point| (Role::RGauge { station, point }, r_m[point])).collect();
        let what = if station == 0 { "set up the tracker at station" } else { "move the tracker to station" };
        b.stop(format!("{what} {station}; measure the three R gauge points"), station, None, r);
        if station == 0 {
            let mut pts: Vec<(Role, Point3<f64>)> =
                table_points(plan).into_iter().enumerate().map(|(i, p)| (Role::Table(i), p)).collect();
            pts.extend(x_axis_points(plan).into_iter().enumerate().map(|(i, p)| (Role::XAxis(i), p)));
            pts.push((Role::Origin, Point3::origin()));
            b.stop("measure the worktable, the X axis (towards +X) and the origin".into(), 0, None, pts);
        }
        for sweep in planned.iter().filter(|s| plan.sweep_station[s.strut] == station) {
            let strut = sweep.strut;
            let length = nominal.hexapod.initial_lengths_mm()[strut];
            for (pose, commanded) in sweep.commanded.iter().enumerate() {
                let motion = b.motion(commanded, Some((strut, length)), PlanPose::Sweep { strut, pose })?;
                let base = nominal.hexapod.base_joints_m()[strut];
                let joint = commanded.transform_point(&nominal.hexapod.platform_joints_s()[strut]);
                let gauges = strut_points(base, joint, plan.gauge_fixture_mm, plan.strut_gauge_offset_mm);
                let mut pts: Vec<(Role, Point3<f64>)> =
                    (0..2).map(|gauge| (Role::StrutGauge { strut, pose, gauge }, gauges[gauge])).collect();
                let g = b.gauge_m(commanded);
                pts.extend((0..3).map(|point| (Role::SweepPlatform { strut, pose, point }, g[point])));
                let action = format!("sweep of strut {strut}, pose {} of {}", pose + 1, sweep.commanded.len());
                b.stop(action, station, Some(motion), pts);
            }
        }
        if station == 0 {
            if let Some(poses) = poses {
                poses::pose_stops(&mut b, poses)?;
            }
            let motion = b.motion(&home, None, PlanPose::Home)?;
            let g = b.gauge_m(&home);
            let pts = (0..3).map(|k| (Role::SpindlePlatform(k), g[k])).collect();
            b.stop("at home: measure the platform gauge points for the spindle circle".into(), 0, Some(motion), pts);
            let stops = spindle_points_s(plan);
            for (i, p) in stops.iter().enumerate() {
                let angle = 360.0 * i as f64 / stops.len() as f64;
                let action = format!("turn the spindle by hand to {angle:.1} deg; measure its gauge point");
                b.stop(action, 0, None, vec![(Role::Spindle(i), home.transform_point(p))]);
            }
            let repeats = if sequential { plan.home_repeats } else { 0 };
            for repeat in 0..repeats {
                let motion = b.motion(&home, None, PlanPose::Home)?;
                let pts = (0..3).map(|point| (Role::Home { repeat, point }, g[point])).collect();
                let action = format!("re-home the machine (repeat {} of {})", repeat + 1, plan.home_repeats);
                b.stop(action, 0, Some(motion), pts);
            }
        }
    }
    Ok(Program { stops: b.stops })
}

/// Every point of a calibration input with its role and station, in program order: what a
/// tracker would export for that input (the inverse of [`intake::assemble`] for a full plan).
#[must_use]
pub fn roles_of(input: &DefaultCalibrationInput<f64>) -> Vec<(Role, usize, Point3<f64>)> {
    let mut out = Vec::new();
    for (station, pts) in input.stations.iter().enumerate() {
        out.extend(pts.iter().enumerate().map(|(point, p)| (Role::RGauge { station, point }, station, *p)));
    }
    let st = |m: &Measured<f64>| usize::from(m.station);
    out.extend(input.table_points.iter().enumerate().map(|(i, m)| (Role::Table(i), st(m), m.point)));
    out.extend(input.x_axis_points.iter().enumerate().map(|(i, m)| (Role::XAxis(i), st(m), m.point)));
    out.extend(input.origin.iter().map(|m| (Role::Origin, st(m), m.point)));
    for (strut, sweep) in input.sweeps.iter().enumerate() {
        for (pose, s) in sweep.iter().enumerate() {
            let station = usize::from(s.station);
            for (gauge, p) in s.strut_points.iter().enumerate() {
                out.push((Role::StrutGauge { strut, pose, gauge }, station, *p));
            }
            for (point, p) in s.platform_points.iter().enumerate() {
                out.push((Role::SweepPlatform { strut, pose, point }, station, *p));
            }
        }
    }
    if let Some(c) = &input.spindle {
        let station = usize::from(c.station);
        out.extend(c.platform_points.iter().enumerate().map(|(k, p)| (Role::SpindlePlatform(k), station, *p)));
        out.extend(c.gauge_points.iter().enumerate().map(|(i, p)| (Role::Spindle(i), station, *p)));
    }
    for (repeat, h) in input.home.iter().enumerate() {
        let station = usize::from(h.station);
        out.extend(h.platform_points.iter().enumerate().map(|(point, p)| (Role::Home { repeat, point }, station, *p)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_program_names_every_point_once_and_holds_each_strut() {
        let config = MachineConfig::default();
        let p = program(&config).unwrap();
        let names: Vec<&str> = p.points().map(|(_, q)| q.name.as_str()).collect();
        let unique: std::collections::BTreeSet<&str> = names.iter().copied().collect();
        assert_eq!(names.len(), unique.len());
        // 2 stations × 3 R + 16 + 5 + 1 + 6 × 24 × 5 + 3 + 12 + 10 × 3
        assert_eq!(names.len(), 6 + 22 + 720 + 15 + 30);
        let nominal = Machine::controller(&config).unwrap();
        for stop in &p.stops {
            if let Some(Motion { pose, held: Some((strut, length)), .. }) = &stop.motion {
                let l = hexcal_core::kinematics::strut_lengths_mm(&nominal.hexapod, pose);
                assert!((l[*strut] - length).abs() < 1e-9);
            }
        }
        assert!(unique.contains("SWEEP5.24.PR3") && unique.contains("ST1.R2") && unique.contains("HOME.10.PR1"));
    }
}
