//! Studies: the floor between the library and the command line.
//!
//! Each study takes validated settings (plain structs, no clap), computes with [`crate::theory`], returns typed
//! results (named row structs, never rows read back by position), and writes its files through [`crate::io`] and
//! [`crate::plot`]. The studies are silent: progress goes through [`progress::Progress`] (the command line
//! draws it on a terminal), and printing is left to the command line (`src/cli`), which turns its flags into these settings and
//! calls one study per command. The tests, the benchmarks and the Python bindings call the studies directly.
//!
//! * [`model`]: the state point, model switches and tabulated pressure of a configuration file (shared by the
//!   force-based studies), and the header lines their files carry.
//! * [`state`], [`structure`]: the homogeneous driven state and the structure factors of one state point.
//! * [`force`], [`nonadditivity`]: the force on every intruder of a configuration; the force on a target against
//!   the sum of its pair forces, optionally swept over a position.
//! * [`phase`], [`field`]: phase-diagram slices of the sign of the pair force; the force field on a test intruder.
//! * [`reproduce`]: every theory figure and table of SSW12, one file per figure or table.
//! * [`replica`]: the one replica runner (checkpoints, resume, interval logs, stop rule) of every study that runs
//!   MD: [`md`] (an MD run and its folder), [`validate`] (theory against MD: plan runs, shards, merges, Slurm
//!   scripts); [`mod@bench`]: the engine's speed and the machine's memory latency.
//! * [`parse`]: the text forms of settings values (`60x60`, `d=30`, `a,b`), shared by the command line and the
//!   bindings.

pub mod bench;
pub mod field;
pub mod force;
pub mod md;
pub mod model;
pub mod nonadditivity;
pub mod parse;
pub mod phase;
pub mod progress;
pub mod replica;
pub mod reproduce;
pub mod state;
pub mod structure;
pub mod validate;

use std::path::{Path, PathBuf};

/// `PREFIX` + `suffix` as a path (the files of a study written under one prefix: `PREFIX-grid.csv`, ...).
pub fn with_suffix(prefix: &Path, suffix: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_os_string();
    s.push(suffix);
    PathBuf::from(s)
}

/// The file names `stem` + each of `suffixes` (the files a study writes under one prefix in an output folder).
pub fn suffixed_names(stem: &str, suffixes: &[&str]) -> Vec<String> {
    suffixes.iter().map(|s| format!("{stem}{s}")).collect()
}

/// The error and its causes, `: `-separated, leaving out a cause whose text the message already contains
/// (the crate's own errors name their source in their message, as `I/O error on PATH: SOURCE`): what the binary
/// prints after `error: ` and the Python bindings raise.
pub fn error_chain(e: &anyhow::Error) -> String {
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
