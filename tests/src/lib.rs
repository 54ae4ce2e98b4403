//! hexcal-tests.
