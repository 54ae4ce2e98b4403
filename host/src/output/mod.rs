//! What a run writes and prints: raw per-trial streams ([`raw`]), the terminal tables and the
//! run summary ([`report`]), SVG plots ([`plots`]), the perfect-dataset export ([`export`])
//! and the parameter names ([`params`]).

pub mod export;
pub mod params;
pub mod plots;
pub mod raw;
pub mod report;
