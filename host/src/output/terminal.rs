//! The full tables of a finished run, in the order `hexcal simulate` prints them after the
//! run's summary ([`crate::output::headline`]).

use std::fmt::Write as _;

use crate::output::report;
use crate::propagation::summary::RunSummary;

/// The full tables of a finished run: the error model, the sweep caps, the adaptive
/// procedure's stop, the parameters, the fit residuals, the contributions, the acceptance
/// tests and the workspace map.
#[must_use]
pub fn render_run(summary: &RunSummary) -> String {
    let mut out = format!("\nError model: {}\n", summary.error_model.preset.name());
    let caps: Vec<String> = summary.cap_half_angle_deg.iter().map(|c| format!("{c:.1}°")).collect();
    let _ = writeln!(out, "\nSweep caps (half-angle about the base joint): {}", caps.join(", "));
    if let Some(a) = &summary.adaptive {
        let _ = writeln!(
            out,
            "Adaptive: {} blocks of {} trials, converged: {} (worst 2·s/δ {:.3}, {}); stopping rule: {}",
            a.blocks, a.block_size, a.converged, a.worst_ratio, a.worst, a.criterion
        );
    }
    let _ = writeln!(out, "\n{}", report::render_parameters(summary));
    let _ = writeln!(out, "{}", report::render_residuals(summary));
    if let Some(c) = &summary.contributions {
        let _ = writeln!(out, "{}", report::render_contributions(c));
    }
    if let Some(a) = &summary.acceptance {
        let _ = writeln!(out, "{}", report::render_acceptance(a, summary.contributions.as_ref()));
        let _ = writeln!(out, "{}", crate::output::worse::render(a));
    }
    if let Some(m) = &summary.map {
        let _ = writeln!(out, "{}", report::render_map(m));
    }
    out
}
