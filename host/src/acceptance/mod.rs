//! Simulated acceptance tests (paper steps 7–8): the controller drives the test path with a
//! trial's recovered model; the true machine executes the commanded strut displacements with
//! its strut errors — the machine's uncertainty applied a second time (paper §2): drawn afresh
//! at every point under the paper's error model, the trial's own machine realisation (its
//! repeatable and drifting errors, the tests on their own clock, [`TestClock`]) and fresh
//! random errors under the physical one — and the test instrument reads the result with its
//! own uncertainty.
//!
//! The physical tool position comes from one Newton step of the true machine's forward
//! kinematics from the commanded pose: the commanded and actual poses differ by the model's
//! error (tenths of a millimetre), so the step's neglected second-order term is of the order
//! of (0.3 mm)²/(1 m) ≈ 0.1 µm; `tests::one_newton_step_matches_full_forward_kinematics`
//! measures it against the full warm-started solve. The step's Jacobian depends only on the
//! true machine and the path, so it is factored once for all trials.

mod circular;
mod conditions;
mod error;
pub mod map;
mod names;
mod path;
pub mod pose;
mod positioning;
pub mod readings;

pub use circular::{CircleFigures, circle_figures};
pub use conditions::{CircleConditions, LinearConditions, PoseConditions, TestConditions, conditions};
pub use error::AcceptanceError;
pub use names::{
    AXIS_FIGURES_BEFORE_MEANS, CIRCLE_FIGURES, axis_figure_count, figure_is_signed, figure_names, figure_quantity,
    linear_targets_mm, not_run, plane_name, test_starts,
};
pub use path::{PathPoint, PosePoint, SECONDS_PER_CIRCLE, TestClock, TestPath, TurnedModel, seconds_per_approach};
pub use pose::PoseReadings;
pub use positioning::{AxisFigures, Unidirectional, axis_figures};
pub use readings::{AxisReadings, CircleReadings, Readings, axis_row, circle_row, pose_row};

use hexcal_core::Hexapod;
use hexcal_core::correction::StrutCorrection;
use nalgebra::Vector3;

use crate::config::Tests;
use crate::machine::Machine;
use crate::procedure::budget::Draw;

/// Where the true machine puts the tool for each point of `path` when `model` commands it.
///
/// # Errors
/// A command outside the stroke (the reason names the strut).
pub fn execute(
    path: &TestPath,
    truth: &Machine,
    model: &Hexapod<f64>,
    correction: &StrutCorrection<f64>,
    draw: &mut impl Draw,
) -> Result<Vec<Vector3<f64>>, AcceptanceError> {
    let angles = path.cos_sin.iter().copied().map(Some).chain(core::iter::repeat(None));
    let mut model = TurnedModel::new(model);
    path.points
        .iter()
        .zip(angles)
        .enumerate()
        .map(|(i, (p, angle))| {
            if let Some(cos_sin) = angle {
                draw.path_at(cos_sin);
            }
            p.actual_formed(truth, &mut model, correction, draw, path.formed_at(i))
        })
        .collect()
}

/// [`execute`] on the tests' clock: each point at its own time, `step_s` apart.
fn execute_timed(
    path: &TestPath,
    truth: &Machine,
    model: &Hexapod<f64>,
    correction: &StrutCorrection<f64>,
    draw: &mut impl Draw,
    clock: &mut TestClock,
    step_s: f64,
) -> Result<Vec<Vector3<f64>>, AcceptanceError> {
    let mut model = TurnedModel::new(model);
    path.points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            clock.tick(draw, step_s);
            p.actual_formed(truth, &mut model, correction, draw, path.formed_at(i))
        })
        .collect()
}

/// The acceptance tests of a machine, with everything that does not depend on the trial
/// precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Acceptance {
    /// One path per circular test and direction: (test index, clockwise, path).
    circles: Vec<(usize, bool, TestPath)>,
    /// One path per axis: the targets run up then down, `runs` times.
    axes: Vec<(usize, TestPath)>,
    /// The ISO 9283 pose test, when the machine file asks for it.
    pose_test: Option<pose::PoseTestPath>,
    /// The workspace map, when the machine file asks for it.
    map: Option<map::WorkspaceGrid>,
    config: Tests,
    correction: StrutCorrection<f64>,
}

/// The traces of one trial's circular tests, for the polar plot: per test and direction, the
/// radial deviation (reading minus nominal radius) at each commanded angle, mm.
pub type Traces = Vec<Vec<f64>>;

