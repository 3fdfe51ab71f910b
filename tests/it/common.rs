//! Helpers shared by the integration tests.

use std::process::{Command, Output};

/// Run the real `grancasimir` binary with `args` from the crate root.
#[allow(dead_code)]
pub fn run_cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grancasimir"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the grancasimir binary runs")
}
