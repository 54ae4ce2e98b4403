//! Strut-length correction: the sensor value a controller commands for a desired pose.
//!
//! The calibrated model gives the joint-to-joint length Lᵢ each strut must have (inverse
//! kinematics). The actuator does not produce that length alone: the strut tube grows with
//! temperature by αᵢ·Lᵢ·(θᵢ − θ_ref), which the displacement sensor does not see, and the
//! sensor itself reads `offset + scale × displacement`. The actuator displacement is
//! therefore dᵢ = Lᵢ − L0ᵢ − αᵢ·Lᵢ·(θᵢ − θ_ref), and the commanded sensor value is
//! sᵢ = offsetᵢ + scaleᵢ·dᵢ. Stroke limits bound dᵢ; a displacement beyond them is an
//! error naming the strut and the value, never clamped.

use core::fmt;

use crate::hexapod::{Hexapod, STRUTS};
use crate::kinematics::{IkError, StrutLengths, inverse};
use crate::pose::Pose;
use crate::real::Real;

/// Why a correction could not be computed or was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum CorrectionError<T> {
    /// A temperature, sensor reading or correction parameter is NaN or infinite.
    NonFinite,
    /// A sensor scale is zero or negative.
    InvalidScale {
        /// Strut index (0–5).
        strut: usize,
    },
    /// A stroke range is empty (minimum above maximum).
    InvalidStroke {
        /// Strut index (0–5).
        strut: usize,
    },
    /// Inverse kinematics failed for the pose.
    Kinematics(IkError),
    /// The actuator displacement the pose needs lies outside the strut's stroke.
    StrokeExceeded {
        /// Strut index (0–5).
        strut: usize,
        /// The displacement the pose needs, mm.
        displacement_mm: T,
        /// Lower stroke limit, mm.
        min_mm: T,
        /// Upper stroke limit, mm.
        max_mm: T,
    },
}

impl<T: fmt::Display> fmt::Display for CorrectionError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "temperature, reading or correction parameter is not finite"),
            Self::InvalidScale { strut } => {
                write!(f, "sensor scale of strut {strut} is not positive")
            }
            Self::InvalidStroke { strut } => write!(f, "stroke range of strut {strut} is empty"),
            Self::Kinematics(e) => write!(f, "inverse kinematics: {e}"),
            Self::StrokeExceeded { strut, displacement_mm, min_mm, max_mm } => write!(
                f,
                "strut {strut} needs displacement {displacement_mm} mm, outside its stroke [{min_mm}, {max_mm}] mm"
            ),
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for CorrectionError<T> {}

impl<T> From<IkError> for CorrectionError<T> {
    fn from(e: IkError) -> Self {
        Self::Kinematics(e)
    }
}

/// Allowed actuator displacement of one strut, mm from home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke<T> {
    /// Lower limit, mm (negative: shorter than home).
    pub min_mm: T,
    /// Upper limit, mm.
    pub max_mm: T,
}

impl<T: Real> Stroke<T> {
    /// `Ok` if `displacement_mm` is within the stroke of `strut`.
    ///
    /// # Errors
    /// [`CorrectionError::StrokeExceeded`] naming the strut, the value and the limits.
    pub fn check(&self, strut: usize, displacement_mm: T) -> Result<(), CorrectionError<T>> {
        if displacement_mm < self.min_mm || displacement_mm > self.max_mm {
            return Err(CorrectionError::StrokeExceeded {
                strut,
                displacement_mm,
                min_mm: self.min_mm,
                max_mm: self.max_mm,
            });
        }
        Ok(())
    }
}

/// Per-strut correction parameters, validated by [`StrutCorrection::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutCorrection<T> {
    expansion_per_c: [T; STRUTS],
    reference_temperature_c: T,
    sensor_offset_mm: [T; STRUTS],
    sensor_scale: [T; STRUTS],
    stroke: [Stroke<T>; STRUTS],
}

/// What the controller sends to the six strut servos for one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutCommand<T> {
    /// Joint-to-joint lengths the calibrated model needs, mm.
    pub lengths_mm: [T; STRUTS],
    /// Actuator displacements from home after thermal correction, mm.
    pub displacements_mm: [T; STRUTS],
    /// Sensor values to command (offset + scale × displacement), in sensor mm.
    pub sensor_mm: [T; STRUTS],
}

