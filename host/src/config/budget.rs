//! The `[budget]` section: the machine's half-strut error budgets (paper Tables 1 and 2) and
//! the laser tracker's accuracy statement.

use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// Probability distribution of an error component within its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform over ± bound (the paper's choice, step 5).
    Uniform,
    /// Normal with standard deviation = bound / 2 (bound read as a 95 % expanded uncertainty).
    Normal,
}

/// One error component of a budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Component {
    /// Name as printed in the table.
    pub name: String,
    /// Bound of the error, mm.
    pub bound_mm: f64,
    /// Its distribution within the bound.
    pub distribution: Distribution,
}

/// The laser tracker's maximum permissible errors, ± (a + b·L) with L the range in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracker {
    /// Constant term of the distance (along the beam) MPE, mm.
    pub distance_a_mm: f64,
    /// Range-proportional term of the distance MPE, mm per metre of range.
    pub distance_b_mm_per_m: f64,
    /// Constant term of the transverse (angle) MPE, mm.
    pub transverse_a_mm: f64,
    /// Range-proportional term of the transverse MPE, mm per metre of range.
    pub transverse_b_mm_per_m: f64,
    /// Distribution of each error within its MPE.
    pub distribution: Distribution,
}

/// The error budgets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Base-joint half strut (paper Table 1): joint to gauge fixture.
    pub base_half: Vec<Component>,
    /// Platform-joint half strut (paper Table 2): gauge fixture to platform joint.
    pub platform_half: Vec<Component>,
    /// The tracker.
    pub tracker: Tracker,
}

impl Component {
    fn new(name: &str, bound_mm: f64) -> Self {
        Self { name: name.into(), bound_mm, distribution: Distribution::Uniform }
    }
}

impl Default for Budget {
    /// The paper's Tables 1 and 2, and a tracker of the paper's era (an assumption: see
    /// docs/BUDGET.md).
    fn default() -> Self {
        Self {
            base_half: vec![
                Component::new("Base joint sphericity", 0.013),
                Component::new("Strut flexibility", 0.003),
                Component::new("Thermal effects", 0.007),
                Component::new("Command mismatch", 0.005),
                Component::new("Least count motion", 0.001),
            ],
            platform_half: vec![
                Component::new("Platform joint sphericity", 0.013),
                Component::new("Strut flexibility", 0.003),
                Component::new("Thermal effects", 0.007),
            ],
            tracker: Tracker {
                distance_a_mm: 0.005,
                distance_b_mm_per_m: 0.0005,
                transverse_a_mm: 0.010,
                transverse_b_mm_per_m: 0.010,
                distribution: Distribution::Uniform,
            },
        }
    }
}

impl Budget {
    /// Checks the section's values.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let max = super::geometry::MAX_LENGTH_TOLERANCE_MM;
        for (key, list) in
            [("budget.base_half.bound_mm", &self.base_half), ("budget.platform_half.bound_mm", &self.platform_half)]
        {
            if let Some((i, c)) = list.iter().enumerate().find(|(_, c)| !(c.bound_mm >= 0.0 && c.bound_mm <= max)) {
                return Err(super::invalid_in(
                    key,
                    i,
                    format!("of component `{}` is {} mm; a bound is between 0 and {max} mm", c.name, c.bound_mm),
                ));
            }
        }
        let t = &self.tracker;
        let terms = [
            ("budget.tracker.distance_a_mm", t.distance_a_mm),
            ("budget.tracker.distance_b_mm_per_m", t.distance_b_mm_per_m),
            ("budget.tracker.transverse_a_mm", t.transverse_a_mm),
            ("budget.tracker.transverse_b_mm_per_m", t.transverse_b_mm_per_m),
        ];
        if let Some((key, v)) = terms.into_iter().find(|(_, v)| !(*v >= 0.0 && *v <= max)) {
            return Err(invalid(key, format!("is {v}; a tracker term is between 0 and {max} (mm, or mm per m)")));
        }
        Ok(())
    }
}
