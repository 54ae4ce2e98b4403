//! `--export-dataset`: the perfect dataset, the true parameters and the budget as JSON, so
//! that any other tool can run the same calibration on identical data (schema in
//! `docs/OUTPUT.md`).

use std::path::Path;

use hexcal_core::calibration::{DefaultCalibrationInput, Measured};
use nalgebra::Point3;
use serde::Serialize;

use crate::config::{Budget, MachineConfig};
use crate::output::error::OutputError;
use crate::procedure::budget::NoErrors;
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::procedure::poseset::PoseSet;
use crate::program::intake::dataset::{
    DatasetHome, DatasetPoint, DatasetPose, DatasetReadings, DatasetSpindle, DatasetSweep,
};

fn xyz(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn point(m: &Measured<f64>) -> DatasetPoint {
    DatasetPoint { station: usize::from(m.station), xyz_mm: xyz(&m.point) }
}

#[derive(Serialize)]
struct Dataset<'a> {
    schema: &'static str,
    units: &'static str,
    machine: &'a str,
    #[serde(flatten)]
    readings: DatasetReadings,
    true_parameters: Vec<(String, f64)>,
    /// The machine file's model (the controller's during the measurement), whose inverse
    /// kinematics of the commanded poses gives the displacement readings.
    nominal_parameters: Vec<(String, f64)>,
    budget: &'a Budget,
    procedure: Procedure,
}

/// A pose as the genhexkins world coordinates: nose position (mm) and A, B, C (degrees).
#[derive(Serialize)]
struct PoseXyzAbc {
    xyz_mm: [f64; 3],
    abc_deg: [f64; 3],
}

fn pose(p: &hexcal_core::Pose<f64>) -> PoseXyzAbc {
    let (a, b, c) = p.abc_rad();
    PoseXyzAbc {
        xyz_mm: xyz(&Point3::from(p.position_mm())),
        abc_deg: [a.to_degrees(), b.to_degrees(), c.to_degrees()],
    }
}

/// One sweep pause as the machine made it.
#[derive(Serialize)]
struct SweepPause {
    commanded: PoseXyzAbc,
    physical: PoseXyzAbc,
    /// ∂pose/∂L of the held strut: δt (mm) and δθ (rad, rotation vector in M) per mm.
    pose_per_length: [f64; 6],
}

/// Everything the error model needs beyond the readings (schema 2): where the stations and
/// the features are, the commanded and physical poses, and how the strut errors move them.
#[derive(Serialize)]
struct Procedure {
    /// Each station's frame in M: the point p_meas maps to p_M = R·p_meas + t.
    stations: Vec<StationFrame>,
    r_gauge_points_m_mm: [[f64; 3]; 3],
    table_points_m_mm: Vec<[f64; 3]>,
    x_axis_points_m_mm: Vec<[f64; 3]>,
    origin_m_mm: [f64; 3],
    /// The strut held at fixed length in sweep s is strut s; its commanded length is its
    /// nominal initial length (the controller holds displacement 0).
    held_length_commanded_mm: [f64; 6],
    sweep_station: [usize; 6],
    sweeps: Vec<Vec<SweepPause>>,
    /// The true machine's platform gauge points in S, mm.
    platform_gauge_points_s_mm: [[f64; 3]; 3],
    /// The spindle gauge point's stops in S, mm.
    spindle_points_s_mm: Vec<[f64; 3]>,
    home_commanded: PoseXyzAbc,
    home_physical: PoseXyzAbc,
    /// ∂pose/∂L at home, rows δt (mm) then δθ (rad), one column per strut.
    home_pose_per_length: [[f64; 6]; 6],
    home_repeats: usize,
    gauge_fixture_mm: f64,
    strut_gauge_offset_mm: f64,
    fixture_offset_mm: f64,
    /// The simultaneous identification's pose set (schema 3); absent without one.
    pose_set: Option<PoseSetProcedure>,
}

/// The pose set as the machine made it: every pose measured by `station`.
#[derive(Serialize)]
struct PoseSetProcedure {
    station: usize,
    poses: Vec<SetPause>,
}

/// One pose of the set.
#[derive(Serialize)]
struct SetPause {
    commanded: PoseXyzAbc,
    /// The six displacement readings: the commanded displacements (nominal inverse
    /// kinematics), mm.
    displacements_mm: [f64; 6],
    physical: PoseXyzAbc,
    /// ∂pose/∂L of the physical machine, rows δt (mm) then δθ (rad), one column per strut.
    pose_per_length: [[f64; 6]; 6],
}

fn m6(m: &nalgebra::Matrix6<f64>) -> [[f64; 6]; 6] {
    core::array::from_fn(|r| core::array::from_fn(|c| m[(r, c)]))
}

fn pose_set_procedure(set: &PoseSet, readings: &[DatasetPose]) -> PoseSetProcedure {
    let poses = set
        .commanded
        .iter()
        .zip(&set.physical)
        .zip(&set.per_length)
        .zip(readings)
        .map(|(((c, p), j), r)| SetPause {
            commanded: pose(c),
            displacements_mm: r.displacements_mm,
            physical: pose(p),
            pose_per_length: m6(j),
        })
        .collect();
    PoseSetProcedure { station: 0, poses }
}

#[derive(Serialize)]
struct StationFrame {
    rotation: [[f64; 3]; 3],
    translation_mm: [f64; 3],
}

