//! Integration tests: forces on configurations of intruders (docs/theory.md sections 6-7 and 9), through the
//! public API and the real binary.

use crate::common::run_cli;
use grancasimir::config::{ConfigFile, StateOverrides};
use grancasimir::theory::casimir::{
    chain, chain_forces, nonadditivity, pair_force, pair_force_at, sign_change_packing_fraction,
    PressureTable, TableSettings,
};
use grancasimir::theory::{DrivenFluid, GeometryRule, KDependence, ModelOptions, Normalisation};
use grancasimir::{Configuration, Intruder, StatePoint};
use std::f64::consts::PI;
use std::path::PathBuf;

/// theory.md section 0: the reference values are reproduced "to about 1e-3 relative".
const REFERENCE_RELATIVE: f64 = 1e-3;
/// Tolerance on phi_c from Brent's method (the reference values have 3-4 digits).
const ROOT_TOLERANCE: f64 = 1e-5;
/// Forces that vanish by symmetry or at alpha = 1: a few ulps of the largest p_f difference.
const ZERO_FORCE: f64 = 1e-12;

/// SSW12's own construction (the `axis` geometry rule), which every reference value of docs/theory.md section 7
/// was computed with; the covariant rules are tested in tests/it/geometry.rs.
fn axis() -> ModelOptions {
    ModelOptions {
        geometry: GeometryRule::Axis,
        ..Default::default()
    }
}

fn options(model: KDependence) -> ModelOptions {
    ModelOptions {
        k_dependence: model,
        ..axis()
    }
}

fn reference() -> Configuration {
    Configuration::reference_pair(200.0, 10.0, 30.0).unwrap()
}

fn table(phi: f64, alpha: f64, options: &ModelOptions, box_side: f64) -> PressureTable {
    let point = StatePoint::new(phi, alpha).unwrap();
    let fluid = DrivenFluid::new(&point, options).unwrap();
    PressureTable::new(&fluid, box_side).unwrap()
}

fn force(phi: f64, alpha: f64, options: &ModelOptions, config: &Configuration) -> f64 {
    pair_force(&table(phi, alpha, options, config.box_side()), config).unwrap()
}

/// `value` agrees with a reference given to `digits` decimal places: within half a unit of the last digit.
fn assert_digits(value: f64, expected: f64, decimals: i32, what: &str) {
    let half_unit = 0.5 * 10f64.powi(-decimals);
    assert!(
        (value - expected).abs() <= half_unit,
        "{what}: {value} vs {expected} (+- {half_unit})"
    );
}

fn assert_relative(value: f64, expected: f64, what: &str) {
    assert!(
        (value / expected - 1.0).abs() < REFERENCE_RELATIVE,
        "{what}: {value} vs {expected}"
    );
}

#[test]
fn library_example_reference_pair() {
    // The few lines a user writes (also the crate-level example of the README).
    let point = StatePoint::new(0.66, 0.8).unwrap();
    let fluid = DrivenFluid::new(&point, &axis()).unwrap();
    let config = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    let table = PressureTable::new(&fluid, config.box_side()).unwrap();
    let forces = table.forces(&config).unwrap();
    assert!(forces[0].force[0] > 0.0, "A is pulled towards B");
    assert_relative(forces[0].force[0], 0.0385, "f_x on A");
    assert!(forces[0].force[1].abs() < ZERO_FORCE);
    assert_relative(pair_force(&table, &config).unwrap(), -0.0385, "F_AB");
}

#[test]
fn force_versus_phi_reference_values() {
    // theory.md 7.4, L1-B (default) and L0; 8: L0 F(0.66) = -0.03549, F(0.24) = +0.02052.
    let c = reference();
    let full = options(KDependence::Full);
    let small = options(KDependence::SmallK);
    assert_relative(force(0.66, 0.8, &full, &c), -0.0385, "L1-B F(0.66)");
    // +0.0170 is at a rounding boundary (we get 0.016950, i.e. 0.01695 to four digits): half a unit of the last
    // digit, widened by the 1e-3 relative reproduction tolerance of theory.md section 0.
    let f024 = force(0.24, 0.8, &full, &c);
    assert!(
        (f024 - 0.0170).abs() <= 0.5e-4 + REFERENCE_RELATIVE * 0.0170,
        "{f024}"
    );
    assert_digits(f024, 0.01695, 5, "L1-B F(0.24) to five decimals");
    assert_relative(force(0.66, 0.8, &small, &c), -0.03549, "L0 F(0.66)");
    assert_relative(force(0.24, 0.8, &small, &c), 0.02052, "L0 F(0.24)");
    let kick = ModelOptions {
        kick_temperature_noise: true,
        ..axis()
    };
    assert_relative(force(0.66, 0.8, &kick, &c), -0.1034, "L1-A F(0.66)");
    for (phi, expected) in [
        (0.10, 0.0069),
        (0.40, 0.0181),
        (0.50, 0.0094),
        (0.60, -0.0134),
    ] {
        assert_digits(
            force(phi, 0.8, &full, &c),
            expected,
            4,
            &format!("L1-B F({phi})"),
        );
    }
}