impl Acceptance {
    /// Plans the tests of `tests` on the physical machine `truth`.
    ///
    /// # Errors
    /// A path point where the true machine's Jacobian is singular.
    pub fn new(tests: &Tests, truth: &Machine) -> Result<Self, AcceptanceError> {
        let mut circles = Vec::new();
        for (i, b) in tests.ball_bar.iter().enumerate() {
            for clockwise in [true, false] {
                circles.push((
                    i,
                    clockwise,
                    TestPath::circle(truth, b, tests.ball_bar_radius_mm, tests.ball_bar_points, clockwise)?,
                ));
            }
        }
        let home = truth.home.position_mm();
        let axes = (0..3)
            .map(|axis| {
                let half = if axis == 2 { tests.linear_half_travel_z_mm } else { tests.linear_half_travel_mm };
                let centre = Vector3::new(0.0, 0.0, home.z);
                let targets_mm = linear_targets_mm(tests, centre[axis], half);
                TestPath::line(truth, &centre, axis, &targets_mm, tests.linear_runs).map(|p| (axis, p))
            })
            .collect::<Result<_, _>>()?;
        let correction = StrutCorrection::ideal(truth.stroke)?;
        let pose_test = tests.pose_test.as_ref().map(|t| pose::PoseTestPath::new(truth, t)).transpose()?;
        let map = tests.map.as_ref().map(|g| map::WorkspaceGrid::new(truth, g)).transpose()?;
        Ok(Self { circles, axes, pose_test, map, config: tests.clone(), correction })
    }

    /// Every strut state the tests and the map command (six per point), for checking them
    /// against the physical model's working cone.
    pub fn strut_states(&self) -> impl Iterator<Item = &crate::procedure::budget::StrutAt> {
        let paths = self.circles.iter().map(|(_, _, p)| p).chain(self.axes.iter().map(|(_, p)| p));
        let points = paths.flat_map(|p| p.points.iter());
        let poses = self.pose_test.iter().flat_map(|t| t.points()).chain(self.map.iter().flat_map(|m| m.points()));
        points.chain(poses.map(|p| &p.point)).flat_map(|p| p.struts.iter())
    }

    /// The same tests with the joint-form terms of every circle's and axis's points formed
    /// once for `model`'s cone when it is the physical error model (nothing to form under the
    /// paper's): the trials' figures bit for bit the same, each point's form evaluated
    /// from them.
    #[must_use]
    pub fn formed_for(mut self, model: &crate::procedure::budget::ErrorModel) -> Self {
        if let Some(c) = model.characters() {
            let paths = self.circles.iter_mut().map(|(_, _, p)| p).chain(self.axes.iter_mut().map(|(_, p)| p));
            for path in paths {
                path.form_terms(c.inv_sin_cone);
            }
        }
        self
    }

    /// The circular tests' nominal radius, mm.
    #[must_use]
    pub fn ball_bar_radius_mm(&self) -> f64 {
        self.config.ball_bar_radius_mm
    }

    /// The same tests without the linear positioning tests (for the throughput benchmark).
    #[must_use]
    pub fn circles_only(mut self) -> Self {
        self.axes.clear();
        self.pose_test = None;
        self.map = None;
        self
    }

    /// The same tests with only the linear positioning tests (for the per-test benchmarks).
    #[must_use]
    pub fn axes_only(mut self) -> Self {
        self.circles.clear();
        self.pose_test = None;
        self.map = None;
        self
    }

    /// The planned workspace map, if the machine file asks for one.
    #[must_use]
    pub fn map(&self) -> Option<&map::WorkspaceGrid> {
        self.map.as_ref()
    }

    /// The controller's strut-length correction the tests command through (ideal sensors,
    /// reference temperature, the machine's stroke).
    #[must_use]
    pub fn correction(&self) -> &StrutCorrection<f64> {
        &self.correction
    }

