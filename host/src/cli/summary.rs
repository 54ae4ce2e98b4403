//! The end of the one-screen summary `simulate` and `calibrate` lead with
//! ([`crate::output::headline`]): a finished run's headline figures and flags, printed
//! under the lines of what was run and before the full tables.

use crate::output::headline::{SUMMARY_END, flags, render_figures, render_flags};
use crate::propagation::summary::RunSummary;

/// Prints `summary`'s headline figures and its flags with `more` (the caller's own, first),
/// then the summary's last line.
pub fn print_run(summary: &RunSummary, more: &[String]) {
    let mut all = more.to_vec();
    all.extend(flags(summary));
    out!("{}{}", render_figures(summary), render_flags(&all));
    outln!("{SUMMARY_END}");
}

/// Prints the summary of the second of two compared runs at the head of its section: its
/// headline figures and flags.
pub fn print_compared(summary: &RunSummary) {
    outln!("Summary of this run");
    out!("{}{}", render_figures(summary), render_flags(&flags(summary)));
}
