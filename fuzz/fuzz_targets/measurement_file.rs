//! The measurement-file intake on arbitrary text: a tracker CSV (or a dataset when the text
//! is a JSON object) read, matched by name to the built-in machine's program and calibrated
//! — refused with a message at any stage, never a panic, and a calibration that succeeds has
//! finite parameters.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use hexcal::config::MachineConfig;
use hexcal::program::intake::{Units, assemble, csv_file, dataset};
use hexcal::program::{Program, program};
use libfuzzer_sys::fuzz_target;

fn the_program() -> &'static Program {
    static PROGRAM: OnceLock<Program> = OnceLock::new();
    PROGRAM.get_or_init(|| program(&MachineConfig::default()).unwrap())
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.csv");
    let readings = if dataset::is_dataset(text) {
        dataset::parse(path, text)
    } else {
        csv_file::parse(path, text, Some(Units::Mm), false).map(|(r, _)| r)
    };
    let Ok(readings) = readings else { return };
    for r in &readings {
        assert!(r.xyz_mm.iter().all(|v| v.is_finite()));
    }
    let Ok(assembled) = assemble(path, the_program(), &readings, &[], 100.0) else { return };
    if let Ok(cal) = hexcal_core::calibration::calibrate(&assembled.input) {
        assert!(cal.hexapod.to_parameters().iter().all(|v| v.is_finite()));
    }
});
