//! The `state` command: the homogeneous-state table of docs/theory.md section 7.2 for one state point
//! ([`crate::study::state`]).

use crate::cli::flags::FluidFlags;
use crate::study::state::{format_table, homogeneous_state};

/// Arguments of `grancasimir state`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Packing fraction phi of the small disks, 0 < phi < 0.9069.
    #[arg(long)]
    pub phi: Option<f64>,
    /// Shared state-point and model flags.
    #[command(flatten)]
    pub fluid: FluidFlags,
}

/// Run `grancasimir state`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let fluid = homogeneous_state(args.phi, &args.fluid.settings())?;
    crate::cli::print_warnings(&fluid.state_point().warnings());
    print!("{}", format_table(&fluid));
    Ok(())
}
