//! The `md` command (not yet implemented).

/// Arguments of `grancasimir md`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir md`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir md` is not implemented yet")
}
