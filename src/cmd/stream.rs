//! `comanip stream` (not implemented yet).

/// Arguments of `comanip stream`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip stream` is not implemented yet")
}