#[test]
fn geometry_integral_of_the_small_k_model() {
    // F_AB = -(G2/pi^2) I_geo (theory.md 6.4): I_geo = 60.158 for the reference pair.
    let point = StatePoint::new(0.66, 0.8).unwrap();
    let fluid = DrivenFluid::new(&point, &options(KDependence::SmallK)).unwrap();
    let table = PressureTable::new(&fluid, 200.0).unwrap();
    let i_geo = -PI * PI * pair_force(&table, &reference()).unwrap() / fluid.integrand_amplitude();
    assert_digits(i_geo, 60.158, 3, "I_geo");
}

#[test]
fn force_versus_distance_and_box_side() {
    // theory.md 7.5 at phi = 0.24 (L1-B).
    let full = axis();
    let t200 = table(0.24, 0.8, &full, 200.0);
    for (distance, expected) in [
        (40.0, 0.0141),
        (50.0, 0.0111),
        (60.0, 0.0084),
        (70.0, 0.0060),
        (80.0, 0.0039),
        (90.0, 0.0019),
    ] {
        let c = Configuration::reference_pair(200.0, 10.0, distance).unwrap();
        assert_digits(
            pair_force(&t200, &c).unwrap(),
            expected,
            4,
            &format!("D_AB = {distance}"),
        );
    }
    let half = Configuration::reference_pair(200.0, 10.0, 100.0).unwrap();
    assert!(pair_force(&t200, &half).unwrap().abs() < ZERO_FORCE);
    for (box_side, expected) in [
        (100.0, 0.0075),
        (150.0, 0.0133),
        (300.0, 0.0217),
        (400.0, 0.0249),
        (600.0, 0.0293),
        (800.0, 0.0324),
    ] {
        let c = Configuration::reference_pair(box_side, 10.0, 30.0).unwrap();
        assert_digits(
            force(0.24, 0.8, &full, &c),
            expected,
            4,
            &format!("L = {box_side}"),
        );
    }
}

#[test]
fn sign_change_packing_fractions() {
    // theory.md 7.4-7.5.
    let full = axis();
    let phi_c = |config: &Configuration, alpha: f64, opts: &ModelOptions| {
        sign_change_packing_fraction(config, alpha, opts, 0.3, 0.68, ROOT_TOLERANCE).unwrap()
    };
    let c = reference();
    assert_digits(phi_c(&c, 0.8, &full), 0.551, 3, "phi_c L1-B");
    assert_digits(
        phi_c(&c, 0.8, &options(KDependence::SmallK)),
        0.5707,
        4,
        "phi_c L0",
    );
    assert_digits(phi_c(&c, 0.6, &full), 0.479, 3, "phi_c alpha = 0.6");
    assert_digits(phi_c(&c, 0.7, &full), 0.497, 3, "phi_c alpha = 0.7");
    for (distance, expected) in [(40.0, 0.616), (50.0, 0.631)] {
        let c = Configuration::reference_pair(200.0, 10.0, distance).unwrap();
        assert_digits(
            phi_c(&c, 0.8, &full),
            expected,
            3,
            &format!("phi_c D_AB = {distance}"),
        );
    }
    // alpha = 0.9: repulsive throughout below 0.68, so no bracket.
    assert!(sign_change_packing_fraction(&c, 0.9, &full, 0.3, 0.68, ROOT_TOLERANCE).is_err());
    assert!(pair_force_at(&c, 0.66, 0.9, &full).unwrap() > 0.0);
}

