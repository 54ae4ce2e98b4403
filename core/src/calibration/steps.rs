//! The four calibration steps.

use core::fmt;

use heapless::Vec;
use nalgebra::{Isometry3, IsometryMatrix3, Point3, Vector3};

use super::input::{CalibrationInput, MAX_STATIONS, Measured, SweepPose};
use crate::fit::{
    CircleStats, ConcentricSpheres, FitError, FitStats, fit_circle, fit_concentric_spheres, fit_line, fit_plane,
    fit_sphere,
};
use crate::frame::{FrameError, frame_matrix_from_three_points, machine_frame_matrix, to_quaternion_isometry};
use crate::hexapod::{AssemblyMode, Hexapod, HexapodError, STRUTS, spindle_frame_in_pr};
use crate::real::Real;

/// Where in the procedure something happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Step {
    /// Tying a tracker station to R (step 1).
    Station(u8),
    /// The worktable plane (step 1).
    TablePlane,
    /// The X-axis line (step 1).
    XAxis,
    /// The machine origin (step 1).
    Origin,
    /// The base-joint fit of a strut's sweep (step 2).
    BaseJoint(u8),
    /// The platform-joint fit of a strut's sweep, or its PR frames (step 2).
    PlatformJoint(u8),
    /// The spindle circle (step 3).
    Spindle,
    /// The home measurements (step 4).
    Home,
    /// A measured pose of the simultaneous identification.
    Pose(u16),
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Station(s) => write!(f, "station {s}"),
            Self::TablePlane => write!(f, "worktable plane"),
            Self::XAxis => write!(f, "X axis"),
            Self::Origin => write!(f, "machine origin"),
            Self::BaseJoint(s) => write!(f, "base joint of strut {s}"),
            Self::PlatformJoint(s) => write!(f, "platform joint of strut {s}"),
            Self::Spindle => write!(f, "spindle circle"),
            Self::Home => write!(f, "home lengths"),
            Self::Pose(j) => write!(f, "measured pose {j}"),
        }
    }
}

/// Why a calibration failed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum CalibrationError<T> {
    /// A step's measurements are missing (no origin, no spindle circle, no home repeats, no
    /// station).
    MissingStep(Step),
    /// A measurement names a station that measured no R gauge points.
    UnknownStation {
        /// The step whose measurement named it.
        step: Step,
        /// The station index.
        station: u8,
    },
    /// A frame could not be built (collinear gauge points).
    Frame {
        /// The step.
        step: Step,
        /// What went wrong.
        error: FrameError<T>,
    },
    /// A fit failed (too few points, degenerate geometry, non-finite input, no convergence).
    Fit {
        /// The step.
        step: Step,
        /// What went wrong.
        error: FitError<T>,
    },
    /// The recovered parameters do not form a valid hexapod, or the home measurements put
    /// the platform joints in the base joints' plane (no assembly mode).
    Parameters(HexapodError),
    /// [`CalibrationOptions::shared`] pairs a joint with itself, with a joint out of range,
    /// or with a joint that does not name it back.
    UnpairedSharedCentre {
        /// The step of the joint.
        step: Step,
    },
    /// A step's working list outgrew its fixed capacity. The input's own capacities bound
    /// every list the steps build, so this reports a broken invariant, not bad data.
    CapacityExceeded {
        /// The step.
        step: Step,
        /// The capacity that was exceeded.
        capacity: usize,
    },
}

impl<T: fmt::Display> fmt::Display for CalibrationError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MissingStep(step) => write!(f, "no measurements for the {step}"),
            Self::UnknownStation { step, station } => {
                write!(f, "{step}: station {station} has no R gauge points")
            }
            Self::Frame { step, error } => write!(f, "{step}: {error}"),
            Self::Fit { step, error } => write!(f, "{step}: {error}"),
            Self::Parameters(e) => write!(f, "recovered parameters: {e}"),
            Self::UnpairedSharedCentre { step } => {
                write!(f, "{step}: a shared centre must pair two different joints, each naming the other")
            }
            Self::CapacityExceeded { step, capacity } => {
                write!(f, "{step}: more than {capacity} entries in a fixed-capacity list")
            }
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for CalibrationError<T> {}

