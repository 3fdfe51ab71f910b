//! The `nonadditivity` command (not yet implemented).

/// Arguments of `grancasimir nonadditivity`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir nonadditivity`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir nonadditivity` is not implemented yet")
}
