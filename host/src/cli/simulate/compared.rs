//! `simulate --method both` and `--error-model both`: the second run on the same trials (run
//! before the summary, which states both sides), its tables, then the two runs side by side.

use std::time::Instant;

use super::check_failures;
use crate::cli::CliError;
use crate::config::MachineConfig;
use crate::operations::Progress;
use crate::operations::simulate::{self, Compared, MethodsComparison, ModelsComparison, SimulateRequest};
use crate::output::headline_compared::Side;
use crate::output::terminal::render_run;
use crate::procedure::budget::render;
use crate::program::Method;
use crate::propagation::summary::RunSummary;

/// The second of two compared runs and how long it took, s.
#[derive(Debug)]
pub(super) struct Second {
    /// The second run and its comparison with the first.
    pub compared: Compared,
    /// Its wall time, s.
    pub seconds: f64,
}

/// The second run the request asks for after `first` (`--method both`: the simultaneous
/// identification; `--error-model both`: the physical model), on the same trials; `None`
/// for a single run.
pub(super) fn run_second(
    config: &MachineConfig,
    request: &SimulateRequest,
    first: &RunSummary,
    progress: &dyn Progress,
) -> Result<Option<Second>, CliError> {
    let started = Instant::now();
    let compared = if request.method == Method::Both {
        simulate::compare_methods(config, request, first, progress)?.map(Compared::Methods)
    } else if request.compare_models {
        simulate::compare_models(config, request, first, progress)?.map(Compared::Models)
    } else {
        None
    };
    Ok(compared.map(|compared| Second { compared, seconds: started.elapsed().as_secs_f64() }))
}

/// The two sides of a comparison as the summary labels them: the first run, then the
/// second of `compared`.
pub(super) fn sides<'a>(first: &'a RunSummary, compared: &'a Compared) -> [Side<'a>; 2] {
    match compared {
        Compared::Methods(c) => [("sequential", first), ("simultaneous", &c.simultaneous)],
        Compared::Models(c) => [("paper", first), ("physical", &c.physical)],
    }
}

/// The heading of the second run's section.
pub(super) fn heading(compared: &Compared) -> &'static str {
    match compared {
        Compared::Methods(_) => "\n== the same trials by simultaneous identification ==",
        Compared::Models(_) => "\n== the same trials under the physical error model ==",
    }
}

/// The second run's section: its heading, budget (the physical model's), tables and time,
/// then the comparison.
pub(super) fn print_second(config: &MachineConfig, second: &Second) -> Result<(), CliError> {
    outln!("{}", heading(&second.compared));
    match &second.compared {
        Compared::Methods(c) => {
            out!("{}", render_run(&c.simultaneous));
            outln!("{} trials in {:.1} s", c.simultaneous.trials, second.seconds);
            print_methods(c)
        }
        Compared::Models(c) => {
            outln!();
            out!("{}", render(&simulate::physical_config(config).budget));
            out!("{}", render_run(&c.physical));
            outln!("{} trials in {:.1} s", c.physical.trials, second.seconds);
            print_models(c)
        }
    }
}

/// The methods' comparison: the table, where it was written, the simultaneous run's failures.
pub(super) fn print_methods(c: &MethodsComparison) -> Result<(), CliError> {
    outln!("\n{}", crate::output::methods::render(&c.rows, c.simultaneous.trials));
    if let Some(csv) = &c.written {
        outln!("comparison written to {} and methods.svg", csv.display());
    }
    check_failures(&c.simultaneous)
}

/// The error models' comparison: the table, where it was written, the physical run's failures.
pub(super) fn print_models(c: &ModelsComparison) -> Result<(), CliError> {
    outln!("\n{}", crate::output::models::render(&c.rows, c.physical.trials));
    if let Some(path) = &c.written {
        outln!("comparison written to {}", path.display());
    }
    check_failures(&c.physical)
}
