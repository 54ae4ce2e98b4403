//! Names and units of the 47 kinematic parameters, in `Hexapod::to_parameters` order.

use hexcal_core::hexapod::PARAMETER_COUNT;

/// The name of parameter `i` (e.g. `base3.y`, `platform0.z`, `L0_5`, `nose.x`, `axis.x`).
#[must_use]
pub fn name(i: usize) -> String {
    const XYZ: [&str; 3] = ["x", "y", "z"];
    match i {
        0..=17 => format!("base{}.{}", i / 3, XYZ[i % 3]),
        18..=35 => format!("platform{}.{}", (i - 18) / 3, XYZ[(i - 18) % 3]),
        36..=41 => format!("L0_{}", i - 36),
        42..=44 => format!("nose.{}", XYZ[i - 42]),
        45 => "axis.x".into(),
        _ => "axis.y".into(),
    }
}

/// The unit of parameter `i`: "mm", or "rad" for the two axis direction cosines (a small
/// tilt in radians).
#[must_use]
pub fn unit(i: usize) -> &'static str {
    if i >= 45 { "rad" } else { "mm" }
}

/// All names.
#[must_use]
pub fn names() -> Vec<String> {
    (0..PARAMETER_COUNT).map(name).collect()
}
