//! The LinuxCNC files' values the tests read back: HAL `setp` lines and INI joint keys.
#![allow(clippy::unwrap_used, clippy::panic)] // test support: failures should stop loudly

/// The value of HAL `setp NAME VALUE` lines.
pub fn setp(hal: &str, name: &str) -> f64 {
    hal.lines()
        .find_map(|l| l.strip_prefix("setp ")?.strip_prefix(name)?.strip_prefix(' ')?.trim().parse().ok())
        .unwrap_or_else(|| panic!("no setp {name}"))
}

/// The joint's `HOME_OFFSET` from the INI text.
pub fn home_offset(ini: &str, joint: usize) -> f64 {
    let section = ini.split(&format!("[JOINT_{joint}]")).nth(1).unwrap();
    section.lines().find_map(|l| l.strip_prefix("HOME_OFFSET = ")?.trim().parse().ok()).unwrap()
}