/// Residuals and spreads of every step, to judge a calibration by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<T> {
    /// Worktable plane fit.
    pub table_plane: FitStats<T>,
    /// X-axis line fit.
    pub x_axis: FitStats<T>,
    /// Concentric-sphere fit about each base joint (in M).
    pub base_joints: [FitStats<T>; STRUTS],
    /// Sphere radii of the two strut gauge points about each base joint, mm.
    pub base_radii_mm: [[T; 2]; STRUTS],
    /// Concentric-sphere fit about each platform joint (in PR).
    pub platform_joints: [FitStats<T>; STRUTS],
    /// Sphere radii of the two strut gauge points about each platform joint, mm.
    pub platform_radii_mm: [[T; 2]; STRUTS],
    /// Spindle circle fit (in PR).
    pub spindle: CircleStats<T>,
    /// Spindle circle radius, mm.
    pub spindle_radius_mm: T,
    /// Largest minus smallest home length of each strut over the repeats, mm.
    pub home_range_mm: [T; STRUTS],
    /// Sample standard deviation of each strut's home lengths (0 for one repeat), mm.
    pub home_std_mm: [T; STRUTS],
}

/// A calibration's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration<T: Real> {
    /// The recovered kinematic parameters.
    pub hexapod: Hexapod<T>,
    /// R expressed in M (M T R).
    pub m_t_r: Isometry3<T>,
    /// Per-step residuals.
    pub diagnostics: Diagnostics<T>,
}

type Result<V, T> = core::result::Result<V, CalibrationError<T>>;

pub(super) struct Stations<T: Real> {
    r_t_meas: Vec<IsometryMatrix3<T>, MAX_STATIONS>,
}

impl<T: Real> Stations<T> {
    fn to_r(&self, step: Step, m: &Measured<T>) -> Result<Point3<T>, T> {
        self.r_t_meas
            .get(usize::from(m.station))
            .map(|t| t * m.point)
            .ok_or(CalibrationError::UnknownStation { step, station: m.station })
    }

    fn transform(&self, step: Step, station: u8) -> Result<&IsometryMatrix3<T>, T> {
        self.r_t_meas.get(usize::from(station)).ok_or(CalibrationError::UnknownStation { step, station })
    }

    /// R T PR from three platform gauge points measured by `station`.
    pub(super) fn platform_frame(
        &self,
        step: Step,
        station: u8,
        points: &[Point3<T>; 3],
    ) -> Result<IsometryMatrix3<T>, T> {
        let t = self.transform(step, station)?;
        let [a, b, c] = points.map(|p| t * p);
        frame_matrix_from_three_points(&a, &b, &c).map_err(|error| CalibrationError::Frame { step, error })
    }
}

/// How the joint centres are fitted in step 2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum JointFit {
    /// One concentric fit of both gauge points' spheres (one centre, two radii): better
    /// conditioned, the default.
    #[default]
    Concentric,
    /// The paper's separate fits: one sphere per gauge point, the joint at the mean of the
    /// two centres.
    Separate,
}

/// Which joints the calibration fits as one shared centre: `base[i] == Some(j)` fits base
/// joint i and base joint j as one centre to both struts' sweeps (and so for `platform`).
/// `None` everywhere (the default) fits each strut's joints to its own sweep alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SharedCentres {
    /// The base joint each base joint shares its centre with.
    pub base: [Option<usize>; STRUTS],
    /// The platform joint each platform joint shares its centre with.
    pub platform: [Option<usize>; STRUTS],
}

impl SharedCentres {
    /// The pairs a machine's own geometry shares ([`crate::hexapod::shared_centres`]): fit one
    /// centre wherever the nominal model has one.
    #[must_use]
    pub fn of<T: Real>(nominal: &Hexapod<T>) -> Self {
        let (base, platform) = crate::hexapod::shared_centres(nominal);
        Self { base, platform }
    }

