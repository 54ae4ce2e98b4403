//! The sequential and the simultaneous calibration of one measurement side by side
//! (`hexcal calibrate --method both`): per parameter the difference, each method's standard
//! uncertainty, their combined uncertainty √(u₁² + u₂²), the standard uncertainty of the
//! difference from the two Monte Carlo runs' paired trials, and whether the difference is
//! within it; `methods.csv` and the terminal table.

use std::fmt::Write as _;

use std::path::Path;

use crate::output::calibration::CalibrationResult;
use crate::output::error::OutputError;
use crate::output::raw::read_raw;

/// Family-wise rate of the agreement test over the 47 parameters.
pub const AGREEMENT_FALSE_ALARM: f64 = 0.05;
/// |z| of a parameter's difference beyond which the two methods disagree grossly and the
/// calibration is flagged (docs/MEASUREMENTS.md, "Gross errors"): the agreement threshold
/// over 47 parameters is 3.27, the samples reach 3.1.
pub const GROSS_DISAGREEMENT_Z: f64 = 5.0;
/// The name the gross disagreements are recorded under among the checks.
pub const DISAGREEMENT_CHECK: &str = "agreement of the sequential and simultaneous calibrations";
/// Below this standard uncertainty of the difference (mm or rad) a parameter is shared:
/// both methods compute it from the same measurements by the same step.
pub const SHARED: f64 = 1e-12;

/// One parameter by both methods.
#[derive(Clone, Debug, PartialEq)]
pub struct Compared {
    /// The parameter's name (`base0.x`).
    pub name: String,
    /// Its unit (`mm`, `rad`).
    pub unit: String,
    /// The sequential calibration's value.
    pub sequential: f64,
    /// The simultaneous calibration's value.
    pub simultaneous: f64,
    /// The uncertainties, when both Monte Carlo runs ran.
    pub u: Option<Uncertainties>,
}

/// The standard uncertainties of one comparison (mm or rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uncertainties {
    /// The sequential calibration's.
    pub sequential: f64,
    /// The simultaneous calibration's.
    pub simultaneous: f64,
    /// The difference's, from the paired trials.
    pub difference: f64,
}

impl Compared {
    /// sequential − simultaneous.
    #[must_use]
    pub fn difference(&self) -> f64 {
        self.sequential - self.simultaneous
    }

    /// difference / u(difference), `None` without uncertainties or for a shared parameter.
    #[must_use]
    pub fn z(&self) -> Option<f64> {
        let u = self.u?;
        (u.difference > SHARED).then(|| self.difference() / u.difference)
    }

    /// Whether the two agree at |z| ≤ `threshold`: `yes`, `no`, `shared` (one step computes
    /// it for both), or `-` without uncertainties.
    #[must_use]
    pub fn verdict(&self, threshold: f64) -> &'static str {
        match (self.u, self.z()) {
            (None, _) => "-",
            (Some(_), None) if self.difference().abs() <= 1e-9 => "shared",
            (Some(_), None) => "no",
            (Some(_), Some(z)) if z.abs() <= threshold => "yes",
            _ => "no",
        }
    }
}

/// The standard deviation of each parameter's paired difference e_seq − e_sim over the
/// trials both Monte Carlo runs completed.
///
/// # Errors
/// [`OutputError`] naming a `trials.bin` that cannot be read.
pub fn paired(seq_dir: &Path, sim_dir: &Path) -> Result<Vec<f64>, OutputError> {
    let (_, a) = read_raw(&seq_dir.join("trials.bin"))?;
    let (_, b) = read_raw(&sim_dir.join("trials.bin"))?;
    let pairs: Vec<(&[f64; 47], &[f64; 47])> =
        a.iter().zip(&b).filter(|(x, y)| x.iter().chain(y.iter()).all(|v| v.is_finite())).collect();
    let n = pairs.len() as f64;
    Ok((0..47)
        .map(|k| {
            let d: Vec<f64> = pairs.iter().map(|(x, y)| x[k] - y[k]).collect();
            let mean = d.iter().sum::<f64>() / n;
            (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        })
        .collect())
}

/// The two calibrations side by side, with the standard uncertainties of the paired
/// differences (`paired`, per parameter) when both Monte Carlo runs ran.
#[must_use]
pub fn compare(seq: &CalibrationResult, sim: &CalibrationResult, paired: Option<&[f64]>) -> Vec<Compared> {
    seq.parameters
        .iter()
        .zip(&sim.parameters)
        .enumerate()
        .map(|(k, (a, b))| Compared {
            name: a.name.clone(),
            unit: a.unit.clone(),
            sequential: a.calibrated,
            simultaneous: b.calibrated,
            u: match (a.u, b.u, paired) {
                (Some(ua), Some(ub), Some(p)) => {
                    Some(Uncertainties { sequential: ua, simultaneous: ub, difference: p[k] })
                }
                _ => None,
            },
        })
        .collect()
}

/// The parameters whose difference is beyond [`GROSS_DISAGREEMENT_Z`].
#[must_use]
pub fn disagreements(rows: &[Compared]) -> Vec<crate::judge::checks::Failure> {
    rows.iter()
        .filter_map(|r| {
            let z = r.z().filter(|z| z.abs() > GROSS_DISAGREEMENT_Z)?;
            Some(crate::judge::checks::Failure {
                check: DISAGREEMENT_CHECK,
                subject: r.name.clone(),
                seen: format!("difference {:.3e} {}, z = {z:.2}", r.difference(), r.unit),
                possible: format!("|z| ≤ {GROSS_DISAGREEMENT_Z}"),
                cause: None,
            })
        })
        .collect()
}

/// `methods.csv` of `hexcal calibrate --method both`: per parameter both values, the
/// difference, the uncertainties, z and the verdict.
#[must_use]
pub fn records(rows: &[Compared], threshold: f64) -> String {
    let mut out = String::from(
        "name,unit,sequential,simultaneous,difference,u_sequential,u_simultaneous,u_combined,u_difference,z,agree\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.12e}"));
    for r in rows {
        let u = r.u;
        let _ = writeln!(
            out,
            "{},{},{:.12e},{:.12e},{:.12e},{},{},{},{},{},{}",
            r.name,
            r.unit,
            r.sequential,
            r.simultaneous,
            r.difference(),
            opt(u.map(|u| u.sequential)),
            opt(u.map(|u| u.simultaneous)),
            opt(u.map(|u| u.sequential.hypot(u.simultaneous))),
            opt(u.map(|u| u.difference)),
            r.z().map_or(String::new(), |z| format!("{z:.3}")),
            r.verdict(threshold)
        );
    }
    out
}

