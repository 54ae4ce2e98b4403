//! The machine file parser on arbitrary text: refused with a message, or a configuration that
//! validates and round-trips through TOML — never a panic.
#![no_main]

use hexcal::config::MachineConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(config) = MachineConfig::from_toml(text) {
        config.validate().unwrap();
        let again = MachineConfig::from_toml(&config.to_toml().unwrap()).unwrap();
        assert_eq!(again, config);
    }
});
