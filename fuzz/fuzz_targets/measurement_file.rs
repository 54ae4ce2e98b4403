//! The measurement-file intake on arbitrary text: a tracker CSV (or a dataset when the text
//! is a JSON object, in the units it states), optionally after a name map (`lab,hexcal` rows,
//! then a line `---`), matched by name to the built-in machine's program, checked for
//! physical possibility and calibrated — refused with a message at any stage, never a panic;
//! readings are finite and in reach, and a calibration that succeeds has finite parameters.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use hexcal::config::MachineConfig;
use hexcal::judge::checks::geometry::{self, Context};
use hexcal::judge::checks::{Checks, result};
use hexcal::program::intake::text::MAX_COORDINATE_MM;
use hexcal::program::intake::{Units, assemble, csv_file, read};
use hexcal::program::{Program, program};
use libfuzzer_sys::fuzz_target;

fn the_program() -> &'static Program {
    static PROGRAM: OnceLock<Program> = OnceLock::new();
    PROGRAM.get_or_init(|| program(&MachineConfig::default()).unwrap())
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let (map, text) = match text.split_once("\n---\n") {
        Some((map, rest)) => (Some(map), rest),
        None => (None, text),
    };
    let path = Path::new("fuzz.csv");
    let map = match map.map(|m| csv_file::parse_map(Path::new("map.csv"), m, the_program())) {
        Some(Ok(map)) => Some(map),
        Some(Err(e)) => {
            assert!(!e.to_string().is_empty());
            return;
        }
        None => None,
    };
    // A CSV without a units line is read as mm (as `--units mm` would), to reach further in.
    let stated = text.contains("units") || text.trim_start().starts_with('{');
    let Ok(mut read) = read::parse(path, text, (!stated).then_some(Units::Mm)) else { return };
    for r in &mut read.readings {
        assert!(r.xyz_mm.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_MM));
        if let Some(to) = map.as_ref().and_then(|m| m.get(&r.name)) {
            r.name.clone_from(to);
        }
    }
    let config = MachineConfig::default();
    let Ok(assembled) = assemble(path, the_program(), &read.readings, &[], config.plan.fixture_offset_mm) else { return };
    let ctx = Context { config: &config, assembled: &assembled, units: read.units };
    let mut checks = Checks::default();
    geometry::check(&ctx, &mut checks);
    if let Ok(cal) = hexcal_core::calibration::calibrate(&assembled.input) {
        assert!(cal.hexapod.to_parameters().iter().all(|v| v.is_finite()));
        result::check(&ctx, &cal, None, &mut checks);
    }
    assert!(checks.failed() >= checks.failures.len());
});
