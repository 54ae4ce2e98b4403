//! The linearised propagation (GUM uncertainty framework, JCGM 100 §5) through the same
//! calibration, to validate the Monte Carlo result against (GUM S1 §8).
//!
//! Every scalar error input of the simulated procedure — each tracker reading's three
//! components (along the beam and across it) and each strut-half error at each pause — is
//! perturbed alone by ± its standard uncertainty; the calibration is re-run and the central
//! difference gives that input's contribution cᵢ·u(xᵢ) to every parameter. The inputs are
//! independent, so u²(yₖ) = Σᵢ (cₖᵢ·u(xᵢ))².

use hexcal_core::calibration::{CalibrationError, calibrate};
use hexcal_core::hexapod::PARAMETER_COUNT;
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::procedure::budget::{Beam, Draw, ErrorModel};
use crate::procedure::dataset::PerfectDataset;

/// A draw that is zero everywhere but at input `target`, where it is `sign` × u; it counts
/// inputs in draw order and can record each input's standard uncertainty.
struct Probe<'a> {
    model: &'a ErrorModel,
    target: usize,
    sign: f64,
    count: usize,
    record: Option<&'a mut Vec<f64>>,
}

impl Probe<'_> {
    fn scalar(&mut self, u: f64) -> f64 {
        let i = self.count;
        self.count += 1;
        if let Some(r) = self.record.as_deref_mut() {
            r.push(u);
        }
        if i == self.target { self.sign * u } else { 0.0 }
    }
}

impl Draw for Probe<'_> {
    fn tracker(&mut self, beam: &Beam) -> Vector3<f64> {
        let (ud, ut) = self.model.tracker_u_mm(beam.range_mm);
        let frame = beam.frame;
        frame[0] * self.scalar(ud) + frame[1] * self.scalar(ut) + frame[2] * self.scalar(ut)
    }
    fn base_half_mm(&mut self) -> f64 {
        let u = self.model.base_half_u_mm();
        self.scalar(u)
    }
    fn platform_half_mm(&mut self) -> f64 {
        let u = self.model.platform_half_u_mm();
        self.scalar(u)
    }
}

/// The linearised result.
#[derive(Clone, Debug, PartialEq)]
pub struct Linear {
    /// Scalar error inputs with a non-zero standard uncertainty.
    pub inputs: usize,
    /// Standard uncertainty of each parameter, mm (rad for the axis).
    pub u: [f64; PARAMETER_COUNT],
}

/// A perturbed calibration of the linearised propagation failed; the calibration's error is
/// the source.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("linearised propagation: {0}")]
pub struct LinearError(#[from] pub CalibrationError<f64>);

fn parameters(data: &PerfectDataset, probe: &mut Probe<'_>) -> Result<[f64; PARAMETER_COUNT], LinearError> {
    let input = data.input(probe);
    Ok(calibrate(&input)?.hexapod.to_parameters())
}

/// Runs the linearised propagation of `model` through the calibration of `data`.
///
/// # Errors
/// [`LinearError`] with the calibration's error, if a perturbed calibration fails.
pub fn propagate(data: &PerfectDataset, model: &ErrorModel) -> Result<Linear, LinearError> {
    let mut us = Vec::new();
    let mut probe = Probe { model, target: usize::MAX, sign: 0.0, count: 0, record: Some(&mut us) };
    parameters(data, &mut probe)?;
    let active: Vec<(usize, f64)> = us.iter().copied().enumerate().filter(|(_, u)| *u > 0.0).collect();
    let contributions: Vec<Result<[f64; PARAMETER_COUNT], LinearError>> = active
        .par_iter()
        .map(|&(target, _)| {
            let plus = parameters(data, &mut Probe { model, target, sign: 1.0, count: 0, record: None })?;
            let minus = parameters(data, &mut Probe { model, target, sign: -1.0, count: 0, record: None })?;
            let mut c = [0.0; PARAMETER_COUNT];
            for ((c, p), m) in c.iter_mut().zip(&plus).zip(&minus) {
                *c = (p - m) / 2.0;
            }
            Ok(c)
        })
        .collect();
    let mut var = [0.0; PARAMETER_COUNT];
    for c in contributions {
        for (v, x) in var.iter_mut().zip(&c?) {
            *v += x * x;
        }
    }
    Ok(Linear { inputs: active.len(), u: var.map(f64::sqrt) })
}
