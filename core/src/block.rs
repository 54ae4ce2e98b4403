//! The calibrated parameter block: what the host writes and the controller loads, one codec
//! for both sides (`hexcal export block` writes it, `hexcal-firmware-sim` loads it).
//!
//! Layout (little-endian, [`BLOCK_LEN`] bytes; the offsets are the constants [`MAGIC_AT`] …
//! [`CRC_AT`], and [`value_at`] of the value indices [`KINEMATIC`] … [`STROKE_MAX`], which the
//! encoder and the decoder both use and a test checks against this table):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `HXCP` |
//! | 4 | 2 | layout version ([`VERSION`]) |
//! | 6 | 2 | count of f32 values that follow ([`VALUES`]) |
//! | 8 | 2 | assembly mode: 1 platform below base, 2 platform above base |
//! | 10 | 2 | reserved, zero |
//! | 12 | 4 × 47 | kinematic parameters in the core's layout (`hexcal_core::hexapod::layout`: mm; axis direction cosines) |
//! | 200 | 4 × 6 | strut expansion coefficients, 1/°C |
//! | 224 | 4 | reference temperature, °C |
//! | 228 | 4 × 6 | sensor offsets, mm |
//! | 252 | 4 × 6 | sensor scales |
//! | 276 | 4 × 6 | stroke minima, mm |
//! | 300 | 4 × 6 | stroke maxima, mm |
//! | 324 | 4 | CRC-32 (ISO-HDLC, as zlib) of bytes 0..324 |
//!
//! A block of another layout version (version 1 has no assembly mode) is refused with
//! [`BlockError::Version`].

use core::fmt;

use crate::correction::{CorrectionError, Stroke, StrutCorrection};
use crate::hexapod::{PARAMETER_COUNT, STRUTS};
use crate::{AssemblyMode, Hexapod, HexapodError};

/// Magic bytes at the start of a block.
pub const MAGIC: [u8; 4] = *b"HXCP";
/// The layout version this controller reads.
pub const VERSION: u16 = 2;
/// Byte offset of the magic.
pub const MAGIC_AT: usize = 0;
/// Byte offset of the layout version (u16).
pub const VERSION_AT: usize = 4;
/// Byte offset of the value count (u16).
pub const COUNT_AT: usize = 6;
/// Byte offset of the assembly-mode code (u16).
pub const ASSEMBLY_AT: usize = 8;
/// Byte offset of the reserved u16, zero.
pub const RESERVED_AT: usize = 10;
/// Bytes before the values: magic, version, value count, assembly mode, reserved.
pub const HEADER_LEN: usize = 12;

/// Index among the f32 values of the first kinematic parameter (the core's layout).
pub const KINEMATIC: usize = 0;
/// Index of strut 0's expansion coefficient, 1/°C; strut i's at `EXPANSION + i`.
pub const EXPANSION: usize = KINEMATIC + PARAMETER_COUNT;
/// Index of the reference temperature, °C.
pub const REFERENCE_TEMPERATURE: usize = EXPANSION + STRUTS;
/// Index of strut 0's sensor offset, mm.
pub const SENSOR_OFFSET: usize = REFERENCE_TEMPERATURE + 1;
/// Index of strut 0's sensor scale.
pub const SENSOR_SCALE: usize = SENSOR_OFFSET + STRUTS;
/// Index of strut 0's stroke minimum, mm.
pub const STROKE_MIN: usize = SENSOR_SCALE + STRUTS;
/// Index of strut 0's stroke maximum, mm.
pub const STROKE_MAX: usize = STROKE_MIN + STRUTS;
/// f32 values in the block.
pub const VALUES: usize = STROKE_MAX + STRUTS;

/// Byte offset of the f32 value of index `value` (one of the indices above, plus a strut or
/// parameter number).
#[must_use]
pub const fn value_at(value: usize) -> usize {
    HEADER_LEN + 4 * value
}

