//! Every measured point's residual from the feature the calibration fitted to it, by the
//! same rule for measured and for simulated data.

use hexcal_core::calibration::{Calibration, DefaultCalibrationInput};
use hexcal_core::fit::{FitError, fit_circle, fit_line};
use hexcal_core::frame::{FrameError, frame_from_three_points};
use nalgebra::{Isometry3, Point3};

use crate::program::Role;
use crate::program::intake::Kept;

/// The fit a residual belongs to: one per calibration step (per strut for the joints and
/// the home lengths).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// Distance from the worktable plane (signed, +z of M).
    Plane,
    /// Distance from the X-axis line.
    Line,
    /// Distance from the base-joint sphere of a strut (signed, outwards).
    BaseSphere(usize),
    /// Distance from the platform-joint sphere of a strut (signed, outwards).
    PlatformSphere(usize),
    /// Distance from the spindle circle.
    Circle,
    /// A home repeat's length of a strut minus the mean over the repeats (signed).
    HomeLength(usize),
    /// A pose-set pose's strut length from its measured platform pose minus the identified
    /// initial length and the displacement reading (the identification's residual, signed).
    PoseLength(usize),
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Plane => write!(f, "worktable plane"),
            Self::Line => write!(f, "X-axis line"),
            Self::BaseSphere(s) => write!(f, "base-joint sphere {s}"),
            Self::PlatformSphere(s) => write!(f, "platform-joint sphere {s}"),
            Self::Circle => write!(f, "spindle circle"),
            Self::HomeLength(s) => write!(f, "home length {s}"),
            Self::PoseLength(s) => write!(f, "pose-set length {s}"),
        }
    }
}

/// One residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// The point (or, for a home length, the repeat's group).
    pub role: Role,
    /// The fit.
    pub kind: Kind,
    /// The residual, mm.
    pub value_mm: f64,
}

