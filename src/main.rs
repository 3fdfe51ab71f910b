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
            std::process::ExitCode::from(exit_code(&e))
        }
    }
}

/// The exit status of a failed command: 2 when the command or its inputs must change (a value out of range, a
/// malformed configuration, a geometry that does not fit, an output folder that may not be used), 1 when valid
/// work failed while running (a file that cannot be read or written, a numerical failure, a figure that cannot be
/// drawn, a damaged checkpoint or data file).
fn exit_code(e: &anyhow::Error) -> u8 {
    use grancasimir::Error;
    match e.chain().find_map(|c| c.downcast_ref::<Error>()) {
        Some(
            Error::OutOfRange { .. }
            | Error::InvalidParameter { .. }
            | Error::Config { .. }
            | Error::Geometry(_)
            | Error::OutputExists { .. }
            | Error::ForeignFolder { .. }
            | Error::ForeignFile { .. }
            | Error::Locked { .. },
        ) => 2,
        Some(_) => 1,
        // Errors of the command line itself (clap exits 2 on its own) and plain messages of the commands.
        None if e
            .chain()
            .any(|c| c.downcast_ref::<std::io::Error>().is_some()) =>
        {
            1
        }
        None => 2,
    }
}

/// A reader that closed the pipe (`grancasimir force ... | head -1`) ends the program quietly with status 0,
/// as other Unix tools do; another failure to print (a full disk behind `> /dev/full`) is an error that names
/// the stream, with status 1 (a runtime failure), instead of the standard library's panic (`println!` panics when it cannot write).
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
                std::process::exit(1)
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
