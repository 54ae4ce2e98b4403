//! The one-screen summary of two compared runs (`simulate --method both`, `--error-model
//! both`, `calibrate --method both`): each side labelled, one line per headline figure with
//! both sides' values, and the flags of both (a flag both sides raise stated once).

use std::fmt::Write as _;

use crate::output::headline::{WORSE_MARK, group_uncertainties, headline_figure, map_figures, percent, worse_share};
use crate::output::rounding::stated;
use crate::propagation::summary::RunSummary;

/// One side of a comparison: its label (e.g. `sequential`, `physical`) and its run.
pub type Side<'a> = (&'a str, &'a RunSummary);

/// The headline figures of the two runs `sides`: trials, the parameter groups' RMS u, the
/// tool point's p95 over the workspace map, and every headline acceptance figure's p95
/// (calibrated / nominal model, µm) on one line for both sides.
#[must_use]
pub fn render_compared_figures(sides: [Side<'_>; 2]) -> String {
    let mut out = String::from("  trials: ");
    let trials: Vec<String> =
        sides.iter().map(|(l, s)| format!(" {l} {} run, {} failed", s.trials, s.failures.len())).collect();
    let _ = writeln!(out, "{}", trials.join(";"));
    let _ = writeln!(out, "  calibrated parameters, RMS standard uncertainty:");
    for (label, s) in sides {
        let _ = writeln!(out, "    {label}: {}", group_uncertainties(s));
    }
    let maps: Vec<_> = sides.iter().filter_map(|(l, s)| map_figures(s).map(|m| (*l, m))).collect();
    if let Some((_, (poses, _, _))) = maps.first() {
        let _ = writeln!(out, "  tool point over the workspace ({poses} poses), p95 of the position error:");
        for (label, (_, models, numerical)) in &maps {
            let _ = writeln!(out, "    {label}: {models} (numerical u of a p95 {numerical})");
        }
    }
    out += &acceptance_lines(sides);
    out
}

/// The headline acceptance figures of both sides, one line per figure: each side's
/// calibrated / nominal p95 at two significant digits of its spread, and the mark of a side
/// that calibration makes worse.
fn acceptance_lines(sides: [Side<'_>; 2]) -> String {
    let (Some(a), Some(b)) = (&sides[0].1.acceptance, &sides[1].1.acceptance) else { return String::new() };
    let mut out = format!(
        "  acceptance figures, p95 across calibrations, calibrated model / nominal model: {} | {}\n",
        sides[0].0, sides[1].0
    );
    for (k, name) in a.names.iter().enumerate().filter(|(_, n)| headline_figure(n)) {
        let Some(j) = b.names.iter().position(|n| n == name) else { continue };
        let q = crate::acceptance::figure_quantity(name);
        let (scale, unit) = (q.display_scale(), q.display_symbol());
        let pair = |r: &crate::propagation::summary::AcceptanceReport, k: usize| {
            let (Some(c), Some(n)) = (r.calibrated.get(k), r.nominal.get(k)) else { return "-".to_string() };
            let c = stated(c.p95 * scale, c.std * scale, 1).value;
            let n = stated(n.p95 * scale, n.std * scale, 1).value;
            format!("{c:>6} / {n:>6} {unit}")
        };
        let worse: Vec<String> = [(sides[0].0, a, k), (sides[1].0, b, j)]
            .iter()
            .filter_map(|(l, r, k)| worse_share(r, *k).map(|s| format!("{l} {}", percent(s))))
            .collect();
        let mark =
            if worse.is_empty() { String::new() } else { format!("  {WORSE_MARK} worse in {}", worse.join(", ")) };
        let _ = writeln!(out, "    {name:<26} {} | {}{mark}", pair(a, k), pair(b, j));
    }
    out
}

/// The flags of both sides, `flags[i]` side i's: a flag both raise once, every other with
/// its side's label.
#[must_use]
pub fn compared_flags(labels: [&str; 2], flags: [Vec<String>; 2]) -> Vec<String> {
    let mut out = Vec::new();
    for flag in &flags[0] {
        if flags[1].contains(flag) {
            out.push(format!("both: {flag}"));
        } else {
            out.push(format!("{}: {flag}", labels[0]));
        }
    }
    out.extend(flags[1].iter().filter(|f| !flags[0].contains(f)).map(|f| format!("{}: {f}", labels[1])));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flag_both_sides_raise_is_stated_once_and_the_others_are_labelled() {
        let flags = compared_flags(["paper", "physical"], [vec!["a".into(), "b".into()], vec!["b".into(), "c".into()]]);
        assert_eq!(flags, ["paper: a", "both: b", "physical: c"]);
    }
}
