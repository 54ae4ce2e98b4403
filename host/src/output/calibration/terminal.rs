//! What `hexcal calibrate` prints: the intake, the judgement and the simultaneous
//! identification (the parameters: [`super::render_parameters`]).

use std::fmt::Write as _;

use crate::judge::Judgement;
use crate::output::calibration::{CalibrationResult, StrutIdentified};

/// The terminal table of the judgement.
#[must_use]
pub fn render_judgement(j: &Judgement) -> String {
    let mut out = format!(
        "Fit residuals against the budget (simulated: {} trials of the measured machine; a step is flagged above the 99.5th percentile of its RMS)\n",
        j.trials
    );
    out += "step                       points   RMS µm   max µm  expected µm  limit µm\n";
    for s in &j.steps {
        let flag = if s.flagged { "  FLAGGED" } else { "" };
        let _ = writeln!(
            out,
            "{:<26} {:>6} {:>8.2} {:>8.2} {:>12.2} {:>9.2}{flag}",
            s.step,
            s.points,
            s.rms_mm * 1e3,
            s.max_mm * 1e3,
            s.expected_rms_mm * 1e3,
            s.limit_mm * 1e3
        );
    }
    let _ = writeln!(
        out,
        "\nLargest normalised residuals (|z| > {:.2} is an outlier at a {} % false-alarm rate over the whole measurement):",
        j.threshold,
        j.false_alarm * 100.0
    );
    for p in j.points.iter().take(5) {
        let flag = if p.flagged { "  OUTLIER" } else { "" };
        let _ = writeln!(
            out,
            "  {:<18} {:<24} residual {:>9.2} µm  σ {:>7.2} µm  z {:>7.2}{flag}",
            p.name,
            p.fit,
            p.residual_mm * 1e3,
            p.sigma_mm * 1e3,
            p.z
        );
    }
    out
}

/// The terminal lines of the intake: the measurement and machine files, the assembly mode,
/// the repeated points and what was left out, each line ended by a newline.
#[must_use]
pub fn render_intake(r: &CalibrationResult) -> String {
    let mut out = format!("Calibrating {} (machine file: {})\n", r.measurements, r.machine);
    let _ = writeln!(out, "assembly mode at home: {}", r.assembly);
    if !r.repeated.is_empty() {
        let worst = r.repeated.iter().map(|p| p.spread_mm).fold(0.0, f64::max);
        let _ = writeln!(
            out,
            "{} points measured more than once (means used; largest spread {:.2} µm)",
            r.repeated.len(),
            worst * 1e3
        );
    }
    for l in &r.left_out {
        let _ = writeln!(out, "left out: {l}");
    }
    out
}

/// The terminal lines of the simultaneous identification at `poses` measured poses.
#[must_use]
pub fn render_identification(poses: usize, struts: &[StrutIdentified]) -> String {
    let mut out = format!(
        "Simultaneous identification from {poses} measured poses (singular values of the column-scaled Jacobian at the identified model and the measured poses):\n"
    );
    out += "strut  iterations  RMS residual µm  smallest σ  largest σ\n";
    for s in struts {
        let _ = writeln!(
            out,
            "{:>5} {:>11} {:>16.2} {:>11.4} {:>10.3}",
            s.strut,
            s.iterations,
            s.rms_mm * 1e3,
            s.singular_values[0],
            s.singular_values[6]
        );
    }
    out
}