fn procedure(data: &PerfectDataset, pose_set: Option<PoseSetProcedure>) -> Procedure {
    let p = &data.procedure;
    let pts = |v: &[Point3<f64>]| v.iter().map(xyz).collect();
    Procedure {
        stations: p
            .stations
            .iter()
            .map(|s| {
                let r = s.rotation.to_rotation_matrix().into_inner();
                StationFrame {
                    rotation: core::array::from_fn(|i| core::array::from_fn(|j| r[(i, j)])),
                    translation_mm: s.translation.vector.into(),
                }
            })
            .collect(),
        r_gauge_points_m_mm: p.r_points_m.map(|q| xyz(&q)),
        table_points_m_mm: pts(&p.table_m),
        x_axis_points_m_mm: pts(&p.x_axis_m),
        origin_m_mm: xyz(&p.origin_m),
        held_length_commanded_mm: *p.nominal.hexapod.initial_lengths_mm(),
        sweep_station: p.sweep_station,
        sweeps: p
            .sweeps
            .iter()
            .zip(&p.commanded_sweeps)
            .map(|(samples, commanded)| {
                samples
                    .iter()
                    .zip(commanded)
                    .map(|(s, c)| SweepPause {
                        commanded: pose(c),
                        physical: pose(&s.pose),
                        pose_per_length: s.pose_per_length.into(),
                    })
                    .collect()
            })
            .collect(),
        platform_gauge_points_s_mm: p.truth.platform_gauge_s.map(|q| xyz(&q)),
        spindle_points_s_mm: pts(&p.spindle_s),
        home_commanded: pose(&p.nominal.home),
        home_physical: pose(&p.home),
        home_pose_per_length: m6(&p.home_pose_per_length),
        home_repeats: p.home_repeats,
        gauge_fixture_mm: p.gauge_fixture_mm,
        strut_gauge_offset_mm: p.strut_gauge_offset_mm,
        fixture_offset_mm: p.fixture_offset_mm,
        pose_set,
    }
}

fn dataset<'a>(
    config: &'a MachineConfig,
    input: &DefaultCalibrationInput<f64>,
    data: &PerfectDataset,
    set: Option<&PoseSet>,
    nominal: &[f64],
) -> Dataset<'a> {
    let truth = data.procedure.truth.hexapod.to_parameters();
    let mut readings = readings(input);
    if let Some(set) = set {
        let mut poses = Vec::new();
        set.fill(&mut poses, &mut NoErrors);
        readings.poses = poses
            .iter()
            .map(|m| DatasetPose {
                station: usize::from(m.station),
                platform_points_mm: m.platform_points.map(|q| xyz(&q)),
                displacements_mm: m.displacements_mm,
            })
            .collect();
    }
    let pose_set = set.map(|s| pose_set_procedure(s, &readings.poses));
    Dataset {
        schema: "hexcal-dataset/3",
        units: "mm; every point in the frame of the station that measured it",
        machine: &config.name,
        readings,
        true_parameters: truth.iter().enumerate().map(|(i, v)| (crate::machine::params::name(i), *v)).collect(),
        nominal_parameters: nominal.iter().enumerate().map(|(i, v)| (crate::machine::params::name(i), *v)).collect(),
        budget: &config.budget,
        procedure: procedure(data, pose_set),
    }
}

/// The readings of `input`, step by step.
fn readings(input: &DefaultCalibrationInput<f64>) -> DatasetReadings {
    DatasetReadings {
        stations_r_gauge_points_mm: input.stations.iter().map(|s| s.map(|p| xyz(&p))).collect(),
        table_points: input.table_points.iter().map(point).collect(),
        x_axis_points: input.x_axis_points.iter().map(point).collect(),
        origin: input.origin.as_ref().map(point),
        sweeps: input
            .sweeps
            .iter()
            .map(|s| {
                s.iter()
                    .map(|p| DatasetSweep {
                        station: usize::from(p.station),
                        strut_points_mm: p.strut_points.map(|q| xyz(&q)),
                        platform_points_mm: p.platform_points.map(|q| xyz(&q)),
                    })
                    .collect()
            })
            .collect(),
        spindle: input.spindle.as_ref().map(|s| DatasetSpindle {
            station: usize::from(s.station),
            platform_points_mm: s.platform_points.map(|q| xyz(&q)),
            gauge_points_mm: s.gauge_points.iter().map(xyz).collect(),
            fixture_offset_mm: s.fixture_offset_mm,
        }),
        home: input
            .home
            .iter()
            .map(|h| DatasetHome {
                station: usize::from(h.station),
                platform_points_mm: h.platform_points.map(|q| xyz(&q)),
            })
            .collect(),
        poses: Vec::new(),
    }
}

/// Why the perfect dataset could not be exported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The perfect dataset cannot be built.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Writes the perfect dataset of `config` to `path`, with its pose set when the machine file
/// has one.
///
/// # Errors
/// [`ExportError`]: a dataset or pose set that cannot be built, or a file that cannot be
/// written.
pub fn write_dataset(config: &MachineConfig, path: &Path) -> Result<(), ExportError> {
    let data = PerfectDataset::build(config)?;
    let input = data.input(&mut NoErrors);
    let set = match config.plan.simultaneous {
        Some(_) => Some(PoseSet::build(&data.procedure, crate::program::poses::pose_set_commanded(config)?)?),
        None => None,
    };
    let nominal = crate::machine::Machine::controller(config).map_err(ProcedureError::from)?.hexapod.to_parameters();
    let json = dataset(config, &input, &data, set.as_ref(), &nominal);
    crate::output::raw::write_json(path, &json)?;
    Ok(())
}