    /// The first strut whose pairing is not a pair: a partner out of range, the joint itself,
    /// or a partner that does not name it back. `None` when every pairing is mutual.
    #[must_use]
    pub fn first_unpaired(&self) -> Option<(bool, usize)> {
        for (is_base, partners) in [(true, &self.base), (false, &self.platform)] {
            for (i, p) in partners.iter().enumerate() {
                if let Some(j) = *p
                    && (j == i || partners.get(j).copied().flatten() != Some(i))
                {
                    return Some((is_base, i));
                }
            }
        }
        None
    }
}

/// Options of the calibration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CalibrationOptions {
    /// How joint centres are fitted.
    pub joint_fit: JointFit,
    /// Joints fitted as one centre shared by two struts (none by default).
    pub shared: SharedCentres,
}

/// Runs the sequential calibration (paper §3) on `input` with the default options.
///
/// # Errors
/// [`CalibrationError`] naming the step that failed and why.
pub fn calibrate<T: Real, const N: usize>(input: &CalibrationInput<T, N>) -> Result<Calibration<T>, T> {
    calibrate_with(input, &CalibrationOptions::default())
}

/// Runs the sequential calibration (paper §3) on `input`.
///
/// # Errors
/// [`CalibrationError`] naming the step that failed and why.
pub fn calibrate_with<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    options: &CalibrationOptions,
) -> Result<Calibration<T>, T> {
    if let Some((base, joint)) = options.shared.first_unpaired() {
        let strut = joint as u8;
        let step = if base { Step::BaseJoint(strut) } else { Step::PlatformJoint(strut) };
        return Err(CalibrationError::UnpairedSharedCentre { step });
    }
    let stations = tie_stations(input)?;
    let (m_t_r, table_plane, x_axis) = machine_frame_in_r(input, &stations)?;
    let mut base_joints_m = [Point3::origin(); STRUTS];
    let mut platform_joints_pr = [Point3::origin(); STRUTS];
    let mut diag = empty_diagnostics(table_plane, x_axis);
    // One sweep per strut: `input.sweeps`, `base_joints_m` and `platform_joints_pr` are all
    // [_; STRUTS], so the zip visits every strut.
    let slots = base_joints_m.iter_mut().zip(platform_joints_pr.iter_mut());
    // One buffer for every strut's sweep points, filled in place: built per strut (or returned
    // by value) its 4·N points were set or copied each time.
    let mut sweep = SweepPoints::empty();
    for (strut, (b, p)) in slots.enumerate() {
        let joints = joint_centres(input, &stations, &m_t_r, strut, options, &mut sweep)?;
        *b = joints.base_m;
        *p = joints.platform_pr;
        record_joint_diagnostics(&mut diag, strut, &joints);
    }
    let (nose_pr, axis_pr) = spindle(input, &stations, &platform_joints_pr, &mut diag)?;
    let pr_t_s = spindle_frame_in_pr(&nose_pr, &axis_pr)
        .ok_or(CalibrationError::Parameters(HexapodError::DegenerateSpindleAxis))?;
    let s_t_pr = pr_t_s.inverse();
    let platform_joints_s = platform_joints_pr.map(|p| s_t_pr * p);
    let (initial, assembly) = home_lengths(input, &stations, &m_t_r, &base_joints_m, &platform_joints_pr, &mut diag)?;
    let hexapod = Hexapod::new(base_joints_m, platform_joints_s, initial, nose_pr, axis_pr.into_inner(), assembly)
        .map_err(CalibrationError::Parameters)?;
    Ok(Calibration { hexapod, m_t_r: to_quaternion_isometry(&m_t_r), diagnostics: diag })
}

