//! Propagation of the uncertainty through the calibration: the Monte Carlo engine
//! ([`montecarlo`]), the GUM S1 statistics ([`stats`]), the linearised propagation
//! ([`linear`]), the runs of the `hexcal simulate` and `merge` commands ([`run`]) and the
//! throughput measurement ([`bench`]).

pub mod bench;
pub mod linear;
pub mod montecarlo;
pub mod run;
pub mod stats;
