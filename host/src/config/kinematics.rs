//! The optional `[kinematics]` and `[true_machine.kinematics]` tables: a machine given by its
//! 47 kinematic parameters instead of the circle geometry — a calibrated machine, as
//! `hexcal calibrate` writes it.

use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// Largest departure of the PR gauge points from PR's own construction accepted, mm:
/// rounding of the printed values, far below any measurement.
pub const GAUGE_FRAME_TOLERANCE_MM: f64 = 1e-6;

/// A machine given by its kinematic parameters (docs/ARCHITECTURE.md, frames M, PR, S).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kinematics {
    /// The six base-joint centres in M, mm.
    #[serde(deserialize_with = "super::exact::rows")]
    pub base_joints_mm: [[f64; 3]; 6],
    /// The six platform-joint centres in S, mm.
    #[serde(deserialize_with = "super::exact::rows")]
    pub platform_joints_mm: [[f64; 3]; 6],
    /// The strut lengths (joint centre to joint centre) at sensor zero, mm.
    #[serde(deserialize_with = "super::exact::array")]
    pub initial_lengths_mm: [f64; 6],
    /// The spindle nose in PR, mm.
    #[serde(deserialize_with = "super::exact::array")]
    pub spindle_nose_mm: [f64; 3],
    /// The spindle axis in PR (a direction; normalised on reading).
    #[serde(deserialize_with = "super::exact::array")]
    pub spindle_axis: [f64; 3],
    /// The three platform gauge points r1, r2, r3 in PR, mm: PR is built from them (origin
    /// r1, x towards r2, r3 in the xy plane with positive y), so r1 is the origin, r2 lies on
    /// +x and r3 in the xy plane at positive y.
    #[serde(deserialize_with = "super::exact::rows")]
    pub platform_gauge_points_mm: [[f64; 3]; 3],
}

impl Kinematics {
    /// Checks that every value is finite and that the gauge points are in PR's own
    /// construction (within [`GAUGE_FRAME_TOLERANCE_MM`]). The joints' geometry is checked
    /// when the machine is built (`hexcal_core::Hexapod::new`).
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the key under `section` (`kinematics` or
    /// `true_machine.kinematics`).
    pub fn validate(&self, keys: &KinematicsKeys) -> Result<(), ConfigError> {
        let finite = |key: &'static str, values: &[f64]| {
            if values.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(invalid(key, "must be finite numbers")) }
        };
        finite(keys.base, self.base_joints_mm.as_flattened())?;
        finite(keys.platform, self.platform_joints_mm.as_flattened())?;
        finite(keys.lengths, &self.initial_lengths_mm)?;
        finite(keys.nose, &self.spindle_nose_mm)?;
        finite(keys.axis, &self.spindle_axis)?;
        finite(keys.gauge, self.platform_gauge_points_mm.as_flattened())?;
        let [r1, r2, r3] = self.platform_gauge_points_mm;
        let off = [r1[0], r1[1], r1[2], r2[1], r2[2], r3[2]].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if off > GAUGE_FRAME_TOLERANCE_MM || r2[0] <= 0.0 || r3[1] <= 0.0 {
            return Err(invalid(
                keys.gauge,
                "must be r1 = [0, 0, 0], r2 = [x > 0, 0, 0], r3 = [x, y > 0, 0] (the gauge points in the PR frame they define)",
            ));
        }
        Ok(())
    }
}

/// The dotted keys of one [`Kinematics`] table, for messages.
#[derive(Clone, Copy, Debug)]
pub struct KinematicsKeys {
    base: &'static str,
    platform: &'static str,
    lengths: &'static str,
    nose: &'static str,
    axis: &'static str,
    gauge: &'static str,
}

/// The keys of `[kinematics]` (the nominal machine).
pub const NOMINAL_KEYS: KinematicsKeys = KinematicsKeys {
    base: "kinematics.base_joints_mm",
    platform: "kinematics.platform_joints_mm",
    lengths: "kinematics.initial_lengths_mm",
    nose: "kinematics.spindle_nose_mm",
    axis: "kinematics.spindle_axis",
    gauge: "kinematics.platform_gauge_points_mm",
};

/// The keys of `[true_machine.kinematics]` (the physical machine).
pub const TRUE_KEYS: KinematicsKeys = KinematicsKeys {
    base: "true_machine.kinematics.base_joints_mm",
    platform: "true_machine.kinematics.platform_joints_mm",
    lengths: "true_machine.kinematics.initial_lengths_mm",
    nose: "true_machine.kinematics.spindle_nose_mm",
    axis: "true_machine.kinematics.spindle_axis",
    gauge: "true_machine.kinematics.platform_gauge_points_mm",
};
