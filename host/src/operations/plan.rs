//! The `plan` operations: the measurement program of a machine file written as files (stops,
//! named points, LinuxCNC G-code), and a simulated tracker export of it, the program run on
//! the true machine with the budget's errors of one Monte Carlo trial (docs/MEASUREMENTS.md);
//! [`optimise`], the search for the cheapest plan that meets a target, and [`sensitivity`],
//! what a target figure owes to each group of error inputs (docs/PLANNING.md).

pub mod optimise;
pub mod sensitivity;

use std::path::PathBuf;

use rand::SeedableRng;
use rand::seq::SliceRandom;

use crate::config::MachineConfig;
use crate::output::error::OutputError;
use crate::output::program::{gcode, measurements_csv, points_csv, stops_csv};
use crate::output::rundir::write_atomic;
use crate::procedure::budget::{Draw, NoErrors, Sampler, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::procedure::physical::ProcedureError;
use crate::procedure::poseset::PoseSet;
use crate::program::intake::Units;
use crate::program::poses::pose_set_commanded;
use crate::program::{Method, Program, Role, program_for, roles_of};
use crate::propagation::montecarlo::trial_rng;
use crate::propagation::setup::TrialSetup;

/// Fastest program feed, units per minute (100 m/min in mm: beyond any machine tool's
/// measuring moves; a larger number is a mistake, not a feed).
pub const MAX_FEED: f64 = 100_000.0;

/// Why a `plan` operation failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanOperationError {
    /// The options are out of range.
    #[error("{0}")]
    Usage(String),
    /// A feed that is not a positive feed of at most [`MAX_FEED`].
    #[error("--feed {0:e} must be a positive feed of at most {MAX_FEED} units per minute")]
    Feed(f64),
    /// A seed for a measurement without errors.
    #[error("--seed does nothing with --no-errors")]
    SeedWithoutErrors,
    /// The program cannot be made.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// A file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The target cannot be read, or a plan cannot be evaluated.
    #[error(transparent)]
    Planning(#[from] crate::planning::PlanningError),
    /// No plan of the search space meets the target (its text).
    #[error("no plan in the search space meets {0}")]
    NoPlanMeets(String),
}

/// The measurement program's files: what to write, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportRequest {
    /// The method the program serves.
    pub method: Method,
    /// Length units of the files and the G-code.
    pub units: Units,
    /// Feed of the G-code moves, units per minute.
    pub feed: f64,
    /// The output directory.
    pub out: PathBuf,
    /// Replace an earlier program's files in the output directory.
    pub force: bool,
}

/// The files [`export`] writes into its output directory.
pub const PROGRAM_FILES: [&str; 3] = ["stops.csv", "points.csv", "program.ngc"];

impl ExportRequest {
    /// Refuses a feed that is not positive or above [`MAX_FEED`], and metres: the program's
    /// G-code has millimetre (G21) and inch (G20) modes only, and a metre coordinate under
    /// G21 would send the machine a thousandth of the way.
    ///
    /// # Errors
    /// [`PlanOperationError::Feed`], [`PlanOperationError::Usage`] for `--units m`.
    pub fn check(&self) -> Result<(), PlanOperationError> {
        if self.units == Units::M {
            return Err(PlanOperationError::Usage(
                "--units m: G-code has no metre mode (G21 millimetres, G20 inches): give --units mm or --units in; nothing written"
                    .into(),
            ));
        }
        if self.feed > 0.0 && self.feed <= MAX_FEED { Ok(()) } else { Err(PlanOperationError::Feed(self.feed)) }
    }

    /// Refuses an output directory that holds an earlier program's files (or their partial
    /// files), unless `force`: checked before anything is written.
    ///
    /// # Errors
    /// [`OutputError::DirectoryInUse`] naming the files held.
    pub fn refuse_earlier_program(&self) -> Result<(), PlanOperationError> {
        let out = &self.out;
        let held: Vec<&str> = PROGRAM_FILES
            .iter()
            .copied()
            .filter(|n| out.join(n).exists() || crate::output::rundir::partial(&out.join(n)).exists())
            .collect();
        if held.is_empty() || self.force {
            return Ok(());
        }
        Err(OutputError::DirectoryInUse {
            path: out.clone(),
            holds: format!("an earlier measurement program ({})", held.join(", ")),
        }
        .into())
    }
}

/// What [`export`] wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExportedProgram {
    /// The program's stops.
    pub stops: usize,
    /// Its named points.
    pub points: usize,
}

/// Writes `stops.csv`, `points.csv` and `program.ngc` of `config`'s program for the
/// request's method into its output directory (refused when it holds an earlier program and
/// the request does not force).
///
/// # Errors
/// [`PlanOperationError`]: a refused feed, an earlier program not to be replaced, a program
/// that cannot be made, a file that cannot be written.
pub fn export(config: &MachineConfig, request: &ExportRequest) -> Result<ExportedProgram, PlanOperationError> {
    request.check()?;
    request.refuse_earlier_program()?;
    let p = program_for(config, request.method)?;
    slowest_feed_check(&p, request.units, request.feed)?;
    std::fs::create_dir_all(&request.out).map_err(OutputError::io("creating", &request.out))?;
    let files = [
        ("stops.csv", stops_csv(&p, request.units)),
        ("points.csv", points_csv(&p, request.units)),
        ("program.ngc", gcode(&p, &config.name, request.units, request.feed)),
    ];
    for (name, text) in files {
        write_atomic(&request.out.join(name), text.as_bytes())?;
    }
    Ok(ExportedProgram { stops: p.stops.len(), points: p.points().count() })
}

