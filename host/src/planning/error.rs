//! Why a plan search's target cannot be read, or a candidate plan cannot be placed, simulated
//! or linearised; the stage's error is the source.

use std::sync::Arc;

use crate::acceptance::AcceptanceError;
use crate::machine::MachineError;
use crate::procedure::physical::ProcedureError;
use crate::propagation::linear::LinearError;

/// Why a target or a candidate plan failed. Cloned with every screened candidate that keeps
/// it (the procedure's error, which is not `Clone`, is shared).
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanningError {
    /// The target text cannot be read.
    #[error("target `{text}`: {problem}")]
    Target {
        /// The target as the user wrote it.
        text: String,
        /// What is wrong with it.
        problem: TargetProblem,
    },
    /// The target's figure is not one of the machine file's acceptance figures.
    #[error("{0} is not an acceptance figure of this machine file (hexcal simulate prints their names)")]
    UnknownFigure(String),
    /// The linearised screening was asked for an acceptance figure's target.
    #[error("the linearised screening needs a u.GROUP target")]
    NotAGroupTarget,
    /// The linear surrogate was asked for a parameter group's target.
    #[error("a parameter group's target is screened by the law of propagation")]
    GroupTarget,
    /// A candidate puts a tracker station too close to the machine.
    #[error(
        "station {station} would stand {distance_mm:.0} mm from the machine's axis, within {clearance_mm} mm of its base joints ({base_mm:.0} mm)"
    )]
    StationTooClose {
        /// The station (0-based).
        station: usize,
        /// Its horizontal distance from the machine's axis, mm.
        distance_mm: f64,
        /// The clearance it must keep beyond the base joints, mm.
        clearance_mm: f64,
        /// The base joints' largest horizontal distance from the axis, mm.
        base_mm: f64,
    },
    /// The controller's model of the machine cannot be built.
    #[error("{0}")]
    Machine(#[from] MachineError),
    /// The plan cannot be executed on the physical machine.
    #[error("{0}")]
    Procedure(#[source] Arc<ProcedureError>),
    /// The acceptance tests cannot be planned on the machine.
    #[error("{0}")]
    Acceptance(#[from] AcceptanceError),
    /// A perturbed calibration of the linearised propagation failed.
    #[error("{0}")]
    Linear(#[from] LinearError),
}

impl From<ProcedureError> for PlanningError {
    fn from(e: ProcedureError) -> Self {
        Self::Procedure(Arc::new(e))
    }
}

/// What is wrong with a target's text.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TargetProblem {
    /// No `<=`.
    #[error("write FIGURE.STATISTIC<=VALUE UNIT, e.g. circle_XY.G_bidirectional.p95<=100um, or u.GROUP<=VALUE UNIT")]
    Form,
    /// A figure without `.STATISTIC`.
    #[error("the figure needs a statistic, .p95, .mean or .u")]
    NoStatistic,
    /// A statistic other than p95, mean or u.
    #[error("statistic `{0}` is not p95, mean or u")]
    Statistic(String),
    /// A `u.GROUP` that names no parameter group.
    #[error("group `{name}` is not one of {groups}")]
    Group {
        /// The name given.
        name: String,
        /// The groups' names, comma-separated.
        groups: String,
    },
    /// The limit is not a number.
    #[error("`{0}` is not a number")]
    Number(String),
    /// The limit's unit is none of um, mm, urad, rad (empty: no unit given).
    #[error("{}", unit_problem(.0))]
    Unit(String),
    /// A length's limit in an angle's unit, or the other way round.
    #[error("{what} is {kind}, not {unit}")]
    Kind {
        /// The figure or group.
        what: String,
        /// "an angle" or "a length".
        kind: &'static str,
        /// The unit given.
        unit: String,
    },
    /// A limit that is not positive.
    #[error("the limit must be positive")]
    NotPositive,
    /// A limit that is not finite (`1e400um`).
    #[error("the limit is not finite")]
    NotFinite,
}

/// What is wrong with the unit `unit` of a limit: none given, or not one of those known.
fn unit_problem(unit: &str) -> String {
    if unit.is_empty() {
        "no unit after the value: give a unit: um, mm, urad or rad".into()
    } else {
        format!("unit `{unit}` is not um, mm, urad or rad")
    }
}
