//! `hexcal machine`: the built-in machine, or a machine file validated, printed as TOML.

use std::path::PathBuf;

use crate::cli::{CliError, load};

/// Arguments of `hexcal machine`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// A machine file to check and print.
    #[arg(long)]
    pub machine: Option<PathBuf>,
}

/// Prints the machine file.
///
/// # Errors
/// [`CliError`] for an unusable machine file.
pub fn run(args: &Args) -> Result<(), CliError> {
    print!("{}", load(args.machine.as_ref())?.to_toml().map_err(CliError::Toml)?);
    Ok(())
}
