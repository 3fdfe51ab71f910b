//! The `structure` command (not yet implemented).

/// Arguments of `grancasimir structure`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir structure`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir structure` is not implemented yet")
}
