//! `comanip features` (not implemented yet).

/// Arguments of `comanip features`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip features` is not implemented yet")
}
