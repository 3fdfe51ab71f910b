//! The `validate` command (not yet implemented).

/// Arguments of `grancasimir validate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir validate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir validate` is not implemented yet")
}
