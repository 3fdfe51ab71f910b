//! The `reproduce` command (not yet implemented).

/// Arguments of `grancasimir reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir reproduce`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir reproduce` is not implemented yet")
}