#[test]
fn small_k_force_versus_restitution() {
    // theory.md 7.5, L0 versus alpha: (alpha, F(0.66), F(0.24), decimals).
    let small = options(KDependence::SmallK);
    let c = reference();
    for (alpha, f066, f024, decimals) in [
        (0.6, -0.093, 0.058, 3),
        (0.7, -0.064, 0.039, 3),
        (0.9, -0.0113, 0.0061, 4),
        (0.95, -0.0032, 0.0017, 4),
    ] {
        assert_digits(
            force(0.66, alpha, &small, &c),
            f066,
            decimals,
            &format!("F(0.66), alpha {alpha}"),
        );
        assert_digits(
            force(0.24, alpha, &small, &c),
            f024,
            decimals,
            &format!("F(0.24), alpha {alpha}"),
        );
    }
}

#[test]
fn literal_normalisation_and_no_subtraction() {
    let c = reference();
    let literal = ModelOptions {
        normalisation: Normalisation::Literal,
        ..axis()
    };
    let physical = force(0.66, 0.8, &axis(), &c);
    let f_literal = force(0.66, 0.8, &literal, &c);
    assert!((f_literal / physical - PI * PI).abs() < 1e-9 * PI * PI);
    assert_digits(f_literal, -0.380, 3, "literal F(0.66)");
    let literal_small = ModelOptions {
        k_dependence: KDependence::SmallK,
        ..literal
    };
    assert_digits(
        force(0.66, 0.8, &literal_small, &c),
        -0.350,
        3,
        "literal L0 F(0.66)",
    );
    let unsubtracted = ModelOptions {
        subtract_equilibrium: false,
        ..axis()
    };
    assert_digits(
        force(0.66, 0.8, &unsubtracted, &c),
        -8.70,
        2,
        "no subtraction F(0.66)",
    );
    assert_digits(
        force(0.24, 0.8, &unsubtracted, &c),
        -1.59,
        2,
        "no subtraction F(0.24)",
    );
    let unsubtracted_literal = ModelOptions {
        normalisation: Normalisation::Literal,
        ..unsubtracted
    };
    assert_digits(
        force(0.66, 0.8, &unsubtracted_literal, &c),
        -85.9,
        1,
        "no subtraction, literal",
    );
}

fn all_configs() -> Vec<(String, Configuration)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/configs");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml") && !n.starts_with("md-"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let file = ConfigFile::load(&dir.join(&name)).unwrap();
            (name, file.configuration(1.0).unwrap().unwrap())
        })
        .collect()
}

#[test]
fn every_shipped_configuration_loads_and_elastic_fluid_gives_no_force() {
    // theory.md section 9, item 2: at alpha = 1 the force vanishes for every geometry.
    let configs = all_configs();
    assert!(configs.len() >= 11, "{}", configs.len());
    for (name, config) in &configs {
        assert!(
            config.warnings().is_empty(),
            "{name}: {:?}",
            config.warnings()
        );
        for model in [KDependence::Full, KDependence::SmallK] {
            let t = table(0.4, 1.0, &options(model), config.box_side());
            for f in t.forces(config).unwrap() {
                assert!(
                    f.magnitude() < ZERO_FORCE,
                    "{name} {model:?} {}: {:?}",
                    f.name,
                    f.force
                );
            }
        }
    }
}

#[test]
fn force_is_proportional_to_the_temperature() {
    let c = reference();
    let base = StatePoint::new(0.4, 0.8).unwrap();
    let hot = base.with_temperature(2.0).unwrap();
    for model in [KDependence::Full, KDependence::SmallK] {
        let o = options(model);
        let f1 = pair_force(
            &PressureTable::new(&DrivenFluid::new(&base, &o).unwrap(), 200.0).unwrap(),
            &c,
        );
        let f2 = pair_force(
            &PressureTable::new(&DrivenFluid::new(&hot, &o).unwrap(), 200.0).unwrap(),
            &c,
        );
        let (f1, f2) = (f1.unwrap(), f2.unwrap());
        assert!((f2 / f1 - 2.0).abs() < 1e-9, "{model:?}: {f1} {f2}");
    }
}

/// A generic configuration with partial cuts in both directions.
fn scattered() -> Configuration {
    Configuration::new(
        200.0,
        vec![
            Intruder::new("A", 60.0, 90.0, 10.0),
            Intruder::new("B", 95.0, 104.0, 10.0),
            Intruder::new("C", 72.0, 131.0, 8.0),
            Intruder::new("D", 180.0, 10.0, 12.0),
        ],
        1.0,
    )
    .unwrap()
}

