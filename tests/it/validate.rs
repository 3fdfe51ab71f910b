//! Integration tests: validate (theory against MD, through the real binary, on a tiny plan).

use crate::common::run_cli;
use grancasimir::validation::run::run_point;
use grancasimir::validation::{run_plan, Mode, RunFolder, StopCause, ValidationPlan};
use std::time::Duration;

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
        "## Per-interval force distributions",
        "(distribution-pair-0.24.png)",
    ] {
        assert!(report.contains(needle), "report lacks {needle}:\n{report}");
    }
    // forces.csv, structure-phi*.csv, triples.csv, triple-intruders.csv and every replica's interval log.
    assert!(crate::csv_files::check_every_csv_in(&out) >= 5);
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
        "distribution-pair-0.24.png",
        "points/pair-0.24/replica-0.csv",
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
    // Every point finished: a resume takes them as they are and writes the same table.
    let rows = |path: &std::path::Path| -> Vec<String> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(str::to_string)
            .collect()
    };
    let before = rows(&out.join("forces.csv"));
    let o = run_cli(&["validate", "--resume", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rows(&out.join("forces.csv")), before);
    // A damaged interval log costs its figure only: the rebuilt report says so and keeps the tables.
    std::fs::write(
        out.join("points/pair-0.24/replica-0.csv"),
        "interval,F_x_A,F_y_A\n0,oops,1\n",
    )
    .unwrap();
    let o = run_cli(&["validate", "--rebuild", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("* pair-0.24: not drawn (data file "),
        "{report}"
    );
    assert!(report.contains("## Pair force against phi"), "{report}");
    assert_eq!(rows(&out.join("forces.csv")), before);
    assert!(
        report.contains("follow the `normal` geometry rule"),
        "{report}"
    );
    // The same MD under the paper's rule: the report names it, the theory columns change, the MD ones do not.
    let o = run_cli(&[
        "validate",
        "--rebuild",
        out.to_str().unwrap(),
        "--geometry",
        "axis",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("follow the `axis` geometry rule"),
        "{report}"
    );
    let under_axis = rows(&out.join("forces.csv"));
    let column = |rows: &[String], k: usize| -> Vec<String> {
        rows.iter()
            .map(|r| r.split(',').nth(k).unwrap_or_default().to_string())
            .collect()
    };
    let md_f_ab = 4;
    assert_eq!(column(&under_axis, md_f_ab), column(&before, md_f_ab));
    assert_ne!(under_axis, before, "the theory columns follow the rule");
    // A folder that is not a run folder is refused, naming what is missing.
    let o = run_cli(&["validate", "--resume", out.join("points").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("plan.toml"));
    let _ = std::fs::remove_dir_all(base);
}

/// A small full-mode plan: one pair in a box of 60 r (334 disks), 2 replicas, checkpoints after every chunk.
fn small_full_plan(full_intervals: usize) -> ValidationPlan {
    ValidationPlan {
        pair_phis: vec![0.3],
        structure_phis: vec![],
        triple_phis: vec![],
        box_side: 60.0,
        radius: 4.0,
        distance: 14.0,
        tau: 5.0,
        max_mode: 4,
        full_intervals,
        replicas: 2,
        seed: 5,
        checkpoint_minutes: 0.0,
        ..ValidationPlan::default()
    }
}

#[test]
fn interrupted_validation_continues_with_the_same_records() {
    let base = temp_dir("resume");
    let no_progress = |_: f64, _: &str| {};
    // Uninterrupted: 12 intervals, 6 per replica.
    let whole_folder = RunFolder::new(base.join("whole"), 0.0);
    let whole = run_plan(
        &small_full_plan(12),
        Mode::Full,
        &no_progress,
        Some(&whole_folder),
    )
    .unwrap();
    let whole = &whole.points[0];
    let label = whole.label.clone();
    assert_eq!(whole.intervals, 12);
    // Interrupted after 3 intervals per replica: the point ran but was never saved as finished, so its
    // checkpoints, partial outcome and CSVs are what a killed run leaves.
    let folder = RunFolder::new(base.join("cut"), 0.0);
    let short = small_full_plan(6);
    let point = &short.points().unwrap()[0];
    let first = run_point(
        &short,
        point,
        0,
        Mode::Full,
        Duration::MAX,
        &|_| {},
        Some(&folder),
    )
    .unwrap();
    assert_eq!(first.intervals, 6);
    let partial = folder
        .load_partial(&label)
        .unwrap()
        .expect("a partial outcome");
    assert_eq!(partial.stop, StopCause::Interrupted);
    assert_eq!(partial.intervals, 6);
    assert!(folder.load_finished(&label).unwrap().is_none());
    // Continued to 12: the same records as the uninterrupted run, bit for bit.
    let resumed = run_plan(
        &small_full_plan(12),
        Mode::Full,
        &no_progress,
        Some(&folder),
    )
    .unwrap();
    let resumed = &resumed.points[0];
    assert_eq!(resumed.intervals, 12);
    assert_eq!(resumed.collisions, whole.collisions);
    let (a, b) = (whole.pair_force.unwrap(), resumed.pair_force.unwrap());
    assert_eq!(a.mean.to_bits(), b.mean.to_bits());
    assert_eq!(a.standard_error.to_bits(), b.standard_error.to_bits());
    assert_eq!(a.sigma.to_bits(), b.sigma.to_bits());
    assert_eq!(
        whole.temperature_ratio.mean.to_bits(),
        resumed.temperature_ratio.mean.to_bits()
    );
    for k in 0..2 {
        let csv = |f: &RunFolder| {
            std::fs::read_to_string(f.point_dir(&label).join(format!("replica-{k}.csv"))).unwrap()
        };
        assert_eq!(csv(&whole_folder), csv(&folder), "replica {k}");
        assert_eq!(
            csv(&folder).lines().filter(|l| !l.starts_with('#')).count(),
            1 + 6
        );
    }
    // Finished: saved, checkpoints removed; a further run takes the point as it is.
    assert!(folder.load_finished(&label).unwrap().is_some());
    assert!(folder.load_partial(&label).unwrap().is_none());
    assert!(!folder.point_dir(&label).join("replica-0.json").exists());
    let again = run_plan(
        &small_full_plan(12),
        Mode::Full,
        &no_progress,
        Some(&folder),
    )
    .unwrap();
    assert_eq!(
        again.points[0].wall_seconds.to_bits(),
        resumed.wall_seconds.to_bits()
    );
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

#[test]
fn triples_take_the_pair_forces_from_reference_folders() {
    let base = temp_dir("pairref");
    std::fs::create_dir_all(&base).unwrap();
    let validate = |name: &str, text: &str| {
        let plan = base.join(format!("{name}.toml"));
        std::fs::write(&plan, text).unwrap();
        run_cli(&[
            "validate",
            "--plan",
            plan.to_str().unwrap(),
            "--out",
            base.join(name).to_str().unwrap(),
        ])
    };
    let short = "quick_minutes = 0.03\ntau = 10.0\nmin_intervals = 1000000\n";
    let pair_force = |name: &str| -> f64 {
        let text = std::fs::read_to_string(base.join(name).join("points/pair-0.24.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["pair_force"]["mean"].as_f64().unwrap()
    };
    // The A-B pair (D = 30) and a pair at C's distance (70).
    for (name, distance) in [("ab", 30.0), ("ac", 70.0)] {
        let o = validate(
            name,
            &format!(
                "pair_phis = [0.24]\nstructure_phis = []\ntriple_phis = []\ndistance = {distance}\n{short}"
            ),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (f_ab, f_ac) = (pair_force("ab"), pair_force("ac"));
    // The run folder names the commit of the binary that ran it, and the report the one that wrote it.
    let command = std::fs::read_to_string(base.join("ab/command")).unwrap();
    let built = format!(
        "(grancasimir built at commit {})",
        grancasimir::BUILD_COMMIT
    );
    assert!(command.trim_end().ends_with(&built), "{command}");
    let report = std::fs::read_to_string(base.join("ab/report.md")).unwrap();
    assert!(
        report.contains(&format!(
            "report written by grancasimir built at commit `{}`",
            grancasimir::BUILD_COMMIT
        )),
        "{report}"
    );
    let folder = |name: &str| format!("{:?}", base.join(name).to_str().unwrap());
    let triples = format!(
        "pair_phis = []\nstructure_phis = []\ntriple_phis = [0.24]\n{short}pair_references = [{}, {}]\n",
        folder("ab"),
        folder("ac")
    );
    let o = validate("triples", &triples);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = base.join("triples");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for needle in [
        "MD F_AB from ",
        "ratio F_A,BC / F_AB = ",
        "MD additive sum F_AB - F_AC = ",
        "F_AC from ",
    ] {
        assert!(report.contains(needle), "report lacks {needle}:\n{report}");
    }
    // No pair points of its own: no pair table, no phi_c line, no link to a force figure that is not drawn.
    assert!(!report.contains("## Pair force against phi"), "{report}");
    assert!(!out.join("force-vs-phi.png").exists());
    // triples.csv: both triples; on A the pair sum is -F_AB along x (y triple: also along y), and -F_AB + F_AC
    // for the x triple.
    let data_rows = |csv: &str| -> Vec<Vec<String>> {
        csv.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let csv = std::fs::read_to_string(out.join("triples.csv")).unwrap();
    let rows = data_rows(&csv);
    assert_eq!(rows.len(), 3, "{csv}");
    assert_eq!(rows[0][..3], ["label", "phi", "md_f_a_x"]);
    let value = |row: &[String], k: usize| -> f64 { row[k].parse().unwrap() };
    for row in &rows[1..] {
        assert_eq!(row.len(), 15, "{row:?}");
        let expected = if row[0].starts_with("triple-x") {
            -f_ab + f_ac
        } else {
            assert!((value(row, 8) + f_ab).abs() < 1e-12, "{row:?}");
            -f_ab
        };
        assert!((value(row, 6) - expected).abs() < 1e-12, "{row:?}");
    }
    // triple-intruders.csv: every intruder of both triples; A's pair sums as above; B of the x triple is half the
    // box from C, a pair force that vanishes by symmetry, so its sum is F_AB; the y triple's B and D have no run at
    // their distance (42.43) and the report names it.
    let csv = std::fs::read_to_string(out.join("triple-intruders.csv")).unwrap();
    let rows = data_rows(&csv);
    assert_eq!(rows.len(), 7, "{csv}");
    assert_eq!(rows[0][..4], ["label", "phi", "intruder", "md_f_x"]);
    let row = |label: &str, name: &str| {
        rows.iter()
            .find(|r| r[0].starts_with(label) && r[2] == name)
            .unwrap_or_else(|| panic!("no row {label} {name}: {csv}"))
    };
    assert!((value(row("triple-x", "A"), 7) - (-f_ab + f_ac)).abs() < 1e-12);
    assert!((value(row("triple-y", "A"), 9) + f_ab).abs() < 1e-12);
    assert!((value(row("triple-x", "B"), 7) - f_ab).abs() < 1e-12);
    assert!((value(row("triple-x", "C"), 7) + f_ac).abs() < 1e-12);
    assert!(value(row("triple-y", "B"), 7).is_nan());
    assert!(
        report.contains("| B | ") && report.contains("no pair run at distance 42.43"),
        "{report}"
    );
    // B and D of the y triple are diagonal neighbours, which the axis rule's chords do not connect (and the
    // default, rotation-covariant rule does).
    let blind = "In the theory the intruders of B-D do not act";
    assert!(!report.contains(blind), "{report}");
    let o = run_cli(&[
        "validate",
        "--rebuild",
        out.to_str().unwrap(),
        "--geometry",
        "axis",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let under_axis = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(under_axis.matches(blind).count(), 1, "{under_axis}");
    // Without the pair at C's distance the x triple is compared with F_AB alone.
    let o = validate(
        "triples-ab",
        &triples.replace(&format!(", {}", folder("ac")), ""),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(base.join("triples-ab/report.md")).unwrap();
    assert!(!report.contains("MD additive sum"), "{report}");
    // A reference run with another tau is refused before anything runs, naming the key and both values.
    let o = validate("other", &triples.replace("tau = 10.0", "tau = 12.0"));
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("pair_references") && e.contains("tau = 10") && e.contains("tau = 12"),
        "{e}"
    );
    assert!(!base.join("other").exists());
    // A folder that is not a validation run is refused.
    let o = validate(
        "none",
        &triples.replace(&folder("ab"), &format!("{:?}", base.to_str().unwrap())),
    );
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("pair_references") && e.contains("plan.toml"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(base);
}

/// The estimator table of the recorded pair runs (`data/validation/estimators.md`): printed with
/// `cargo test --release --test it estimator_table -- --nocapture`. The antisymmetric combination is the cheapest
/// of the three, and merging intervals (a longer tau) leaves its error within 15 %.
#[test]
fn estimator_table_of_the_recorded_pair_runs() {
    use grancasimir::validation::estimators::{markdown, pair_estimators};
    use std::path::Path;
    for (dir, label) in [
        ("data/validation/kick-rate/per-disk-1", "pair-0.24"),
        ("data/validation/long-pair-0.66", "pair-0.66"),
    ] {
        let point: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{dir}/points/{label}.json")).unwrap(),
        )
        .unwrap();
        let collisions = point["collisions"].as_u64().unwrap();
        let logs: Vec<String> = (0..2)
            .map(|k| format!("{dir}/points/{label}/replica-{k}.csv"))
            .collect();
        let paths: Vec<&Path> = logs.iter().map(Path::new).collect();
        let (rows, correlation) = pair_estimators(&paths, collisions).unwrap();
        println!(
            "{dir} ({label}), {collisions} collisions; A-B correlation of F_x {correlation:+.3}\n\n{}",
            markdown(&rows, 2)
        );
        let cost = |i: usize| rows[i].error_per_1e9_collisions;
        assert!(cost(2) <= cost(0).min(cost(1)), "{rows:?}");
        for merged in &rows[3..] {
            assert!(
                (merged.error / rows[2].error - 1.0).abs() < 0.15,
                "{merged:?}"
            );
        }
        // Same data, same mean, whatever the grouping (up to the intervals a group leaves out).
        assert!((rows[3].mean - rows[2].mean).abs() < 3.0 * rows[2].error);
    }
}

/// The contact estimator of a pair run agrees with the impulse estimator within errors: per interval the two
/// readings of `F_AB` differ by a mean within 4 standard errors of the difference (a small box, 334 disks).
#[test]
fn contact_estimator_agrees_with_the_impulse_estimator() {
    use grancasimir::geometry::{Configuration, Intruder};
    use grancasimir::md::statistics::SeriesStatistics;
    use grancasimir::md::MdSettings;
    use grancasimir::state_point::StatePoint;
    use grancasimir::validation::contact::measure;
    let geometry = Configuration::new(
        60.0,
        vec![
            Intruder::new("A", 23.0, 30.0, 4.0),
            Intruder::new("B", 37.0, 30.0, 4.0),
        ],
        1.0,
    )
    .unwrap();
    let point = StatePoint::new(0.3, 0.8).unwrap();
    let settings = MdSettings {
        tau: 20.0,
        warmup: 20.0,
        samples: 0,
        ..MdSettings::default()
    };
    let m = measure(&point, &geometry, &settings, 3, 60, 200, 0.1).unwrap();
    let difference: Vec<f64> = m
        .extrapolated
        .iter()
        .zip(&m.impulse)
        .map(|(c, i)| c - i)
        .collect();
    let d = SeriesStatistics::of(&difference);
    let stats = m.statistics();
    assert!(
        d.mean.abs() < 4.0 * d.standard_error,
        "contact - impulse = {} +- {}; impulse {} +- {}, contact {} +- {}",
        d.mean,
        d.standard_error,
        stats[0].mean,
        stats[0].standard_error,
        stats[4].mean,
        stats[4].standard_error
    );
    assert!(m.collisions > 0 && m.impulse.len() == 60 && m.shells[2].len() == 60);
    // Bad input names the parameter.
    let e = measure(&point, &geometry, &settings, 3, 1, 0, 0.1).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
    let e = measure(&point, &geometry, &settings, 3, 1, 10, 5.0).unwrap_err();
    assert!(e.to_string().contains("width"), "{e}");
}

/// The contact estimator against the impulse estimator on the reference pair (L = 200, R = 10, D = 30,
/// alpha = 0.8) at phi = 0.24 and 0.66, at two sampling rates (`data/validation/estimators.md`, "Contact
/// estimator"): `cargo test --release --test it contact_estimator_table -- --ignored --nocapture`.
#[test]
#[ignore = "several minutes of MD; its table is recorded in data/validation/estimators.md"]
fn contact_estimator_table_of_the_reference_pair() {
    use grancasimir::geometry::Configuration;
    use grancasimir::md::MdSettings;
    use grancasimir::state_point::StatePoint;
    use grancasimir::validation::contact::{contact_markdown, measure};
    let geometry = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    for (phi, intervals) in [(0.24, 200), (0.66, 100)] {
        for samples in [25, 250, 2500] {
            let point = StatePoint::new(phi, 0.8).unwrap();
            let settings = MdSettings {
                samples: 0,
                ..MdSettings::default()
            };
            let m = measure(&point, &geometry, &settings, 7, intervals, samples, 0.1).unwrap();
            println!(
                "phi = {phi}, N = {}, {} intervals of tau = 250, {} collisions, {samples} shell samples per \
                 interval, widths 0.1, 0.2, 0.4 r:\n\n{}",
                m.disks,
                m.intervals,
                m.collisions,
                contact_markdown(&m)
            );
        }
    }
}

/// The structure report's chi^2 per variant (docs/theory.md 3.4 and 9.5): MD structure factors made from one
/// variant's own theory give that variant chi^2 = 0 below k r = 0.3 and over the crossover 0.3 <= k r < 1, and the
/// crossover chi^2 of S_nT/T tells the density-gradient heat flux (its plateau -(mu/n)/D_T S_nn) from local
/// equilibrium.
#[test]
fn structure_variants_chi2_separates_the_large_k_plateau() {
    use grancasimir::md::StructureFactors;
    use grancasimir::theory::DrivenFluid;
    use grancasimir::validation::report::{compare_structure_factors, structure_variants};
    use grancasimir::StatePoint;
    let (phi, alpha) = (0.24, 0.8);
    let variants = structure_variants();
    let (name, options) = variants
        .iter()
        .find(|(name, _)| *name == "kick-T noise + driven transport + mu")
        .unwrap();
    let state = StatePoint::new(phi, alpha).unwrap();
    let fluid = DrivenFluid::new(&state, options).unwrap();
    // One shell per bin of width 0.1 in ln k (ratio 1.2 between shells), from k r = 0.05 to 0.95.
    let k: Vec<f64> = (0..17).map(|j| 0.05 * 1.2f64.powi(j)).collect();
    let s: Vec<_> = k.iter().map(|&k| fluid.structure_factors(k)).collect();
    let rows = |f: &dyn Fn(&grancasimir::theory::StructureFactors) -> f64| -> Vec<f64> {
        s.iter().map(f).collect()
    };
    let structure = StructureFactors {
        k: k.clone(),
        density_density: rows(&|s| s.s_nn),
        density_temperature: rows(&|s| s.s_nt),
        temperature_temperature: rows(&|s| s.s_tt),
        longitudinal: rows(&|s| s.s_par),
        transverse: rows(&|s| s.s_perp),
        samples: 100,
        wavevectors: vec![4; k.len()],
        errors: s
            .iter()
            .map(|s| [s.s_nn, s.s_nt, s.s_tt, s.s_par, s.s_perp].map(|v| Some(0.01 * v.abs())))
            .collect(),
        decorrelation_samples: vec![None; k.len()],
    };
    let comparison = compare_structure_factors(phi, alpha, 1.0, &structure).unwrap();
    assert_eq!(comparison.variants.len(), variants.len());
    let fit = |n: &str| comparison.variants.iter().find(|v| v.name == n).unwrap();
    let own = fit(name);
    let below = k.iter().filter(|&&k| k < 0.3).count();
    assert_eq!(own.bins, below);
    assert_eq!(own.crossover_bins, k.len() - below);
    assert!(own.chi2.iter().all(|&c| c < 1e-12), "{:?}", own.chi2);
    assert!(own.crossover_nt_chi2 < 1e-12);
    // Without mu the crossover sees S_nT -> 0 against the plateau: far off.
    let local = fit("kick-T noise + driven transport");
    assert!(
        local.crossover_nt_chi2 > 1e3 * local.crossover_bins as f64,
        "{}",
        local.crossover_nt_chi2
    );
    // The crossover figure: one panel per point, the MD and the three variants it names, drawable.
    for (i, &k) in comparison.k.iter().enumerate() {
        assert_rel_nt(own.s_nt[i], s[i].s_nt, k);
    }
    let panels =
        grancasimir::validation::report::crossover_panels(std::slice::from_ref(&comparison));
    assert_eq!(panels.len(), 1);
    let dir = std::env::temp_dir().join(format!("grancasimir-crossover-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("crossover.png");
    grancasimir::plot::lines::render(&png, &panels, (800, 640)).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn assert_rel_nt(actual: f64, expected: f64, k: f64) {
    assert!(
        (actual - expected).abs() <= 1e-12 * expected.abs(),
        "S_nT/T at k r = {k}: {actual} against {expected}"
    );
}
