//! Integration tests: md. Every test that builds a state ends with `validate_state`.

use crate::common::run_cli;
use grancasimir::md::{KickSchedule, MdSettings, Simulation};
use grancasimir::{Configuration, Intruder, StatePoint};
use std::path::PathBuf;

/// Relative energy drift allowed at alpha = 1 over 1e6 collisions: rounding of ~1e-16 per collision
/// accumulating as a random walk (sqrt(1e6) * 1e-16 ~ 1e-13), with a wide margin (the spec's 1e-9).
const ENERGY_TOLERANCE: f64 = 1e-9;
/// Momentum bookkeeping: rounding relative to the total momentum exchanged.
const MOMENTUM_TOLERANCE: f64 = 1e-10;
/// Enskog collision frequency with Henderson chi at phi = 0.24: the spec's 3 %.
const ENSKOG_TOLERANCE: f64 = 0.03;
/// Henderson's equation of state is accurate to a few 1e-3 at phi = 0.24; statistical noise ~1e-3.
const EOS_TOLERANCE: f64 = 0.02;
/// Driven steady temperature against the mean-field T_0: the spec's 10 %.
const TEMPERATURE_TOLERANCE: f64 = 0.10;
/// Statistical comparisons: z = 4 standard errors (false alarm about 6e-5 per comparison).
const Z: f64 = 4.0;

fn reference(phi: f64, alpha: f64, settings: &MdSettings, seed: u64) -> Simulation {
    let point = StatePoint::new(phi, alpha).unwrap();
    let geometry = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    Simulation::new(&point, &geometry, settings, seed).unwrap()
}

