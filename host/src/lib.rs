//! # hexcal (host)
//!
//! The std side of hexcal: machine descriptions, error budgets, the simulation of the
//! calibration procedure on a physical machine, the Monte Carlo propagation of the
//! instrument's and the machine's uncertainty through the sequential calibration
//! (Jokiel, Ziegert, Bieg 2001, §2 steps 1–6; GUM Supplement 1), and independent reference
//! solvers that cross-check the embedded arithmetic of `hexcal-core`.

pub mod acceptance;
pub mod bench;
pub mod budget;
pub mod config;
pub mod dataset;
pub mod export;
pub mod linear;
pub mod machine;
pub mod measure;
pub mod montecarlo;
pub mod output;
pub mod params;
pub mod plan;
pub mod plots;
pub mod report;
pub mod simulate;
pub mod stats;
