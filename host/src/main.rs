//! The `hexcal` command line: see `hexcal --help`, README.md and `hexcal::cli`.

use std::process::ExitCode;

use clap::Parser;
use hexcal::cli::{Cli, run};

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hexcal: {e}");
            ExitCode::from(e.exit_status())
        }
    }
}
