//! The calibration procedure simulated on the physical machine (paper step 4), and its
//! corruption by the error model in each Monte Carlo trial (step 5).
//!
//! Physics first, then measurement. The controller commands each pose of the plan with the
//! nominal model; the physical machine turns the commanded displacements into its own strut
//! lengths (its true initial lengths plus the displacements) and its platform goes where its
//! true geometry puts it (forward kinematics). The gauge points are where the physical struts
//! and platform carry them; only then does the tracker measure them, in its own frame.
//!
//! In a trial the machine's strut-length errors move the platform by J⁻¹·δL (the pose
//! sensitivity stored with each pose, exact to first order: the neglected second-order term
//! is of the order δL²/L ≈ 1e-7 mm for δL = 16 µm), and the fixed strut's base half changes
//! the gauge fixture's distance from the base joint.

use hexcal_core::calibration::{CalibrationOptions, DefaultCalibrationInput, SharedCentres};

use crate::config::MachineConfig;
use crate::procedure::budget::Draw;
use crate::procedure::measure::Measurements;
use crate::procedure::physical::{PhysicalProcedure, ProcedureError};

/// The perfect dataset: the plan executed on the physical machine and the measurement
/// geometry through which each trial's errors reach the calibration input.
#[derive(Clone, Debug, PartialEq)]
pub struct PerfectDataset {
    /// Where everything the plan measures physically is, and the truth.
    pub procedure: PhysicalProcedure,
    /// The measurement geometry, precomputed for the trials.
    pub measurements: Measurements,
    /// How every trial calibrates: the shared joint centres of `plan.shared_joint_centres`.
    pub calibration: CalibrationOptions,
}

impl PerfectDataset {
    /// Simulates the whole plan of `config` on its physical machine.
    ///
    /// # Errors
    /// [`ProcedureError`].
    pub fn build(config: &MachineConfig) -> Result<Self, ProcedureError> {
        let procedure = PhysicalProcedure::build(config)?;
        let measurements = Measurements::new(&procedure)?;
        let calibration = calibration_options(config, &procedure.nominal.hexapod)?;
        Ok(Self { procedure, measurements, calibration })
    }

    /// The calibration input one trial measures: the perfect data with the errors `draw`
    /// gives (a random trial, a single-input probe for the linear method, or none at all).
    pub fn input(&self, draw: &mut impl Draw) -> DefaultCalibrationInput<f64> {
        let mut input = DefaultCalibrationInput::new();
        self.measurements.fill(&mut input, draw);
        input
    }
}

/// The calibration's options for `config` on its nominal machine `nominal`.
///
/// # Errors
/// [`ProcedureError::NoSharedCentre`] for `plan.shared_joint_centres = true` on a machine
/// whose joints do not share a centre.
pub fn calibration_options(
    config: &MachineConfig,
    nominal: &hexcal_core::Hexapod<f64>,
) -> Result<CalibrationOptions, ProcedureError> {
    if !config.plan.shared_joint_centres {
        return Ok(CalibrationOptions::default());
    }
    let shared = SharedCentres::of(nominal);
    if shared == SharedCentres::default() {
        return Err(ProcedureError::NoSharedCentre);
    }
    Ok(CalibrationOptions { shared, ..CalibrationOptions::default() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedure::budget::NoErrors;
    use hexcal_core::calibration::calibrate;

    #[test]
    fn perfect_data_returns_the_true_parameters() {
        let config = MachineConfig::default();
        let data = PerfectDataset::build(&config).unwrap();
        let input = data.input(&mut NoErrors);
        let cal = calibrate(&input).unwrap();
        let got = cal.hexapod.to_parameters();
        let want = data.procedure.truth.hexapod.to_parameters();
        let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("perfect data: largest parameter error {worst:e}");
        assert!(worst <= 1e-9, "largest parameter error {worst:e}");
    }

    #[test]
    fn a_plan_larger_than_the_calibration_input_is_refused() {
        // Through the machine file: validation names the key.
        let mut config = MachineConfig::default();
        config.plan.sweep_poses = 40;
        match PerfectDataset::build(&config) {
            Err(ProcedureError::Config(crate::config::ConfigError::Invalid { key, .. })) => {
                assert_eq!(key, "plan.sweep_poses");
            }
            other => panic!("{other:?}"),
        }
        // A procedure assembled by hand: the measurement geometry refuses it.
        let mut procedure = PhysicalProcedure::build(&MachineConfig::default()).unwrap();
        procedure.table_m.extend(std::iter::repeat_n(nalgebra::Point3::origin(), 40));
        match Measurements::new(&procedure) {
            Err(ProcedureError::Capacity { what, count, capacity }) => {
                assert_eq!((what, count, capacity), ("worktable points", 56, 32));
            }
            other => panic!("{other:?}"),
        }
        procedure.table_m.truncate(16);
        procedure.sweep_station[2] = 5;
        assert!(matches!(Measurements::new(&procedure), Err(ProcedureError::Capacity { .. })));
    }
}
