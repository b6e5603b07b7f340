//! `comanip simulate` (not implemented yet).

/// Arguments of `comanip simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`comanip simulate` is not implemented yet")
}
