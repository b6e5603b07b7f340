//! `comanip reproduce` (not implemented yet).

/// Arguments of `comanip reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip reproduce` is not implemented yet")
}
