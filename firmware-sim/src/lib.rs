//! hexcal-firmware-sim.