/// Byte offset of the CRC-32.
pub const CRC_AT: usize = value_at(VALUES);
/// Length of a block, bytes.
pub const BLOCK_LEN: usize = CRC_AT + 4;

const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Why a block was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum BlockError {
    /// The block is not [`BLOCK_LEN`] bytes.
    Length {
        /// Bytes given.
        got: usize,
    },
    /// The magic is wrong: not a parameter block.
    Magic,
    /// A layout version this controller cannot read.
    Version {
        /// The block's version.
        got: u16,
    },
    /// The value count in the header is not [`VALUES`].
    ValueCount {
        /// The count the block gives.
        got: u16,
    },
    /// The assembly-mode code is neither 1 nor 2, or the reserved bytes are not zero.
    Assembly {
        /// The code the block gives.
        code: u16,
    },
    /// The CRC does not match: the block is corrupt.
    Checksum {
        /// CRC stored in the block.
        stored: u32,
        /// CRC of the block's bytes.
        computed: u32,
    },
    /// The kinematic parameters are not a valid hexapod.
    Parameters(HexapodError),
    /// The correction parameters are invalid (non-finite, scale ≤ 0, empty stroke).
    Correction(CorrectionError<f32>),
}

impl fmt::Display for BlockError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length { got } => {
                write!(f, "parameter block is {got} bytes, expected {BLOCK_LEN}")
            }
            Self::Magic => write!(f, "not a parameter block (bad magic)"),
            Self::Version { got } => write!(f, "parameter block version {got}, this controller reads {VERSION}"),
            Self::ValueCount { got } => write!(f, "parameter block holds {got} values, expected {VALUES}"),
            Self::Assembly { code } => write!(f, "parameter block: unknown assembly mode code {code}"),
            Self::Checksum { stored, computed } => {
                write!(f, "parameter block corrupt: CRC {stored:#010x}, computed {computed:#010x}")
            }
            Self::Parameters(e) => write!(f, "parameter block: {e}"),
            Self::Correction(e) => write!(f, "parameter block: {e}"),
        }
    }
}

impl core::error::Error for BlockError {}

/// A decoded, validated parameter block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterBlock {
    /// The calibrated kinematic parameters.
    pub hexapod: Hexapod<f32>,
    /// The strut correction.
    pub correction: StrutCorrection<f32>,
}

fn assembly_code(mode: AssemblyMode) -> u16 {
    match mode {
        AssemblyMode::PlatformBelowBase => 1,
        AssemblyMode::PlatformAboveBase => 2,
    }
}

fn le_u16(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes.get(at).copied().unwrap_or(0), bytes.get(at + 1).copied().unwrap_or(0)])
}

impl ParameterBlock {
    /// Encodes the block.
    #[must_use]
    pub fn encode(&self) -> [u8; BLOCK_LEN] {
        let mut values = [0.0_f32; VALUES];
        let c = &self.correction;
        let stroke = c.stroke();
        put(&mut values, KINEMATIC, self.hexapod.to_parameters());
        put(&mut values, EXPANSION, *c.expansion_per_c());
        put(&mut values, REFERENCE_TEMPERATURE, [c.reference_temperature_c()]);
        put(&mut values, SENSOR_OFFSET, *c.sensor_offset_mm());
        put(&mut values, SENSOR_SCALE, *c.sensor_scale());
        put(&mut values, STROKE_MIN, stroke.map(|s| s.min_mm));
        put(&mut values, STROKE_MAX, stroke.map(|s| s.max_mm));
        let mut out = [0_u8; BLOCK_LEN];
        put_bytes(&mut out, MAGIC_AT, MAGIC);
        put_bytes(&mut out, VERSION_AT, VERSION.to_le_bytes());
        put_bytes(&mut out, COUNT_AT, (VALUES as u16).to_le_bytes());
        put_bytes(&mut out, ASSEMBLY_AT, assembly_code(self.hexapod.assembly()).to_le_bytes());
        put_bytes(&mut out, RESERVED_AT, [0, 0]);
        for (k, v) in values.iter().enumerate() {
            put_bytes(&mut out, value_at(k), v.to_le_bytes());
        }
        seal(&mut out);
        out
    }

