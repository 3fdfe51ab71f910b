//! The `force` command (not yet implemented).

/// Arguments of `grancasimir force`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir force`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir force` is not implemented yet")
}
