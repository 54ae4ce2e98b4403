//! Test paths: commanded poses with the true machine's lengths and tool sensitivity at each.

use super::error::AcceptanceError;
use hexcal_core::correction::{CorrectionError, StrutCorrection};
use hexcal_core::kinematics::{
    inverse_from_lengths, lengths_and_jacobian, rotated_platform_mm, strut_lengths_turned_mm,
};
use hexcal_core::{Hexapod, Pose};
use nalgebra::{Matrix3x6, Vector3, Vector6};

use crate::config::{BallBar, CirclePlane};
use crate::machine::Machine;
use crate::procedure::budget::form::{StrutTerms, strut_terms};
use crate::procedure::budget::{Clock, Draw};
use crate::procedure::strut_state::{JointAxes, StrutAt};

/// One commanded pose of a test, with what the true machine does near it.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// The commanded pose (S parallel to M).
    pub pose: Pose<f64>,
    /// The true machine's strut lengths at that pose, mm.
    pub true_lengths_mm: [f64; 6],
    /// The tool (spindle nose) displacement per mm of each strut's length on the true
    /// machine: the translation rows of J⁻¹ at the pose.
    pub nose_per_length: Matrix3x6<f64>,
    /// The six struts there, for the physical model's repeatable errors.
    pub struts: [StrutAt; 6],
}

/// The struts of `truth` at `pose` whose J⁻¹ is `inv`.
fn struts_at(truth: &Machine, pose: &Pose<f64>, inv: &nalgebra::Matrix6<f64>) -> [StrutAt; 6] {
    let axes = JointAxes::of(truth);
    core::array::from_fn(|i| axes.at(&truth.hexapod, pose, i, -inv[(2, i)]))
}

impl PathPoint {
    pub(crate) fn new(truth: &Machine, pose: Pose<f64>) -> Result<Self, AcceptanceError> {
        let (l, j) = lengths_and_jacobian(&truth.hexapod, &pose);
        let inv = j.try_inverse().ok_or(AcceptanceError::SingularPath)?;
        let struts = struts_at(truth, &pose, &inv);
        Ok(Self { pose, true_lengths_mm: l.into(), nose_per_length: inv.fixed_rows::<3>(0).into_owned(), struts })
    }

    /// Where the true machine's spindle nose goes (in M) when `model` commands this pose:
    /// displacements from the model, the true machine's initial lengths, a strut error per
    /// strut (both half-strut budgets, [`Draw::operating_strut_mm`]), then one Newton step of the true forward
    /// kinematics from the commanded pose.
    ///
    /// # Errors
    /// A command outside the stroke.
    pub fn actual(
        &self,
        truth: &Machine,
        model: &Hexapod<f64>,
        correction: &StrutCorrection<f64>,
        draw: &mut impl Draw,
    ) -> Result<Vector3<f64>, AcceptanceError> {
        self.actual_turned(truth, &mut TurnedModel::new(model), correction, draw)
    }

    /// [`PathPoint::actual`] with the model's platform joints turned for the pose's
    /// orientation taken from `model`'s cache (formed once for a path whose poses share one
    /// orientation), bit for bit the same.
    ///
    /// # Errors
    /// A command outside the stroke.
    pub fn actual_turned(
        &self,
        truth: &Machine,
        model: &mut TurnedModel<'_>,
        correction: &StrutCorrection<f64>,
        draw: &mut impl Draw,
    ) -> Result<Vector3<f64>, AcceptanceError> {
        self.actual_formed(truth, model, correction, draw, None)
    }

    /// [`PathPoint::actual_turned`] with the joint-form terms of this pose's struts formed
    /// once per run when given (`formed`: the cone's 1 / sin of its half-angle and the terms,
    /// [`crate::procedure::budget::form::strut_terms`]), bit for bit the same.
    ///
    /// # Errors
    /// A command outside the stroke.
    #[inline(always)]
    pub fn actual_formed(
        &self,
        truth: &Machine,
        model: &mut TurnedModel<'_>,
        correction: &StrutCorrection<f64>,
        draw: &mut impl Draw,
        formed: Option<(f64, &StrutTerms)>,
    ) -> Result<Vector3<f64>, AcceptanceError> {
        let displacements_mm = model.displacements_mm(&self.pose, correction)?;
        let l0 = truth.hexapod.initial_lengths_mm();
        let machine = match formed {
            Some((inv_sin_cone, terms)) => draw.operating_struts_formed_mm(&self.struts, inv_sin_cone, terms),
            None => draw.operating_struts_mm(&self.struts),
        };
        let dl = Vector6::from_fn(|i, _| l0[i] + displacements_mm[i] + machine[i] - self.true_lengths_mm[i]);
        Ok(self.pose.position_mm() + self.nose_per_length * dl)
    }