    /// Decodes and validates a block.
    ///
    /// # Errors
    /// [`BlockError`]: wrong length, magic, version or value count, a CRC mismatch, an
    /// unknown assembly mode, or parameters that `Hexapod::from_parameters` or
    /// `StrutCorrection::new` refuse.
    pub fn decode(bytes: &[u8]) -> Result<Self, BlockError> {
        if bytes.len() != BLOCK_LEN {
            return Err(BlockError::Length { got: bytes.len() });
        }
        let (body, tail) = bytes.split_at(CRC_AT);
        if body.get(MAGIC_AT..MAGIC_AT + MAGIC.len()) != Some(&MAGIC[..]) {
            return Err(BlockError::Magic);
        }
        let version = le_u16(body, VERSION_AT);
        if version != VERSION {
            return Err(BlockError::Version { got: version });
        }
        let mut stored = [0_u8; 4];
        stored.copy_from_slice(tail);
        let stored = u32::from_le_bytes(stored);
        let computed = CRC.checksum(body);
        if stored != computed {
            return Err(BlockError::Checksum { stored, computed });
        }
        let count = le_u16(body, COUNT_AT);
        if usize::from(count) != VALUES {
            return Err(BlockError::ValueCount { got: count });
        }
        let code = le_u16(body, ASSEMBLY_AT);
        let assembly = match (code, le_u16(body, RESERVED_AT)) {
            (1, 0) => AssemblyMode::PlatformBelowBase,
            (2, 0) => AssemblyMode::PlatformAboveBase,
            _ => return Err(BlockError::Assembly { code }),
        };
        let mut values = [0.0_f32; VALUES];
        for (v, chunk) in values.iter_mut().zip(body.get(value_at(0)..).unwrap_or(&[]).chunks_exact(4)) {
            let mut b = [0_u8; 4];
            b.copy_from_slice(chunk);
            *v = f32::from_le_bytes(b);
        }
        Self::from_values(&values, assembly)
    }

    fn from_values(v: &[f32; VALUES], assembly: AssemblyMode) -> Result<Self, BlockError> {
        let kinematic: [f32; PARAMETER_COUNT] = take(v, KINEMATIC);
        let hexapod = Hexapod::from_parameters(&kinematic, assembly).map_err(BlockError::Parameters)?;
        let (mins, maxs): ([f32; STRUTS], [f32; STRUTS]) = (take(v, STROKE_MIN), take(v, STROKE_MAX));
        let stroke: [Stroke<f32>; STRUTS] = core::array::from_fn(|i| Stroke {
            min_mm: mins.get(i).copied().unwrap_or(f32::NAN),
            max_mm: maxs.get(i).copied().unwrap_or(f32::NAN),
        });
        let [reference] = take(v, REFERENCE_TEMPERATURE);
        let correction =
            StrutCorrection::new(take(v, EXPANSION), reference, take(v, SENSOR_OFFSET), take(v, SENSOR_SCALE), stroke)
                .map_err(BlockError::Correction)?;
        Ok(Self { hexapod, correction })
    }
}

/// The `N` values from index `start` (NaN past the end, which the constants rule out).
fn take<const N: usize>(values: &[f32], start: usize) -> [f32; N] {
    core::array::from_fn(|i| values.get(start + i).copied().unwrap_or(f32::NAN))
}

/// Writes `field` into `values` from index `start`.
fn put<const N: usize>(values: &mut [f32; VALUES], start: usize, field: [f32; N]) {
    for (slot, v) in values.iter_mut().skip(start).zip(field) {
        *slot = v;
    }
}

