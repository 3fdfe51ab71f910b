//! Records the git commit the binary is built from (`GRANCASIMIR_COMMIT`, "unknown" outside a git checkout), so
//! that a result names the code that produced it rather than whatever checkout it happens to run in.

use std::path::Path;
use std::process::Command;

fn main() {
    let commit = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|c| !c.is_empty())
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=GRANCASIMIR_COMMIT={commit}");
    // Rebuild when HEAD moves (a commit or a checkout); never for other changes of the work tree.
    println!("cargo:rerun-if-changed=build.rs");
    for path in [".git/HEAD", ".git/refs/heads", ".git/packed-refs"] {
        if Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
