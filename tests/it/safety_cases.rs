//! Integration tests of issue 15, continued: the cases of its list not covered by `safety.rs` (validate resumes,
//! plan ranges, named flag errors, sizes and durations, a second writer and a killed one, a full disk, a damaged
//! partial outcome). docs/safety.md lists every case of the issue with the test that shows it.

use crate::common::run_cli;
use crate::safety::{md, rows, scratch, stderr, tiny_config};
use grancasimir::validation::run::run_point;
use grancasimir::validation::{run_plan, Mode, RunFolder, ValidationPlan};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A one-point quick plan on a small box (267 disks): a validate run of about two seconds.
fn one_point_plan(dir: &Path) -> PathBuf {
    let path = dir.join("plan.toml");
    std::fs::write(
        &path,
        "pair_phis = [0.24]\nstructure_phis = []\ntriple_phis = []\nquick_minutes = 0.02\ntau = 10.0\n\
         max_mode = 2\nbox_side = 60.0\nradius = 4.0\ndistance = 14.0\nreplicas = 1\n",
    )
    .unwrap();
    path
}

fn tau_line(dir: &Path) -> Option<String> {
    let report = std::fs::read_to_string(dir.join("report.md")).ok()?;
    let at = report.find("tau = ")?;
    Some(report[at..].split(',').next()?.to_string())
}

