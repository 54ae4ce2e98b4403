//! The firmware parameter block decoder on arbitrary bytes: refused, or a valid block that
//! re-encodes to the same bytes — never a panic.
#![no_main]

use hexcal_core::block::{BLOCK_LEN, ParameterBlock, seal};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(block) = ParameterBlock::decode(data) {
        assert!(block.hexapod.to_parameters().iter().all(|v| v.is_finite()));
        assert_eq!(&block.encode()[..], data);
    }
    // The same bytes resealed, so that the fuzzer reaches the validation behind the CRC.
    if data.len() == BLOCK_LEN {
        let mut sealed = [0_u8; BLOCK_LEN];
        sealed.copy_from_slice(data);
        seal(&mut sealed);
        if let Ok(block) = ParameterBlock::decode(&sealed) {
            assert!(block.hexapod.to_parameters().iter().all(|v| v.is_finite()));
        }
    }
});
