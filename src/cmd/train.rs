//! `comanip train` (not implemented yet).

/// Arguments of `comanip train`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip train` is not implemented yet")
}
