//! The controller's parameter block of a machine (`hexcal_core::block`): built from the
//! machine's model in f32, as the firmware takes it, and printed back for a person.

use std::fmt::Write as _;

use hexcal_core::block::{BLOCK_LEN, BlockError, ParameterBlock, VERSION};
use hexcal_core::correction::{CorrectionError, Stroke, StrutCorrection};
use hexcal_core::hexapod::PARAMETER_COUNT;
use hexcal_core::hexapod::layout::PARAMETERS;
use hexcal_core::{Hexapod, HexapodError};

use crate::config::MachineConfig;
use crate::machine::{Machine, MachineError};

/// Why a machine's parameter block could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BlockExportError {
    /// The machine cannot be built from its description.
    #[error("machine: {0}")]
    Machine(#[from] MachineError),
    /// The parameters rounded to f32 are not a valid hexapod.
    #[error("parameters in f32: {0}")]
    Parameters(HexapodError),
    /// The strut correction is invalid.
    #[error("strut correction: {0}")]
    Correction(CorrectionError<f32>),
    /// The encoded block does not decode (a broken invariant of the codec).
    #[error("the encoded block does not decode: {0}")]
    RoundTrip(BlockError),
}

/// The parameter block of the machine `config` describes, and the largest change rounding to
/// f32 made to a parameter (mm, or the direction cosines' unit for the axis).
///
/// The machine file gives the kinematic model and the stroke; it has no thermal or sensor
/// calibration yet, so the correction is the ideal one (no thermal expansion, sensor offsets
/// 0, scales 1) with the file's stroke limits.
///
/// # Errors
/// [`BlockExportError`].
pub fn machine_block(config: &MachineConfig) -> Result<(ParameterBlock, f64), BlockExportError> {
    let machine = Machine::controller(config)?;
    let values64 = machine.hexapod.to_parameters();
    let values32 = values64.map(|v| v as f32);
    let hexapod =
        Hexapod::from_parameters(&values32, machine.hexapod.assembly()).map_err(BlockExportError::Parameters)?;
    let rounding =
        hexapod.to_parameters().iter().zip(&values64).fold(0.0_f64, |a, (f, d)| a.max((f64::from(*f) - d).abs()));
    let stroke = machine.stroke.map(|s| Stroke { min_mm: s.min_mm as f32, max_mm: s.max_mm as f32 });
    let correction = StrutCorrection::ideal(stroke).map_err(BlockExportError::Correction)?;
    let block = ParameterBlock { hexapod, correction };
    ParameterBlock::decode(&block.encode()).map_err(BlockExportError::RoundTrip)?;
    Ok((block, rounding))
}

/// The block as a person reads it: layout version, assembly mode, the 47 parameters with
/// names and units, the correction.
#[must_use]
pub fn render_block(block: &ParameterBlock) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "parameter block, layout version {VERSION}, {BLOCK_LEN} bytes, f32");
    let _ = writeln!(out, "assembly mode: {}", block.hexapod.assembly());
    let values = block.hexapod.to_parameters();
    for (info, v) in PARAMETERS.iter().zip(values.iter()).take(PARAMETER_COUNT) {
        let _ = writeln!(out, "  {:<12} {:>14.6} {}", info.name, v, info.unit.symbol());
    }
    let c = &block.correction;
    let _ = writeln!(out, "strut correction (reference temperature {} °C):", c.reference_temperature_c());
    for i in 0..6 {
        let s = c.stroke()[i];
        let _ = writeln!(
            out,
            "  strut {i}: expansion {:e} /°C, sensor offset {} mm, scale {}, stroke [{}, {}] mm",
            c.expansion_per_c()[i],
            c.sensor_offset_mm()[i],
            c.sensor_scale()[i],
            s.min_mm,
            s.max_mm
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_machine_block_round_trips_and_prints() {
        let (block, rounding) = machine_block(&MachineConfig::default()).unwrap();
        // f32 keeps 24 bits: about 6e-5 mm at 1,560 mm.
        assert!(rounding < 1e-4, "{rounding}");
        let back = ParameterBlock::decode(&block.encode()).unwrap();
        assert_eq!(back, block);
        let text = render_block(&back);
        assert!(text.contains("platform-below-base") && text.contains("L0_5") && text.contains("axis.y"), "{text}");
    }
}