pub(super) fn tie_stations<T: Real, const N: usize>(input: &CalibrationInput<T, N>) -> Result<Stations<T>, T> {
    if input.stations.is_empty() {
        return Err(CalibrationError::MissingStep(Step::Station(0)));
    }
    let mut r_t_meas = Vec::new();
    for (i, [a, b, c]) in input.stations.iter().enumerate() {
        let step = Step::Station(i as u8);
        let meas_t_r =
            frame_matrix_from_three_points(a, b, c).map_err(|error| CalibrationError::Frame { step, error })?;
        // Capacities match (MAX_STATIONS both), so the push cannot fail.
        r_t_meas
            .push(meas_t_r.inverse())
            .map_err(|_| CalibrationError::CapacityExceeded { step, capacity: MAX_STATIONS })?;
    }
    Ok(Stations { r_t_meas })
}

fn collect_in_r<T: Real, const N: usize>(
    step: Step,
    points: &[Measured<T>],
    stations: &Stations<T>,
) -> Result<Vec<Point3<T>, N>, T> {
    let mut out = Vec::new();
    for m in points {
        let p = stations.to_r(step, m)?;
        // `points` holds at most N entries, so the push cannot fail.
        out.push(p).map_err(|_| CalibrationError::CapacityExceeded { step, capacity: N })?;
    }
    Ok(out)
}

/// M T R with the plane and line fit statistics.
type MachineFrameFit<T> = (IsometryMatrix3<T>, FitStats<T>, FitStats<T>);

pub(super) fn machine_frame_in_r<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    stations: &Stations<T>,
) -> Result<MachineFrameFit<T>, T> {
    let table: Vec<Point3<T>, N> = collect_in_r(Step::TablePlane, &input.table_points, stations)?;
    let (plane, table_stats) =
        fit_plane(&table).map_err(|error| CalibrationError::Fit { step: Step::TablePlane, error })?;
    let plane = plane.oriented(&Vector3::z());
    let axis: Vec<Point3<T>, N> = collect_in_r(Step::XAxis, &input.x_axis_points, stations)?;
    let (line, axis_stats) = fit_line(&axis).map_err(|error| CalibrationError::Fit { step: Step::XAxis, error })?;
    let origin = input.origin.as_ref().ok_or(CalibrationError::MissingStep(Step::Origin))?;
    let origin = stations.to_r(Step::Origin, origin)?;
    let r_t_m = machine_frame_matrix(&plane, &line.direction, &origin)
        .map_err(|error| CalibrationError::Frame { step: Step::XAxis, error })?;
    Ok((r_t_m.inverse(), table_stats, axis_stats))
}

struct JointResult<T: Real> {
    base_m: Point3<T>,
    base_stats: FitStats<T>,
    base_radii_mm: [T; 2],
    platform_pr: Point3<T>,
    platform_stats: FitStats<T>,
    platform_radii_mm: [T; 2],
}

/// One strut's two gauge points at each sweep pose, in M and in that pose's PR.
struct SweepPoints<T: Real, const N: usize> {
    in_m: [Vec<Point3<T>, N>; 2],
    in_pr: [Vec<Point3<T>, N>; 2],
}

impl<T: Real, const N: usize> SweepPoints<T, N> {
    /// Empty lists (nothing is written until a sweep fills them).
    fn empty() -> Self {
        Self { in_m: [Vec::new(), Vec::new()], in_pr: [Vec::new(), Vec::new()] }
    }
}

