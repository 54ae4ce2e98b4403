//! hexcal.
