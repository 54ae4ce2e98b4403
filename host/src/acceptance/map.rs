//! The tool-tip error map over the workspace (docs/ACCEPTANCE.md, "The workspace map"): at
//! every pose of the grid, the controller commands the pose with a model and the true machine
//! executes it with fresh strut errors, by the same computation as the acceptance tests
//! ([`PosePoint`]); what is recorded is the tool's position and orientation error.

use hexcal_core::correction::StrutCorrection;
use hexcal_core::{Hexapod, Pose};
use serde::{Deserialize, Serialize};

use super::error::AcceptanceError;
use super::path::{PosePoint, TurnedModel};
use crate::config::MapGrid;
use crate::machine::Machine;
use crate::procedure::budget::Draw;

/// One pose of the grid: where it is, and the slice of the heat maps it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPose {
    /// Position of the tool (spindle nose) in M, mm.
    pub position_mm: [f64; 3],
    /// Orientation (A, B, C), degrees.
    pub orientation_deg: [f64; 3],
}

/// A grid pose the map leaves out, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExcludedPose {
    /// The pose.
    pub pose: GridPose,
    /// Why: outside the stroke or the true machine's Jacobian singular there.
    pub reason: String,
}

/// One trial's errors at one grid pose: position error (x, y, z, mm) then orientation error
/// (small rotation about M's x, y, z, rad); `None` when the model's command fails there.
pub type PoseError6 = Option<[f64; 6]>;

/// The planned map: the grid's poses on the true machine.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceGrid {
    poses: Vec<(GridPose, PosePoint)>,
    /// Grid poses left out at planning.
    pub excluded: Vec<ExcludedPose>,
    /// Trials the map comes from.
    pub trials: usize,
}

/// Every pose of `grid`, slice by slice: orientation, then height, then Y, then X.
#[must_use]
pub fn grid_poses(grid: &MapGrid) -> Vec<GridPose> {
    let mut out = Vec::with_capacity(grid.pose_count());
    for orientation_deg in grid.orientations_deg() {
        for z in &grid.z_mm {
            for y in &grid.y_mm {
                for x in &grid.x_mm {
                    out.push(GridPose { position_mm: [*x, *y, *z], orientation_deg });
                }
            }
        }
    }
    out
}

fn pose_of(g: &GridPose) -> Result<Pose<f64>, AcceptanceError> {
    let [x, y, z] = g.position_mm;
    let [a, b, c] = g.orientation_deg.map(f64::to_radians);
    Ok(Pose::from_xyz_abc_rad(x, y, z, a, b, c)?)
}

impl WorkspaceGrid {
    /// Plans `grid` on the true machine; a pose whose command by the true machine's own
    /// model is outside the stroke, or where its Jacobian is singular, is left out and listed
    /// in [`WorkspaceGrid::excluded`].
    ///
    /// # Errors
    /// A grid pose that is not a finite pose.
    pub fn new(truth: &Machine, grid: &MapGrid) -> Result<Self, AcceptanceError> {
        let correction = StrutCorrection::ideal(truth.stroke)?;
        let mut poses = Vec::new();
        let mut excluded = Vec::new();
        for g in grid_poses(grid) {
            let pose = pose_of(&g)?;
            let planned = correction
                .command(&truth.hexapod, &pose, &[correction.reference_temperature_c(); 6])
                .map_err(AcceptanceError::from)
                .and_then(|_| PosePoint::new(truth, pose));
            match planned {
                Ok(p) => poses.push((g, p)),
                Err(e) => excluded.push(ExcludedPose { pose: g, reason: e.to_string() }),
            }
        }
        Ok(Self { poses, excluded, trials: grid.trials })
    }

    /// The mapped poses, in the order of [`WorkspaceGrid::errors`].
    pub fn poses(&self) -> impl Iterator<Item = &GridPose> {
        self.poses.iter().map(|(g, _)| g)
    }

    /// The mapped poses' planned points, in the order of [`WorkspaceGrid::errors`].
    pub fn points(&self) -> impl Iterator<Item = &PosePoint> {
        self.poses.iter().map(|(_, p)| p)
    }

    /// Number of mapped poses.
    #[must_use]
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether no pose is mapped.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// One trial's tool errors at every mapped pose when `model` commands it (strut errors
    /// from `draw`, six per pose, in pose order).
    pub fn errors(
        &self,
        truth: &Machine,
        model: &Hexapod<f64>,
        correction: &StrutCorrection<f64>,
        draw: &mut impl Draw,
    ) -> Vec<PoseError6> {
        let mut turned = TurnedModel::new(model);
        // The map is the machine at the tests' start: one thermal state for every pose.
        draw.set_clock(crate::procedure::budget::Clock::Tests(0.0));
        self.poses
            .iter()
            .map(|(_, p)| {
                let displacements_mm = turned.displacements_mm(&p.point.pose, correction).ok()?;
                let dl = p.length_errors(truth, &displacements_mm, draw);
                let (position, turn) = p.tool_error(&dl);
                Some([position.x, position.y, position.z, turn.x, turn.y, turn.z])
            })
            .collect()
    }
}
