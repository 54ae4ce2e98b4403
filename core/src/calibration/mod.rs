//! Sequential calibration.