    /// The names of the figures [`Acceptance::run`] returns, in its order ([`figure_names`]).
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        figure_names(&self.config)
    }

    /// The number of figures [`Acceptance::run`] returns.
    #[must_use]
    pub fn figure_count(&self) -> usize {
        CIRCLE_FIGURES * self.config.ball_bar.len()
            + self.axes.len() * axis_figure_count(self.config.linear_targets)
            + self.pose_test.as_ref().map_or(0, |_| 5 * pose::FIGURES_PER_POSE)
    }

    /// Runs every test with the controller's `model` on the true machine, errors from `draw`.
    /// Returns the figures (order of [`figure_names`]) and, if `traces`, the circular traces.
    ///
    /// A test that cannot be run in this trial (a commanded pose outside the stroke, say) is
    /// reported as such — its figures NaN and its traces empty — and the others still run: an
    /// acceptance test that cannot be run says nothing about the calibration, so it never
    /// fails the trial ([`not_run`] counts them).
    #[must_use]
    pub fn run(
        &self,
        truth: &Machine,
        model: &Hexapod<f64>,
        draw: &mut impl Draw,
        traces: bool,
    ) -> (Vec<f64>, Option<Traces>) {
        let readings = self.readings(truth, model, draw);
        let r0 = self.config.ball_bar_radius_mm;
        let trace_out = traces.then(|| {
            let deviation = |r: &[f64]| r.iter().map(|v| v - r0).collect::<Vec<f64>>();
            readings
                .circles
                .iter()
                .flat_map(|c| match c {
                    Some(c) => [deviation(&c.r_cw_mm), deviation(&c.r_ccw_mm)],
                    None => [Vec::new(), Vec::new()],
                })
                .collect()
        });
        (self.figures(&readings), trace_out)
    }

    /// What the test instruments read when the controller's `model` runs every test on the
    /// true machine, errors from `draw` (in a fixed order: each circle clockwise then
    /// counter-clockwise — the machine's strut errors along the path, then the ball bar's
    /// reading errors —, each axis, the pose test). A test that cannot run reads `None`.
    /// The tests run on one [`TestClock`] from zero: a tick per circle, per axis point and
    /// per pose approach.
    #[must_use]
    pub fn readings(&self, truth: &Machine, model: &Hexapod<f64>, draw: &mut impl Draw) -> Readings {
        let reading = self.config.ball_bar_reading_mm;
        let mut circles = Vec::with_capacity(self.config.ball_bar.len());
        let mut clock = TestClock::default();
        for pair in self.circles.chunks(2) {
            let mut traces = Vec::with_capacity(2);
            for (test, _, path) in pair {
                clock.tick(draw, SECONDS_PER_CIRCLE);
                let centre = Vector3::from(self.config.ball_bar[*test].centre_mm);
                draw.begin_path();
                let points = execute(path, truth, model, &self.correction, draw);
                draw.end_path();
                let r: Option<Vec<f64>> = points
                    .ok()
                    .map(|points| points.iter().map(|p| (p - centre).norm() + draw.instrument_mm(reading)).collect());
                traces.push((&path.cos_sin, r));
            }
            circles.push(match traces.as_mut_slice() {
                [(a_cw, Some(r_cw)), (a_ccw, Some(r_ccw))] => Some(CircleReadings {
                    cos_sin_cw: a_cw.to_vec(),
                    r_cw_mm: std::mem::take(r_cw),
                    cos_sin_ccw: a_ccw.to_vec(),
                    r_ccw_mm: std::mem::take(r_ccw),
                }),
                _ => None,
            });
        }
        let mut axes = Vec::with_capacity(self.axes.len());
        for (axis, path) in &self.axes {
            let Ok(actual) =
                execute_timed(path, truth, model, &self.correction, draw, &mut clock, seconds_per_approach())
            else {
                axes.push(None);
                continue;
            };
            let zero = actual.first().map_or(0.0, |p| p[*axis]);
            let start = path.targets_mm.first().copied().unwrap_or(0.0);
            let measured_mm: Vec<f64> = actual
                .iter()
                .map(|p| {
                    let travel = p[*axis] - zero;
                    let bound =
                        self.config.interferometer_a_mm + self.config.interferometer_b_mm_per_m * travel.abs() / 1000.0;
                    start + travel + draw.instrument_mm(bound)
                })
                .collect();
            axes.push(Some(AxisReadings { target_mm: path.targets_mm.clone(), measured_mm }));
        }
        let pose = self.pose_test.as_ref().map(|p| p.readings(truth, model, &self.correction, draw, &mut clock).ok());
        Readings { circles, axes, pose }
    }

    /// The figures of `readings` (order of [`figure_names`]); NaN for a test that did not
    /// run.
    #[must_use]
    pub fn figures(&self, readings: &Readings) -> Vec<f64> {
        let r0 = self.config.ball_bar_radius_mm;
        let (targets, runs) = (self.config.linear_targets, self.config.linear_runs);
        let mut figures = Vec::with_capacity(self.figure_count());
        for c in &readings.circles {
            figures.extend(c.as_ref().map_or([f64::NAN; CIRCLE_FIGURES], |c| circle_row(c, r0)));
        }
        for a in &readings.axes {
            match a {
                Some(a) => figures.extend(axis_row(a, targets, runs)),
                None => figures.extend(std::iter::repeat_n(f64::NAN, axis_figure_count(targets))),
            }
        }
        match &readings.pose {
            Some(Some(p)) => figures.extend(pose_row(p)),
            Some(None) => figures.extend(std::iter::repeat_n(f64::NAN, 5 * pose::FIGURES_PER_POSE)),
            None => {}
        }
        figures
    }

    /// The machine file's tests these paths were planned for.
    #[must_use]
    pub fn tests(&self) -> &Tests {
        &self.config
    }
}

#[cfg(test)]
mod iso_examples;
#[cfg(test)]
mod tests;
