//! The scalar the kinematics is generic over.

use nalgebra::RealField;

/// A real scalar the core computes in: `f32` on a controller without a double-precision FPU,
/// `f64` everywhere else.
///
/// A blanket alias for `RealField + Copy`, so that generic code reads without `.clone()`.
pub trait Real: RealField + Copy {
    /// Converts an `f64` constant into this scalar (rounding to nearest for `f32`).
    #[must_use]
    fn lit(value: f64) -> Self {
        nalgebra::convert(value)
    }

    /// Machine epsilon of this scalar.
    #[must_use]
    fn eps() -> Self {
        Self::default_epsilon()
    }

    /// Converts to `f64` (exactly, for `f32` and `f64`).
    #[must_use]
    fn to_f64(self) -> f64 {
        nalgebra::try_convert(self).unwrap_or(f64::NAN)
    }
}

impl<T: RealField + Copy> Real for T {}

/// `true` when every component of `values` is finite.
#[must_use]
pub fn all_finite<T: Real>(values: &[T]) -> bool {
    values.iter().all(|v| v.is_finite())
}
