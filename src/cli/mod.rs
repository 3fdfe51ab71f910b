//! Command-line interface: clap definitions, flags turned once into the settings of [`crate::study`], one call
//! into a study per command, and the printing. The only module that prints. Commands do not import each other:
//! flags shared by several commands live in [`flags`].

use clap::{Parser, Subcommand};

pub mod bench;
pub mod field;
pub mod flags;
pub mod force;
pub mod man;
pub mod md;
pub mod nonadditivity;
pub mod phase;
pub mod reproduce;
pub mod state;
pub mod structure;
pub mod validate;
pub mod values;

pub use crate::study::error_chain;

/// grancasimir: fluctuation-induced forces between intruders in a randomly driven granular fluid.
///
/// Reduced units throughout: small-disk radius r = 1, mass m = 1, temperatures in units of the mean-field steady
/// temperature T_0; forces in T_0/r. Cartesian force components act on the intruder along +x/+y; the pair force
/// F_AB follows SSW12 (F_AB > 0 is repulsion).
#[derive(Debug, Parser)]
#[command(
    name = "grancasimir",
    version = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("GRANCASIMIR_COMMIT"), ")"),
    about,
    long_about = None
)]
pub struct Cli {
    /// No progress bars (results on standard output, warnings and errors on standard error stay).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the homogeneous-state table (EOS, Enskog, transport, T_0, xi) of a state point.
    State(state::Args),
    /// Structure factors and the pressure integrand g(k) of the driven fluid, as CSV (and a figure).
    Structure(structure::Args),
    /// Fluctuation-induced force on every intruder of a configuration.
    Force(force::Args),
    /// Nonadditivity: the force on a target intruder against the sum of its pair forces.
    Nonadditivity(nonadditivity::Args),
    /// Phase-diagram slice of the sign of the pair force.
    Phase(phase::Args),
    /// Force field on a test intruder around a fixed configuration, with trajectories and equilibria.
    Field(field::Args),
    /// Regenerate every theory figure and table of SSW12 (the main job).
    Reproduce(reproduce::Args),
    /// Event-driven MD simulation of the driven fluid with immobile intruders.
    Md(md::Args),
    /// Speed benchmarks.
    Bench(bench::Args),
    /// Theory against simulation, side by side.
    Validate(validate::Args),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to standard output.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Write the manual pages (grancasimir.1 and one per command, roff) into a folder.
    Man {
        /// The folder (created if missing and marked as grancasimir's; an existing non-empty folder is used only
        /// with --force).
        #[arg(long, default_value = "target/man")]
        out: std::path::PathBuf,
        /// Write into an existing non-empty --out folder, only if `grancasimir man` wrote it (its .grancasimir-run
        /// marker says so): only grancasimir's own manual pages are replaced, other files are left alone.
        #[arg(long)]
        force: bool,
    },
}

/// Run the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    if cli.quiet {
        flags::QUIET.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    match cli.command {
        Command::State(a) => state::run(a),
        Command::Structure(a) => structure::run(a),
        Command::Force(a) => force::run(a),
        Command::Nonadditivity(a) => nonadditivity::run(a),
        Command::Phase(a) => phase::run(a),
        Command::Field(a) => field::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Md(a) => md::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "grancasimir", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { out, force } => {
            let command = <Cli as clap::CommandFactory>::command();
            man::run(command, &out, force)?;
            println!("wrote the manual pages into {}", out.display());
            Ok(())
        }
    }
}

/// Print warnings to stderr, one per line.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    /// clap's own consistency checks of every command and flag (duplicate names, a global `-q` that a command
    /// also defines, ...), which release builds do not run at start-up.
    #[test]
    fn the_command_line_definition_is_consistent() {
        <super::Cli as clap::CommandFactory>::command().debug_assert();
    }
}
