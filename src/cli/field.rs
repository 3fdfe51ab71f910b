//! The `field` command (not yet implemented).

/// Arguments of `grancasimir field`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir field`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir field` is not implemented yet")
}