impl<T: Real> StrutCorrection<T> {
    /// Correction parameters: linear expansion coefficient of each strut (1/°C), the
    /// temperature at which the initial lengths hold (°C), each sensor's offset (mm) and scale
    /// (sensor mm per actuator mm), and each strut's stroke.
    ///
    /// # Errors
    /// [`CorrectionError::NonFinite`], [`CorrectionError::InvalidScale`] for a scale ≤ 0,
    /// [`CorrectionError::InvalidStroke`] for a stroke whose minimum exceeds its maximum.
    pub fn new(
        expansion_per_c: [T; STRUTS],
        reference_temperature_c: T,
        sensor_offset_mm: [T; STRUTS],
        sensor_scale: [T; STRUTS],
        stroke: [Stroke<T>; STRUTS],
    ) -> Result<Self, CorrectionError<T>> {
        let finite = expansion_per_c.iter().chain(&sensor_offset_mm).chain(&sensor_scale).all(|v| v.is_finite())
            && reference_temperature_c.is_finite()
            && stroke.iter().all(|s| s.min_mm.is_finite() && s.max_mm.is_finite());
        if !finite {
            return Err(CorrectionError::NonFinite);
        }
        if let Some(strut) = sensor_scale.iter().position(|s| *s <= T::zero()) {
            return Err(CorrectionError::InvalidScale { strut });
        }
        if let Some(strut) = stroke.iter().position(|s| s.min_mm > s.max_mm) {
            return Err(CorrectionError::InvalidStroke { strut });
        }
        Ok(Self { expansion_per_c, reference_temperature_c, sensor_offset_mm, sensor_scale, stroke })
    }

    /// No thermal expansion, ideal sensors (offset 0, scale 1), and the given strokes.
    ///
    /// # Errors
    /// As [`StrutCorrection::new`].
    pub fn ideal(stroke: [Stroke<T>; STRUTS]) -> Result<Self, CorrectionError<T>> {
        Self::new([T::zero(); STRUTS], T::lit(20.0), [T::zero(); STRUTS], [T::one(); STRUTS], stroke)
    }

    /// The strokes, mm.
    #[must_use]
    pub fn stroke(&self) -> &[Stroke<T>; STRUTS] {
        &self.stroke
    }

    /// Linear expansion coefficient of each strut, 1/°C.
    #[must_use]
    pub fn expansion_per_c(&self) -> &[T; STRUTS] {
        &self.expansion_per_c
    }

    /// Temperature at which the initial lengths hold, °C.
    #[must_use]
    pub fn reference_temperature_c(&self) -> T {
        self.reference_temperature_c
    }

    /// Sensor offsets, mm.
    #[must_use]
    pub fn sensor_offset_mm(&self) -> &[T; STRUTS] {
        &self.sensor_offset_mm
    }

    /// Sensor scales (sensor mm per actuator mm).
    #[must_use]
    pub fn sensor_scale(&self) -> &[T; STRUTS] {
        &self.sensor_scale
    }

    /// The command for `pose` with strut temperatures `temperatures_c` (°C).
    ///
    /// # Errors
    /// [`CorrectionError::NonFinite`] for a non-finite temperature,
    /// [`CorrectionError::Kinematics`] when inverse kinematics fails,
    /// [`CorrectionError::StrokeExceeded`] naming the first strut outside its stroke.
    pub fn command(
        &self,
        hex: &Hexapod<T>,
        pose: &Pose<T>,
        temperatures_c: &[T; STRUTS],
    ) -> Result<StrutCommand<T>, CorrectionError<T>> {
        if !temperatures_c.iter().all(|t| t.is_finite()) {
            return Err(CorrectionError::NonFinite);
        }
        let ik = inverse(hex, pose)?;
        self.command_from_ik(hex, &ik, temperatures_c)
    }

    /// [`StrutCorrection::command`] from the pose's inverse kinematics already computed
    /// (by [`inverse`] or [`crate::kinematics::inverse_from_lengths`]), bit for bit: for a
    /// caller that forms the lengths of many poses of one orientation from their shared
    /// rotation ([`crate::kinematics::rotated_platform_mm`]).
    ///
    /// # Errors
    /// [`CorrectionError::NonFinite`] for a non-finite temperature,
    /// [`CorrectionError::StrokeExceeded`] naming the first strut outside its stroke.
    #[inline]
    pub fn command_from_ik(
        &self,
        hex: &Hexapod<T>,
        ik: &StrutLengths<T>,
        temperatures_c: &[T; STRUTS],
    ) -> Result<StrutCommand<T>, CorrectionError<T>> {
        if !temperatures_c.iter().all(|t| t.is_finite()) {
            return Err(CorrectionError::NonFinite);
        }
        let mut displacements_mm = [T::zero(); STRUTS];
        let mut sensor_mm = [T::zero(); STRUTS];
        let outputs = displacements_mm.iter_mut().zip(sensor_mm.iter_mut());
        let lengths = ik.lengths_mm.iter().zip(hex.initial_lengths_mm());
        let thermal = temperatures_c.iter().zip(&self.expansion_per_c);
        let sensors = self.stroke.iter().zip(self.sensor_offset_mm.iter().zip(&self.sensor_scale));
        let rows = outputs.zip(lengths).zip(thermal).zip(sensors);
        for (strut, ((((ds, ss), (l, l0)), (temp, alpha)), (stroke, (offset, scale)))) in rows.enumerate() {
            let d = *l - *l0 - *alpha * *l * (*temp - self.reference_temperature_c);
            stroke.check(strut, d)?;
            *ds = d;
            *ss = *offset + *scale * d;
        }
        Ok(StrutCommand { lengths_mm: ik.lengths_mm, displacements_mm, sensor_mm })
    }