#[test]
fn translation_and_mirror_invariance() {
    let t = table(0.3, 0.8, &axis(), 200.0);
    let original = scattered();
    let forces = t.forces(&original).unwrap();
    let scale = forces.iter().map(|f| f.magnitude()).fold(0.0, f64::max);
    assert!(scale > 1e-4);
    let transform = |map: &dyn Fn([f64; 2]) -> [f64; 2]| {
        let moved = original
            .intruders()
            .iter()
            .map(|i| {
                let c = map(i.center);
                Intruder::new(i.name.clone(), c[0], c[1], i.radius)
            })
            .collect();
        t.forces(&Configuration::new(200.0, moved, 1.0).unwrap())
            .unwrap()
    };
    // Quadrature nodes sit at the same relative offsets, so only rounding differs.
    let tolerance = 1e-9 * scale;
    let shifted = transform(&|c| {
        [
            (c[0] + 137.5).rem_euclid(200.0),
            (c[1] - 61.25).rem_euclid(200.0),
        ]
    });
    let mirrored = transform(&|c| [200.0 - c[0], c[1]]);
    for i in 0..forces.len() {
        let (f, s, m) = (forces[i].force, shifted[i].force, mirrored[i].force);
        assert!(
            (f[0] - s[0]).abs() < tolerance && (f[1] - s[1]).abs() < tolerance,
            "{f:?} {s:?}"
        );
        assert!(
            (f[0] + m[0]).abs() < tolerance && (f[1] - m[1]).abs() < tolerance,
            "{f:?} {m:?}"
        );
    }
}

#[test]
fn symmetric_configurations_have_symmetric_forces() {
    let t = table(0.24, 0.8, &axis(), 200.0);
    let pair = t.forces(&reference()).unwrap();
    assert!((pair[0].force[0] + pair[1].force[0]).abs() < ZERO_FORCE);
    let (_, square) = all_configs()
        .into_iter()
        .find(|(n, _)| n == "square.toml")
        .unwrap();
    let f = t.forces(&square).unwrap();
    let magnitude = f[0].magnitude();
    assert!(magnitude > 1e-3);
    for (force, angle) in f.iter().zip([-135.0, -45.0, 45.0, 135.0]) {
        assert!((force.magnitude() - magnitude).abs() < 1e-12, "{force:?}");
        assert!((force.angle_degrees() - angle).abs() < 1e-8, "{force:?}");
    }
}

#[test]
fn triples_of_ssw12_at_low_density() {
    // theory.md section 8: D on the y axis adds as vectors; C on the x axis lowers F_{A,BC} below F_AB.
    let t = table(0.24, 0.8, &axis(), 200.0);
    let configs = all_configs();
    let get = |name: &str| configs.iter().find(|(n, _)| n == name).unwrap().1.clone();
    let triple_y = get("triple-y.toml");
    let report = nonadditivity(&t, &triple_y, 0).unwrap();
    assert!(report.deviation < 1e-3, "{report:?}");
    let triple_x = get("triple-x.toml");
    let report = nonadditivity(&t, &triple_x, 0).unwrap();
    let pair_ab = report.pairs[0].force[0];
    // Forces on A along x: the pair A-B pushes A away from B (-x); F_{A,BC} = -f_x is below F_AB.
    assert!(pair_ab < 0.0 && report.full[0] < 0.0);
    assert!(-report.full[0] < -pair_ab, "{report:?}");
    assert!(report.deviation > 0.01, "{report:?}");
}

#[test]
fn chains_against_their_pairwise_sums() {
    let t = table(0.24, 0.8, &axis(), 400.0);
    let points = chain_forces(&t, 8, 30.0, 10.0, 1.0).unwrap();
    assert_eq!(points.len(), 7);
    // n = 2 is the pair itself.
    assert!((points[0].force[0] - points[0].pair_sum[0]).abs() < ZERO_FORCE);
    let pair = chain(2, 30.0, 10.0, 400.0, 1.0).unwrap();
    assert!((points[0].force[0] + pair_force(&t, &pair).unwrap()).abs() < ZERO_FORCE);
    for p in &points {
        assert!(p.force[1].abs() < ZERO_FORCE && p.force[0].is_finite());
    }
}