    /// The same by the full warm-started forward kinematics, for checking the one-step model.
    ///
    /// # Errors
    /// As [`PathPoint::actual`], or a forward-kinematics failure.
    pub fn actual_exact(
        &self,
        truth: &Machine,
        model: &Hexapod<f64>,
        correction: &StrutCorrection<f64>,
        strut_error_mm: &[f64; 6],
    ) -> Result<Vector3<f64>, AcceptanceError> {
        let command = correction.command(model, &self.pose, &[correction.reference_temperature_c(); 6])?;
        let l0 = truth.hexapod.initial_lengths_mm();
        let lengths: [f64; 6] = core::array::from_fn(|i| l0[i] + command.displacements_mm[i] + strut_error_mm[i]);
        Ok(hexcal_core::kinematics::forward(&truth.hexapod, &lengths, &self.pose)?.pose.position_mm())
    }
}

/// A commanded pose with the true machine's orientation change per mm of each strut beside
/// its position sensitivity: a pose of the ISO 9283 test or of the workspace map.
#[derive(Clone, Debug, PartialEq)]
pub struct PosePoint {
    /// The pose, its true lengths and its position sensitivity.
    pub point: PathPoint,
    /// The true machine's small rotation (about M's x, y, z, rad) per mm of each strut: the
    /// rotation rows of J⁻¹ at the pose.
    pub turn_per_length: Matrix3x6<f64>,
}

impl PosePoint {
    /// Plans `pose` on the true machine.
    ///
    /// # Errors
    /// A singular Jacobian of the true machine at the pose.
    pub fn new(truth: &Machine, pose: Pose<f64>) -> Result<Self, AcceptanceError> {
        let (l, j) = lengths_and_jacobian(&truth.hexapod, &pose);
        let inv = j.try_inverse().ok_or(AcceptanceError::SingularPath)?;
        let struts = struts_at(truth, &pose, &inv);
        Ok(Self {
            point: PathPoint {
                pose,
                true_lengths_mm: l.into(),
                nose_per_length: inv.fixed_rows::<3>(0).into_owned(),
                struts,
            },
            turn_per_length: inv.fixed_rows::<3>(3).into_owned(),
        })
    }

    /// The strut-length errors of the true machine (true minus planned, mm) when `command`
    /// (the displacements `model` commands) is run with a strut error per strut ([`Draw::operating_strut_mm`]).
    pub fn length_errors(&self, truth: &Machine, displacements_mm: &[f64; 6], draw: &mut impl Draw) -> Vector6<f64> {
        let l0 = truth.hexapod.initial_lengths_mm();
        let machine = draw.operating_struts_mm(&self.point.struts);
        Vector6::from_fn(|i, _| l0[i] + displacements_mm[i] + machine[i] - self.point.true_lengths_mm[i])
    }

    /// The tool's position error (mm, in M) and orientation error (small rotation about M's
    /// axes, rad) for the strut-length errors `dl`, by one Newton step of the true forward
    /// kinematics.
    #[must_use]
    pub fn tool_error(&self, dl: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (self.point.nose_per_length * dl, self.turn_per_length * dl)
    }
}

/// The controller's model with its platform joints turned into M's axes for the orientation
/// last commanded ([`hexcal_core::kinematics::rotated_platform_mm`]): the part of inverse
/// kinematics that every pose of one orientation shares, formed again only when the
/// orientation (its unit quaternion, bit for bit) changes. A test path's poses share one.
#[derive(Clone, Debug)]
pub struct TurnedModel<'a> {
    model: &'a Hexapod<f64>,
    /// The orientation the joints are turned for, and the turned joints (mm).
    turned: Option<([u64; 4], [Vector3<f64>; 6])>,
}

impl<'a> TurnedModel<'a> {
    /// `model` with no orientation formed yet.
    #[must_use]
    pub fn new(model: &'a Hexapod<f64>) -> Self {
        Self { model, turned: None }
    }

