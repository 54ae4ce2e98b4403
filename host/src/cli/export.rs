//! `hexcal export`: what goes from a machine file to a controller.
//!
//! `hexcal export block --machine FILE -o machine.blk` writes the controller's parameter
//! block (`hexcal_core::block`, f32 as the firmware takes it); `hexcal export block --read
//! machine.blk` checks a block and prints it.

use std::path::PathBuf;

use hexcal_core::block::{BLOCK_LEN, ParameterBlock};

use crate::cli::{CliError, load};
use crate::output::block::{machine_block, render_block};
use crate::output::error::OutputError;

/// Arguments of `hexcal export`.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// What to export.
    #[command(subcommand)]
    pub what: What,
}

/// What `hexcal export` writes.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum What {
    /// The controller's parameter block of a machine (layout version 2, f32, CRC-32), or,
    /// with --read, a block checked and printed.
    Block(BlockArgs),
}

/// Arguments of `hexcal export block`.
#[derive(Clone, Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("action").required(true).args(["out", "read"])))]
pub struct BlockArgs {
    /// Machine description (TOML); the built-in default machine when absent.
    #[arg(long, conflicts_with = "read")]
    pub machine: Option<PathBuf>,
    /// The block file to write.
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
    /// A block file to check and print instead.
    #[arg(long)]
    pub read: Option<PathBuf>,
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportCommandError {
    /// The block could not be built.
    #[error(transparent)]
    Build(#[from] crate::output::block::BlockExportError),
    /// The block file could not be written or read.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The block file is not a valid block.
    #[error("{}: {source}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Why it was refused.
        #[source]
        source: hexcal_core::block::BlockError,
    },
}

/// Runs the command.
///
/// # Errors
/// [`CliError`] for an unusable machine file, a block that cannot be built, written or read,
/// or a refused block.
pub fn run(args: &Args) -> Result<(), CliError> {
    let What::Block(b) = &args.what;
    if let Some(path) = &b.read {
        return read(path).map_err(CliError::from);
    }
    let config = load(b.machine.as_ref())?;
    let (block, rounding_mm) = machine_block(&config).map_err(ExportCommandError::from)?;
    let Some(out) = &b.out else { return Ok(()) };
    crate::output::rundir::write_atomic(out, &block.encode()).map_err(ExportCommandError::from)?;
    print!("{}", render_block(&block));
    println!("largest change by rounding to f32: {rounding_mm:.2e} mm");
    println!("written to {}", out.display());
    Ok(())
}

fn read(path: &std::path::Path) -> Result<(), ExportCommandError> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    let file = std::fs::File::open(path).map_err(OutputError::io("reading", path))?;
    // One byte past a block's length is enough to tell a longer file.
    file.take(BLOCK_LEN as u64 + 1).read_to_end(&mut bytes).map_err(OutputError::io("reading", path))?;
    let block = ParameterBlock::decode(&bytes)
        .map_err(|source| ExportCommandError::Invalid { path: path.to_path_buf(), source })?;
    print!("{}", render_block(&block));
    Ok(())
}