/// The longest program the simulated controller runs, servo ticks at 1 kHz (2²⁴, 4 h 40 min:
/// docs/FIRMWARE.md, the duration bound).
pub const CONTROLLER_MAX_TICKS: f64 = 16_777_216.0;

/// Refuses a `feed` at which the program's path alone would take longer than the controller
/// runs a program, giving the feeds it accepts.
fn slowest_feed_check(p: &Program, units: Units, feed: f64) -> Result<(), PlanOperationError> {
    let path = crate::output::program::path_length(p, units);
    let ticks = path / feed * 60_000.0;
    if ticks <= CONTROLLER_MAX_TICKS {
        return Ok(());
    }
    // The slowest accepted feed, rounded up to three significant digits.
    let slowest = path * 60_000.0 / CONTROLLER_MAX_TICKS;
    let scale = 10f64.powi(slowest.log10().floor() as i32 - 2);
    let slowest = (slowest / scale).ceil() * scale;
    Err(PlanOperationError::Usage(format!(
        "--feed {feed:e}: the program's {path:.0} {units} of path would take at least {ticks:.3e} servo ticks, and the controller runs programs of at most 2^24 = 16777216 ticks (4 h 40 min at 1 kHz; docs/FIRMWARE.md): give a feed between {slowest} and {MAX_FEED} {units} per minute; nothing written"
    )))
}

/// A simulated tracker export of the program: which program, which errors, which file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeasurementRequest {
    /// The program measured.
    pub method: Method,
    /// Seed of the errors (the Monte Carlo's trial 0 of this seed).
    pub seed: u64,
    /// Perfect measurements.
    pub no_errors: bool,
    /// Shuffle the rows from this seed.
    pub shuffle: Option<u64>,
    /// Length units of the file.
    pub units: Units,
    /// The CSV to write.
    pub out: PathBuf,
}

impl MeasurementRequest {
    /// Refuses a seed other than the default for a measurement without errors.
    ///
    /// # Errors
    /// [`PlanOperationError::SeedWithoutErrors`].
    pub fn check(&self) -> Result<(), PlanOperationError> {
        if self.no_errors && self.seed != 1 { Err(PlanOperationError::SeedWithoutErrors) } else { Ok(()) }
    }
}

/// Writes the simulated measurement of `config`'s program to the request's CSV; returns the
/// number of measured points.
///
/// # Errors
/// [`PlanOperationError`]: a program that cannot be made or run, a file that cannot be
/// written.
pub fn simulate_measurement(config: &MachineConfig, request: &MeasurementRequest) -> Result<usize, PlanOperationError> {
    request.check()?;
    let data = PerfectDataset::build(config)?;
    let setup = TrialSetup::without_tests(&data, &config.budget, Sources::All);
    let mut rng = trial_rng(request.seed, 0);
    let mut sampler = Sampler { model: &setup.model, rng: &mut rng };
    let mut rows = if request.no_errors {
        measured_rows(config, &data, request.method, &mut NoErrors)
    } else {
        measured_rows(config, &data, request.method, &mut sampler)
    }?;
    if let Some(s) = request.shuffle {
        rows.shuffle(&mut rand_pcg::Pcg64::seed_from_u64(s));
    }
    let note = if request.no_errors {
        format!("simulated measurement of {}, no errors (hexcal plan simulate)", config.name)
    } else {
        format!("simulated measurement of {}, errors from seed {} (hexcal plan simulate)", config.name, request.seed)
    };
    write_atomic(&request.out, measurements_csv(&rows, request.units, &note).as_bytes())?;
    Ok(rows.len())
}

/// The points of `method`'s program as the tracker measures them, errors from `draw`: the
/// sequential input first, then the pose set (the draw order of a Monte Carlo trial); for
/// the simultaneous program only its own points.
fn measured_rows(
    config: &MachineConfig,
    data: &PerfectDataset,
    method: Method,
    draw: &mut impl Draw,
) -> Result<Vec<(Role, usize, nalgebra::Point3<f64>)>, ProcedureError> {
    let program = program_for(config, method)?;
    let named: std::collections::BTreeSet<Role> = program.points().map(|(_, p)| p.role).collect();
    let input = data.input(draw);
    let mut rows: Vec<_> = roles_of(&input).into_iter().filter(|(role, _, _)| named.contains(role)).collect();
    if method.simultaneous() {
        let set = PoseSet::build(&data.procedure, pose_set_commanded(config)?)?;
        let mut poses = Vec::new();
        set.fill(&mut poses, draw);
        for (pose, m) in poses.iter().enumerate() {
            rows.extend(
                (0..3).map(|point| {
                    (Role::PosePlatform { pose, point }, usize::from(m.station), m.platform_points[point])
                }),
            );
        }
    }
    Ok(rows)
}