    /// The inverse of [`StrutCorrection::command`]: joint-to-joint strut lengths (mm) from
    /// sensor readings (sensor mm) at temperatures `temperatures_c`, for forward kinematics.
    /// Lᵢ = (L0ᵢ + dᵢ) / (1 − αᵢ·Δθᵢ) with dᵢ = (sᵢ − offsetᵢ) / scaleᵢ.
    ///
    /// # Errors
    /// [`CorrectionError::NonFinite`] for a non-finite reading or temperature;
    /// [`CorrectionError::StrokeExceeded`] for a reading outside the stroke.
    pub fn lengths_from_readings(
        &self,
        hex: &Hexapod<T>,
        sensor_mm: &[T; STRUTS],
        temperatures_c: &[T; STRUTS],
    ) -> Result<[T; STRUTS], CorrectionError<T>> {
        if !sensor_mm.iter().chain(temperatures_c).all(|v| v.is_finite()) {
            return Err(CorrectionError::NonFinite);
        }
        let mut lengths = [T::zero(); STRUTS];
        let rows = lengths
            .iter_mut()
            .zip(sensor_mm)
            .zip(temperatures_c)
            .zip(hex.initial_lengths_mm())
            .zip(self.expansion_per_c.iter().zip(&self.sensor_offset_mm).zip(&self.sensor_scale).zip(&self.stroke));
        for (strut, ((((l, s), temp), l0), (((alpha, offset), scale), stroke))) in rows.enumerate() {
            let d = (*s - *offset) / *scale;
            stroke.check(strut, d)?;
            *l = (*l0 + d) / (T::one() - *alpha * (*temp - self.reference_temperature_c));
        }
        Ok(lengths)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::nominal;
    use approx::assert_relative_eq;

    fn correction() -> StrutCorrection<f64> {
        StrutCorrection::new(
            [11.5e-6; 6],
            20.0,
            [0.1, -0.2, 0.05, 0.0, 0.3, -0.1],
            [1.0001, 0.9999, 1.0, 1.0002, 0.9998, 1.0],
            nominal::stroke(),
        )
        .unwrap()
    }

    #[test]
    fn thermal_elongation_shortens_the_command() {
        let hex = nominal::hexapod::<f64>();
        let pose = nominal::home_pose::<f64>();
        let c = correction();
        let cold = c.command(&hex, &pose, &[20.0; 6]).unwrap();
        let warm = c.command(&hex, &pose, &[25.0; 6]).unwrap();
        for i in 0..6 {
            let expected = 11.5e-6 * cold.lengths_mm[i] * 5.0;
            assert_relative_eq!(cold.displacements_mm[i] - warm.displacements_mm[i], expected, epsilon = 1e-12);
        }
    }

    #[test]
    fn readings_invert_the_command() {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(50.0, -80.0, 320.0, 5.0, -3.0, 10.0).unwrap();
        let c = correction();
        let temps = [21.0, 22.0, 19.5, 23.0, 20.0, 24.0];
        let cmd = c.command(&hex, &pose, &temps).unwrap();
        let lengths = c.lengths_from_readings(&hex, &cmd.sensor_mm, &temps).unwrap();
        for i in 0..6 {
            assert_relative_eq!(lengths[i], cmd.lengths_mm[i], epsilon = 1e-9);
        }
    }

    #[test]
    fn stroke_exceeded_names_strut_and_value() {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(0.0, 0.0, 900.0, 0.0, 0.0, 0.0).unwrap();
        let err = correction().command(&hex, &pose, &[20.0; 6]).unwrap_err();
        match err {
            CorrectionError::StrokeExceeded { strut, displacement_mm, min_mm, .. } => {
                assert_eq!(strut, 0);
                assert!(displacement_mm < min_mm);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let s = nominal::stroke::<f64>();
        assert_eq!(
            StrutCorrection::new([0.0; 6], 20.0, [0.0; 6], [1.0, 1.0, 0.0, 1.0, 1.0, 1.0], s),
            Err(CorrectionError::InvalidScale { strut: 2 })
        );
        assert_eq!(StrutCorrection::new([f64::NAN; 6], 20.0, [0.0; 6], [1.0; 6], s), Err(CorrectionError::NonFinite));
        let mut bad = s;
        bad[4] = Stroke { min_mm: 10.0, max_mm: -10.0 };
        assert_eq!(StrutCorrection::ideal(bad), Err(CorrectionError::InvalidStroke { strut: 4 }));
        let hex = nominal::hexapod::<f64>();
        let c = correction();
        assert_eq!(c.command(&hex, &nominal::home_pose(), &[f64::NAN; 6]), Err(CorrectionError::NonFinite));
        assert_eq!(c.lengths_from_readings(&hex, &[0.0; 6], &[f64::INFINITY; 6]), Err(CorrectionError::NonFinite));
    }
}
