//! The calibration procedure on the physical machine: the error budgets and the error model
//! ([`budget`]), the perfect dataset of the plan ([`dataset`]), and the measurement geometry
//! through which each trial's errors reach the calibration input ([`measure`]), and the
//! simultaneous identification's pose set ([`poseset`]).

pub mod budget;
pub mod dataset;
pub mod measure;
pub mod physical;
pub mod poseset;
pub mod strut_state;
pub mod time;
