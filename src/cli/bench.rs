//! The `bench` command (not yet implemented).

/// Arguments of `grancasimir bench`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `grancasimir bench`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`grancasimir bench` is not implemented yet")
}