/// Step 2 for one strut: one concentric fit about each joint, to the strut's own sweep or,
/// for a joint `options.shared` pairs, to both struts' sweeps.
fn joint_centres<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    stations: &Stations<T>,
    m_t_r: &IsometryMatrix3<T>,
    strut: usize,
    options: &CalibrationOptions,
    own: &mut SweepPoints<T, N>,
) -> Result<JointResult<T>, T> {
    let base_step = Step::BaseJoint(strut as u8);
    let plat_step = Step::PlatformJoint(strut as u8);
    sweep_points(input, stations, m_t_r, strut, own)?;
    let how = options.joint_fit;
    let partner = |p: &[Option<usize>; STRUTS]| p.get(strut).copied().flatten();
    let fit_err = |step| move |error| CalibrationError::Fit { step, error };
    let (base, base_stats) = match partner(&options.shared.base) {
        None => joint_fit(slices(&own.in_m), how).map_err(fit_err(base_step))?,
        Some(j) => {
            let mut other = SweepPoints::empty();
            sweep_points(input, stations, m_t_r, j, &mut other)?;
            let sets = pair_sets(strut, j, &own.in_m, &other.in_m);
            shared_fit(sets, strut < j, how).map_err(fit_err(base_step))?
        }
    };
    let (plat, platform_stats) = match partner(&options.shared.platform) {
        None => joint_fit(slices(&own.in_pr), how).map_err(fit_err(plat_step))?,
        Some(j) => {
            let mut other = SweepPoints::empty();
            sweep_points(input, stations, m_t_r, j, &mut other)?;
            let sets = pair_sets(strut, j, &own.in_pr, &other.in_pr);
            shared_fit(sets, strut < j, how).map_err(fit_err(plat_step))?
        }
    };
    Ok(JointResult {
        base_m: base.centre,
        base_stats,
        base_radii_mm: base.radii_mm,
        platform_pr: plat.centre,
        platform_stats,
        platform_radii_mm: plat.radii_mm,
    })
}

/// The strut gauge points of strut `strut`'s sweep in M and in each pose's PR, into `out`.
fn sweep_points<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    stations: &Stations<T>,
    m_t_r: &IsometryMatrix3<T>,
    strut: usize,
    out: &mut SweepPoints<T, N>,
) -> Result<(), T> {
    let base_step = Step::BaseJoint(strut as u8);
    let plat_step = Step::PlatformJoint(strut as u8);
    let sweep: &[SweepPose<T>] = input.sweeps.get(strut).map_or(&[], |s| s.as_slice());
    // Filled in place, without zeroing their capacity first.
    for set in out.in_m.iter_mut().chain(out.in_pr.iter_mut()) {
        set.clear();
    }
    let full = || CalibrationError::CapacityExceeded { step: base_step, capacity: N };
    let mut station_frame: Option<(u8, IsometryMatrix3<T>)> = None;
    for pose in sweep {
        // M T Meas for the station (computed once per station), and Meas T PR straight from
        // the platform points as the station measured them (the three-point frame commutes
        // with the rigid Meas → R map), applied inverted.
        let m_t_meas = match station_frame {
            Some((s, t)) if s == pose.station => t,
            _ => {
                let t = m_t_r * stations.transform(base_step, pose.station)?;
                station_frame = Some((pose.station, t));
                t
            }
        };
        let [a, b, c] = &pose.platform_points;
        let meas_t_pr = frame_matrix_from_three_points(a, b, c)
            .map_err(|error| CalibrationError::Frame { step: plat_step, error })?;
        for ((gauge, m_set), pr_set) in pose.strut_points.iter().zip(out.in_m.iter_mut()).zip(out.in_pr.iter_mut()) {
            // The sweep holds at most N poses, so the pushes cannot fail.
            m_set.push(m_t_meas * gauge).map_err(|_| full())?;
            // Rᵀ(p − t): the rigid frame's inverse applied without forming it.
            pr_set.push(meas_t_pr.inverse_transform_point(gauge)).map_err(|_| full())?;
        }
    }
    Ok(())
}

/// The four gauge-point sets of a shared centre, the lower-numbered strut's first, so that
/// both struts of a pair fit the same sets in the same order (one centre, bit for bit).
fn pair_sets<'a, T: Real, const N: usize>(
    strut: usize,
    partner: usize,
    own: &'a [Vec<Point3<T>, N>; 2],
    other: &'a [Vec<Point3<T>, N>; 2],
) -> [&'a [Point3<T>]; 4] {
    let (lo, hi) = if strut < partner { (own, other) } else { (other, own) };
    let [a, b] = slices(lo);
    let [c, d] = slices(hi);
    [a, b, c, d]
}

