//! The linearised propagation (GUM uncertainty framework, JCGM 100 §5) through the same
//! calibration, to validate the Monte Carlo result against (GUM S1 §8).
//!
//! Every scalar error input of the simulated procedure — each tracker reading's three
//! components (along the beam and across it) and each strut-half error at each pause — is
//! perturbed alone by ± its standard uncertainty; the calibration is re-run and the central
//! difference gives that input's contribution cᵢ·u(xᵢ) to every parameter. The inputs are
//! independent, so u²(yₖ) = Σᵢ (cₖᵢ·u(xᵢ))².
//!
//! [`contributions`] keeps each input's column cᵢ·u(xᵢ) with a label (which error, which
//! step of the procedure, which station), from which the plan search's sensitivity analysis
//! groups them (`planning::sensitivity`).

use hexcal_core::calibration::{CalibrationError, calibrate_with};
use hexcal_core::hexapod::PARAMETER_COUNT;
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::procedure::budget::{Beam, Draw, ErrorModel, Phase};
use crate::procedure::dataset::PerfectDataset;

/// What kind of error a scalar input is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A tracker reading's error along the beam (the distance MPE).
    TrackerAlong,
    /// One of a tracker reading's two errors across the beam (the transverse MPE).
    TrackerTransverse,
    /// The fixed strut's base-joint half-strut error at one pause.
    BaseHalf,
    /// The fixed strut's platform-joint half-strut error at one pause.
    PlatformHalf,
}

/// One scalar input: its kind, the procedure's step it enters at and its standard
/// uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputLabel {
    /// What error it is.
    pub kind: InputKind,
    /// Where in the procedure (for a tracker reading, the station is the phase's: station 0
    /// outside the frames and sweeps).
    pub phase: Phase,
    /// Its standard uncertainty, mm.
    pub u_mm: f64,
}

/// A draw that is zero everywhere but at input `target`, where it is `sign` × u; it counts
/// inputs in draw order and can record each input's label.
struct Probe<'a> {
    model: &'a ErrorModel,
    target: usize,
    sign: f64,
    count: usize,
    phase: Phase,
    record: Option<&'a mut Vec<InputLabel>>,
}

impl Probe<'_> {
    fn scalar(&mut self, kind: InputKind, u_mm: f64) -> f64 {
        let i = self.count;
        self.count += 1;
        if let Some(r) = self.record.as_deref_mut() {
            r.push(InputLabel { kind, phase: self.phase, u_mm });
        }
        if i == self.target { self.sign * u_mm } else { 0.0 }
    }
}

impl Draw for Probe<'_> {
    fn tracker(&mut self, beam: &Beam) -> Vector3<f64> {
        let (ud, ut) = self.model.tracker_u_mm(beam.range_mm);
        let frame = beam.frame;
        frame[0] * self.scalar(InputKind::TrackerAlong, ud)
            + frame[1] * self.scalar(InputKind::TrackerTransverse, ut)
            + frame[2] * self.scalar(InputKind::TrackerTransverse, ut)
    }
    fn base_half_mm(&mut self) -> f64 {
        let u = self.model.base_half_u_mm();
        self.scalar(InputKind::BaseHalf, u)
    }
    fn platform_half_mm(&mut self) -> f64 {
        let u = self.model.platform_half_u_mm();
        self.scalar(InputKind::PlatformHalf, u)
    }
    fn phase(&mut self, phase: Phase) {
        self.phase = phase;
    }
}

fn probe(model: &ErrorModel, target: usize, sign: f64) -> Probe<'_> {
    Probe { model, target, sign, count: 0, phase: Phase::Worktable, record: None }
}

/// Each input's contribution to every parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Contributions {
    /// The inputs with a non-zero standard uncertainty, in draw order.
    pub labels: Vec<InputLabel>,
    /// For each of them, cᵢ·u(xᵢ): the parameters' change (mm, rad for the axis) when that
    /// input alone is at its standard uncertainty, by central differences.
    pub columns: Vec<[f64; PARAMETER_COUNT]>,
}

impl Contributions {
    /// The standard uncertainty of each parameter, √Σᵢ (cₖᵢ·u(xᵢ))².
    #[must_use]
    pub fn u(&self) -> [f64; PARAMETER_COUNT] {
        let mut var = [0.0; PARAMETER_COUNT];
        for c in &self.columns {
            for (v, x) in var.iter_mut().zip(c) {
                *v += x * x;
            }
        }
        var.map(f64::sqrt)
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
    Ok(calibrate_with(&input, &data.calibration)?.hexapod.to_parameters())
}

/// Runs the linearised propagation of `model` through the calibration of `data`.
///
/// # Errors
/// [`LinearError`] with the calibration's error, if a perturbed calibration fails.
pub fn propagate(data: &PerfectDataset, model: &ErrorModel) -> Result<Linear, LinearError> {
    let c = contributions(data, model)?;
    Ok(Linear { inputs: c.labels.len(), u: c.u() })
}

/// Every input's labelled contribution to the parameters ([`Contributions`]).
///
/// # Errors
/// [`LinearError`] with the calibration's error, if a perturbed calibration fails.
pub fn contributions(data: &PerfectDataset, model: &ErrorModel) -> Result<Contributions, LinearError> {
    let mut labels = Vec::new();
    let mut recorder = probe(model, usize::MAX, 0.0);
    recorder.record = Some(&mut labels);
    parameters(data, &mut recorder)?;
    let active: Vec<(usize, InputLabel)> = labels.iter().copied().enumerate().filter(|(_, l)| l.u_mm > 0.0).collect();
    let columns: Vec<Result<[f64; PARAMETER_COUNT], LinearError>> = active
        .par_iter()
        .map(|&(target, _)| {
            let plus = parameters(data, &mut probe(model, target, 1.0))?;
            let minus = parameters(data, &mut probe(model, target, -1.0))?;
            let mut c = [0.0; PARAMETER_COUNT];
            for ((c, p), m) in c.iter_mut().zip(&plus).zip(&minus) {
                *c = (p - m) / 2.0;
            }
            Ok(c)
        })
        .collect();
    Ok(Contributions {
        labels: active.into_iter().map(|(_, l)| l).collect(),
        columns: columns.into_iter().collect::<Result<_, _>>()?,
    })
}