fn small(phi: f64, alpha: f64, box_side: f64, settings: &MdSettings, seed: u64) -> Simulation {
    let point = StatePoint::new(phi, alpha).unwrap();
    let c = box_side / 2.0;
    let geometry = Configuration::new(
        box_side,
        vec![
            Intruder::new("A", c - 8.0, c, 4.0),
            Intruder::new("B", c + 8.0, c, 4.0),
        ],
        1.0,
    )
    .unwrap();
    Simulation::new(&point, &geometry, settings, seed).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grancasimir-md-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn total_momentum_with_intruders(sim: &Simulation) -> [f64; 2] {
    let p = sim.engine().total_momentum();
    let impulse = sim.engine().intruder_impulses();
    [
        p[0] + impulse.iter().map(|i| i[0]).sum::<f64>(),
        p[1] + impulse.iter().map(|i| i[1]).sum::<f64>(),
    ]
}

fn momentum_scale(sim: &Simulation) -> f64 {
    let impulse = sim.engine().intruder_impulses();
    impulse.iter().map(|i| i[0].abs() + i[1].abs()).sum::<f64>() + sim.engine().disk_count() as f64
}

fn elastic_energy_and_momentum(collisions: u64) {
    let mut sim = small(0.4, 1.0, 40.0, &MdSettings::default(), 5);
    sim.engine_mut().disable_driving();
    let e0 = sim.engine().kinetic_energy();
    let p0 = total_momentum_with_intruders(&sim);
    sim.engine_mut().run_until(collisions, f64::MAX);
    let e1 = sim.engine().kinetic_energy();
    let p1 = total_momentum_with_intruders(&sim);
    assert!(((e1 - e0) / e0).abs() < ENERGY_TOLERANCE, "{e0} -> {e1}");
    let scale = momentum_scale(&sim);
    for a in 0..2 {
        assert!(
            (p1[a] - p0[a]).abs() < MOMENTUM_TOLERANCE * scale,
            "{p0:?} -> {p1:?}"
        );
    }
    eprintln!(
        "elastic: {} collisions, relative energy change {:e}",
        sim.engine().counters().disk_collisions,
        (e1 - e0) / e0
    );
    sim.engine().validate_state().unwrap();
}

#[test]
fn elastic_run_conserves_energy_and_momentum_short() {
    elastic_energy_and_momentum(40_000);
}

#[test]
#[ignore = "long: 1e6 collisions"]
fn elastic_run_conserves_energy_and_momentum_long() {
    // 191 disks: 1e6 collisions is about 10^4 collisions per disk.
    elastic_energy_and_momentum(1_000_000);
}

#[test]
fn paired_kicks_conserve_momentum() {
    let mut sim = small(0.4, 0.8, 40.0, &MdSettings::default(), 8);
    let p0 = total_momentum_with_intruders(&sim);
    let n = sim.engine().disk_count() as f64;
    sim.engine_mut()
        .run_until((100.0 * n / 2.0) as u64, f64::MAX);
    assert!(sim.engine().counters().kicks > 0);
    let p1 = total_momentum_with_intruders(&sim);
    let scale = momentum_scale(&sim);
    for a in 0..2 {
        assert!(
            (p1[a] - p0[a]).abs() < MOMENTUM_TOLERANCE * scale,
            "{p0:?} -> {p1:?}"
        );
    }
    sim.engine().validate_state().unwrap();
}

fn no_overlap(collisions_per_disk: f64) {
    for phi in [0.24, 0.66] {
        for schedule in [KickSchedule::PerDisk, KickSchedule::Global] {
            let settings = MdSettings {
                schedule,
                ..MdSettings::default()
            };
            let mut sim = reference(phi, 0.8, &settings, 3);
            let n = sim.engine().disk_count() as f64;
            sim.engine_mut()
                .run_until((collisions_per_disk * n / 2.0) as u64, f64::MAX);
            sim.engine().validate_state().unwrap();
        }
    }
}

#[test]
fn no_overlap_after_driven_runs_at_both_densities() {
    no_overlap(30.0);
}

#[test]
#[ignore = "long: 2000 collisions per disk at N = 3000 and 8300"]
fn no_overlap_after_long_driven_runs() {
    no_overlap(2000.0);
}

fn short_settings() -> MdSettings {
    MdSettings {
        warmup: 20.0,
        tau: 10.0,
        samples: 2,
        ..MdSettings::default()
    }
}

#[test]
fn same_seed_same_trajectory() {
    let run = |seed| {
        let mut sim = small(0.5, 0.8, 40.0, &short_settings(), seed);
        sim.run_intervals(3, |_| {});
        sim.engine().validate_state().unwrap();
        (sim.engine().state_digest(), sim.records().to_vec())
    };
    let (a, ra) = run(21);
    let (b, rb) = run(21);
    let (c, _) = run(22);
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    assert_ne!(a, c);
}

#[test]
fn checkpoint_and_resume_equals_uninterrupted() {
    for schedule in [KickSchedule::PerDisk, KickSchedule::Global] {
        let settings = MdSettings {
            schedule,
            ..short_settings()
        };
        let mut straight = small(0.5, 0.8, 40.0, &settings, 4);
        straight.run_intervals(5, |_| {});
        let dir = temp_dir(&format!("resume-{schedule:?}"));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("checkpoint.json");
        let mut first = small(0.5, 0.8, 40.0, &settings, 4);
        first.run_intervals(3, |_| {});
        first.save_checkpoint(&path).unwrap();
        drop(first);
        let mut resumed = Simulation::load_checkpoint(&path).unwrap();
        resumed.run_intervals(2, |_| {});
        assert_eq!(
            resumed.engine().state_digest(),
            straight.engine().state_digest()
        );
        assert_eq!(resumed.records(), straight.records());
        resumed.engine().validate_state().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn elastic_collision_frequency_matches_enskog_with_henderson_chi() {
    // Empty box, L = 100: N = 764 at phi = 0.24; 400 collisions per disk (1.5e5 collisions, noise ~0.3 %).
    let point = StatePoint::new(0.24, 1.0).unwrap();
    let geometry = Configuration::new(100.0, vec![], 1.0).unwrap();
    let settings = MdSettings {
        warmup: 50.0,
        tau: 50.0,
        samples: 0,
        ..MdSettings::default()
    };
    let mut sim = Simulation::new(&point, &geometry, &settings, 6).unwrap();
    sim.engine_mut().disable_driving();
    sim.run_intervals(8, |_| {});
    let r = sim.results();
    let temperature = sim.engine().temperature();
    let enskog = point.enskog_collision_frequency(temperature);
    let ratio = r.collision_frequency.mean / enskog;
    eprintln!(
        "alpha = 1, phi = 0.24: omega_MD / omega_Enskog = {ratio:.5} (+- {:.5})",
        r.collision_frequency.standard_error / enskog
    );
    assert!((ratio - 1.0).abs() < ENSKOG_TOLERANCE, "{ratio}");
    // Collisional-virial pressure against the Henderson equation of state p = n T (1 + phi^2/8)/(1 - phi)^2.
    let phi: f64 = 0.24;
    let eos = point.number_density() * temperature * (1.0 + phi * phi / 8.0) / (1.0 - phi).powi(2);
    let pressure_ratio = r.pressure.mean / eos;
    eprintln!(
        "alpha = 1, phi = 0.24: p_MD / p_Henderson = {pressure_ratio:.5} (+- {:.5})",
        r.pressure.standard_error / eos
    );
    assert!(
        (pressure_ratio - 1.0).abs() < EOS_TOLERANCE,
        "{pressure_ratio}"
    );
    sim.engine().validate_state().unwrap();
}

#[test]
fn driven_run_reaches_mean_field_temperature() {
    let settings = MdSettings {
        warmup: 50.0,
        tau: 25.0,
        samples: 2,
        ..MdSettings::default()
    };
    let mut sim = reference(0.24, 0.8, &settings, 9);
    sim.run_intervals(6, |_| {});
    let r = sim.results();
    eprintln!(
        "alpha = 0.8, phi = 0.24: T_s/T_0 = {:.5} +- {:.5}",
        r.temperature_ratio.mean, r.temperature_ratio.standard_error
    );
    assert!((r.temperature_ratio.mean - 1.0).abs() < TEMPERATURE_TOLERANCE);
    sim.engine().validate_state().unwrap();
}

#[test]
fn steady_temperature_does_not_depend_on_kick_rate_or_schedule() {
    let mut values = Vec::new();
    for schedule in [KickSchedule::PerDisk, KickSchedule::Global] {
        for kick_rate in [0.5, 2.0] {
            let settings = MdSettings {
                warmup: 50.0,
                tau: 20.0,
                samples: 4,
                kick_rate,
                schedule,
                ..MdSettings::default()
            };
            let point = StatePoint::new(0.3, 0.8).unwrap();
            let geometry = Configuration::new(80.0, vec![], 1.0).unwrap();
            let mut sim = Simulation::new(&point, &geometry, &settings, 12).unwrap();
            sim.run_intervals(16, |_| {});
            let t = sim.results().temperature_ratio;
            eprintln!(
                "{schedule:?}, kick rate {kick_rate}: T_s/T_0 = {:.5} +- {:.5}",
                t.mean, t.standard_error
            );
            sim.engine().validate_state().unwrap();
            values.push(t);
        }
    }
    for a in &values {
        for b in &values {
            let error = (a.standard_error.powi(2) + b.standard_error.powi(2)).sqrt();
            assert!((a.mean - b.mean).abs() <= Z * error, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn too_high_packing_fraction_is_refused() {
    let point = StatePoint::new(0.85, 0.8).unwrap();
    let geometry = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    let e = Simulation::new(&point, &geometry, &MdSettings::default(), 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("phi") && e.contains("0.85") && e.contains("0.8"),
        "{e}"
    );
}

#[test]
fn negative_tau_is_refused() {
    let settings = MdSettings {
        tau: -1.0,
        ..MdSettings::default()
    };
    let point = StatePoint::new(0.3, 0.8).unwrap();
    let geometry = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    let e = Simulation::new(&point, &geometry, &settings, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("tau") && e.contains("-1"), "{e}");
    let out = run_cli(&["md", "--tau=-5", "--out", "/nonexistent/never"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("tau") && stderr.contains("-5"), "{stderr}");
    // Written as two words, the negative number is a value, not an unknown option.
    let out = run_cli(&["md", "--tau", "-5", "--out", "/nonexistent/never"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("parameter `--tau` = -5 is out of range"),
        "{stderr}"
    );
}

#[test]
fn overlapping_intruders_are_refused_by_the_command() {
    let dir = temp_dir("overlap");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("bad.toml");
    std::fs::write(
        &config,
        "box_side = 100.0\n[[intruder]]\nx = 40.0\ny = 50.0\nradius = 10.0\n[[intruder]]\nx = 55.0\ny = 50.0\nradius = 10.0\n",
    )
    .unwrap();
    let out = run_cli(&[
        "md",
        config.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("overlap"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unreadable_checkpoint_is_a_clear_error() {
    let dir = temp_dir("badcheckpoint");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("checkpoint.json");
    std::fs::write(&path, "{ not json").unwrap();
    let e = Simulation::load_checkpoint(&path).unwrap_err().to_string();
    assert!(
        e.contains("checkpoint") && e.contains("not a valid checkpoint"),
        "{e}"
    );
    let e = Simulation::load_checkpoint(&dir.join("missing.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn command_refuses_existing_folder_and_resumes_bitwise() {
    let dir = temp_dir("cli");
    let straight = dir.join("straight");
    let killed = dir.join("killed");
    let common = [
        "--phi",
        "0.3",
        "--tau",
        "10",
        "--warmup",
        "20",
        "--samples",
        "1",
    ];
    let run = |out: &PathBuf, intervals: &str, extra: &[&str]| {
        let mut a = vec!["md"];
        a.extend(common);
        a.extend(["--intervals", intervals, "--out", out.to_str().unwrap()]);
        a.extend(extra);
        run_cli(&a)
    };
    assert!(run(&straight, "3", &[]).status.success());
    // The per-interval force distribution of both intruders is drawn.
    let figure = std::fs::metadata(straight.join("force-distribution.png")).unwrap();
    assert!(figure.len() > 1000, "{} bytes", figure.len());
    let again = run(&straight, "3", &[]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(run(&straight, "3", &["--force"]).status.success());
    assert!(run(&killed, "2", &[]).status.success());
    let resumed = run_cli(&[
        "md",
        "--resume",
        killed.to_str().unwrap(),
        "--intervals",
        "3",
    ]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let digest = |p: &PathBuf| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap())
                .unwrap();
        s["state_digests"].clone()
    };
    assert_eq!(digest(&straight), digest(&killed));
    let rows = |p: &PathBuf| {
        std::fs::read_to_string(p.join("intervals.csv"))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&straight), rows(&killed));
    assert_eq!(rows(&straight).len(), 4);
    // intervals.csv and structure.csv of a fresh run (and of a resumed one) load as pandas would read them.
    assert!(crate::csv_files::check_every_csv_in(&straight) >= 2);
    assert!(crate::csv_files::check_every_csv_in(&killed) >= 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn adaptive_stop_and_results_shape() {
    use grancasimir::md::SeriesStatistics;
    use grancasimir::study::replica::{ReplicaHooks, ReplicaSet, StopCause, StopRule};
    /// Counts the intervals run and watches `F_x` on every intruder.
    struct Watch(u64);
    impl ReplicaHooks for Watch {
        fn round(&mut self, _: &ReplicaSet, ran: u64) -> grancasimir::Result<()> {
            self.0 += ran;
            Ok(())
        }
        fn watched(&self, set: &ReplicaSet) -> Vec<SeriesStatistics> {
            set.sims()[0]
                .results()
                .forces
                .iter()
                .map(|f| f.force_x)
                .collect()
        }
    }
    let sim = small(0.4, 0.8, 40.0, &short_settings(), 2);
    let rule = StopRule {
        min_intervals: 1,
        max_intervals: 3,
        resolve_sign_at: None,
        target_error: Some(1e-12),
        time_budget: None,
    };
    let mut set = ReplicaSet::new(vec![sim]);
    let mut watch = Watch(0);
    let reason = set.run(&rule, &mut watch).unwrap();
    assert_eq!(reason, StopCause::IntervalLimit);
    assert_eq!(watch.0, 3);
    let sim = set.into_sims().remove(0);
    let r = sim.results();
    assert_eq!(r.forces.len(), 2);
    assert_eq!(r.forces[0].force_x.samples, 3);
    let s = &r.structure;
    assert_eq!(s.k.len(), s.transverse.len());
    assert!(s.samples == 6 && s.k.windows(2).all(|w| w[0] < w[1]));
    sim.engine().validate_state().unwrap();
}

/// `md --trajectory FILE --every 2`: extended-XYZ frames parsed back (count line, the Lattice/Properties header,
/// intruders then disks with species, positions, velocities and radii), and the run's intervals unchanged by
/// writing them.
#[test]
fn trajectory_frames_parse_back_and_leave_the_run_unchanged() {
    let dir = temp_dir("trajectory");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("run.xyz");
    let common = [
        "md",
        "--phi",
        "0.3",
        "--tau",
        "10",
        "--warmup",
        "20",
        "--samples",
        "1",
        "--intervals",
        "4",
    ];
    let mut with: Vec<&str> = common.to_vec();
    let out_with = dir.join("with");
    let out_without = dir.join("without");
    with.extend([
        "--out",
        out_with.to_str().unwrap(),
        "--trajectory",
        file.to_str().unwrap(),
        "--every",
        "2",
    ]);
    let o = run_cli(&with);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut without: Vec<&str> = common.to_vec();
    without.extend(["--out", out_without.to_str().unwrap()]);
    assert!(run_cli(&without).status.success());
    assert_eq!(
        std::fs::read_to_string(out_with.join("intervals.csv")).unwrap(),
        std::fs::read_to_string(out_without.join("intervals.csv")).unwrap()
    );
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    let mut intervals = Vec::new();
    while let Some(count) = lines.next() {
        let n: usize = count.parse().unwrap();
        let header = lines.next().unwrap();
        assert!(
            header.starts_with("Lattice=\"200 0 0 0 200 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 pbc=\"T T F\" Time="),
            "{header}"
        );
        intervals.push(header.rsplit("Interval=").next().unwrap().to_string());
        let mut energy = 0.0;
        let mut disks = 0usize;
        let mut intruders = Vec::new();
        for _ in 0..n {
            let cells: Vec<&str> = lines.next().unwrap().split(' ').collect();
            assert_eq!(cells.len(), 8, "{cells:?}");
            let v: Vec<f64> = cells[1..].iter().map(|c| c.parse().unwrap()).collect();
            assert!(v.iter().all(|x| x.is_finite()));
            assert_eq!(v[2], 0.0);
            match cells[0] {
                "intruder" => intruders.push((v[0], v[1], v[6])),
                "disk" => {
                    assert!(disks > 0 || intruders.len() == 2, "intruders come first");
                    assert!((0.0..200.0).contains(&v[0]) && (0.0..200.0).contains(&v[1]));
                    assert_eq!(v[6], 1.0);
                    energy += 0.5 * (v[3] * v[3] + v[4] * v[4]);
                    disks += 1;
                }
                other => panic!("species {other}"),
            }
        }
        assert_eq!(intruders, [(85.0, 100.0, 10.0), (115.0, 100.0, 10.0)]);
        // The kinetic temperature sum m v^2 / (2N) of a driven run near T_0 (T_s/T_0 about 1.1 at this density).
        let temperature = energy / disks as f64;
        assert!((0.7..1.6).contains(&temperature), "{temperature}");
    }
    assert_eq!(intervals, ["0", "2", "4"]);
    let o = run_cli(&[
        "md",
        "--every",
        "2",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--trajectory"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A box narrower than three cells of one diameter is named as `box_side` with the least side (it suggested a
/// cell width below the smallest one before).
#[test]
fn a_box_below_three_diameters_names_box_side() {
    let dir = temp_dir("tinybox");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("tiny.toml");
    std::fs::write(&config, "box_side = 5\nphi = 0.3\nalpha = 0.8\n").unwrap();
    let o = run_cli(&[
        "-q",
        "md",
        config.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("`box_side` = 5") && e.contains("box_side >= 6"),
        "{e}"
    );
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A warm-up that ends without the temperature settling (here the driving is all but off, so the fluid cools
/// for good) is said on standard error; a settled one is not.
#[test]
fn an_unsettled_warm_up_is_a_warning() {
    let dir = temp_dir("unsettled");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "-q",
            "md",
            "--phi",
            "0.3",
            "--tau",
            "1",
            "--warmup",
            "1",
            "--intervals",
            "1",
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let o = run_cli(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let cold = run("cold", &["--kick-rate", "1e-300"]);
    assert!(
        cold.contains("warning:") && cold.contains("without the temperature settling"),
        "{cold}"
    );
    let settled = run("settled", &[]);
    assert!(!settled.contains("settling"), "{settled}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A resume that asks for fewer intervals than the run has says so and keeps them all; the speed line does not
/// claim 0 collisions per CPU-second for a command that ran none.
#[test]
fn a_resume_to_fewer_intervals_says_nothing_is_run() {
    let dir = temp_dir("fewer");
    let out = dir.join("run");
    let o = run_cli(&[
        "-q",
        "md",
        "--phi",
        "0.3",
        "--tau",
        "1",
        "--warmup",
        "1",
        "--intervals",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run_cli(&[
        "-q",
        "md",
        "--resume",
        out.to_str().unwrap(),
        "--intervals",
        "2",
    ]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("already has 3 intervals, more than the 2 asked for"),
        "{stderr}"
    );
    assert!(
        stdout.contains("3 intervals") && stdout.contains("no collisions run by this command"),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
