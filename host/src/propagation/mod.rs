//! Propagation of the uncertainty through the calibration: the Monte Carlo engine
//! ([`montecarlo`]) and its failed trials ([`failure`]), the GUM S1 statistics ([`stats`]), the linearised propagation
//! ([`linear`]), the runs of a propagation ([`run`]) and what they report ([`summary`]) and the
//! throughput measurement ([`mod@bench`]).

pub mod adaptive;
pub mod bench;
pub mod columns;
pub mod failure;
pub mod linear;
pub mod map;
pub mod montecarlo;
pub mod run;
pub mod stats;
pub mod summary;
pub mod validation;