/// The residuals cannot be computed: a frame or fit of the calibration's own data failed,
/// which the calibration that succeeded on the same data rules out.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResidualError {
    /// A station's or a platform's three gauge points give no frame.
    #[error("recomputing the residuals: collinear gauge points: {0}")]
    Frame(#[source] FrameError<f64>),
    /// A reading names a station the input has no frame for.
    #[error("recomputing the residuals: unknown station {0}")]
    UnknownStation(u8),
    /// The X-axis points give no line.
    #[error("recomputing the residuals: X-axis line: {0}")]
    XAxisLine(#[source] FitError<f64>),
    /// The input has no spindle circle to take residuals from.
    #[error("recomputing the residuals: no spindle circle")]
    NoSpindleCircle,
    /// The spindle points give no circle.
    #[error("recomputing the residuals: spindle circle: {0}")]
    SpindleCircle(#[source] FitError<f64>),
}

pub(super) fn three_point_frame(points: &[Point3<f64>; 3]) -> Result<Isometry3<f64>, ResidualError> {
    let [a, b, c] = points;
    frame_from_three_points(a, b, c).map_err(ResidualError::Frame)
}

/// Every residual of `input` (whose lists hold the program entries `kept`) against the
/// features of `cal`.
///
/// # Errors
/// [`ResidualError`] when a frame or fit cannot be rebuilt.
pub fn residuals(
    input: &DefaultCalibrationInput<f64>,
    kept: &Kept,
    cal: &Calibration<f64>,
) -> Result<Vec<Residual>, ResidualError> {
    let mut out = Vec::with_capacity(800);
    let m_t_meas: Vec<Isometry3<f64>> = input
        .stations
        .iter()
        .map(|r| three_point_frame(r).map(|meas_t_r| cal.m_t_r * meas_t_r.inverse()))
        .collect::<Result<_, _>>()?;
    let to_m = |station: u8, p: &Point3<f64>| {
        m_t_meas.get(usize::from(station)).map(|t| t * p).ok_or(ResidualError::UnknownStation(station))
    };
    for (m, &i) in input.table_points.iter().zip(&kept.table) {
        out.push(Residual { role: Role::Table(i), kind: Kind::Plane, value_mm: to_m(m.station, &m.point)?.z });
    }
    let axis: Vec<Point3<f64>> =
        input.x_axis_points.iter().map(|m| to_m(m.station, &m.point)).collect::<Result<_, _>>()?;
    let (line, _) = fit_line(&axis).map_err(ResidualError::XAxisLine)?;
    for (p, &i) in axis.iter().zip(&kept.x_axis) {
        let d = p - line.point;
        let off = d - line.direction.into_inner() * d.dot(&line.direction);
        out.push(Residual { role: Role::XAxis(i), kind: Kind::Line, value_mm: off.norm() });
    }
    sweep_residuals(input, kept, cal, &to_m, &mut out)?;
    spindle_residuals(input, kept, &mut out)?;
    home_residuals(input, kept, cal, &to_m, &mut out)?;
    Ok(out)
}

fn sweep_residuals(
    input: &DefaultCalibrationInput<f64>,
    kept: &Kept,
    cal: &Calibration<f64>,
    to_m: &impl Fn(u8, &Point3<f64>) -> Result<Point3<f64>, ResidualError>,
    out: &mut Vec<Residual>,
) -> Result<(), ResidualError> {
    let hex = &cal.hexapod;
    let pr_t_s = hex.spindle_in_pr();
    let d = &cal.diagnostics;
    for (strut, (sweep, poses)) in input.sweeps.iter().zip(&kept.sweeps).enumerate() {
        let base = hex.base_joints_m()[strut];
        let joint_pr = pr_t_s * hex.platform_joints_s()[strut];
        for (s, &pose) in sweep.iter().zip(poses) {
            let meas_t_pr = three_point_frame(&s.platform_points)?;
            for (gauge, g) in s.strut_points.iter().enumerate() {
                let role = Role::StrutGauge { strut, pose, gauge };
                let in_m = to_m(s.station, g)?;
                let value_mm = (in_m - base).norm() - d.base_radii_mm[strut][gauge];
                out.push(Residual { role, kind: Kind::BaseSphere(strut), value_mm });
                let in_pr = meas_t_pr.inverse_transform_point(g);
                let value_mm = (in_pr - joint_pr).norm() - d.platform_radii_mm[strut][gauge];
                out.push(Residual { role, kind: Kind::PlatformSphere(strut), value_mm });
            }
        }
    }
    Ok(())
}

fn spindle_residuals(
    input: &DefaultCalibrationInput<f64>,
    kept: &Kept,
    out: &mut Vec<Residual>,
) -> Result<(), ResidualError> {
    let Some(c) = &input.spindle else { return Err(ResidualError::NoSpindleCircle) };
    let meas_t_pr = three_point_frame(&c.platform_points)?;
    let in_pr: Vec<Point3<f64>> = c.gauge_points.iter().map(|p| meas_t_pr.inverse_transform_point(p)).collect();
    let (circle, _) = fit_circle(&in_pr).map_err(ResidualError::SpindleCircle)?;
    for (p, &i) in in_pr.iter().zip(&kept.spindle) {
        let d = p - circle.centre;
        let axial = d.dot(&circle.normal);
        let radial = (d - circle.normal.into_inner() * axial).norm() - circle.radius_mm;
        out.push(Residual { role: Role::Spindle(i), kind: Kind::Circle, value_mm: axial.hypot(radial) });
    }
    Ok(())
}

fn home_residuals(
    input: &DefaultCalibrationInput<f64>,
    kept: &Kept,
    cal: &Calibration<f64>,
    to_m: &impl Fn(u8, &Point3<f64>) -> Result<Point3<f64>, ResidualError>,
    out: &mut Vec<Residual>,
) -> Result<(), ResidualError> {
    let hex = &cal.hexapod;
    let pr_t_s = hex.spindle_in_pr();
    for (h, &repeat) in input.home.iter().zip(&kept.home) {
        let meas_t_pr = three_point_frame(&h.platform_points)?;
        for strut in 0..6 {
            let joint_meas = meas_t_pr * (pr_t_s * hex.platform_joints_s()[strut]);
            let length = (to_m(h.station, &joint_meas)? - hex.base_joints_m()[strut]).norm();
            let value_mm = length - hex.initial_lengths_mm()[strut];
            out.push(Residual { role: Role::Home { repeat, point: 0 }, kind: Kind::HomeLength(strut), value_mm });
        }
    }
    Ok(())
}

/// Program indices of every entry of a full plan's lists (a simulated dataset keeps all).
#[must_use]
pub fn full(input: &DefaultCalibrationInput<f64>) -> Kept {
    Kept {
        table: (0..input.table_points.len()).collect(),
        x_axis: (0..input.x_axis_points.len()).collect(),
        sweeps: core::array::from_fn(|s| (0..input.sweeps[s].len()).collect()),
        spindle: (0..input.spindle.as_ref().map_or(0, |c| c.gauge_points.len())).collect(),
        home: (0..input.home.len()).collect(),
    }
}

#[cfg(test)]
mod tests {
    use hexcal_core::calibration::calibrate;

    use super::*;
    use crate::config::MachineConfig;
    use crate::procedure::budget::NoErrors;
    use crate::procedure::dataset::PerfectDataset;

    #[test]
    fn perfect_data_has_zero_residuals_and_a_broken_input_says_which_fit() {
        let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
        let input = data.input(&mut NoErrors);
        let cal = calibrate(&input).unwrap();
        let list = residuals(&input, &full(&input), &cal).unwrap();
        assert!(
            list.iter().all(|r| r.value_mm.abs() < 1e-9),
            "{:?}",
            list.iter().map(|r| r.value_mm).fold(0.0, f64::max)
        );
        let mut no_spindle = input.clone();
        no_spindle.spindle = None;
        let e = residuals(&no_spindle, &full(&no_spindle), &cal).unwrap_err();
        assert_eq!(
            (e, e.to_string().as_str()),
            (ResidualError::NoSpindleCircle, "recomputing the residuals: no spindle circle")
        );
        let mut collinear = input.clone();
        collinear.stations[0][2] = collinear.stations[0][1];
        let e = residuals(&collinear, &full(&collinear), &cal).unwrap_err();
        assert!(matches!(e, ResidualError::Frame(_)), "{e}");
        assert!(e.to_string().starts_with("recomputing the residuals: collinear gauge points: frame points"), "{e}");
        let mut far = input;
        far.table_points[0].station = 9;
        let e = residuals(&far, &full(&far), &cal).unwrap_err();
        assert_eq!(e.to_string(), "recomputing the residuals: unknown station 9");
    }
}
