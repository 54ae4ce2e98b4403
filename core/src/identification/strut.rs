//! One strut's identification: Levenberg–Marquardt on its seven unknowns. Indices are loop
//! counters and fixed positions bounded by the 7 × 7 matrices they index ([`STRUT_UNKNOWNS`]).
#![allow(clippy::indexing_slicing)]

use nalgebra::{Point3, SMatrix, SVector, Vector3};

use super::{IdentificationError, IdentifyOptions, PoseReading, StrutParameters};
use crate::linalg::{lu_solve, symmetric_eigen};
use crate::real::Real;

/// Unknowns per strut: base joint (3), platform joint (3), initial length.
pub const STRUT_UNKNOWNS: usize = 7;
/// Their names, in the order of the identification's vectors.
pub const UNKNOWN_NAMES: [&str; STRUT_UNKNOWNS] =
    ["base.x", "base.y", "base.z", "platform.x", "platform.y", "platform.z", "L0"];

type Unknowns<T> = SVector<T, STRUT_UNKNOWNS>;
type Normal<T> = SMatrix<T, STRUT_UNKNOWNS, STRUT_UNKNOWNS>;

/// One strut's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutIdentification<T: Real> {
    /// The identified unknowns.
    pub parameters: StrutParameters<T>,
    /// Levenberg–Marquardt iterations.
    pub iterations: u32,
    /// RMS inverse-kinematic residual at the solution, mm.
    pub rms_mm: T,
    /// Singular values of the column-scaled Jacobian at the solution, ascending
    /// (dimensionless: each column scaled to unit length).
    pub singular_values: [T; STRUT_UNKNOWNS],
}

impl<T: Real> StrutIdentification<T> {
    /// All zeros (a slot to be filled).
    #[must_use]
    pub fn zero() -> Self {
        let o = Point3::origin();
        Self {
            parameters: StrutParameters { base_m: o, platform_pr: o, initial_length_mm: T::zero() },
            iterations: 0,
            rms_mm: T::zero(),
            singular_values: [T::zero(); STRUT_UNKNOWNS],
        }
    }
}

fn pack<T: Real>(s: &StrutParameters<T>) -> Unknowns<T> {
    let (b, p) = (s.base_m, s.platform_pr);
    Unknowns::from([b.x, b.y, b.z, p.x, p.y, p.z, s.initial_length_mm])
}

fn unpack<T: Real>(x: &Unknowns<T>) -> StrutParameters<T> {
    StrutParameters {
        base_m: Point3::new(x[0], x[1], x[2]),
        platform_pr: Point3::new(x[3], x[4], x[5]),
        initial_length_mm: x[6],
    }
}

/// The normal matrix JᵀJ, the gradient Jᵀr and Σr² of strut `strut` at `x`.
fn normal_equations<T: Real>(
    readings: &[PoseReading<T>],
    strut: usize,
    x: &Unknowns<T>,
) -> (Normal<T>, Unknowns<T>, T) {
    let (b, p) = (Vector3::new(x[0], x[1], x[2]), Point3::new(x[3], x[4], x[5]));
    let mut a = Normal::zeros();
    let mut g = Unknowns::zeros();
    let mut cost = T::zero();
    for reading in readings {
        let d = reading.displacements_mm.get(strut).copied().unwrap_or(T::zero());
        let v = (reading.m_t_pr * p).coords - b;
        let l = v.norm();
        let u = v / l;
        let r = l - x[6] - d;
        let up = reading.m_t_pr.rotation.inverse_transform_vector(&u);
        let row = Unknowns::from([-u.x, -u.y, -u.z, up.x, up.y, up.z, -T::one()]);
        a += row * row.transpose();
        g += row * r;
        cost += r * r;
    }
    (a, g, cost)
}

/// The scaled normal matrix D·A·D with D = diag(1/√Aₖₖ): the normal matrix of the Jacobian
/// with unit columns.
fn scaled<T: Real>(a: &Normal<T>) -> Normal<T> {
    let d = Unknowns::from_fn(|k, _| {
        let v = a[(k, k)];
        if v > T::zero() { T::one() / v.sqrt() } else { T::zero() }
    });
    Normal::from_fn(|i, j| a[(i, j)] * d[i] * d[j])
}

/// Singular values (ascending) of the unit-column Jacobian whose normal matrix is `a`, and the
/// right singular vectors as columns.
fn singular<T: Real>(a: &Normal<T>) -> ([T; STRUT_UNKNOWNS], Normal<T>) {
    let (values, vectors) = symmetric_eigen(&scaled(a));
    (values.map(|v| if v > T::zero() { v.sqrt() } else { T::zero() }), vectors)
}