/// One centre fitted to both struts' gauge-point sets (`sets` as [`pair_sets`] orders them);
/// the radii returned are this strut's own (the first two sets when `own_first`).
fn shared_fit<T: Real>(
    sets: [&[Point3<T>]; 4],
    own_first: bool,
    how: JointFit,
) -> core::result::Result<(ConcentricSpheres<T, 2>, FitStats<T>), FitError<T>> {
    let (centre, radii, stats) = match how {
        JointFit::Concentric => {
            let (fit, stats) = fit_concentric_spheres(&sets)?;
            (fit.centre, fit.radii_mm, stats)
        }
        JointFit::Separate => {
            let mut sum = Vector3::zeros();
            let mut radii = [T::zero(); 4];
            let mut stats = FitStats { points: 0, rms_mm: T::zero(), max_mm: T::zero(), iterations: 0 };
            let mut sum_sq = T::zero();
            for (set, r) in sets.iter().zip(radii.iter_mut()) {
                let (sphere, q) = fit_sphere(set)?;
                sum += sphere.centre.coords;
                *r = sphere.radius_mm;
                sum_sq += q.rms_mm * q.rms_mm * T::lit(q.points as f64);
                stats.points += q.points;
                stats.max_mm = stats.max_mm.max(q.max_mm);
                stats.iterations = stats.iterations.max(q.iterations);
            }
            stats.rms_mm = (sum_sq / T::lit(stats.points.max(1) as f64)).sqrt();
            (Point3::from(sum * T::lit(0.25)), radii, stats)
        }
    };
    let [r0, r1, r2, r3] = radii;
    let radii_mm = if own_first { [r0, r1] } else { [r2, r3] };
    Ok((ConcentricSpheres { centre, radii_mm }, stats))
}

/// The points of each of the two sets.
fn slices<T: Real, const N: usize>(sets: &[Vec<Point3<T>, N>; 2]) -> [&[Point3<T>]; 2] {
    let [a, b] = sets;
    [a.as_slice(), b.as_slice()]
}

/// One joint from its two gauge-point sets, concentric or as the paper's separate fits.
fn joint_fit<T: Real>(
    sets: [&[Point3<T>]; 2],
    how: JointFit,
) -> core::result::Result<(ConcentricSpheres<T, 2>, FitStats<T>), FitError<T>> {
    let [a, b] = sets;
    match how {
        JointFit::Concentric => fit_concentric_spheres(&[a, b]),
        JointFit::Separate => {
            let (sa, qa) = fit_sphere(a)?;
            let (sb, qb) = fit_sphere(b)?;
            let centre = Point3::from((sa.centre.coords + sb.centre.coords) * T::lit(0.5));
            let (na, nb) = (T::lit(qa.points as f64), T::lit(qb.points as f64));
            let rms = ((qa.rms_mm * qa.rms_mm * na + qb.rms_mm * qb.rms_mm * nb) / (na + nb)).sqrt();
            let stats = FitStats {
                points: qa.points + qb.points,
                rms_mm: rms,
                max_mm: qa.max_mm.max(qb.max_mm),
                iterations: qa.iterations.max(qb.iterations),
            };
            Ok((ConcentricSpheres { centre, radii_mm: [sa.radius_mm, sb.radius_mm] }, stats))
        }
    }
}

pub(super) fn empty_diagnostics<T: Real>(table_plane: FitStats<T>, x_axis: FitStats<T>) -> Diagnostics<T> {
    let none = FitStats { points: 0, rms_mm: T::zero(), max_mm: T::zero(), iterations: 0 };
    Diagnostics {
        table_plane,
        x_axis,
        base_joints: [none; STRUTS],
        base_radii_mm: [[T::zero(); 2]; STRUTS],
        platform_joints: [none; STRUTS],
        platform_radii_mm: [[T::zero(); 2]; STRUTS],
        spindle: CircleStats { in_plane: none, out_of_plane: none },
        spindle_radius_mm: T::zero(),
        home_range_mm: [T::zero(); STRUTS],
        home_std_mm: [T::zero(); STRUTS],
    }
}