/// Writes `field` into `block` from byte `at`.
fn put_bytes<const N: usize>(block: &mut [u8; BLOCK_LEN], at: usize, field: [u8; N]) {
    for (slot, b) in block.iter_mut().skip(at).zip(field) {
        *slot = b;
    }
}

/// Writes the CRC of every byte before it into the last four bytes.
pub fn seal(block: &mut [u8; BLOCK_LEN]) {
    let crc = CRC.checksum(block.get(..CRC_AT).unwrap_or(&[]));
    if let Some(tail) = block.get_mut(CRC_AT..) {
        tail.copy_from_slice(&crc.to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::nominal;

    fn block() -> (ParameterBlock, [u8; BLOCK_LEN]) {
        let b = ParameterBlock {
            hexapod: nominal::hexapod::<f32>(),
            correction: StrutCorrection::ideal(nominal::stroke()).unwrap(),
        };
        let bytes = b.encode();
        (b, bytes)
    }

    #[test]
    fn round_trip() {
        let (b, bytes) = block();
        let back = ParameterBlock::decode(&bytes).unwrap();
        let (x, y) = (back.hexapod.to_parameters(), b.hexapod.to_parameters());
        for i in 0..PARAMETER_COUNT {
            assert!((x[i] - y[i]).abs() <= 1e-6 * (1.0 + y[i].abs()), "{i}");
        }
        assert_eq!(back.correction, b.correction);
    }

    #[test]
    fn corrupt_blocks_are_refused() {
        let (_, bytes) = block();
        assert_eq!(ParameterBlock::decode(&bytes[..100]), Err(BlockError::Length { got: 100 }));
        let mut bad = bytes;
        bad[0] = b'X';
        assert_eq!(ParameterBlock::decode(&bad), Err(BlockError::Magic));
        let mut bad = bytes;
        bad[4] = 9;
        assert_eq!(ParameterBlock::decode(&bad), Err(BlockError::Version { got: 9 }));
        let mut bad = bytes;
        bad[50] ^= 0x10;
        assert!(matches!(ParameterBlock::decode(&bad), Err(BlockError::Checksum { .. })));
    }

    #[test]
    fn out_of_range_values_with_a_good_checksum_are_refused() {
        let (_, mut bytes) = block();
        // Sensor scale of strut 3 set to −1, then resealed.
        let at = value_at(SENSOR_SCALE + 3);
        bytes[at..at + 4].copy_from_slice(&(-1.0_f32).to_le_bytes());
        seal(&mut bytes);
        assert_eq!(
            ParameterBlock::decode(&bytes),
            Err(BlockError::Correction(CorrectionError::InvalidScale { strut: 3 }))
        );
        // A NaN joint coordinate.
        let (_, mut bytes) = block();
        bytes[HEADER_LEN..HEADER_LEN + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        seal(&mut bytes);
        assert_eq!(ParameterBlock::decode(&bytes), Err(BlockError::Parameters(HexapodError::NonFinite)));
        // An unknown assembly mode, a wrong value count.
        let (_, mut bytes) = block();
        bytes[8] = 3;
        seal(&mut bytes);
        assert_eq!(ParameterBlock::decode(&bytes), Err(BlockError::Assembly { code: 3 }));
        let (_, mut bytes) = block();
        bytes[6] = 1;
        seal(&mut bytes);
        assert!(matches!(ParameterBlock::decode(&bytes), Err(BlockError::ValueCount { .. })));
    }

    #[test]
    fn every_single_bit_flip_is_refused() {
        let (_, bytes) = block();
        for byte in 0..BLOCK_LEN {
            for bit in 0..8 {
                let mut bad = bytes;
                bad[byte] ^= 1 << bit;
                assert!(ParameterBlock::decode(&bad).is_err(), "flip of bit {bit} of byte {byte} accepted");
            }
        }
    }

    #[test]
    fn truncated_oversized_and_wrong_version_blocks_have_their_own_errors() {
        let (_, bytes) = block();
        assert_eq!(ParameterBlock::decode(&bytes[..BLOCK_LEN - 1]), Err(BlockError::Length { got: BLOCK_LEN - 1 }));
        let mut long = [0_u8; BLOCK_LEN + 1];
        long[..BLOCK_LEN].copy_from_slice(&bytes);
        assert_eq!(ParameterBlock::decode(&long), Err(BlockError::Length { got: BLOCK_LEN + 1 }));
        assert_eq!(ParameterBlock::decode(&[]), Err(BlockError::Length { got: 0 }));
        let mut old = bytes;
        old[4..6].copy_from_slice(&1_u16.to_le_bytes());
        seal(&mut old);
        assert_eq!(ParameterBlock::decode(&old), Err(BlockError::Version { got: 1 }));
    }

    #[test]
    fn the_assembly_mode_travels_with_the_block() {
        let hex = nominal::hexapod::<f32>();
        let above = Hexapod::from_parameters(&hex.to_parameters(), AssemblyMode::PlatformAboveBase).unwrap();
        let b = ParameterBlock { hexapod: above, correction: StrutCorrection::ideal(nominal::stroke()).unwrap() };
        let back = ParameterBlock::decode(&b.encode()).unwrap();
        assert_eq!(back.hexapod.assembly(), AssemblyMode::PlatformAboveBase);
    }

    /// The offset column of the module's layout table, row by row, against the constants.
    #[test]
    fn the_documented_offsets_are_the_codecs() {
        let doc: std::vec::Vec<(usize, &str)> = include_str!("block.rs")
            .lines()
            .filter_map(|l| l.strip_prefix("//! | "))
            .filter_map(|row| {
                let (offset, rest) = row.split_once(" | ")?;
                Some((offset.parse().ok()?, rest))
            })
            .collect();
        let offsets: std::vec::Vec<usize> = doc.iter().map(|(o, _)| *o).collect();
        let code = [
            MAGIC_AT,
            VERSION_AT,
            COUNT_AT,
            ASSEMBLY_AT,
            RESERVED_AT,
            value_at(KINEMATIC),
            value_at(EXPANSION),
            value_at(REFERENCE_TEMPERATURE),
            value_at(SENSOR_OFFSET),
            value_at(SENSOR_SCALE),
            value_at(STROKE_MIN),
            value_at(STROKE_MAX),
            CRC_AT,
        ];
        assert_eq!(offsets, code);
        assert_eq!(code, [0, 4, 6, 8, 10, 12, 200, 224, 228, 252, 276, 300, 324]);
        assert_eq!((HEADER_LEN, VALUES, BLOCK_LEN), (12, 78, 328));
        // Each field at its offset in an encoded block: a strut's value by its strut number.
        let mut b = block().0;
        let stroke = b.correction.stroke().map(|s| Stroke { min_mm: s.min_mm, max_mm: s.max_mm + 1.0 });
        b.correction =
            StrutCorrection::new([1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5], 20.5, [0.1; 6], [1.0; 6], stroke).unwrap();
        let bytes = b.encode();
        let f32_at = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!(&bytes[MAGIC_AT..MAGIC_AT + 4], b"HXCP");
        assert_eq!(u16::from_le_bytes([bytes[VERSION_AT], bytes[VERSION_AT + 1]]), VERSION);
        assert_eq!(f32_at(value_at(KINEMATIC + 40)), b.hexapod.to_parameters()[40]);
        assert_eq!(f32_at(value_at(EXPANSION + 2)), 3e-5);
        assert_eq!(f32_at(value_at(REFERENCE_TEMPERATURE)), 20.5);
        assert_eq!(f32_at(value_at(STROKE_MAX + 5)), stroke[5].max_mm);
        assert_eq!(f32_at(value_at(STROKE_MIN + 5)), stroke[5].min_mm);
        assert_eq!(ParameterBlock::decode(&bytes).unwrap().correction, b.correction);
    }
}