    /// The command `correction` gives for `pose` at the reference temperature: bit for bit
    /// [`StrutCorrection::command`]'s.
    ///
    /// # Errors
    /// A pose with a zero strut length, a command outside the stroke.
    pub fn command(
        &mut self,
        pose: &Pose<f64>,
        correction: &StrutCorrection<f64>,
    ) -> Result<hexcal_core::correction::StrutCommand<f64>, AcceptanceError> {
        let lengths = strut_lengths_turned_mm(self.model, self.turned_for(pose), &pose.position_mm());
        let ik = inverse_from_lengths(self.model, lengths).map_err(CorrectionError::from)?;
        Ok(correction.command_from_ik(self.model, &ik, &[correction.reference_temperature_c(); 6])?)
    }

    /// The actuator displacements (mm from home) of [`TurnedModel::command`], bit for bit,
    /// refusing the same poses with the same errors, without the sensor values and the
    /// command's copies: the acceptance tests' per-position command. At the reference
    /// temperature the thermal term αᵢ·Lᵢ·(θ − θ_ref) is the same signed zero the full
    /// command subtracts, so it is kept as the same product.
    ///
    /// # Errors
    /// A pose with a zero strut length, a command outside the stroke.
    #[inline(always)]
    pub fn displacements_mm(
        &mut self,
        pose: &Pose<f64>,
        correction: &StrutCorrection<f64>,
    ) -> Result<[f64; 6], AcceptanceError> {
        let lengths = strut_lengths_turned_mm(self.model, self.turned_for(pose), &pose.position_mm());
        // θ − θ_ref at the reference temperature: +0 (the correction's reference is finite).
        let warmer = 0.0;
        let l0 = self.model.initial_lengths_mm();
        let alpha = correction.expansion_per_c();
        let mut d = [0.0; 6];
        let mut positive = true;
        for i in 0..6 {
            positive &= lengths[i] > 0.0;
            d[i] = lengths[i] - l0[i] - alpha[i] * lengths[i] * warmer;
        }
        let stroke = correction.stroke();
        let inside = (0..6).all(|i| !(d[i] < stroke[i].min_mm || d[i] > stroke[i].max_mm));
        if !(positive && inside) {
            // The first failure in the full command's order: a zero length, then the stroke.
            inverse_from_lengths(self.model, lengths).map_err(CorrectionError::from)?;
            for (i, (s, d)) in stroke.iter().zip(d).enumerate() {
                s.check(i, d)?;
            }
        }
        Ok(d)
    }

    /// The model's platform joints turned for `pose`'s orientation: the cached ones when the
    /// orientation is the one last formed (its unit quaternion bit for bit), formed anew
    /// otherwise (mm, in M's axes).
    #[inline(always)]
    fn turned_for(&mut self, pose: &Pose<f64>) -> &[Vector3<f64>; 6] {
        let key: [u64; 4] = pose.isometry().rotation.coords.map(f64::to_bits).into();
        if !matches!(self.turned, Some((k, _)) if k == key) {
            self.turned = Some((key, rotated_platform_mm(self.model, &pose.rotation_matrix())));
        }
        &self.turned.get_or_insert_with(|| (key, rotated_platform_mm(self.model, &pose.rotation_matrix()))).1
    }
}

/// The tests' clock (docs/ERROR_MODEL.md): seconds from the end of the calibration
/// measurement ([`Clock::Tests`]), advanced by each test as it runs; the drift components of
/// the physical error model follow it, the paper's model ignores it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TestClock {
    /// Seconds since the tests began.
    pub seconds: f64,
}

/// Seconds one direction of a circular test takes: a 150 mm-radius circle at a feed of about
/// 1 m/min (an assumption; the points of a circle share its thermal state, so G does not
/// depend on how many are read).
pub const SECONDS_PER_CIRCLE: f64 = 60.0;

impl TestClock {
    /// Sets `draw`'s clock to now, then advances by `seconds`.
    #[inline(always)]
    pub fn tick(&mut self, draw: &mut impl Draw, seconds: f64) {
        draw.set_clock(Clock::Tests(self.seconds));
        self.seconds += seconds;
    }
}

/// Seconds of one approach of a linear or pose test: a move and a reading at the
/// measurement clock's default rates.
#[must_use]
pub fn seconds_per_approach() -> f64 {
    crate::procedure::time::default_seconds(1, 1)
}