#[test]
fn table_refinement_changes_the_force_by_less_than_its_tolerance() {
    // Reference pair at phi = 0.66 and 0.24, the dilute phi = 0.10 (r* = l* = 4.70) and the largest box, L = 800.
    for (phi, box_side, model) in [
        (0.66, 200.0, KDependence::Full),
        (0.24, 200.0, KDependence::Full),
        (0.10, 200.0, KDependence::Full),
        (0.24, 800.0, KDependence::Full),
        (0.66, 200.0, KDependence::SmallK),
    ] {
        let point = StatePoint::new(phi, 0.8).unwrap();
        let fluid = DrivenFluid::new(&point, &options(model)).unwrap();
        let config = Configuration::reference_pair(box_side, 10.0, 30.0).unwrap();
        let coarse = PressureTable::new(&fluid, box_side).unwrap();
        let fine =
            PressureTable::with_settings(&fluid, box_side, TableSettings::default().refined())
                .unwrap();
        let (a, b) = (
            pair_force(&coarse, &config).unwrap(),
            pair_force(&fine, &config).unwrap(),
        );
        assert!(
            (a / b - 1.0).abs() < grancasimir::theory::casimir::TABLE_TOLERANCE,
            "phi {phi}, L {box_side}: {a} {b}"
        );
    }
}

#[test]
fn state_overrides_reach_the_force() {
    let file = ConfigFile::load(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/configs/reference.toml"),
    )
    .unwrap();
    let point = file
        .state_point(StateOverrides::default(), (None, None))
        .unwrap();
    assert_eq!(point.packing_fraction(), 0.66);
    assert_eq!(point.restitution(), 0.8);
}

// ---- the real binary ----

