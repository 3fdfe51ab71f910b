//! The `phase` command (not yet implemented).

/// Arguments of `grancasimir phase`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir phase`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir phase` is not implemented yet")
}