fn record_joint_diagnostics<T: Real>(diag: &mut Diagnostics<T>, strut: usize, joints: &JointResult<T>) {
    if let Some(s) = diag.base_joints.get_mut(strut) {
        *s = joints.base_stats;
    }
    if let Some(s) = diag.base_radii_mm.get_mut(strut) {
        *s = joints.base_radii_mm;
    }
    if let Some(s) = diag.platform_joints.get_mut(strut) {
        *s = joints.platform_stats;
    }
    if let Some(s) = diag.platform_radii_mm.get_mut(strut) {
        *s = joints.platform_radii_mm;
    }
}

/// Step 3: the spindle nose and axis in PR. The axis is oriented towards the platform joints.
pub(super) fn spindle<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    stations: &Stations<T>,
    platform_joints_pr: &[Point3<T>; STRUTS],
    diag: &mut Diagnostics<T>,
) -> Result<(Point3<T>, nalgebra::Unit<Vector3<T>>), T> {
    let step = Step::Spindle;
    let circle = input.spindle.as_ref().ok_or(CalibrationError::MissingStep(step))?;
    // PR T Meas straight from the platform points as the station measured them (the
    // three-point frame commutes with the rigid Meas → R map), applied as Rᵀ(p − t).
    stations.transform(step, circle.station)?;
    let [a, b, c] = &circle.platform_points;
    let meas_t_pr = frame_matrix_from_three_points(a, b, c).map_err(|error| CalibrationError::Frame { step, error })?;
    let mut in_pr: Vec<Point3<T>, N> = Vec::new();
    for p in &circle.gauge_points {
        in_pr
            .push(meas_t_pr.inverse_transform_point(p))
            .map_err(|_| CalibrationError::CapacityExceeded { step, capacity: N })?;
    }
    let (fit, stats) = fit_circle(&in_pr).map_err(|error| CalibrationError::Fit { step, error })?;
    let joints_centroid = platform_joints_pr.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / T::lit(STRUTS as f64);
    let towards = joints_centroid - fit.centre.coords;
    let axis = if fit.normal.dot(&towards) < T::zero() { -fit.normal } else { fit.normal };
    diag.spindle = stats;
    diag.spindle_radius_mm = fit.radius_mm;
    Ok((fit.centre + axis.into_inner() * circle.fixture_offset_mm, axis))
}

