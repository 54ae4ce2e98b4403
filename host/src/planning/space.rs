//! The search space of `hexcal plan optimise`: a discrete grid over the sequential plan's
//! choices (docs/PLANNING.md).

use serde::Serialize;

use crate::config::MachineConfig;

/// One candidate plan: the values it sets in `[plan]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// Poses per strut sweep.
    pub sweep_poses: usize,
    /// Largest lateral nose excursion of a sweep, mm (with the tilt, it sets the cap).
    pub sweep_reach_mm: f64,
    /// Largest tilt of a sweep, degrees.
    pub sweep_tilt_deg: f64,
    /// The strut gauge fixture's distance from the base joint, mm.
    pub gauge_fixture_mm: f64,
    /// Home repeats.
    pub home_repeats: usize,
    /// Every sweep measured from station 0, the other stations dropped (no station move); else
    /// the machine file's stations and their sweeps.
    pub one_station: bool,
}

/// The grid's values per choice.
pub const SWEEP_POSES: [usize; 3] = [12, 24, 32];
/// Sweep reach values, mm.
pub const SWEEP_REACH_MM: [f64; 5] = [150.0, 200.0, 250.0, 300.0, 350.0];
/// Sweep tilt values, degrees.
pub const SWEEP_TILT_DEG: [f64; 4] = [0.0, 5.0, 10.0, 15.0];
/// Gauge fixture distances, mm (the paper's 400 in the middle).
pub const GAUGE_FIXTURE_MM: [f64; 3] = [300.0, 400.0, 500.0];
/// Home repeats.
pub const HOME_REPEATS: [usize; 3] = [5, 10, 20];

/// Every candidate of the grid (3 · 5 · 4 · 3 · 3 · 2 = 1,080), in a fixed order.
#[must_use]
pub fn grid() -> Vec<Candidate> {
    let mut out = Vec::with_capacity(1_080);
    for sweep_poses in SWEEP_POSES {
        for sweep_reach_mm in SWEEP_REACH_MM {
            for sweep_tilt_deg in SWEEP_TILT_DEG {
                for gauge_fixture_mm in GAUGE_FIXTURE_MM {
                    for home_repeats in HOME_REPEATS {
                        for one_station in [false, true] {
                            out.push(Candidate {
                                sweep_poses,
                                sweep_reach_mm,
                                sweep_tilt_deg,
                                gauge_fixture_mm,
                                home_repeats,
                                one_station,
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

impl Candidate {
    /// `config` with this candidate's plan values.
    #[must_use]
    pub fn apply(&self, config: &MachineConfig) -> MachineConfig {
        let mut c = config.clone();
        c.plan.sweep_poses = self.sweep_poses;
        c.plan.sweep_reach_mm = self.sweep_reach_mm;
        c.plan.sweep_tilt_deg = self.sweep_tilt_deg;
        c.plan.gauge_fixture_mm = self.gauge_fixture_mm;
        c.plan.home_repeats = self.home_repeats;
        if self.one_station {
            c.plan.stations.truncate(1);
            c.plan.sweep_station = [0; 6];
        }
        c
    }

    /// The candidate of `config`'s own plan.
    #[must_use]
    pub fn of(config: &MachineConfig) -> Self {
        let p = &config.plan;
        Self {
            sweep_poses: p.sweep_poses,
            sweep_reach_mm: p.sweep_reach_mm,
            sweep_tilt_deg: p.sweep_tilt_deg,
            gauge_fixture_mm: p.gauge_fixture_mm,
            home_repeats: p.home_repeats,
            one_station: p.stations.len() == 1,
        }
    }
}
