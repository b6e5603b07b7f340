//! `comanip plot-trial` (not implemented yet).

/// Arguments of `comanip plot-trial`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip plot-trial` is not implemented yet")
}
