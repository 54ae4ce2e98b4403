//! What a run writes and prints: raw per-trial streams ([`raw`]), the terminal tables and the
//! run summary ([`report`]), SVG plots ([`plots`]), the files of a finished run ([`files`]), the merge of shards
//! ([`merge`]), the perfect-dataset export ([`export`]), the directory a run owns
//! ([`rundir`]: nothing written under its final name before it is complete), the check that no
//! output overwrites an input or another output ([`paths`]); errors name their file ([`error`]).

pub mod agreement;
pub mod block;
pub mod calibration;
pub mod candidates;
pub mod clock;
pub mod columns;
pub mod error;
pub mod export;
pub mod files;
pub mod headline;
pub mod headline_compared;
pub mod heatmap;
pub mod html;
pub mod linuxcnc;
pub mod map;
pub mod merge;
pub mod methods;
pub mod models;
pub mod paths;
pub mod planning;
pub mod plots;
pub mod program;
pub mod raw;
pub mod report;
pub mod rounding;
pub mod rundir;
pub mod sensitivity;
pub mod signals;
pub mod terminal;
pub mod worse;
