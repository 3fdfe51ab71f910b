//! Integration tests: validate (theory against MD, through the real binary, on a tiny plan).

use crate::common::run_cli;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "grancasimir-validate-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn tiny_plan(dir: &std::path::Path) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let plan = dir.join("plan.toml");
    // Two short pair points, one intruder-free structure run, the triples: a few seconds in all.
    std::fs::write(
        &plan,
        "pair_phis = [0.24, 0.66]\nstructure_phis = [0.24]\ntriple_phis = [0.24]\nquick_minutes = 0.08\n\
         tau = 10.0\nmax_mode = 4\n",
    )
    .unwrap();
    plan
}

#[test]
fn quick_validation_writes_a_report_with_verdicts() {
    let base = temp_dir("report");
    let plan = tiny_plan(&base);
    let out = base.join("out");
    let o = run_cli(&[
        "validate",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for needle in [
        "## Pair force against phi",
        "| 0.24 |",
        "| 0.66 |",
        "sigma",
        "## Structure factors",
        "triple-x",
    ] {
        assert!(report.contains(needle), "report lacks {needle}:\n{report}");
    }
    let csv = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(
        header.starts_with("phi,intervals,t_s_over_t_0,frequency_over_enskog,md_f_ab,md_stderr"),
        "{header}"
    );
    assert_eq!(
        csv.lines().filter(|l| !l.starts_with('#')).count(),
        3,
        "header + two points"
    );
    for f in [
        "force-vs-phi.png",
        "structure.png",
        "report.json",
        "points/pair-0.24.json",
        "structure-phi0.24.csv",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    // An existing folder is not overwritten without --force.
    let o = run_cli(&[
        "validate",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    let _ = std::fs::remove_dir_all(base);
}

#[test]
fn bad_plan_key_is_named() {
    let base = temp_dir("badplan");
    std::fs::create_dir_all(&base).unwrap();
    let plan = base.join("plan.toml");
    std::fs::write(&plan, "pair_phi = [0.3]\n").unwrap();
    let o = run_cli(&[
        "validate",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        base.join("o").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("pair_phi"), "{e}");
    let _ = std::fs::remove_dir_all(base);
}
