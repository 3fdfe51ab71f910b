//! The `state` command (not yet implemented).

/// Arguments of `grancasimir state`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir state`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir state` is not implemented yet")
}