#[test]
fn validate_resume_refuses_settings_and_an_edited_plan_and_keeps_its_tau() {
    let base = scratch("validate-resume");
    let plan = one_point_plan(&base);
    let run = base.join("run");
    let o = run_cli(&[
        "validate",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        tau_line(&run).as_deref(),
        Some("tau = 10 collisions per disk")
    );
    // Settings, --out and --force with --resume: usage errors naming both flags (they were silently ignored).
    for extra in [
        vec!["--out", "elsewhere"],
        vec!["--force"],
        vec!["--plan", "other.toml"],
        vec!["--minutes", "1"],
        vec!["--target-error", "0.1"],
        vec!["--replicas", "3"],
        vec!["--seed", "99"],
        vec!["--full"],
        vec!["--geometry", "axis"],
    ] {
        let mut a = vec!["validate", "--resume", run.to_str().unwrap()];
        a.extend(&extra);
        let o = run_cli(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let e = stderr(&o);
        assert!(
            e.contains("'--resume <DIR>' cannot be used with") && e.contains(extra[0]),
            "{extra:?}: {e}"
        );
    }
    // The plan edited after the run started (tau 10 -> 12): refused, naming the file; nothing rewritten.
    let saved = run.join("plan.toml");
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("tau = 10.0"), "{text}");
    let report = std::fs::read_to_string(run.join("report.md")).unwrap();
    std::fs::write(&saved, text.replace("tau = 10.0", "tau = 12.0")).unwrap();
    let o = run_cli(&["validate", "--resume", run.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("plan.toml") && stderr(&o).contains("edited after the run started"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(run.join("report.md")).unwrap(),
        report
    );
    // Restored, with its point unfinished: the resume runs it again under the plan's own tau.
    std::fs::write(&saved, &text).unwrap();
    std::fs::remove_file(run.join("points/pair-0.24.json")).unwrap();
    let o = run_cli(&["validate", "--resume", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(run.join("points/pair-0.24.json").exists());
    assert_eq!(
        tau_line(&run).as_deref(),
        Some("tau = 10 collisions per disk")
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn plan_range_and_geometry_errors_name_key_and_file_before_any_folder() {
    let base = scratch("plan-ranges");
    let plan = base.join("bad-plan.toml");
    let out = base.join("out");
    for (line, key, says) in [
        ("pair_phis = [0.95]", "pair_phis", "0 < phi <= 0.8"),
        ("box_side = 0.0", "box_side", "box_side > 0"),
        ("box_side = 1e300", "box_side", "fewer than 2^31 disks"),
        ("radius = 100.0", "radius", "does not fit"),
        ("distance = 5.0", "distance", "overlap"),
    ] {
        std::fs::write(&plan, format!("{line}\nquick_minutes = 0.02\n")).unwrap();
        let started = Instant::now();
        let o = run_cli(&[
            "validate",
            "--plan",
            plan.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{line}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("bad-plan.toml") && e.contains(&format!("`{key}`")) && e.contains(says),
            "{line}: {e}"
        );
        assert!(!out.exists(), "{line}: the folder was made");
        assert!(started.elapsed() < Duration::from_secs(30), "{line}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bad_values_of_phase_field_state_and_structure_flags_are_named_errors() {
    // (arguments, text the message must hold, text it must not hold)
    let cases: [(&[&str], &str, &str); 10] = [
        (
            &["phase", "--rows", "2.0,nan"],
            "`--rows` = NaN",
            "panicked",
        ),
        (
            &["phase", "--nx", "3", "--ny", "3", "--rows", "2.0"],
            "`--rows` = 2",
            "panicked",
        ),
        (&["phase", "--tolerance", "nan"], "`--tolerance`", "`phi`"),
        (
            &["phase", "--alpha-range", "-1,0.5"],
            "`--alpha-range` = -1",
            "unexpected argument",
        ),
        (
            &["phase", "--nx", "3", "--ny", "3", "--others", "500"],
            "`--others` = 500 is out of range",
            "panicked",
        ),
        (
            &["field", "--ring-radius", "nan"],
            "`--ring-radius` = NaN",
            "panicked",
        ),
        (
            &["field", "--trajectories", "ring", "--ring-radius", "-3"],
            "`--ring-radius` = -3",
            "panicked",
        ),
        (
            &["state", "--phi", "0.3", "--xi", "1e308"],
            "`--xi` = 1e308",
            "panicked",
        ),
        (
            &["structure", "--phi", "0.3", "--k", "1e308"],
            "`--k` = 1e308",
            "panicked",
        ),
        (
            &["structure", "--phi", "0.3", "--points", "100000000"],
            "`--points`",
            "panicked",
        ),
    ];
    for (args, says, never) in cases {
        let started = Instant::now();
        let o = run_cli(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says) && !e.contains(never), "{args:?}: {e}");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            !out.contains("NaN") && !out.contains("inf"),
            "{args:?}: {out}"
        );
        assert!(started.elapsed() < Duration::from_secs(20), "{args:?}");
    }
}

#[test]
fn md_sizes_and_durations_are_refused_up_front_saying_what_they_need() {
    let base = scratch("md-sizes");
    let config = tiny_config(&base);
    let out = base.join("out");
    for (flag, range) in [
        ("--tau", "0 < tau <= 1e7"),
        ("--warmup", "0 <= warmup <= 1e7"),
        ("--kick-rate", "0 < kick_rate <= 1000"),
    ] {
        let started = Instant::now();
        let o = md(&config, &out, &[flag, "1e300"]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
        let e = stderr(&o);
        assert!(
            e.contains(&format!("`{flag}` = 1e300")) && e.contains(range),
            "{e}"
        );
        assert!(started.elapsed() < Duration::from_secs(10), "{flag}");
        assert!(!out.exists());
    }
    // Ranges that each pass but add up to more than a year of events: refused, saying how long it would take.
    let o = run_cli(&[
        "md",
        "--intervals",
        "100000000",
        "--tau",
        "1e7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`--intervals`")
            && stderr(&o).contains("years at 1e8 events per second"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // A box too large for the engine, and one too large for the memory: named, with what it would need.
    let huge = base.join("huge.toml");
    for (side, needs) in [("1e300", "more than 1e308 disks"), ("1e5", "GiB of memory")] {
        std::fs::write(
            &huge,
            format!("phi = 0.3\nalpha = 0.8\nbox_side = {side}\n"),
        )
        .unwrap();
        let o = md(&huge, &out, &[]);
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(
            e.contains("huge.toml") && e.contains("`box_side`") && e.contains(needs),
            "{e}"
        );
        assert!(!out.exists());
    }
    // bench: refused before anything is timed, with the memory the size would need.
    let o = run_cli(&["bench", "md", "--sizes", "1000,1000000000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`--sizes` = 1e9") && stderr(&o).contains("GiB of memory"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
    let o = run_cli(&["bench", "md", "--sizes", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`--sizes` = 0") && !stderr(&o).contains("intruder"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn an_intruder_touching_its_own_image_is_refused_naming_the_rule() {
    let base = scratch("fit");
    let config = base.join("fit.toml");
    std::fs::write(
        &config,
        "phi = 0.3\nalpha = 0.8\nbox_side = 22.0\n[[intruder]]\nx = 11.0\ny = 11.0\nradius = 10.0\n",
    )
    .unwrap();
    let out = base.join("out");
    let o = md(&config, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("fit.toml") && e.contains("intruder A") && e.contains("need L > 2 R + 2 r"),
        "{e}"
    );
    assert!(!out.exists());
    // The library refuses it too, and accepts the smallest box that leaves a disk's room.
    let intruder = || vec![grancasimir::Intruder::new("A", 11.0, 11.0, 10.0)];
    assert!(grancasimir::Configuration::new(22.0, intruder(), 1.0).is_err());
    assert!(grancasimir::Configuration::new(22.5, intruder(), 1.0).is_ok());
    let _ = std::fs::remove_dir_all(&base);
}

/// Arguments of a long `md` run of the tiny system (about 130 disks, intervals of one collision per disk).
fn long_md(config: &Path, out: &Path, intervals: &str) -> Vec<String> {
    [
        "md",
        config.to_str().unwrap(),
        "--tau",
        "1",
        "--warmup",
        "10",
        "--samples",
        "0",
        "--intervals",
        intervals,
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn data_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("intervals.csv"))
        .map(|t| {
            t.lines()
                .filter(|l| !l.starts_with('#'))
                .count()
                .saturating_sub(1)
        })
        .unwrap_or(0)
}

/// A real second writer while a run is going, then that run killed (SIGKILL, so it leaves its lock behind)
/// before its first periodic checkpoint (5 minutes by default): the second writer is refused naming the
/// running process, the dead writer's lock is taken over, and the run resumes from the checkpoint written right
/// after its warm-up, to the same intervals as a run never stopped.
#[test]
fn a_second_writer_is_refused_and_a_killed_run_resumes_from_its_first_checkpoint() {
    let base = scratch("writers");
    let config = tiny_config(&base);
    let run = base.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_grancasimir"))
        .args(long_md(&config, &run, "10000000"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id();
    let started = Instant::now();
    while data_rows(&run) < 20 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the run wrote no intervals"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let lock = std::fs::read_to_string(run.join(".lock")).unwrap();
    assert!(lock.starts_with(&format!("{pid} ")), "{lock}");
    assert!(
        run.join("checkpoint.json").exists(),
        "no checkpoint after the warm-up"
    );
    let holder = format!("in use by process {pid}");
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&holder), "{}", stderr(&o));
    let o = md(&config, &run, &["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(&holder), "{}", stderr(&o));
    let o = md(&config, &run, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(data_rows(&run) >= 20);
    assert!(run.join(".lock").exists(), "a killed run leaves its lock");
    // The lock of the dead process is stale: taken over; the run continues from its first checkpoint.
    let o = run_cli(&["md", "--resume", run.to_str().unwrap(), "--intervals", "30"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!run.join(".lock").exists());
    let straight = base.join("straight");
    let a: Vec<String> = long_md(&config, &straight, "30");
    let o = run_cli(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&run), rows(&straight));
    assert_eq!(rows(&run).len(), 31);
    let _ = std::fs::remove_dir_all(&base);
}

/// Names in `dir` that look like temporaries of the atomic writer or of a folder replacement.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".tmp-") || n.contains(".replacing-"))
                .collect()
        })
        .unwrap_or_default()
}

/// A full disk. Two ways, with the real binary:
/// * a small tmpfs in a private mount namespace (`unshare -rm`; skipped with a note where user namespaces are
///   not allowed): "No space left on device" on the checkpoint (64 KiB) and on `intervals.csv` (160 KiB), then
///   the disk grown and the run resumed;
/// * a file-size limit (`ulimit -f`, SIGXFSZ ignored so the write fails with EFBIG), which needs no privilege.
///
/// Each time the error names the file, no temporary is left behind and the run folder's lock is released.
#[test]
fn a_full_disk_names_the_file_and_leaves_no_temporary() {
    let base = scratch("disk");
    let config = tiny_config(&base);
    let bin = env!("CARGO_BIN_EXE_grancasimir");
    let quote = |p: &Path| format!("'{}'", p.display());
    let args = |out: &str| {
        format!(
            "md {} --tau 1 --warmup 10 --samples 0 --intervals 2000 --checkpoint-minutes 60 --out {out}",
            quote(&config)
        )
    };
    // The file-size limit: the checkpoint (about 78 KB) is the first file beyond 16 blocks.
    let under_limit = |extra: &str, out: &Path| {
        Command::new("sh")
            .arg("-c")
            .arg(format!(
                "trap '' XFSZ; ulimit -f 16; exec '{bin}' {} {extra}",
                args(&quote(out))
            ))
            .output()
            .unwrap()
    };
    let limited = base.join("limited");
    let o = under_limit("", &limited);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let too_large =
        |dir: &Path| format!("{}: File too large", dir.join("checkpoint.json").display());
    assert!(stderr(&o).contains(&too_large(&limited)), "{}", stderr(&o));
    assert!(
        temporaries(&limited).is_empty(),
        "{:?}",
        temporaries(&limited)
    );
    assert!(!limited.join(".lock").exists());
    assert!(!limited.join("checkpoint.json").exists());
    // --force over a finished run, failing the same way: the old run is untouched, the unfinished replacement
    // is named on standard error and can be continued, and then it replaces the old run.
    let good = base.join("good");
    let o = run_cli(&["md", "--resume", limited.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::rename(&limited, &good).unwrap();
    let before = rows(&good);
    assert_eq!(before.len(), 2001);
    let o = under_limit("--force", &good);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let sibling = base.join(
        std::fs::read_dir(&base)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .find(|n| n.starts_with(".good.replacing-"))
            .expect("the unfinished replacement"),
    );
    let e = stderr(&o);
    assert!(e.contains(&too_large(&sibling)), "{e}");
    assert!(
        e.contains(&format!(
            "note: {} is unchanged; the unfinished run that was to replace it stays in {}",
            good.display(),
            sibling.display()
        )),
        "{e}"
    );
    assert_eq!(rows(&good), before);
    assert!(temporaries(&sibling).is_empty() && !sibling.join(".lock").exists());
    let o = run_cli(&["md", "--resume", sibling.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!sibling.exists());
    assert_eq!(rows(&good), before, "the same seed, the same run");
    // The tmpfs: everything is checked inside the namespace (the mounts vanish with it), results written outside.
    let probe = Command::new("unshare")
        .args(["-rm", "sh", "-c", "true"])
        .stderr(Stdio::null())
        .status();
    if !probe.is_ok_and(|s| s.success()) {
        eprintln!("note: no private mount namespace (unshare -rm): the tmpfs part of the full-disk test is skipped");
        let _ = std::fs::remove_dir_all(&base);
        return;
    }
    let (small, medium) = (base.join("m64"), base.join("m160"));
    std::fs::create_dir_all(&small).unwrap();
    std::fs::create_dir_all(&medium).unwrap();
    let report = base.join("report");
    let script = format!(
        "set -u
         mount -t tmpfs -o size=64k tmpfs {s} || exit 77
         mount -t tmpfs -o size=160k tmpfs {m} || exit 77
         '{bin}' {a1} >/dev/null 2>{r}/err-checkpoint; echo $? >{r}/code-checkpoint
         ls -A {s}/run >{r}/ls-checkpoint
         '{bin}' {a2} >/dev/null 2>{r}/err-csv; echo $? >{r}/code-csv
         ls -A {m}/run >{r}/ls-csv
         mount -o remount,size=8m {m}
         '{bin}' md --resume {m}/run >/dev/null 2>{r}/err-resume; echo $? >{r}/code-resume
         ls -A {m}/run >{r}/ls-resume
         grep -vc '^#' {m}/run/intervals.csv >{r}/rows-resume
         head -c 16m /dev/zero >{m}/filler 2>/dev/null
         '{bin}' {a2} --force >/dev/null 2>{r}/err-force; echo $? >{r}/code-force
         ls -A {m} >{r}/ls-force
         grep -vc '^#' {m}/run/intervals.csv >{r}/rows-force
         exit 0",
        s = quote(&small),
        m = quote(&medium),
        r = quote(&report),
        a1 = args(&format!("{}/run", quote(&small))),
        a2 = args(&format!("{}/run", quote(&medium))),
    );
    std::fs::create_dir_all(&report).unwrap();
    let o = Command::new("unshare")
        .args(["-rm", "sh", "-c", &script])
        .output()
        .unwrap();
    if o.status.code() == Some(77) {
        eprintln!(
            "note: tmpfs cannot be mounted here: the tmpfs part of the full-disk test is skipped"
        );
        let _ = std::fs::remove_dir_all(&base);
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |name: &str| std::fs::read_to_string(report.join(name)).unwrap();
    for (case, file) in [("checkpoint", "checkpoint.json"), ("csv", "intervals.csv")] {
        assert_eq!(read(&format!("code-{case}")).trim(), "1", "{case}");
        let e = read(&format!("err-{case}"));
        assert!(
            e.contains(&format!("run/{file}: No space left on device")),
            "{case}: {e}"
        );
        let names = read(&format!("ls-{case}"));
        assert!(
            !names.contains(".tmp-") && !names.contains(".lock"),
            "{case}: {names}"
        );
    }
    // The checkpoint written before the disk filled is intact: with room again, the run resumes and completes.
    assert_eq!(read("code-resume").trim(), "0", "{}", read("err-resume"));
    assert!(read("ls-resume").contains("summary.json"));
    assert_eq!(read("rows-resume").trim(), "2001");
    // --force on a disk with no room left: refused naming the file; the old run stays, nothing else is left.
    assert_eq!(read("code-force").trim(), "1", "{}", read("err-force"));
    assert!(
        read("err-force").contains("No space left on device"),
        "{}",
        read("err-force")
    );
    assert!(
        !read("ls-force").contains(".replacing-"),
        "{}",
        read("ls-force")
    );
    assert_eq!(read("rows-force").trim(), "2001");
    let _ = std::fs::remove_dir_all(&base);
}

/// A one-pair full-mode plan on a small box (131 disks): one replica, a checkpoint after every chunk.
fn small_plan(full_intervals: usize) -> ValidationPlan {
    ValidationPlan {
        pair_phis: vec![0.3],
        structure_phis: vec![],
        triple_phis: vec![],
        box_side: 40.0,
        radius: 4.0,
        distance: 14.0,
        tau: 5.0,
        max_mode: 2,
        full_intervals,
        replicas: 1,
        checkpoint_minutes: 0.0,
        ..ValidationPlan::default()
    }
}

/// `partial.json` of an interrupted point with a wall time below zero or beyond a year (an edited file): the
/// resume refuses it naming the file and the key (a negative value panicked converting to a `Duration`).
#[test]
fn a_partial_outcome_with_wall_seconds_outside_a_year_is_refused() {
    let base = scratch("partial");
    let folder = RunFolder::new(base.join("cut"), 0.0);
    let plan = small_plan(10);
    let point = &plan.points().unwrap()[0];
    run_point(
        &plan,
        point,
        0,
        Mode::Full,
        Duration::MAX,
        &|_| {},
        Some(&folder),
    )
    .unwrap();
    let path = folder.point_dir(&point.label).join("partial.json");
    let mut partial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for bad in [-5.0, 1e300] {
        partial["wall_seconds"] = serde_json::json!(bad);
        std::fs::write(&path, partial.to_string()).unwrap();
        let e = run_plan(&small_plan(20), Mode::Full, &|_, _| {}, Some(&folder))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("partial.json") && e.contains("wall_seconds"),
            "{bad}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// Every printing command, with its standard output closed (a reader gone: exit 0, quietly) and full
/// (`/dev/full`: exit 1 naming the stream); the issue found a panic in all of them but `structure`.
#[test]
fn every_printing_command_survives_a_closed_or_full_standard_output() {
    let bin = env!("CARGO_BIN_EXE_grancasimir");
    let commands: [&[&str]; 6] = [
        &["state", "--phi", "0.3"],
        &["structure", "--phi", "0.3"],
        &["force", "data/configs/reference.toml"],
        &[
            "nonadditivity",
            "data/configs/triple-x.toml",
            "--target",
            "A",
        ],
        &["phase", "--nx", "3", "--ny", "3"],
        &["field", "--grid", "4x4", "--seeds", "1"],
    ];
    for args in commands {
        let mut child = Command::new(bin)
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        if Path::new("/dev/full").exists() {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let o = Command::new(bin)
                .args(args)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .stdout(full)
                .output()
                .unwrap();
            assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
            let e = stderr(&o);
            assert!(
                e.contains("cannot write to standard output")
                    || e.contains("I/O error on <stdout>: No space left"),
                "{args:?}: {e}"
            );
        }
    }
}

/// `force --out DIR --format csv|json` wrote no `forces.csv` (the CSV or JSON went to standard output only, and
/// DIR was left empty); `nonadditivity` wrote its file. Now `--out` writes its file whatever the format.
#[test]
fn force_out_writes_its_csv_whatever_the_stdout_format() {
    let base = scratch("force-out-format");
    for format in ["text", "csv", "json"] {
        let dir = base.join(format);
        let o = run_cli(&[
            "force",
            "data/configs/reference.toml",
            "--out",
            dir.to_str().unwrap(),
            "--format",
            format,
        ]);
        assert!(o.status.success(), "{format}: {}", stderr(&o));
        let csv = std::fs::read_to_string(dir.join("forces.csv"))
            .unwrap_or_else(|e| panic!("{format}: no forces.csv: {e}"));
        assert!(csv.starts_with("# grancasimir"), "{format}: {csv}");
        assert!(
            csv.contains("intruder,x,y,radius,f_x,f_y"),
            "{format}: {csv}"
        );
        let out = String::from_utf8_lossy(&o.stdout);
        match format {
            "csv" => assert!(out.starts_with("# grancasimir"), "{out}"),
            "json" => {
                let v: serde_json::Value = serde_json::from_str(&out).unwrap();
                assert!(v["forces"].is_array(), "{out}");
            }
            _ => assert!(out.contains("wrote"), "{out}"),
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// Replicas of one interval each printed a zero error bar (`F_x = -0.80121 +- 0.00000`, a single replica
/// `+- n/a`): each replica's error, undefined from one interval, was summed as 0. The error now comes from the
/// scatter of the replicas; with one interval in all it stays unavailable, and `validate --compare-geometry`
/// refuses a run without a single error (it wrote NaN fits) and names the components it leaves out.
#[test]
fn replicas_of_one_interval_get_an_honest_error_and_the_geometry_fit_needs_errors() {
    let base = scratch("one-interval-replicas");
    let config = tiny_config(&base);
    let short = ["--tau", "1", "--warmup", "1", "--intervals", "1"];
    let two = base.join("two");
    let o = md(
        &config,
        &two,
        &[&short[..], &["--replicas", "2"][..]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        out.contains("F_x = ") && !out.contains("+- 0.00000") && !out.contains("+- n/a"),
        "{out}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(two.join("summary.json")).unwrap()).unwrap();
    let fx = &summary["results"]["forces"][0]["force_x"];
    assert_eq!(fx["samples"], 2, "{fx}");
    assert!(fx["standard_error"].as_f64().unwrap() > 0.0, "{fx}");
    let one = base.join("one");
    let o = md(&config, &one, &short);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("+- n/a"));
    // One interval in all: no error to fit with, refused before anything is written.
    let report = base.join("report");
    let o = run_cli(&[
        "validate",
        "--compare-geometry",
        one.to_str().unwrap(),
        "--out",
        report.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("standard error") && e.contains("geometry sources"),
        "{e}"
    );
    assert!(!report.exists());
    // With the two-replica run: fitted, the one-interval components left out by name.
    let both = format!("{},{}", one.display(), two.display());
    let o = run_cli(&[
        "validate",
        "--compare-geometry",
        &both,
        "--out",
        report.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning: F_x on intruder") && e.contains("left out of the fits"),
        "{e}"
    );
    let fits = std::fs::read_to_string(report.join("geometry-fits.csv")).unwrap();
    assert!(!fits.contains("NaN"), "{fits}");
    let md_report = String::from_utf8_lossy(&o.stdout);
    assert!(md_report.contains("+- n/a") && md_report.contains("Left out of the fits"));
    let _ = std::fs::remove_dir_all(&base);
}

/// `field --points` inside an intruder or its exclusion zone printed `|F| = NaN` with exit 0, and so did a
/// default table point that fell in the exclusion zone of a single intruder. A given point there is now an error
/// naming `--points`, the point and why (before any folder is made); a default one is left out with a warning.
#[test]
fn field_table_points_in_an_excluded_zone_are_refused_or_left_out() {
    let base = scratch("field-points");
    let single = base.join("single.toml");
    std::fs::write(
        &single,
        "phi = 0.24\nalpha = 0.8\nbox_side = 200.0\n[[intruder]]\nname = \"A\"\nx = 100.0\ny = 100.0\n\
         radius = 10.0\n",
    )
    .unwrap();
    let out = base.join("out");
    for (config, point) in [
        ("data/configs/square.toml", "70,70"),
        ("data/configs/square.toml", "60,95"),
        (single.to_str().unwrap(), "100,125"),
    ] {
        let o = run_cli(&[
            "field",
            config,
            "--grid",
            "4x4",
            "--seeds",
            "1",
            "--points",
            &format!("150,20;{point}"),
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{point}: {e}");
        let (x, y) = point.split_once(',').unwrap();
        assert!(
            e.contains("`--points`")
                && e.contains(&format!("point B = ({x}, {y})"))
                && e.contains("excluded zone of intruder"),
            "{point}: {e}"
        );
        assert!(!String::from_utf8_lossy(&o.stdout).contains("NaN"));
        assert!(
            !out.exists(),
            "{point}: the folder was made before the check"
        );
    }
    // A single intruder: the default point D = (103, 88) lies in its zone (centre distance 12.4 < 30).
    let o = run_cli(&[
        "field",
        single.to_str().unwrap(),
        "--grid",
        "4x4",
        "--seeds",
        "1",
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning: default table point D = (103.00, 88.00) left out")
            && e.contains("excluded zone of intruder A"),
        "{e}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(!stdout.contains("NaN"), "{stdout}");
    assert!(
        stdout.contains("  A (") && stdout.contains("  C (") && !stdout.contains("  D ("),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

/// Plan keys were checked less strictly than the flags: `target_error = -1` was accepted (`--target-error -1` is
/// refused) and `triple_distances = [30, 70, 80]` silently cut to `[30, 70]`. Both are refused naming the key
/// and the file, before any folder is made.
#[test]
fn plan_target_error_and_triple_distances_are_checked_like_the_flags() {
    let base = scratch("plan-keys");
    let out = base.join("run");
    for (line, says) in [
        (
            "target_error = -1.0",
            "parameter `target_error` = -1 is out of range",
        ),
        (
            "target_error = inf",
            "parameter `target_error` = inf is out of range",
        ),
        (
            "triple_distances = [30.0, 70.0, 80.0]",
            "expected an array of length 2",
        ),
    ] {
        let plan = base.join("plan.toml");
        std::fs::write(&plan, format!("{line}\nquick_minutes = 0.02\n")).unwrap();
        let o = run_cli(&[
            "validate",
            "--plan",
            plan.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{line}: {e}");
        assert!(
            e.contains(says) && e.contains(&format!("configuration file {}", plan.display())),
            "{line}: {e}"
        );
        if line.starts_with("triple") {
            assert!(e.contains("triple_distances"), "{e}");
        } else {
            assert!(e.contains("target_error >= 0"), "{e}");
        }
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// Counts without an upper limit ran for hours: `nonadditivity --points 100000000`, `field --ring-count
/// 100000000`, `field --seeds 100000` (refused only with grid starts), `bench md --repeat 1000000`; `--repeat 0`
/// ran once. Each is refused at once, naming the flag, its value and the range, before any folder is made.
#[test]
fn huge_counts_are_refused_up_front_naming_the_flag_and_range() {
    let base = scratch("huge-counts");
    let out = base.join("out");
    let o_ = out.to_str().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &[
                "nonadditivity",
                "data/configs/triple-x.toml",
                "--target",
                "A",
                "--sweep-x",
                "C",
                "--from",
                "10",
                "--to",
                "40",
                "--points",
                "100000000",
                "--out",
                o_,
            ],
            "parameter `--points` = 100000000 is out of range: expected 2 <= points <= 100000",
        ),
        (
            &[
                "field",
                "--trajectories",
                "ring",
                "--ring-count",
                "100000000",
                "--out",
                o_,
            ],
            "parameter `--ring-count` = 100000000 is out of range: expected 1 <= ring-count <= 10000",
        ),
        (
            &["field", "--seeds", "100000", "--out", o_],
            "parameter `--seeds` = 100000 is out of range: expected 1 <= seeds <= 100",
        ),
        (
            &["field", "--trajectories", "ring", "--seeds", "100000"],
            "parameter `--seeds` = 100000 is out of range",
        ),
        (
            &["field", "--trajectories", "ring", "--ring-count", "0"],
            "parameter `--ring-count` = 0 is out of range",
        ),
        (
            &["bench", "md", "--quick", "--repeat", "1000000"],
            "parameter `--repeat` = 1000000 is out of range: expected 1 <= repeat <= 1000",
        ),
        (
            &["bench", "md", "--quick", "--repeat", "0"],
            "parameter `--repeat` = 0 is out of range: expected 1 <= repeat <= 1000",
        ),
    ];
    for (args, says) in cases {
        let started = Instant::now();
        let o = run_cli(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
        assert!(o.stdout.is_empty(), "{args:?}: work began");
        assert!(started.elapsed() < Duration::from_secs(10), "{args:?}");
        assert!(!out.exists(), "{args:?}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// `--seed 18446744073709551615 --replicas 2` wrapped replica 1 to seed 0 (a panic in a debug build): the
/// derived seeds `seed + k` (md) and `seed + 1000 j + i` (validate) must fit a u64, and a seed for which they do
/// not is refused naming `--seed` and the largest allowed. The seeds of valid runs are unchanged.
#[test]
fn seeds_whose_replica_seeds_overflow_are_refused() {
    let base = scratch("seed-overflow");
    let config = tiny_config(&base);
    let out = base.join("md");
    let o = md(
        &config,
        &out,
        &["--seed", "18446744073709551615", "--replicas", "2"],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("invalid parameter `--seed`: seed = 18446744073709551615")
            && e.contains("expected seed <= 18446744073709551614"),
        "{e}"
    );
    assert!(!out.exists());
    // The largest seed allowed runs, its replicas with seeds seed and seed + 1.
    let o = md(
        &config,
        &out,
        &[
            "--seed",
            "18446744073709551614",
            "--replicas",
            "2",
            "--intervals",
            "2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["results"]["seeds"],
        serde_json::json!([18446744073709551614u64, 18446744073709551615u64])
    );
    // validate: replica i of point j has seed + 1000 j + i.
    let plan = one_point_plan(&base);
    let run = base.join("validate");
    let o = run_cli(&[
        "validate",
        "--plan",
        plan.to_str().unwrap(),
        "--seed",
        "18446744073709551615",
        "--replicas",
        "2",
        "--out",
        run.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("invalid parameter `--seed`: seed = 18446744073709551615")
            && e.contains("expected seed <= 18446744073709551614"),
        "{e}"
    );
    assert!(!run.exists());
    let _ = std::fs::remove_dir_all(&base);
}

/// `structure --k 1e-300` (or `--k-min 1e-300`) printed inf and NaN with exit 0, and `--k-max 1e300 --points 3`
/// blamed the middle grid value 3.16e148. Wavenumbers now start at 1e-9 (the structure factors, as 1/k^2, are
/// still finite there), and a grid's ends are checked first, each named.
#[test]
fn tiny_wavenumbers_and_grid_ends_are_named_errors() {
    let base = scratch("tiny-k");
    let file = base.join("grid.toml");
    std::fs::write(&file, "k_min = 1e-300\n").unwrap();
    let f = file.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--k", "1e-300"],
            "parameter `--k` = 1e-300 is out of range: expected 1e-9 <= k <= 1e6 (in 1/r)",
        ),
        (
            &["--k", "0.1,1e-10"],
            "parameter `--k` = 1e-10 is out of range",
        ),
        (
            &["--k-min", "1e-300"],
            "parameter `--k-min` = 1e-300 is out of range: expected 1e-9 <= k",
        ),
        (
            &["--k-max", "1e300", "--points", "3"],
            "parameter `--k-max` = 1e300 is out of range",
        ),
        (
            &["--k-min", "1", "--k-max", "0.5"],
            "parameter `--k-max` = 0.5 is out of range: expected k_max >= k_min",
        ),
        (
            &["--config", f],
            "parameter `k_min` = 1e-300 is out of range",
        ),
    ];
    for (extra, says) in cases {
        let mut args = vec!["structure", "--phi", "0.3"];
        args.extend(extra);
        let o = run_cli(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert!(e.contains(says), "{extra:?}: {e}");
        assert!(!e.contains("3.16"), "{extra:?}: {e}");
        if extra[0] == "--config" {
            assert!(e.contains(&format!("configuration file {f}")), "{e}");
        }
    }
    // The ends of the range: finite everywhere, elastic too.
    for alpha in ["0.8", "1"] {
        let o = run_cli(&[
            "structure",
            "--phi",
            "0.3",
            "--alpha",
            alpha,
            "--k-min",
            "1e-9",
            "--k-max",
            "1e6",
            "--points",
            "5",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        let rows: Vec<&str> = out
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .collect();
        assert_eq!(rows.len(), 5, "{out}");
        assert!(
            !out.contains("NaN") && !out.contains("inf"),
            "alpha = {alpha}: {out}"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// The number of frames of an extended-XYZ trajectory (its comment lines).
fn frames(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("Lattice="))
        .count()
}

/// `md --trajectory FILE`: every check of FILE runs before the run folder is made (a folder, a missing folder, a
/// file for a folder: exit 2 naming `--trajectory` and the path, no run folder, so the corrected run needs no
/// `--force`); an existing FILE is replaced only with `--force` and only if grancasimir wrote it (a user's file and
/// another run's `summary.json` are left as they were); a resume appends to its own trajectory only; FILE may be
/// in a parent of the run folder that the run makes; a FILE named in the run folder goes with the folder, also
/// when `--force` replaces it.
#[test]
fn md_trajectory_is_checked_before_the_run_folder_and_never_replaces_a_users_file() {
    let base = scratch("trajectory");
    let config = tiny_config(&base);
    let out = base.join("run");
    let at = |p: &Path| p.to_str().unwrap().to_string();
    let precious = base.join("precious.txt");
    std::fs::write(&precious, "my precious notes\n").unwrap();
    let refused = |extra: &[&str], says: &[&str]| {
        let o = md(&config, &out, extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("`--trajectory`"), "{extra:?}: {e}");
        for s in says {
            assert!(e.contains(s), "{extra:?}: {e}");
        }
        assert!(!out.exists(), "{extra:?}: the run folder was made");
    };
    let p = at(&precious);
    refused(&["--trajectory", &p], &[&p, "exists; pass --force"]);
    refused(
        &["--trajectory", &p, "--force"],
        &[&p, "not written by grancasimir"],
    );
    assert_eq!(
        std::fs::read_to_string(&precious).unwrap(),
        "my precious notes\n"
    );
    let folder = at(&base);
    refused(&["--trajectory", &folder], &[&folder, "is a folder"]);
    let missing = at(&base.join("missing/run.xyz"));
    refused(&["--trajectory", &missing], &[&missing, "does not exist"]);
    let under_file = at(&precious.join("run.xyz"));
    refused(&["--trajectory", &under_file], &["is not a folder"]);
    refused(
        &["--trajectory", &at(&out.join("summary.json"))],
        &["a file of the run folder itself"],
    );
    // The corrected run needs no --force; another run's summary.json is not a trajectory to replace.
    let file = base.join("run.xyz");
    let o = md(&config, &out, &["--trajectory", &at(&file)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&file), 4);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let other = base.join("other");
    let o = md(
        &config,
        &other,
        &["--trajectory", &at(&out.join("summary.json")), "--force"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not written by grancasimir"));
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        summary
    );
    assert!(!other.exists());
    // Its own trajectory: refused without --force, replaced with it.
    let o = md(&config, &other, &["--trajectory", &at(&file)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("pass --force") && !other.exists());
    let o = md(
        &config,
        &other,
        &["--trajectory", &at(&file), "--force", "--intervals", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&file), 3);
    // A resume appends to its own trajectory, and to nothing else.
    let o = run_cli(&[
        "md",
        "--resume",
        &at(&other),
        "--intervals",
        "4",
        "--trajectory",
        &at(&file),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&file), 5);
    let o = run_cli(&[
        "md",
        "--resume",
        &at(&other),
        "--intervals",
        "5",
        "--trajectory",
        &p,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("appends only to its own files"));
    assert_eq!(
        std::fs::read_to_string(&precious).unwrap(),
        "my precious notes\n"
    );
    // Beside a run folder made with its parents.
    let deep = base.join("new/run");
    let beside = base.join("new/run.xyz");
    let o = md(&config, &deep, &["--trajectory", &at(&beside)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&beside), 4);
    // A trajectory in the run folder: written there, and kept when --force replaces the folder.
    let inside = base.join("inside");
    let traj = at(&inside.join("run.xyz"));
    let o = md(&config, &inside, &["--trajectory", &traj]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&inside.join("run.xyz")), 4);
    let o = md(
        &config,
        &inside,
        &["--trajectory", &traj, "--force", "--intervals", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(frames(&inside.join("run.xyz")), 3);
    let _ = std::fs::remove_dir_all(&base);
}

/// `--plot FILE` of `phase`, `structure` and `field`: checked before any work: a missing folder is refused by
/// name (not made), an existing file is replaced only with `--force` (which needs no `--out` here); a figure in
/// the `--out` folder the command makes, or in one of the parents it makes with it, is fine.
#[test]
fn plot_files_are_checked_before_any_work_and_replaced_only_with_force() {
    let base = scratch("plot-files");
    let at = |p: &Path| p.to_str().unwrap().to_string();
    let users = base.join("user.png");
    std::fs::write(&users, "my own figure").unwrap();
    let missing = base.join("missing/dir/x.png");
    let commands: [&[&str]; 3] = [
        &["phase", "--nx", "3", "--ny", "3"],
        &["structure", "--phi", "0.3", "--points", "5"],
        &["field", "--grid", "4x4", "--seeds", "1"],
    ];
    for command in commands {
        for (extra, says) in [
            (
                vec!["--plot", users.to_str().unwrap()],
                "exists; pass --force",
            ),
            (
                vec!["--plot", missing.to_str().unwrap(), "--force"],
                "missing/dir does not exist",
            ),
        ] {
            let mut a = command.to_vec();
            a.extend(&extra);
            let started = Instant::now();
            let o = run_cli(&a);
            assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
            let e = stderr(&o);
            assert!(e.contains("`--plot`") && e.contains(says), "{a:?}: {e}");
            assert!(started.elapsed() < Duration::from_secs(10), "{a:?}");
        }
        assert_eq!(std::fs::read_to_string(&users).unwrap(), "my own figure");
        assert!(!base.join("missing").exists());
    }
    // In the --out folder the command makes, or in one of the parents it makes with it.
    let made = base.join("made");
    let out = made.join("out");
    let plots = format!("{},{}", at(&out.join("s.png")), at(&made.join("s.svg")));
    let o = run_cli(&[
        "structure",
        "--phi",
        "0.3",
        "--points",
        "5",
        "--out",
        &at(&out),
        "--plot",
        &plots,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("s.png").exists() && out.join("structure.csv").exists());
    assert!(made.join("s.svg").exists());
    let o = run_cli(&[
        "structure",
        "--phi",
        "0.3",
        "--points",
        "5",
        "--plot",
        &at(&users),
        "--force",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&users).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&base);
}

/// `man --out DIR`: a user's folder is refused (without `--force`: it exists; with it: it has no marker), and a
/// folder of `man`'s own is reused only with `--force`, replacing only grancasimir's pages.
#[test]
fn man_refuses_a_users_folder_and_replaces_only_its_own_pages() {
    let base = scratch("man");
    let mine = base.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("grancasimir.1"), "my own page\n").unwrap();
    for extra in [&[][..], &["--force"][..]] {
        let mut a = vec!["man", "--out", mine.to_str().unwrap()];
        a.extend(extra);
        let o = run_cli(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("mine"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(mine.join("grancasimir.1")).unwrap(),
            "my own page\n"
        );
    }
    assert_eq!(std::fs::read_dir(&mine).unwrap().count(), 1);
    let own = base.join("pages");
    let out = own.to_str().unwrap();
    assert!(run_cli(&["man", "--out", out]).status.success());
    let page = std::fs::read_to_string(own.join("grancasimir-md.1")).unwrap();
    let o = run_cli(&["man", "--out", out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("pass --force"), "{}", stderr(&o));
    std::fs::write(own.join("notes.txt"), "mine").unwrap();
    std::fs::write(own.join("grancasimir-md.1"), "stale").unwrap();
    std::fs::write(own.join("grancasimir-force.1"), "").unwrap();
    let o = run_cli(&["man", "--out", out, "--force"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("grancasimir-force.1")
            && stderr(&o).contains("not written by grancasimir"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(own.join("grancasimir-md.1")).unwrap(),
        "stale"
    );
    std::fs::remove_file(own.join("grancasimir-force.1")).unwrap();
    std::fs::write(own.join("grancasimir-md.1"), &page[..page.len() / 2]).unwrap();
    let o = run_cli(&["man", "--out", out, "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(own.join("grancasimir-md.1")).unwrap(),
        page
    );
    assert!(own.join("grancasimir-force.1").exists());
    assert_eq!(
        std::fs::read_to_string(own.join("notes.txt")).unwrap(),
        "mine"
    );
    let _ = std::fs::remove_dir_all(&base);
}