/// Refuses a pose set whose scaled Jacobian at `x` has singular values below the limit.
fn check_observable<T: Real>(
    a: &Normal<T>,
    strut: usize,
    options: &IdentifyOptions<T>,
) -> Result<(), IdentificationError<T>> {
    let (sigma, vectors) = singular(a);
    let largest = sigma[STRUT_UNKNOWNS - 1];
    let limit = options.min_singular_ratio * largest;
    let count = sigma.iter().filter(|s| !(**s >= limit)).count();
    if count == 0 {
        return Ok(());
    }
    let directions = core::array::from_fn(|c| core::array::from_fn(|r| vectors[(r, c)]));
    let ratio = if largest > T::zero() { sigma[0] / largest } else { T::zero() };
    Err(IdentificationError::Unobservable { strut, ratio, count, directions })
}

/// Identifies strut `strut` from `readings`, starting at `start`.
///
/// # Errors
/// [`IdentificationError::TooFewPoses`], [`IdentificationError::NonFinite`],
/// [`IdentificationError::Unobservable`] (checked at the start and at the solution) and
/// [`IdentificationError::NotConverged`].
pub fn identify_strut<T: Real>(
    readings: &[PoseReading<T>],
    strut: usize,
    start: &StrutParameters<T>,
    options: &IdentifyOptions<T>,
) -> Result<StrutIdentification<T>, IdentificationError<T>> {
    if readings.len() < STRUT_UNKNOWNS {
        return Err(IdentificationError::TooFewPoses { poses: readings.len(), needed: STRUT_UNKNOWNS });
    }
    let mut x = pack(start);
    let (mut a, mut g, mut cost) = normal_equations(readings, strut, &x);
    if !(cost.is_finite() && x.iter().all(|v| v.is_finite())) {
        return Err(IdentificationError::NonFinite);
    }
    check_observable(&a, strut, options)?;
    let scale = x.iter().fold(T::one(), |m, v| m.max(v.abs()));
    // 1024 ε of the largest unknown (3e-10 mm at 1.4 m in f64): Gauss–Newton converges
    // quadratically to it; below it, the rounding of the gradient, magnified along a weakly
    // determined direction, sets the step's floor.
    let tolerance = T::eps() * T::lit(1024.0) * scale;
    let mut lambda = T::lit(1e-3);
    let n = T::lit(readings.len() as f64);
    for iterations in 1..=options.max_iterations {
        let damped = Normal::from_fn(|i, j| if i == j { a[(i, j)] * (T::one() + lambda) } else { a[(i, j)] });
        let step = lu_solve(damped, -g, T::zero()).map(|(s, _)| s).unwrap_or_else(|_| Unknowns::zeros());
        let trial = x + step;
        let (a_t, g_t, cost_t) = normal_equations(readings, strut, &trial);
        // A cost equal to the current one within its rounding still accepts the step: each
        // residual is a difference of lengths of the size of `scale`, rounded to about ε of
        // it, so Σr² is known to 2ε·scale·Σ|r| only; along a weakly determined direction the
        // cost cannot tell parameters apart to 1e-8 mm, the steps (from the gradient) can.
        let slack = T::eps() * T::lit(16.0) * scale * (cost * n).sqrt();
        if cost_t.is_finite() && cost_t <= cost + slack {
            (x, a, g, cost) = (trial, a_t, g_t, cost_t);
            // Only a nearly undamped (Gauss–Newton) step measures the distance to the
            // minimum: a heavily damped one is small anywhere.
            let undamped = lambda <= T::lit(1e-6);
            lambda = (lambda * T::lit(0.1)).max(T::lit(1e-12));
            if undamped && step.amax() <= tolerance {
                return finish(readings, strut, &x, &a, cost, iterations, options);
            }
        } else {
            lambda *= T::lit(10.0);
            if lambda > T::lit(1e12) {
                // No step lowers the cost: at the minimum to rounding.
                return finish(readings, strut, &x, &a, cost, iterations, options);
            }
        }
    }
    let rms_mm = (cost / T::lit(readings.len() as f64)).sqrt();
    Err(IdentificationError::NotConverged { strut, rms_mm })
}

fn finish<T: Real>(
    readings: &[PoseReading<T>],
    strut: usize,
    x: &Unknowns<T>,
    a: &Normal<T>,
    cost: T,
    iterations: u32,
    options: &IdentifyOptions<T>,
) -> Result<StrutIdentification<T>, IdentificationError<T>> {
    check_observable(a, strut, options)?;
    Ok(StrutIdentification {
        parameters: unpack(x),
        iterations,
        rms_mm: (cost / T::lit(readings.len() as f64)).sqrt(),
        singular_values: singular(a).0,
    })
}
