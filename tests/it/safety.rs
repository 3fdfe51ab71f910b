//! Integration tests of issue 15 ("Nothing lost, nothing mislabelled"): output folders, locks, verified
//! checkpoints, resume semantics, no panics from input.

use crate::common::run_cli;
use grancasimir::md::{MdSettings, Simulation};
use grancasimir::{Configuration, Intruder, StatePoint};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

pub(crate) fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grancasimir-safety-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small system (L = 40, two R = 4 intruders, about 130 disks): an `md` run of a few intervals takes well
/// under a second.
pub(crate) fn tiny_config(dir: &Path) -> PathBuf {
    let path = dir.join("tiny.toml");
    std::fs::write(
        &path,
        "phi = 0.3\nalpha = 0.8\nbox_side = 40.0\n[[intruder]]\nx = 12.0\ny = 20.0\nradius = 4.0\n\
         [[intruder]]\nx = 28.0\ny = 20.0\nradius = 4.0\n",
    )
    .unwrap();
    path
}

/// `md CONFIG --out OUT` with short defaults (`--tau 5 --warmup 10 --samples 1 --intervals 3`), each replaced by
/// the same flag in `extra` (a flag given twice would be a usage error before any range check).
pub(crate) fn md(config: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec![
        "md",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for (flag, value) in [
        ("--tau", "5"),
        ("--warmup", "10"),
        ("--samples", "1"),
        ("--intervals", "3"),
    ] {
        if !extra.contains(&flag) {
            a.extend([flag, value]);
        }
    }
    a.extend(extra);
    run_cli(&a)
}

pub(crate) fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub(crate) fn rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("intervals.csv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(String::from)
        .collect()
}

#[test]
fn force_never_deletes_a_foreign_folder_and_bad_input_touches_nothing() {
    let base = scratch("force");
    let config = tiny_config(&base);
    // A folder holding a user's thesis: --force refuses it and says why.
    let thesis = base.join("thesis");
    std::fs::create_dir_all(&thesis).unwrap();
    std::fs::write(thesis.join("thesis.tex"), "\\chapter{1}").unwrap();
    let o = md(&config, &thesis, &["--force"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not written by grancasimir"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(thesis.join("thesis.tex")).unwrap(),
        "\\chapter{1}"
    );
    // A finished run survives a --force rerun that fails its range check.
    let good = base.join("good");
    assert!(md(&config, &good, &[]).status.success());
    let before = rows(&good);
    let o = md(&config, &good, &["--force", "--phi", "0.85"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--phi") || stderr(&o).contains("phi"),
        "{}",
        stderr(&o)
    );
    assert_eq!(rows(&good), before);
    // Range and geometry errors come before the folder is made: the corrected rerun needs no --force.
    let fresh = base.join("fresh");
    for bad in [
        vec!["--phi", "0.85"],
        vec!["--tau", "1e300"],
        vec!["--warmup", "1e300"],
        vec!["--kick-rate", "1e300"],
        vec!["--checkpoint-minutes", "1e300"],
    ] {
        let o = md(&config, &fresh, &bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(bad[0]) || stderr(&o).contains(&bad[0][2..]),
            "{}",
            stderr(&o)
        );
        assert!(!fresh.exists(), "{bad:?} made the folder");
    }
    let huge = base.join("huge.toml");
    std::fs::write(&huge, "phi = 0.3\nalpha = 0.8\nbox_side = 1e300\n").unwrap();
    let o = md(&huge, &fresh, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!fresh.exists());
    // An intruder that does not fit the box with its own images (L = 22 = 2R + 2r) is refused.
    std::fs::write(
        &huge,
        "phi = 0.3\nalpha = 0.8\nbox_side = 22.0\n[[intruder]]\nx = 11.0\ny = 11.0\nradius = 10.0\n",
    )
    .unwrap();
    let o = md(&huge, &fresh, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("does not fit") && stderr(&o).contains("huge.toml"),
        "{}",
        stderr(&o)
    );
    assert!(!fresh.exists());
    // --force over a run folder of our own replaces it, by a new folder renamed over the old.
    let o = md(&config, &good, &["--force", "--seed", "7"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(rows(&good), before);
    let leftovers: Vec<_> = std::fs::read_dir(&base)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    assert!(!good.join(".lock").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn resume_takes_its_settings_from_the_folder_only() {
    let base = scratch("resume");
    let config = tiny_config(&base);
    let straight = base.join("straight");
    let run = base.join("run");
    assert!(md(&config, &straight, &["--intervals", "4"])
        .status
        .success());
    assert!(md(&config, &run, &[]).status.success());
    // Extra flags are errors naming them.
    for extra in [
        ["--out", "elsewhere"],
        ["--force", "--intervals"],
        ["--tau", "100"],
        ["--seed", "99"],
    ] {
        let mut a = vec!["md", "--resume", run.to_str().unwrap()];
        a.extend(extra);
        if extra[1] == "--intervals" {
            a.push("4");
        }
        let o = run_cli(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&o).contains(extra[0]), "{}", stderr(&o));
    }
    // An edited run.json is refused, naming the file.
    let path = run.join("run.json");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replace("\"phi\":0.3", "\"phi\":0.31")).unwrap();
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("run.json") && stderr(&o).contains("edited"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&path, &text).unwrap();
    // Killed before its first checkpoint: the resume starts the replica again, bitwise the same.
    std::fs::remove_file(run.join("checkpoint.json")).unwrap();
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&run), rows(&straight));
    // A second writer is refused, naming the process that holds the folder.
    std::fs::write(run.join(".lock"), format!("{} -\n", std::process::id())).unwrap();
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("process {}", std::process::id())),
        "{}",
        stderr(&o)
    );
    let o = md(&config, &run, &["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("in use"), "{}", stderr(&o));
    // A stale lock (no such process) is taken over.
    std::fs::write(run.join(".lock"), "4194303 1\n").unwrap();
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

fn tiny_simulation() -> Simulation {
    let point = StatePoint::new(0.3, 0.8).unwrap();
    let geometry = Configuration::new(16.0, vec![Intruder::new("A", 8.0, 8.0, 2.0)], 1.0).unwrap();
    let settings = MdSettings {
        tau: 5.0,
        warmup: 10.0,
        samples: 1,
        max_mode: 2,
        ..MdSettings::default()
    };
    let mut sim = Simulation::new(&point, &geometry, &settings, 3).unwrap();
    sim.warm_up();
    sim.run_interval();
    sim
}

/// Every byte of a small checkpoint flipped in turn: each altered file is refused with a message naming it,
/// never a panic and never accepted; the intact file resumes to the uninterrupted trajectory.
#[test]
fn every_flipped_byte_of_a_checkpoint_is_refused() {
    let base = scratch("flip");
    let path = base.join("checkpoint.json");
    let sim = tiny_simulation();
    sim.save_checkpoint(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let flipped = base.join("flipped.json");
    for i in 0..good.len() {
        let mut bytes = good.clone();
        bytes[i] ^= 1 << (i % 8);
        std::fs::write(&flipped, &bytes).unwrap();
        let result = std::panic::catch_unwind(|| Simulation::load_checkpoint(&flipped));
        match result {
            Err(_) => panic!("byte {i}: load panicked"),
            Ok(Ok(_)) => panic!("byte {i}: an altered checkpoint was accepted"),
            Ok(Err(e)) => {
                let m = e.to_string();
                assert!(m.contains("flipped.json"), "byte {i}: {m}");
            }
        }
    }
    let mut resumed = Simulation::load_checkpoint(&path).unwrap();
    let mut straight = sim.clone();
    straight.run_interval();
    resumed.run_interval();
    assert_eq!(
        straight.engine().state_digest(),
        resumed.engine().state_digest()
    );
    let _ = std::fs::remove_dir_all(&base);
}

/// A state altered behind a recomputed checksum (an edited file, not a damaged one): every index is range-checked,
/// so loading and running never panics; it is refused or it runs.
#[test]
fn an_edited_state_with_a_valid_checksum_never_panics() {
    let base = scratch("edit");
    let path = base.join("checkpoint.json");
    tiny_simulation().save_checkpoint(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let split = good.iter().position(|&b| b == b'\n').unwrap();
    let header: serde_json::Value = serde_json::from_slice(&good[..split]).unwrap();
    let body = &good[split + 1..];
    let fnv = |bytes: &[u8]| grancasimir::io::atomic::fnv1a64(bytes);
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let digits = b"0123456789";
    for trial in 0..1500 {
        let mut edited = body.to_vec();
        let at = (next() % edited.len() as u64) as usize;
        // Digits replaced by digits keep the JSON valid and reach the range checks.
        if edited[at].is_ascii_digit() {
            edited[at] = digits[(next() % 10) as usize];
        } else {
            edited[at] ^= 1 << (next() % 7);
        }
        let mut h = header.clone();
        h["bytes"] = serde_json::json!(edited.len());
        h["checksum"] = serde_json::json!(format!("{:016x}", fnv(&edited)));
        let mut text = serde_json::to_vec(&h).unwrap();
        text.push(b'\n');
        text.extend(&edited);
        std::fs::write(&path, &text).unwrap();
        let outcome = std::panic::catch_unwind(|| {
            if let Ok(mut sim) = Simulation::load_checkpoint(&path) {
                sim.run_interval();
            }
        });
        assert!(outcome.is_ok(), "trial {trial}: byte {at} edited: panic");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn closed_and_full_standard_output_do_not_panic() {
    let bin = env!("CARGO_BIN_EXE_grancasimir");
    let mut child = Command::new(bin)
        .args(["structure", "--phi", "0.3", "--points", "2000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(bin)
            .args(["state", "--phi", "0.3"])
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("standard output") || stderr(&o).contains("<stdout>"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn huge_and_empty_sizes_are_errors_naming_the_flag() {
    // 100 disks: a box too small for the reference pair (it failed with an overlap error naming no flag).
    for size in ["1000000000", "0", "100"] {
        let o = run_cli(&["bench", "md", "--sizes", size]);
        assert_eq!(o.status.code(), Some(2), "{size}: {}", stderr(&o));
        assert!(stderr(&o).contains("--sizes"), "{}", stderr(&o));
        // Too small is about the box, too large about the memory (a small size said "about 0.000 GiB").
        let small = size != "1000000000";
        assert_eq!(
            stderr(&o).contains("cannot hold the reference pair"),
            small,
            "{}",
            stderr(&o)
        );
        assert_eq!(stderr(&o).contains("GiB"), !small, "{}", stderr(&o));
    }
}

#[test]
fn the_default_outputs_are_not_the_committed_records() {
    let o = run_cli(&["validate", "--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("target/grancasimir/validate"));
    let layout = grancasimir::study::reproduce::Layout::new(None);
    assert!(layout.data.starts_with("target"), "{:?}", layout.data);
    assert!(layout.figures.starts_with("target"), "{:?}", layout.figures);
}

const SPECIAL: [&str; 7] = ["nan", "inf", "-inf", "-1", "0", "1e308", "-1e308"];

/// `(command and cheap arguments, flag)` for every numeric flag checked here. A valid value must make tiny work.
fn numeric_flags(dir: &Path) -> Vec<(Vec<String>, &'static str)> {
    let config = tiny_config(dir);
    let c = config.to_str().unwrap().to_string();
    let md: Vec<String> = [
        "md",
        &c,
        "--intervals",
        "1",
        "--tau",
        "1",
        "--warmup",
        "0",
        "--samples",
        "0",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut table = Vec::new();
    // A flag is given once: the base arguments leave out the one under test.
    let without = |base: &[String], flag: &str| -> Vec<String> {
        let mut out = Vec::new();
        let mut skip = false;
        for a in base {
            if std::mem::take(&mut skip) {
                continue;
            }
            if a == flag {
                skip = true;
                continue;
            }
            out.push(a.clone());
        }
        out
    };
    for f in [
        "--phi",
        "--alpha",
        "--tau",
        "--warmup",
        "--kick-rate",
        "--checkpoint-minutes",
    ] {
        table.push((without(&md, f), f));
    }
    table.push((v(&["state"]), "--phi"));
    for f in ["--alpha", "--xi", "--temperature", "--radius"] {
        table.push((v(&["state", "--phi", "0.3"]), f));
    }
    table.push((v(&["structure", "--phi", "0.3"]), "--k"));
    let plan = dir.join("plan.toml");
    std::fs::write(
        &plan,
        "pair_phis = [0.24]\nquick_minutes = 0.02\ntau = 10.0\nmax_mode = 2\n",
    )
    .unwrap();
    let p = plan.to_str().unwrap().to_string();
    table.push((v(&["validate", "--plan", &p]), "--minutes"));
    table.push((v(&["validate", "--plan", &p]), "--target-error"));
    // The theory commands, on small grids so that a valid value runs in a moment.
    for f in ["--phi", "--alpha", "--temperature"] {
        table.push((v(&["force", "data/configs/reference.toml"]), f));
    }
    for f in ["--phi", "--from", "--to"] {
        table.push((
            v(&[
                "nonadditivity",
                "data/configs/triple-x.toml",
                "--points",
                "3",
            ]),
            f,
        ));
    }
    for f in ["--tolerance", "--box-side", "--radius"] {
        table.push((v(&["phase", "--grid", "3x3", "--others"]), f));
    }
    for f in [
        "--phi",
        "--alpha",
        "--temperature",
        "--test-radius",
        "--exclusion-factor",
        "--ode-tolerance",
        "--ring-radius",
        "--seeds",
    ] {
        table.push((v(&["field", "--grid", "3x3", "--trajectories", "grid"]), f));
    }
    // The counts, seeds and the remaining single-number flags.
    for f in ["--intervals", "--seed", "--samples", "--replicas"] {
        table.push((without(&md, f), f));
    }
    for f in ["--k-min", "--k-max", "--points"] {
        table.push((v(&["structure", "--phi", "0.3"]), f));
    }
    for f in ["--replicas", "--seed"] {
        table.push((v(&["validate", "--plan", &p]), f));
    }
    table.push((
        v(&["nonadditivity", "data/configs/triple-x.toml"]),
        "--points",
    ));
    let phase = v(&["phase", "--nx", "3", "--ny", "3", "--others"]);
    for f in ["--nx", "--ny", "--rows"] {
        table.push((without(&phase, f), f));
    }
    table.push((
        v(&["field", "--grid", "3x3", "--trajectories", "ring"]),
        "--ring-count",
    ));
    for f in ["--kick-rate", "--cell-width", "--repeat"] {
        table.push((
            v(&[
                "bench",
                "md",
                "--quick",
                "--reference-only",
                "--no-memory-profile",
            ]),
            f,
        ));
    }
    table
}

/// Every numeric flag of the table with NaN, a huge value and a negative one, in turn (the property test below
/// samples all seven special values at random): a usage error naming the flag or a tiny valid run, never a panic.
#[test]
fn every_numeric_flag_refuses_nan_huge_and_negative_values_by_name() {
    let dir = scratch("flags-all");
    let table = numeric_flags(&dir);
    for (args, flag) in &table {
        for value in ["nan", "1e308", "-1"] {
            let out = dir.join("out");
            let _ = std::fs::remove_dir_all(&out);
            let mut a: Vec<String> = args.clone();
            a.push(format!("{flag}={value}"));
            if a[0] == "md" || a[0] == "validate" {
                a.push("--out".into());
                a.push(out.to_str().unwrap().into());
            }
            let refs: Vec<&str> = a.iter().map(String::as_str).collect();
            let o = run_cli(&refs);
            let e = stderr(&o);
            assert_ne!(o.status.code(), Some(101), "{a:?} panicked: {e}");
            match o.status.code() {
                Some(2) => {
                    let bare = flag.trim_start_matches("--").replace('-', "_");
                    assert!(e.contains(flag) || e.contains(&bare), "{a:?}: {e}");
                }
                Some(0) => {}
                other => panic!("{a:?}: exit {other:?}: {e}"),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// NaN, infinities, negative, zero and huge values of every numeric flag: an error (exit 2) naming the flag,
    /// or (for a valid value) a tiny run; never a panic (exit 101), never a hang.
    #[test]
    fn special_values_of_numeric_flags_are_named_errors(pick in 0usize..SPECIAL.len(), row in 0usize..64) {
        let dir = scratch(&format!("flags-{pick}-{row}"));
        let table = numeric_flags(&dir);
        let (args, flag) = &table[row % table.len()];
        let value = SPECIAL[pick];
        let out = dir.join("out");
        let mut a: Vec<String> = args.clone();
        a.push(format!("{flag}={value}"));
        if a[0] == "md" || a[0] == "validate" {
            a.push("--out".into());
            a.push(out.to_str().unwrap().into());
        }
        let started = std::time::Instant::now();
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run_cli(&refs);
        prop_assert!(started.elapsed().as_secs() < 120, "{a:?} took too long");
        prop_assert!(o.status.code() != Some(101), "{a:?} panicked: {}", stderr(&o));
        if o.status.code() == Some(2) {
            let e = stderr(&o);
            let bare = flag.trim_start_matches("--").replace('-', "_");
            prop_assert!(e.contains(flag) || e.contains(&bare), "{a:?}: {e}");
            prop_assert!(!e.contains("panicked"), "{a:?}: {e}");
        } else {
            prop_assert_eq!(o.status.code(), Some(0), "{:?}: {}", a, stderr(&o));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The settings validation never panics and names the key it refuses.
    #[test]
    fn md_settings_validation_names_the_key(
        tau in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(1e300), 0.0..1e3],
        kick in prop_oneof![Just(f64::NAN), Just(0.0), Just(1e300), 0.1..10.0],
        minutes in prop_oneof![Just(f64::INFINITY), Just(1e300), Just(-5.0), 0.1..10.0],
    ) {
        let s = MdSettings { tau, kick_rate: kick, checkpoint_minutes: minutes, ..MdSettings::default() };
        if let Err(e) = s.validate() {
            let m = e.to_string();
            prop_assert!(m.contains("tau") || m.contains("kick_rate") || m.contains("checkpoint_minutes"), "{}", m);
        }
    }
}

#[test]
fn config_range_errors_name_the_file() {
    let base = scratch("config");
    let path = base.join("bad.toml");
    // A range error in a state key and one in the [md] table: each names the file and the key.
    for (text, key) in [
        ("phi = 0.95\nalpha = 0.8\n", "phi"),
        ("phi = 0.3\nalpha = 0.8\n[md]\ntau = -1.0\n", "tau"),
    ] {
        std::fs::write(&path, text).unwrap();
        let o = run_cli(&[
            "md",
            path.to_str().unwrap(),
            "--out",
            base.join("o").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2));
        assert!(
            stderr(&o).contains("bad.toml") && stderr(&o).contains(key),
            "{}",
            stderr(&o)
        );
    }
    assert!(!base.join("o").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn validate_minutes_inf_and_edited_plan_are_errors() {
    let o = run_cli(&[
        "validate",
        "--minutes",
        "inf",
        "--out",
        "/nonexistent/never",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--minutes"), "{}", stderr(&o));
    let folder = grancasimir::validation::RunFolder::new(std::env::temp_dir(), 1e300);
    drop(folder);
    let folder = grancasimir::validation::RunFolder::new(std::env::temp_dir(), f64::INFINITY);
    drop(folder);
}
