//! Names and units of the 47 kinematic parameters, from the core's one layout
//! (`hexcal_core::hexapod::layout`).

use hexcal_core::hexapod::PARAMETER_COUNT;
use hexcal_core::hexapod::layout::{PARAMETERS, Quantity};

/// The name of parameter `i` (e.g. `base3.y`, `platform0.z`, `L0_5`, `nose.x`, `axis.x`);
/// `"?"` past the last.
#[must_use]
pub fn name(i: usize) -> String {
    PARAMETERS.get(i).map_or("?", |p| p.name).to_owned()
}

/// The unit of parameter `i`: "mm", or "rad" for the two axis direction cosines (a small
/// tilt in radians).
#[must_use]
pub fn unit(i: usize) -> &'static str {
    PARAMETERS.get(i).map_or("?", |p| p.unit.symbol())
}

/// What parameter `i` is, a length or (the two axis direction cosines) an angle, which
/// decides its display unit and scale; a length past the last.
#[must_use]
pub fn quantity(i: usize) -> Quantity {
    hexcal_core::hexapod::layout::quantity(i).unwrap_or(Quantity::Length)
}

/// All names.
#[must_use]
pub fn names() -> Vec<String> {
    (0..PARAMETER_COUNT).map(name).collect()
}
