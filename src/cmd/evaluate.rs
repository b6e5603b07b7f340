//! `comanip evaluate` (not implemented yet).

/// Arguments of `comanip evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip evaluate` is not implemented yet")
}
