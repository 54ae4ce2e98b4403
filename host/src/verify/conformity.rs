//! Conformity with specification limits (ISO 14253-1), the decision rule stated with the
//! result (ISO/IEC 17025 §7.1.3), for the measured figures and for the prediction.

use serde::{Deserialize, Serialize};

use super::formats::MeasuredTest;
use super::stated::Statement;
use crate::planning::target::Limit;

/// The decision rule, as every output states it.
pub const DECISION_RULE: &str = "ISO 14253-1 guarded acceptance for an upper specification limit L on a figure's magnitude |x|: a measured figure conforms when |x| ≤ L − U and does not conform when |x| > L + U, and the decision is undecided between, U being the expanded uncertainty (k = 2) of the measured figure as the test instrument's file (# expanded_uncertainty) or --uncertainty states it. A prediction is stated as a probability: the share of Monte Carlo trials of the calibrated machine in which |x| ≤ L (the trials include the simulated test instrument's errors), beside the share in which |x| ≤ L − U, the chance that the measured test will be found conforming (U the measured figure's, or for a figure not measured the U of the test to be run as --uncertainty states it).";

/// A measured figure's decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Decision {
    /// |x| ≤ L − U.
    Conform,
    /// |x| > L + U.
    NonConform,
    /// Within the guard band: L − U < |x| ≤ L + U.
    Undecided,
}

impl Decision {
    /// "conform", "non-conform", "undecided".
    #[must_use]
    pub fn text(self) -> &'static str {
        match self {
            Self::Conform => "conform",
            Self::NonConform => "non-conform",
            Self::Undecided => "undecided",
        }
    }
}

/// The decision of `value` with expanded uncertainty `u` against the upper limit `limit`.
#[must_use]
pub fn decide(value: f64, u: f64, limit: f64) -> Decision {
    if value.abs() <= limit - u {
        Decision::Conform
    } else if value.abs() > limit + u {
        Decision::NonConform
    } else {
        Decision::Undecided
    }
}

/// One specification limit, measured and predicted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecResult {
    /// The specification as given.
    pub spec: String,
    /// The figure.
    pub figure: String,
    /// The limit, mm or rad.
    pub limit: f64,
    /// The measured value, when the figure was measured.
    pub measured: Option<f64>,
    /// The expanded uncertainty U (k = 2) of the measured figure, or of the test to be run
    /// (`--uncertainty` on a figure not measured): the guard band.
    pub expanded_uncertainty: Option<f64>,
    /// Where U comes from.
    pub uncertainty_from: Option<String>,
    /// The decision on the measured value.
    pub decision: Option<Decision>,
    /// Predicted trials in which the figure's test ran.
    pub trials: usize,
    /// Share of them with |x| ≤ L.
    pub probability_meets: f64,
    /// Share of them with |x| ≤ L − U (when U is known, measured or stated): the chance of a
    /// conforming test.
    pub probability_conforming_test: Option<f64>,
}

/// Every limit against the measured figures (when measured) and the predicted trials. The U
/// of a figure not measured comes from `statements` (`--uncertainty`, the U of the test to be
/// run): with it the prediction gives the chance of a conforming test.
///
/// # Errors
/// A limit on a figure the prediction does not have, or a measured figure without a stated
/// uncertainty (no decision can be made without its guard band).
pub fn conformity(
    limits: &[Limit],
    names: &[String],
    rows: &[Vec<f64>],
    measured: &[MeasuredTest],
    statements: &[Statement],
) -> Result<Vec<SpecResult>, String> {
    let mut out = Vec::with_capacity(limits.len());
    for l in limits {
        let k = names.iter().position(|n| *n == l.figure).ok_or_else(|| {
            format!(
                "--spec `{}`: the prediction has no figure `{}` (its figures are named as in acceptance.csv)",
                l.text, l.figure
            )
        })?;
        let m = measured.iter().flat_map(|t| &t.figures).find(|f| f.name == l.figure);
        let u = match m {
            Some(f) => Some(f.expanded_uncertainty.ok_or_else(|| no_uncertainty(l))?),
            None => statements.iter().find(|s| s.figure == l.figure).map(|s| s.u),
        };
        let from = match m {
            Some(f) => f.uncertainty_from.clone(),
            None => statements.iter().find(|s| s.figure == l.figure).map(|s| format!("--uncertainty {}", s.text)),
        };
        let sample: Vec<f64> = rows.iter().filter_map(|r| r.get(k).copied()).filter(|v| !v.is_nan()).collect();
        let share = |bound: f64| sample.iter().filter(|v| v.abs() <= bound).count() as f64 / sample.len().max(1) as f64;
        out.push(SpecResult {
            spec: l.text.clone(),
            figure: l.figure.clone(),
            limit: l.limit,
            measured: m.map(|f| f.value),
            expanded_uncertainty: u,
            uncertainty_from: from,
            decision: m.zip(u).map(|(f, u)| decide(f.value, u, l.limit)),
            trials: sample.len(),
            probability_meets: share(l.limit),
            probability_conforming_test: u.map(|u| share(l.limit - u)),
        });
    }
    Ok(out)
}

/// Why limit `l` on a measured figure without a stated U cannot be decided, naming the
/// field and the unit of its kind (lengths, angles).
fn no_uncertainty(l: &Limit) -> String {
    let (field, units, unit) = if l.figure.ends_with("_rad") {
        ("expanded_uncertainty_angle", "angle units", "urad")
    } else {
        ("expanded_uncertainty", "units", "um")
    };
    format!(
        "--spec `{}`: the measured {} has no stated uncertainty, so no decision can be made; state it in its file (# {field}: VALUE, k = 2, in the file's {units}) or with --uncertainty {}=VALUE{unit}",
        l.text, l.figure, l.figure
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_guard_band_decides() {
        assert_eq!(decide(0.140, 0.005, 0.150), Decision::Conform);
        assert_eq!(decide(0.145, 0.005, 0.150), Decision::Conform);
        assert_eq!(decide(0.1451, 0.005, 0.150), Decision::Undecided);
        assert_eq!(decide(0.155, 0.005, 0.150), Decision::Undecided);
        assert_eq!(decide(0.1551, 0.005, 0.150), Decision::NonConform);
        assert_eq!(decide(-0.2, 0.005, 0.150), Decision::NonConform);
    }

    #[test]
    fn a_limit_without_its_figures_u_names_the_field_and_unit_of_its_kind() {
        let angle: Limit = "pose_P1.AP_a_rad<=0.005rad".parse().unwrap();
        let e = no_uncertainty(&angle);
        assert!(e.contains("# expanded_uncertainty_angle: VALUE") && e.ends_with("pose_P1.AP_a_rad=VALUEurad"), "{e}");
        let length: Limit = "axis_X.A<=0.2mm".parse().unwrap();
        let e = no_uncertainty(&length);
        assert!(e.contains("# expanded_uncertainty: VALUE") && e.ends_with("axis_X.A=VALUEum"), "{e}");
    }
}
