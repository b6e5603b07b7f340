//! `comanip import` (not implemented yet).

/// Arguments of `comanip import`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip import` is not implemented yet")
}
