//! The `state` command: the homogeneous-state table of docs/theory.md section 7.2 for one state point
//! ([`crate::study::state`]).

use crate::cli::flags::{flatten_numbers, FluidFlags, OutputFormat};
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
    /// Output: a table (`text`), long-format CSV (`quantity,value`) or JSON.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    pub format: OutputFormat,
}

/// Run `grancasimir state`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let fluid = homogeneous_state(args.phi, &args.fluid.settings())?;
    crate::cli::print_warnings(&fluid.state_point().warnings());
    match args.format {
        OutputFormat::Text => print!("{}", format_table(&fluid)),
        OutputFormat::Json => println!("{}", serde_json::to_string_pretty(&fluid.table())?),
        OutputFormat::Csv => {
            let mut pairs = Vec::new();
            flatten_numbers("", &serde_json::to_value(fluid.table())?, &mut pairs);
            let rows: Vec<Vec<String>> = pairs
                .into_iter()
                .map(|(name, value)| vec![name, value.to_string()])
                .collect();
            crate::io::csv_out::write_text_table(
                None,
                &["homogeneous driven state (docs/theory.md section 7.2); reduced units r = m = 1, temperatures in T_0"
                    .to_string()],
                &["quantity", "value"],
                &rows,
            )?;
        }
    }
    Ok(())
}
