//! The end of the one-screen summary `simulate` and `calibrate` lead with
//! ([`crate::output::headline`]): a finished run's headline figures and flags, printed
//! under the lines of what was run and before the full tables, then a blank line.

use crate::output::headline::{SUMMARY_END, flags, render_figures, render_flags};
use crate::output::headline_compared::{Side, compared_flags, render_compared_figures};
use crate::propagation::summary::RunSummary;

/// Prints `summary`'s headline figures and its flags with `more` (the caller's own, first),
/// then the summary's last line and a blank line.
pub fn print_run(summary: &RunSummary, more: &[String]) {
    let mut all = more.to_vec();
    all.extend(flags(summary));
    out!("{}{}", render_figures(summary), render_flags(&all));
    outln!("{SUMMARY_END}\n");
}

/// Prints the summary's end for two compared runs: both sides' headline figures, labelled,
/// and the flags of both, then the summary's last line and a blank line.
pub fn print_compared(sides: [Side<'_>; 2]) {
    let all = compared_flags([sides[0].0, sides[1].0], [flags(sides[0].1), flags(sides[1].1)]);
    out!("{}{}", render_compared_figures(sides), render_flags(&all));
    outln!("{SUMMARY_END}\n");
}