fn stdout(args: &[&str]) -> String {
    let out = run_cli(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn temporary(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grancasimir-forces-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn cli_force_on_the_reference_pair() {
    let out = temporary("reference");
    let text = stdout(&[
        "force",
        "data/configs/reference.toml",
        "--geometry",
        "axis",
        "--out",
        out.to_str().unwrap(),
    ]);
    let csv = out.join("forces.csv");
    assert!(
        text.contains("F_AB > 0 repulsion") && text.contains("Cartesian force ON each intruder"),
        "{text}"
    );
    let a_line = text
        .lines()
        .find(|l| l.trim_start().starts_with("A "))
        .unwrap();
    let cells: Vec<&str> = a_line.split_whitespace().collect();
    let (f_x, f_y): (f64, f64) = (cells[4].parse().unwrap(), cells[5].parse().unwrap());
    assert!(
        (f_x / 0.0385 - 1.0).abs() < REFERENCE_RELATIVE && f_x > 0.0,
        "{a_line}"
    );
    assert!(f_y.abs() < 1e-7, "{a_line}");
    assert!(text.contains("F_AB = -0.0385"), "{text}");
    assert!(text.contains("attraction"), "{text}");
    let written = std::fs::read_to_string(&csv).unwrap();
    let header = written.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(header, "intruder,x,y,radius,f_x,f_y,f_abs,angle_deg");
    assert!(
        written.contains("# conventions:") && written.contains("# model:"),
        "{written}"
    );
    let row = written.lines().find(|l| l.starts_with("A,")).unwrap();
    let f_x: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
    assert!((f_x / 0.0385 - 1.0).abs() < REFERENCE_RELATIVE, "{row}");
    assert_eq!(crate::csv_files::check_every_csv_in(&out), 1);
    // The folder now holds a file: reused only with --force, and then only grancasimir's own files are replaced.
    let again = run_cli(&[
        "force",
        "data/configs/reference.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let forced = [
        "force",
        "data/configs/reference.toml",
        "--out",
        out.to_str().unwrap(),
        "--force",
    ];
    assert!(run_cli(&forced).status.success());
    std::fs::write(&csv, "intruder\nmy own numbers\n").unwrap();
    let refused = run_cli(&forced);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("was not written by grancasimir"));
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        "intruder\nmy own numbers\n"
    );
}

#[test]
fn cli_force_default_rule_is_normal() {
    let text = stdout(&["force", "data/configs/reference.toml"]);
    assert!(text.contains("geometry=normal"), "{text}");
    // docs/theory.md section 6.5: normal F(0.66) = -0.01681 (independent cross-check, 1e-4).
    assert!(text.contains("F_AB = -0.0168"), "{text}");
}

#[test]
fn cli_model_flags() {
    let text = stdout(&[
        "force",
        "data/configs/reference.toml",
        "--geometry",
        "axis",
        "--model",
        "small-k",
        "--phi",
        "0.24",
    ]);
    assert!(text.contains("F_AB = +0.0205"), "{text}");
    let text = stdout(&[
        "force",
        "data/configs/reference.toml",
        "--geometry",
        "axis",
        "--no-subtract-equilibrium",
        "--normalisation",
        "literal",
    ]);
    assert!(
        text.contains("F_AB = -85.9") || text.contains("F_AB = -86.0"),
        "{text}"
    );
    let text = stdout(&[
        "force",
        "data/configs/reference.toml",
        "--geometry",
        "axis",
        "--kick-t-noise",
        "--mean-free-path",
        "thermal-speed",
    ]);
    assert!(
        text.contains("kick_t_noise=true") && text.contains("F_AB = -0.103"),
        "{text}"
    );
}

#[test]
fn cli_nonadditivity_and_sweep() {
    let text = stdout(&[
        "nonadditivity",
        "data/configs/triple-x.toml",
        "--geometry",
        "axis",
        "--target",
        "A",
    ]);
    assert!(
        text.contains("sum of pairs") && text.contains("nonadditivity e ="),
        "{text}"
    );
    let out = temporary("sweep");
    let csv = out.join("nonadditivity.csv");
    stdout(&[
        "nonadditivity",
        "data/configs/triple-x.toml",
        "--geometry",
        "axis",
        "--target",
        "A",
        "--sweep-x",
        "C",
        "--from",
        "5",
        "--to",
        "55",
        "--points",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let written = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = written.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows[0], "x_C,full_x,full_y,pair_sum_x,pair_sum_y,e");
    assert_eq!(rows.len(), 4);
    assert_eq!(crate::csv_files::check_every_csv_in(&out), 1);
    // --format csv and json on standard output.
    let triple = [
        "nonadditivity",
        "data/configs/triple-x.toml",
        "--target",
        "A",
    ];
    let csv_text = stdout(&[&triple[..], &["--format", "csv"]].concat());
    let rows: Vec<&str> = csv_text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows[0], "term,f_x,f_y,f_abs");
    assert_eq!(rows.len(), 5, "full, two pairs, their sum: {csv_text}");
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&[&triple[..], &["--format", "json"]].concat())).unwrap();
    assert!(
        json["result"]["comparison"]["deviation"].as_f64().unwrap() > 0.0,
        "{json}"
    );
    let out = run_cli(&[
        "nonadditivity",
        "data/configs/triple-x.toml",
        "--geometry",
        "axis",
        "--target",
        "Z",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no intruder of that name"));
}

/// Run `force` on a TOML text that must fail; return stderr.
fn failing(name: &str, toml: &str) -> String {
    let path = temporary(name);
    std::fs::write(&path, toml).unwrap();
    let out = run_cli(&["force", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{name} should fail");
    String::from_utf8(out.stderr).unwrap()
}

const STATE: &str = "phi = 0.4\nalpha = 0.8\n";

#[test]
fn cli_rejects_bad_configurations_with_clear_messages() {
    let intruder =
        |x: f64, y: f64, r: f64| format!("[[intruder]]\nx = {x}\ny = {y}\nradius = {r}\n");
    let e = failing(
        "overlap.toml",
        &format!(
            "{STATE}box_side = 200.0\n{}{}",
            intruder(85.0, 100.0, 10.0),
            intruder(100.0, 100.0, 10.0)
        ),
    );
    assert!(e.contains("intruders A and B overlap"), "{e}");
    let e = failing(
        "outside.toml",
        &format!("{STATE}box_side = 200.0\n{}", intruder(250.0, 100.0, 10.0)),
    );
    assert!(
        e.contains("intruder A x") && e.contains("inside the box"),
        "{e}"
    );
    let e = failing(
        "radius.toml",
        &format!("{STATE}box_side = 200.0\n{}", intruder(85.0, 100.0, 0.0)),
    );
    assert!(
        e.contains("intruder A radius") && e.contains("radius > 0"),
        "{e}"
    );
    let e = failing(
        "no-box.toml",
        &format!("{STATE}{}", intruder(85.0, 100.0, 10.0)),
    );
    assert!(e.contains("box_side"), "{e}");
    let e = failing(
        "no-x.toml",
        &format!("{STATE}box_side = 200.0\n[[intruder]]\ny = 100.0\nradius = 10.0\n"),
    );
    assert!(e.contains("missing field `x`"), "{e}");
    let e = failing("empty.toml", &format!("{STATE}box_side = 200.0\n"));
    assert!(e.contains("no `[[intruder]]`"), "{e}");
    let e = failing(
        "no-phi.toml",
        &format!(
            "alpha = 0.8\nbox_side = 200.0\n{}",
            intruder(85.0, 100.0, 10.0)
        ),
    );
    assert!(e.contains("phi"), "{e}");
}

#[test]
fn cli_warns_in_the_depletion_regime() {
    let path = temporary("close.toml");
    std::fs::write(
        &path,
        format!(
            "{STATE}box_side = 200.0\n[[intruder]]\nx = 88.0\ny = 100.0\nradius = 10.0\n[[intruder]]\nx = 112.0\ny = 100.0\nradius = 10.0\n"
        ),
    )
    .unwrap();
    let folder = temporary("close");
    let csv = folder.join("forces.csv");
    let out = run_cli(&[
        "force",
        path.to_str().unwrap(),
        "--out",
        folder.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("warning: intruders A and B are 24.000 apart"));
    assert!(std::fs::read_to_string(&csv)
        .unwrap()
        .contains("# warning: intruders A and B"));
}

/// The surface quadrature (48 nodes on an undivided surface, fewer on shorter segments) against 256 nodes.
const SURFACE_QUADRATURE: f64 = 1e-8;

#[test]
fn surface_quadrature_is_converged() {
    let point = StatePoint::new(0.3, 0.8).unwrap();
    let fluid = DrivenFluid::new(&point, &axis()).unwrap();
    let many = TableSettings {
        surface_nodes: 256,
        ..Default::default()
    };
    let fine = PressureTable::with_settings(&fluid, 200.0, many).unwrap();
    let default = PressureTable::new(&fluid, 200.0).unwrap();
    let c = scattered();
    let (f_fine, f_default) = (fine.forces(&c).unwrap(), default.forces(&c).unwrap());
    let scale = f_fine.iter().map(|f| f.magnitude()).fold(0.0, f64::max);
    for (a, b) in f_default.iter().zip(&f_fine) {
        for axis in 0..2 {
            assert!(
                (a.force[axis] - b.force[axis]).abs() < SURFACE_QUADRATURE * scale,
                "{a:?} {b:?}"
            );
        }
    }
    let ratio =
        pair_force(&default, &reference()).unwrap() / pair_force(&fine, &reference()).unwrap();
    assert!((ratio - 1.0).abs() < SURFACE_QUADRATURE, "{ratio}");
}

/// `force --structure RUN` puts an md run's measured S_nn, S_nT into g(k): a short intruder-free run at
/// phi = 0.24 gives a repulsion of the theory's size with an error, and a run at another phi is refused.
#[test]
fn force_with_measured_structure_factors_gives_the_pair_force_with_an_error() {
    let dir = std::env::temp_dir().join(format!(
        "grancasimir-force-structure-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("bulk.toml");
    std::fs::write(
        &config,
        "phi = 0.24\nalpha = 0.8\nbox_side = 80.0\n[md]\nintervals = 20\ntau = 20\nwarmup = 30\nmax_mode = 4\n",
    )
    .unwrap();
    let run = dir.join("run");
    let md = run_cli(&[
        "md",
        config.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(
        md.status.success(),
        "{}",
        String::from_utf8_lossy(&md.stderr)
    );
    let force = run_cli(&[
        "force",
        "data/configs/reference.toml",
        "--phi",
        "0.24",
        "--structure",
        run.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&force.stdout);
    assert!(
        force.status.success(),
        "{}",
        String::from_utf8_lossy(&force.stderr)
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("pair force"))
        .unwrap();
    let words: Vec<&str> = line.split_whitespace().collect();
    let value: f64 = words[4].parse().unwrap();
    let error: f64 = words[words.iter().position(|w| *w == "+-").unwrap() + 1]
        .parse()
        .unwrap();
    // The theory gives +0.0063 T_0/r; the MD's S(k) raise it (data/validation/structure/NOTES.md).
    assert!(value > 0.003 && value < 0.03, "{line}");
    assert!(error > 0.0 && error < value, "{line}");
    assert!(stdout.contains("measured by the md run"), "{stdout}");
    // The reference file's phi = 0.66 is not the run's.
    let refused = run_cli(&[
        "force",
        "data/configs/reference.toml",
        "--structure",
        run.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("--structure") && stderr.contains("phi = 0.24"),
        "{stderr}"
    );
    // A folder that is no md run.
    let empty = run_cli(&[
        "force",
        "data/configs/reference.toml",
        "--phi",
        "0.24",
        "--structure",
        dir.to_str().unwrap(),
    ]);
    assert!(!empty.status.success());
    assert!(String::from_utf8_lossy(&empty.stderr).contains("summary.json"));
    let _ = std::fs::remove_dir_all(dir);
}

/// `--format csv|json` on `state` and `force`: CSV that loads with one field count and numeric values, and JSON
/// with the same numbers as the table.
#[test]
fn state_and_force_print_csv_and_json() {
    let dir = std::env::temp_dir().join(format!("grancasimir-format-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let state = run_cli(&["state", "--phi", "0.66", "--format", "csv"]);
    assert!(state.status.success());
    let csv = dir.join("state.csv");
    std::fs::write(&csv, &state.stdout).unwrap();
    crate::csv_files::check_csv(&csv).unwrap();
    let text = String::from_utf8_lossy(&state.stdout);
    assert!(text.contains("\npacking_fraction,0.66\n"), "{text}");
    assert!(text.contains("transport.shear_viscosity,"), "{text}");
    let json = run_cli(&["state", "--phi", "0.66", "--format", "json"]);
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(value["packing_fraction"], 0.66);
    let force = run_cli(&["force", "data/configs/reference.toml", "--format", "json"]);
    assert!(force.status.success());
    let value: serde_json::Value = serde_json::from_slice(&force.stdout).unwrap();
    let pair = value["pair_force"].as_f64().unwrap();
    assert!((pair + 0.0168).abs() < 1e-4, "{pair}");
    assert_eq!(value["forces"].as_array().unwrap().len(), 2);
    let force_csv = run_cli(&["force", "data/configs/reference.toml", "--format", "csv"]);
    let path = dir.join("force.csv");
    std::fs::write(&path, &force_csv.stdout).unwrap();
    crate::csv_files::check_csv(&path).unwrap();
    let _ = std::fs::remove_dir_all(dir);
}

/// `force --structure` on a folder that holds no finished md run names the flag and says what is missing (it
/// called the absent summary.json a checkpoint before).
#[test]
fn structure_from_a_folder_without_a_finished_run_names_the_flag() {
    let dir = std::env::temp_dir().join(format!("gc-structure-norun-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let o = run_cli(&[
        "-q",
        "force",
        "data/configs/reference.toml",
        "--structure",
        dir.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("`--structure`") && e.contains("no summary.json"),
        "{e}"
    );
    assert!(!e.contains("checkpoint"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Flags that only mean something with another one are refused without it, instead of being ignored without a
/// word: the sweep's `--from`, `--to` and `--points` of `nonadditivity` need `--sweep-x`, and `structure --k`
/// replaces the log grid, so it takes no `--k-min`, `--k-max` or `--points`.
#[test]
fn flags_that_would_be_ignored_are_refused() {
    for (args, says) in [
        (
            &[
                "nonadditivity",
                "data/configs/triple-x.toml",
                "--target",
                "A",
                "--points",
                "5",
            ][..],
            "--sweep-x",
        ),
        (
            &[
                "nonadditivity",
                "data/configs/triple-x.toml",
                "--target",
                "A",
                "--from",
                "5",
                "--to",
                "9",
            ][..],
            "--sweep-x",
        ),
        (
            &["structure", "--phi", "0.3", "--k", "0.1", "--points", "3"][..],
            "cannot be used with",
        ),
        (
            &["structure", "--phi", "0.3", "--k", "0.1", "--k-min", "0.01"][..],
            "cannot be used with",
        ),
    ] {
        let o = run_cli(args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
    }
}

/// The ends of a `nonadditivity` sweep are coordinates of the box: outside `[0, L)` they are refused before any
/// folder is made (they were wrapped, and printed as given).
#[test]
fn sweep_ends_outside_the_box_are_refused() {
    let out = std::env::temp_dir().join(format!("gc-sweep-ends-{}", std::process::id()));
    for (from, to, named) in [
        ("-50", "55", "`--from` = -50"),
        ("5", "1e9", "`--to` = 1e9"),
    ] {
        let o = run_cli(&[
            "-q",
            "nonadditivity",
            "data/configs/triple-x.toml",
            "--target",
            "A",
            "--sweep-x",
            "C",
            "--from",
            from,
            "--to",
            to,
            "--points",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(named) && e.contains("box_side = 200"), "{e}");
        assert!(!out.exists());
    }
}