/// A test's commanded path.
#[derive(Clone, Debug, PartialEq)]
pub struct TestPath {
    /// The points, in the order the machine runs them.
    pub points: Vec<PathPoint>,
    /// For a circle: (cos θ, sin θ) of each commanded angle θ.
    pub cos_sin: Vec<(f64, f64)>,
    /// For a line: the target coordinate along the axis of each point, mm.
    pub targets_mm: Vec<f64>,
    /// The joint-form terms of each point's struts on the cone of the error model the path
    /// was formed for (its 1 / sin of the half-angle, then one [`StrutTerms`] per point), or
    /// `None` (the draws form them at every point).
    formed: Option<(f64, Vec<StrutTerms>)>,
}

fn pose_at(p: Vector3<f64>) -> Result<Pose<f64>, AcceptanceError> {
    Ok(Pose::from_xyz_abc_rad(p.x, p.y, p.z, 0.0, 0.0, 0.0)?)
}

impl TestPath {
    /// Forms the joint-form terms of every point's struts once, on the cone of 1 / sin of
    /// its half-angle `inv_sin_cone` (the physical error model's), for
    /// [`TestPath::formed_at`]: about 1.2 kB a point, the same for every trial.
    pub fn form_terms(&mut self, inv_sin_cone: f64) {
        let terms = self.points.iter().map(|p| strut_terms(&p.struts, inv_sin_cone)).collect();
        self.formed = Some((inv_sin_cone, terms));
    }

    /// Point `index`'s joint-form terms and their cone, when formed ([`TestPath::form_terms`]).
    #[inline(always)]
    #[must_use]
    pub fn formed_at(&self, index: usize) -> Option<(f64, &StrutTerms)> {
        self.formed.as_ref().and_then(|(k, terms)| terms.get(index).map(|t| (*k, t)))
    }

    /// A ball-bar circle of `points` stops starting at angle 0, counter-clockwise seen from
    /// the positive normal axis (Z for XY, X for YZ, Y for ZX) or clockwise.
    ///
    /// # Errors
    /// A singular Jacobian on the path.
    pub fn circle(
        truth: &Machine,
        test: &BallBar,
        radius_mm: f64,
        points: usize,
        clockwise: bool,
    ) -> Result<Self, AcceptanceError> {
        let c = Vector3::from(test.centre_mm);
        let (u, v) = match test.plane {
            CirclePlane::XY => (Vector3::x(), Vector3::y()),
            CirclePlane::YZ => (Vector3::y(), Vector3::z()),
            CirclePlane::ZX => (Vector3::z(), Vector3::x()),
        };
        let sign = if clockwise { -1.0 } else { 1.0 };
        let angles_rad: Vec<f64> =
            (0..points).map(|k| sign * std::f64::consts::TAU * k as f64 / points as f64).collect();
        let points = angles_rad
            .iter()
            .map(|a| PathPoint::new(truth, pose_at(c + (u * a.cos() + v * a.sin()) * radius_mm)?))
            .collect::<Result<_, _>>()?;
        let cos_sin = angles_rad.iter().map(|a| (a.cos(), a.sin())).collect();
        Ok(Self { points, cos_sin, targets_mm: Vec::new(), formed: None })
    }

    /// A linear positioning test along `axis` (0 = X, 1 = Y, 2 = Z) through `centre`: the
    /// targets `targets_mm` (increasing, [`crate::acceptance::linear_targets_mm`]) approached
    /// up then down, `runs` times (ISO 230-2's bidirectional cycle).
    ///
    /// # Errors
    /// A singular Jacobian on the path.
    pub fn line(
        truth: &Machine,
        centre: &Vector3<f64>,
        axis: usize,
        targets_mm: &[f64],
        runs: usize,
    ) -> Result<Self, AcceptanceError> {
        let n = targets_mm.len();
        let order: Vec<usize> = (0..runs).flat_map(|_| (0..n).chain((0..n).rev())).collect();
        let targets_mm: Vec<f64> = order.iter().map(|i| targets_mm[*i]).collect();
        let points = targets_mm
            .iter()
            .map(|t| {
                let mut p = *centre;
                p[axis] = *t;
                PathPoint::new(truth, pose_at(p)?)
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { points, cos_sin: Vec::new(), targets_mm, formed: None })
    }
}