/// Step 4: initial strut lengths, the mean over the home repeats, and the assembly mode the
/// first repeat shows (which side of the base joints the measured platform joints are on).
fn home_lengths<T: Real, const N: usize>(
    input: &CalibrationInput<T, N>,
    stations: &Stations<T>,
    m_t_r: &IsometryMatrix3<T>,
    base_m: &[Point3<T>; STRUTS],
    platform_pr: &[Point3<T>; STRUTS],
    diag: &mut Diagnostics<T>,
) -> Result<([T; STRUTS], AssemblyMode), T> {
    let step = Step::Home;
    if input.home.is_empty() {
        return Err(CalibrationError::MissingStep(step));
    }
    let mut sum = [T::zero(); STRUTS];
    let mut sum_sq = [T::zero(); STRUTS];
    let mut low = [T::max_value().unwrap_or(T::one()); STRUTS];
    let mut high = [T::zero(); STRUTS];
    let mut frame: Option<HomeStation<T>> = None;
    let mut first: Option<([T; STRUTS], AssemblyMode)> = None;
    for h in &input.home {
        if frame.as_ref().is_none_or(|f| f.station != h.station) {
            frame = Some(HomeStation::new(stations, m_t_r, base_m, h.station)?);
        }
        let Some(f) = frame.as_ref() else { return Err(CalibrationError::MissingStep(step)) };
        let (lengths, meas_t_pr) = f.lengths(platform_pr, &h.platform_points)?;
        let (reference, _) = match first {
            Some(r) => r,
            None => *first.insert((lengths, f.assembly(base_m, platform_pr, &meas_t_pr)?)),
        };
        for i in 0..STRUTS {
            if let (Some(l), Some(r), Some(s), Some(q), Some(lo), Some(hi)) =
                (lengths.get(i), reference.get(i), sum.get_mut(i), sum_sq.get_mut(i), low.get_mut(i), high.get_mut(i))
            {
                // Shifted sums (about the first repeat) keep the variance accurate.
                let d = *l - *r;
                *s += d;
                *q += d * d;
                *lo = lo.min(*l);
                *hi = hi.max(*l);
            }
        }
    }
    let Some((reference, assembly)) = first else { return Err(CalibrationError::MissingStep(step)) };
    let n = T::lit(input.home.len() as f64);
    let mut mean = [T::zero(); STRUTS];
    for i in 0..STRUTS {
        if let (Some(m), Some(r), Some(s), Some(q), Some(lo), Some(hi), Some(range), Some(std)) = (
            mean.get_mut(i),
            reference.get(i),
            sum.get(i),
            sum_sq.get(i),
            low.get(i),
            high.get(i),
            diag.home_range_mm.get_mut(i),
            diag.home_std_mm.get_mut(i),
        ) {
            *m = *r + *s / n;
            *range = *hi - *lo;
            *std = if input.home.len() > 1 {
                ((*q - *s * *s / n) / (n - T::one())).max(T::zero()).sqrt()
            } else {
                T::zero()
            };
        }
    }
    Ok((mean, assembly))
}

/// The station that measured home repeats: M T Meas and the base joints in its frame, so
/// that each repeat's lengths come from its platform frame alone (a rigid map keeps lengths).
struct HomeStation<T: Real> {
    station: u8,
    m_t_meas: IsometryMatrix3<T>,
    base_meas: [Point3<T>; STRUTS],
}

impl<T: Real> HomeStation<T> {
    fn new(
        stations: &Stations<T>,
        m_t_r: &IsometryMatrix3<T>,
        base_m: &[Point3<T>; STRUTS],
        station: u8,
    ) -> Result<Self, T> {
        let m_t_meas = m_t_r * stations.transform(Step::Home, station)?;
        let base_meas = base_m.map(|b| m_t_meas.inverse_transform_point(&b));
        Ok(Self { station, m_t_meas, base_meas })
    }

    /// One home repeat: the strut lengths (mm) and Meas T PR.
    fn lengths(
        &self,
        platform_pr: &[Point3<T>; STRUTS],
        points: &[Point3<T>; 3],
    ) -> Result<([T; STRUTS], IsometryMatrix3<T>), T> {
        let [a, b, c] = points;
        let meas_t_pr = frame_matrix_from_three_points(a, b, c)
            .map_err(|error| CalibrationError::Frame { step: Step::Home, error })?;
        let mut lengths = [T::zero(); STRUTS];
        for ((l, b), p) in lengths.iter_mut().zip(&self.base_meas).zip(platform_pr) {
            *l = (meas_t_pr * p - b).norm();
        }
        Ok((lengths, meas_t_pr))
    }

    /// The assembly mode of the platform joints at Meas T PR `meas_t_pr` (in M).
    fn assembly(
        &self,
        base_m: &[Point3<T>; STRUTS],
        platform_pr: &[Point3<T>; STRUTS],
        meas_t_pr: &IsometryMatrix3<T>,
    ) -> Result<AssemblyMode, T> {
        let m_t_pr = self.m_t_meas * meas_t_pr;
        let platform_m = platform_pr.map(|p| m_t_pr * p);
        let size = base_m.iter().chain(platform_m.iter()).fold(T::one(), |a, p| a.max(p.coords.amax()));
        AssemblyMode::of_joints(base_m, &platform_m, size * T::lit(1e-9)).map_err(CalibrationError::Parameters)
    }
}
