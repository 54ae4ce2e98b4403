//! `simulate --method both` and `--error-model both`: the second run on the same trials,
//! its summary and tables, then the two runs side by side.

use std::time::Instant;

use super::check_failures;
use crate::cli::CliError;
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::operations::simulate::{self, MethodsComparison, ModelsComparison, SimulateRequest};
use crate::output::terminal::render_run;
use crate::procedure::budget::render;
use crate::propagation::summary::RunSummary;

/// `--method both`: the simultaneous run on the same trials, then the two side by side.
pub(super) fn compare_methods(
    config: &MachineConfig,
    request: &SimulateRequest,
    sequential: &RunSummary,
    progress: &dyn Progress,
) -> Result<(), CliError> {
    outln!("\n== the same trials by simultaneous identification ==");
    let started = Instant::now();
    let Some(c) = simulate::compare_methods(config, request, sequential, progress)? else { return Ok(()) };
    crate::cli::summary::print_compared(&c.simultaneous);
    out!("{}", render_run(&c.simultaneous));
    outln!("{} trials in {:.1} s", c.simultaneous.trials, started.elapsed().as_secs_f64());
    print_methods(&c)
}

/// The methods' comparison: the table, where it was written, the simultaneous run's failures.
pub(super) fn print_methods(c: &MethodsComparison) -> Result<(), CliError> {
    outln!("\n{}", crate::output::methods::render(&c.rows, c.simultaneous.trials));
    if let Some(csv) = &c.written {
        outln!("comparison written to {} and methods.svg", csv.display());
    }
    check_failures(&c.simultaneous)
}

/// `--error-model both`: the physical model's run on the same trials, then the two side by
/// side.
pub(super) fn compare_models(
    config: &MachineConfig,
    request: &SimulateRequest,
    paper: &RunSummary,
    progress: &dyn Progress,
) -> Result<(), CliError> {
    outln!("\n== the same trials under the physical error model ==");
    let started = Instant::now();
    let Some(c) = simulate::compare_models(config, request, paper, progress)? else { return Ok(()) };
    crate::cli::summary::print_compared(&c.physical);
    outln!();
    out!("{}", render(&simulate::physical_config(config).budget));
    out!("{}", render_run(&c.physical));
    outln!("{} trials in {:.1} s", c.physical.trials, started.elapsed().as_secs_f64());
    print_models(&c)
}

/// The error models' comparison: the table, where it was written, the physical run's failures.
pub(super) fn print_models(c: &ModelsComparison) -> Result<(), CliError> {
    outln!("\n{}", crate::output::models::render(&c.rows, c.physical.trials));
    if let Some(path) = &c.written {
        outln!("comparison written to {}", path.display());
    }
    check_failures(&c.physical)
}
