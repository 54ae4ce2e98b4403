//! Standard uncertainties of the budget's inputs, for the linearised propagation.

use super::ErrorModel;
use crate::config::Distribution;

impl ErrorModel {
    /// Standard uncertainty of the base-half error (RSS of its components' standard
    /// uncertainties), mm.
    #[must_use]
    pub fn base_half_u_mm(&self) -> f64 {
        self.base_half.list().iter().map(|(b, d)| u_of(*b, *d).powi(2)).sum::<f64>().sqrt()
    }

    /// Standard uncertainty of the platform-half error, mm.
    #[must_use]
    pub fn platform_half_u_mm(&self) -> f64 {
        self.platform_half.list().iter().map(|(b, d)| u_of(*b, *d).powi(2)).sum::<f64>().sqrt()
    }

    /// Standard uncertainties (along the beam, across it) of a tracker reading at `range_mm`.
    #[must_use]
    pub fn tracker_u_mm(&self, range_mm: f64) -> (f64, f64) {
        match &self.tracker {
            Some(t) => {
                (u_of(t.distance_mpe_mm(range_mm), t.distribution), u_of(t.transverse_mpe_mm(range_mm), t.distribution))
            }
            None => (0.0, 0.0),
        }
    }
}

/// The standard uncertainty of an error within ± `bound` (mm) from `d`: bound/√3 for a
/// uniform one, bound/2 for a normal one (its bound is 2σ).
#[must_use]
pub fn u_of(bound: f64, d: Distribution) -> f64 {
    match d {
        Distribution::Uniform => bound / 3f64.sqrt(),
        Distribution::Normal => bound / 2.0,
    }
}
