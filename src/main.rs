//! The `grancasimir` binary: parse, run, map errors to exit codes.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = grancasimir::cli::Cli::parse();
    match grancasimir::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            std::process::ExitCode::from(2)
        }
    }
}

/// The error and its causes, `: `-separated, leaving out a cause whose text the message already contains
/// (the crate's own errors name their source in their message, as `I/O error on PATH: SOURCE`).
fn error_chain(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}
