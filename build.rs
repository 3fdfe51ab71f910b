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
    // Rebuild when HEAD moves (a commit or a checkout); never for other changes of the work tree. The files come
    // from git itself, so that a linked worktree (where .git is a file) watches its own HEAD and branch.
    let git_path = |name: &str| {
        Command::new("git")
            .args(["rev-parse", "--git-path", name])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let branch = Command::new("git")
        .args(["symbolic-ref", "-q", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let mut watched = vec![".git/HEAD".to_string(), ".git/packed-refs".to_string()];
    for name in ["HEAD", "packed-refs"]
        .into_iter()
        .map(str::to_string)
        .chain(branch)
    {
        watched.extend(git_path(&name));
    }
    for path in watched {
        if Path::new(&path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