/// The quantity a parameter is shown as (a length in µm, a direction cosine in µrad), from
/// the parameter layout by its name.
fn display_quantity(name: &str) -> hexcal_core::hexapod::layout::Quantity {
    use hexcal_core::hexapod::layout::{PARAMETERS, Quantity};
    PARAMETERS.iter().find(|p| p.name == name).map_or(Quantity::Length, |p| p.unit.quantity())
}

/// The terminal table of the comparison.
#[must_use]
pub fn render(rows: &[Compared], threshold: f64) -> String {
    let mut out = format!(
        "Sequential against simultaneous calibration (difference = sequential − simultaneous; u(diff) from the paired Monte Carlo trials; they agree when |z| ≤ {threshold:.2}, a {} % family-wise rate over {} parameters):\n",
        AGREEMENT_FALSE_ALARM * 100.0,
        rows.len()
    );
    out += "parameter      unit     diff      u seq      u sim     u comb     u diff       z  agree\n";
    let f = |v: Option<f64>, s: f64| v.map_or("-".to_owned(), |v| format!("{:.2}", v * s));
    for r in rows {
        let quantity = display_quantity(&r.name);
        let s = quantity.display_scale();
        let u = r.u;
        let _ = writeln!(
            out,
            "{:<14} {:<5} {:>8.2} {:>10} {:>10} {:>10} {:>10} {:>7} {:>6}",
            r.name,
            quantity.display_symbol(),
            r.difference() * s,
            f(u.map(|u| u.sequential), s),
            f(u.map(|u| u.simultaneous), s),
            f(u.map(|u| u.sequential.hypot(u.simultaneous)), s),
            f(u.map(|u| u.difference), s),
            r.z().map_or("-".to_owned(), |z| format!("{z:.2}")),
            r.verdict(threshold)
        );
    }
    let disagree = rows.iter().filter(|r| r.verdict(threshold) == "no").count();
    if rows.iter().all(|r| r.u.is_none()) {
        out += "(no Monte Carlo: no uncertainties to compare the differences with)\n";
    } else {
        let _ = writeln!(out, "{} of {} parameters disagree", disagree, rows.len());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_difference_beyond_the_gross_limit_is_named() {
        let row = |name: &str, d: f64| Compared {
            name: name.into(),
            unit: "mm".into(),
            sequential: d,
            simultaneous: 0.0,
            u: Some(Uncertainties { sequential: 1.0, simultaneous: 1.0, difference: 1.0 }),
        };
        let gross = disagreements(&[row("base0.x", 4.9), row("base0.z", -5.96)]);
        assert_eq!(gross.len(), 1);
        assert_eq!(gross[0].subject, "base0.z");
        assert!(gross[0].seen.contains("z = -5.96"), "{}", gross[0].seen);
    }

    /// Each row states its own unit: a spindle-axis direction cosine in µrad, a length in µm.
    #[test]
    fn each_row_of_the_table_states_its_unit() {
        let row = |name: &str, unit: &str| Compared {
            name: name.into(),
            unit: unit.into(),
            sequential: 2e-6,
            simultaneous: 1e-6,
            u: Some(Uncertainties { sequential: 1e-6, simultaneous: 1e-6, difference: 1e-6 }),
        };
        let table = render(&[row("base0.x", "mm"), row("axis.x", "rad")], 3.27);
        let line = |name: &str| table.lines().find(|l| l.starts_with(name)).unwrap_or_default().to_owned();
        assert!(line("base0.x").contains(" µm ") && line("base0.x").contains("0.00"), "{table}");
        assert!(line("axis.x").contains(" µrad ") && line("axis.x").contains("1.00"), "{table}");
    }
}
