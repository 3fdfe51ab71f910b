//! The `grancasimir` binary: parse, run, map errors to exit codes.

use clap::Parser;
use std::io::Write;

fn main() -> std::process::ExitCode {
    quiet_on_closed_streams();
    let cli = grancasimir::cli::Cli::parse();
    match grancasimir::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Nothing more can be said if stderr itself is gone.
            let _ = writeln!(
                std::io::stderr(),
                "error: {}",
                grancasimir::cli::error_chain(&e)
            );
            std::process::ExitCode::from(2)
        }
    }
}

/// A reader that closed the pipe (`grancasimir force ... | head -1`) ends the program quietly with status 0,
/// as other Unix tools do; another failure to print (a full disk behind `> /dev/full`) is an error that names
/// the stream, with status 2, instead of the standard library's panic (`println!` panics when it cannot write).
fn quiet_on_closed_streams() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        let stream = if message.starts_with("failed printing to stdout") {
            Some("standard output")
        } else if message.starts_with("failed printing to stderr") {
            Some("standard error")
        } else {
            None
        };
        match stream {
            Some(_) if message.contains("Broken pipe") => std::process::exit(0),
            Some(name) => {
                let reason = message.split_once(": ").map_or(message, |(_, r)| r);
                let _ = writeln!(std::io::stderr(), "error: cannot write to {name}: {reason}");
                std::process::exit(2)
            }
            None => default(info),
        }
    }));
}

/// Whether `e` is a write to a closed pipe.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
