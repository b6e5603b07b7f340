//! `comanip sweep` (not implemented yet).

/// Arguments of `comanip sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip sweep` is not implemented yet")
}
