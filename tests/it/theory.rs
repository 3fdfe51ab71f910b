//! Integration tests: theory (docs/theory.md sections 2-5 and 7.1-7.3) through the public API and the binary.

use grancasimir::theory::{critical_packing_fraction, DrivenFluid, ModelOptions};
use grancasimir::StatePoint;

/// Reference values of docs/theory.md section 7 are given to 4-5 digits: "about 1e-3 relative".
const REFERENCE_TOLERANCE: f64 = 1e-3;
/// Closed forms versus the Lyapunov route (section 7.1): 1e-10 relative.
const SOLVER_AGREEMENT: f64 = 1e-10;
/// Elastic-limit identities (section 7.1): exact up to rounding in a few dozen flops.
const ELASTIC_TOLERANCE: f64 = 1e-12;

fn fluid(phi: f64, alpha: f64) -> DrivenFluid {
    DrivenFluid::new(
        &StatePoint::new(phi, alpha).unwrap(),
        &ModelOptions::default(),
    )
    .unwrap()
}

fn fluid_with(phi: f64, alpha: f64, options: ModelOptions) -> DrivenFluid {
    DrivenFluid::new(&StatePoint::new(phi, alpha).unwrap(), &options).unwrap()
}

/// The closed forms of section 4.5 against the generic Lyapunov solver at 21 wavenumbers from 1e-3 to 10.
fn assert_closed_forms_match_lyapunov(f: &DrivenFluid) {
    for i in 0..=20 {
        let k = 1e-3 * 10f64.powf(4.0 * i as f64 / 20.0);
        let (a, b) = (
            f.structure_factors(k),
            f.structure_factors_lyapunov(k).unwrap(),
        );
        for (x, y, name) in [
            (a.s_nn, b.s_nn, "s_nn"),
            (a.s_nt, b.s_nt, "s_nt"),
            (a.s_tt, b.s_tt, "s_tt"),
            (a.s_par, b.s_par, "s_par"),
        ] {
            assert_rel(x, y, SOLVER_AGREEMENT, name);
        }
    }
}

fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let rel = (actual - expected).abs() / expected.abs();
    assert!(
        rel <= tolerance,
        "{what}: got {actual}, expected {expected} (relative error {rel:.3e} > {tolerance:.1e})"
    );
}

/// Absolute tolerance for reference entries printed with few significant digits (e.g. -1.529e-4 with 4 digits
/// but a value that is itself a small remainder): half a unit in the last printed digit.
fn assert_printed(actual: f64, expected: f64, last_digit: f64, what: &str) {
    let tol = (REFERENCE_TOLERANCE * expected.abs()).max(0.5 * last_digit);
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual}, expected {expected} (tolerance {tol:.2e})"
    );
}

#[test]
fn state_table_reference_values() {
    // docs/theory.md section 7.2, alpha = 0.8:
    // phi, n, chi, g_n, omega, l*, Z, f', n f'', nu, nu_l, D_T, g_eq
    let rows: [[f64; 13]; 4] = [
        [
            0.24, 0.07639, 1.5495, 1.5143, 0.8393, 1.4934, 1.7438, 2.8700, 3.3523, 2.6622, 3.5014,
            12.406, 0.5840,
        ],
        [
            0.40, 0.12732, 2.2917, 2.1212, 2.0687, 0.6058, 2.8333, 6.7222, 15.741, 2.8102, 4.8789,
            12.975, 1.1708,
        ],
        [
            0.57, 0.18144, 4.0596, 3.3189, 5.2221, 0.2400, 5.6280, 20.988, 92.824, 4.7141, 9.9362,
            20.534, 2.2114,
        ],
        [
            0.66, 0.21008, 6.1527, 4.4764, 9.1642, 0.1368, 9.1215, 45.477, 287.196, 7.3768, 16.541,
            31.113, 3.1576,
        ],
    ];
    let names = [
        "n", "chi", "g_n", "omega", "l*", "Z", "f'", "n f''", "nu", "nu_l", "D_T", "g_eq",
    ];
    for row in rows {
        let t = fluid(row[0], 0.8).table();
        let got = [
            t.number_density,
            t.contact_value,
            t.collision_density_exponent,
            t.collision_frequency,
            t.mean_free_path,
            t.compressibility_factor,
            t.first_derivative,
            t.density_times_second_derivative,
            t.transport.kinematic_viscosity,
            t.transport.longitudinal_viscosity,
            t.transport.thermal_diffusivity,
            t.equilibrium_plateau,
        ];
        for (i, name) in names.iter().enumerate() {
            assert_rel(
                got[i],
                row[i + 1],
                REFERENCE_TOLERANCE,
                &format!("{name} at phi = {}", row[0]),
            );
        }
    }
    // gamma_0 omega (section 7.2) and xi_perp (section 4.3).
    assert_rel(
        fluid(0.24, 0.8).cooling_rate(),
        0.07553,
        REFERENCE_TOLERANCE,
        "gamma_0 omega at 0.24",
    );
    assert_rel(
        fluid(0.66, 0.8).cooling_rate(),
        0.8248,
        REFERENCE_TOLERANCE,
        "gamma_0 omega at 0.66",
    );
    assert_rel(
        fluid(0.24, 0.8).table().transverse_correlation_length,
        5.94,
        1e-3,
        "xi_perp at 0.24",
    );
    assert_rel(
        fluid(0.66, 0.8).table().transverse_correlation_length,
        2.99,
        2e-3,
        "xi_perp at 0.66",
    );
    assert_eq!(fluid(0.24, 0.8).cutoff_length(), 2.0);
}

#[test]
fn mean_field_temperature_from_driving_strength() {
    // docs/theory.md section 2: xi = 1, phi = 0.66, alpha = 0.8 gives T_0 = 0.71629.
    let point = StatePoint::new(0.66, 0.8)
        .unwrap()
        .with_driving_strength(1.0)
        .unwrap();
    let f = DrivenFluid::new(&point, &ModelOptions::default()).unwrap();
    assert_rel(f.temperature(), 0.71629, 1e-5, "T_0");
    assert_rel(f.table().driving_strength, 1.0, 1e-12, "xi round trip");
}

/// Section 7.3 tables: k, S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T, g/T, g_ex/T.
const TABLE_024: [[f64; 8]; 6] = [
    [
        0.01, 27.69, -27.638, 28.039, 31.278, 284.73, -32.908, -33.492,
    ],
    [
        0.03, 3.2121, -2.9317, 3.1441, 4.1064, 32.525, -3.0303, -3.6143,
    ],
    [
        0.10, 0.5653, -0.25540, 0.71812, 1.1771, 3.8373, 0.21455, -0.36947,
    ],
    [
        0.30, 0.4084, -0.048992, 0.87550, 1.0868, 1.3153, 0.54400, -0.040021,
    ],
    [
        1.00, 0.3588, -0.006101, 0.98286, 1.0191, 1.0284, 0.58387, -1.529e-4,
    ],
    [
        3.00, 0.3497, -0.000710, 0.99799, 1.0024, 1.0032, 0.58409, 6.64e-5,
    ],
];
const TABLE_066: [[f64; 8]; 6] = [
    [
        0.01, 7.3971, -22.020, 65.876, 135.53, 1119.1, 60.793, 57.635,
    ],
    [
        0.03, 0.83213, -2.4289, 7.4209, 15.687, 125.23, 9.0320, 5.8744,
    ],
    [
        0.10, 0.088737, -0.21006, 0.89818, 2.1194, 12.181, 3.1896, 0.031974,
    ],
    [
        0.30, 0.030659, -0.029618, 0.69369, 1.1241, 2.2423, 3.0556, -0.10201,
    ],
    [
        1.00, 0.023716, -0.004530, 0.93356, 1.0372, 1.1118, 3.1995, 0.041918,
    ],
    [
        3.00, 0.022221, -0.000570, 0.99136, 1.0053, 1.0124, 3.1650, 0.0073785,
    ],
];

fn check_structure_table(phi: f64, table: &[[f64; 8]; 6]) {
    let f = fluid(phi, 0.8);
    let (n, t) = (f.table().number_density, f.temperature());
    let names = [
        "S_nn/n",
        "S_nT/T",
        "S_TT n/T^2",
        "S_par/T",
        "S_perp/T",
        "g/T",
        "g_ex/T",
    ];
    for row in table {
        let k = row[0];
        let s = f.structure_factors(k);
        let got = [
            s.s_nn / n,
            s.s_nt / t,
            s.s_tt * n / (t * t),
            s.s_par / t,
            s.s_perp / t,
            f.integrand(k) / t,
            f.excess_integrand(k) / t,
        ];
        for (i, name) in names.iter().enumerate() {
            let expected = row[i + 1];
            // The last printed digit of small remainders (g_ex at large k, S_nT at k = 3) sets the tolerance.
            let digits = if expected.abs() < 1e-2 { 1e-6 } else { 0.0 };
            let what = format!("{name} at phi = {phi}, k = {k}");
            assert_printed(got[i], expected, digits, &what);
        }
    }
}

#[test]
fn structure_factor_reference_table_phi_024() {
    check_structure_table(0.24, &TABLE_024);
}

#[test]
fn structure_factor_reference_table_phi_066() {
    check_structure_table(0.66, &TABLE_066);
}

#[test]
fn amplitudes_reference_values() {
    // docs/theory.md section 5.3.
    for (phi, s2, g2) in [
        (0.24, 2.1062e-4, -3.3667e-3),
        (0.40, 3.3036e-4, -4.2443e-3),
        (0.66, 1.5517e-4, 5.8233e-3),
    ] {
        let f = fluid(phi, 0.8);
        assert_rel(
            f.density_amplitude(),
            s2,
            REFERENCE_TOLERANCE,
            &format!("S2 at {phi}"),
        );
        assert_rel(
            f.integrand_amplitude(),
            g2,
            REFERENCE_TOLERANCE,
            &format!("G2 at {phi}"),
        );
    }
    // 0.57 is near phi*, G2 is printed to 3 digits.
    let f = fluid(0.57, 0.8);
    assert_rel(
        f.density_amplitude(),
        2.4230e-4,
        REFERENCE_TOLERANCE,
        "S2 at 0.57",
    );
    assert!(
        (f.integrand_amplitude() - -3.52e-5).abs() < 0.01e-5,
        "G2 at 0.57: {}",
        f.integrand_amplitude()
    );
}

#[test]
fn critical_packing_fraction_is_0_5707() {
    let phi_star = critical_packing_fraction().unwrap();
    assert!((phi_star - 0.5707).abs() < 1e-4, "phi* = {phi_star}");
}

/// The pair force `F_AB` that `grancasimir ARGS` prints (its "pair force F_AB = " line), for a command that must
/// succeed.
fn cli_pair_force(args: &[&str]) -> f64 {
    let out = crate::common::run_cli(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let line = text
        .lines()
        .find(|l| l.starts_with("pair force F_AB = "))
        .unwrap();
    line["pair force F_AB = ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// The equation-of-state switch (docs/theory.md sections 2.1 and 9.12): Luding's phi* and the reference pair at
/// phi = 0.66 under both covariant and axis rules; Henderson stays the default.
#[test]
fn luding_equation_of_state_moves_phi_star_and_the_reference_force() {
    use crate::common::run_cli;
    use grancasimir::theory::{critical_packing_fraction_of, EquationOfStateModel};
    let phi_star = critical_packing_fraction_of(EquationOfStateModel::Luding).unwrap();
    assert!((phi_star - 0.5958).abs() < 1e-4, "phi* = {phi_star}");
    assert_eq!(
        ModelOptions::default().equation_of_state,
        EquationOfStateModel::Henderson
    );
    let pair = |eos: &str, rule: &str| -> f64 {
        cli_pair_force(&[
            "force",
            "data/configs/reference.toml",
            "--eos",
            eos,
            "--geometry",
            rule,
        ])
    };
    // Quadrature and interpolation tolerance of the reference values (docs/theory.md section 7).
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-3;
    assert!(
        close(pair("luding", "normal"), -0.0057222),
        "{}",
        pair("luding", "normal")
    );
    assert!(
        close(pair("luding", "axis"), -0.0101355),
        "{}",
        pair("luding", "axis")
    );
    assert!(close(pair("henderson", "axis"), -0.0385252));
    // The state table follows the chosen chi: Z at phi = 0.659734 is Luding's 8.88609.
    let state = run_cli(&[
        "state", "--phi", "0.659734", "--eos", "luding", "--format", "json",
    ]);
    let json: serde_json::Value = serde_json::from_slice(&state.stdout).unwrap();
    let z = json["compressibility_factor"].as_f64().unwrap();
    assert!((z - 8.88609).abs() < 1e-5, "{json}");
}

#[test]
fn closed_forms_match_lyapunov_solver() {
    let mut worst = 0.0_f64;
    for &phi in &[0.1, 0.24, 0.4, 0.57, 0.66] {
        for &alpha in &[0.5, 0.8, 0.95, 1.0] {
            for &kick in &[false, true] {
                let options = ModelOptions {
                    kick_temperature_noise: kick,
                    ..Default::default()
                };
                let f = fluid_with(phi, alpha, options);
                for i in 0..=40 {
                    let k = 1e-3 * 10f64.powf(4.0 * i as f64 / 40.0);
                    let a = f.structure_factors(k);
                    let b = f.structure_factors_lyapunov(k).unwrap();
                    for (x, y, name) in [
                        (a.s_nn, b.s_nn, "s_nn"),
                        (a.s_nt, b.s_nt, "s_nt"),
                        (a.s_tt, b.s_tt, "s_tt"),
                        (a.s_par, b.s_par, "s_par"),
                        (a.s_perp, b.s_perp, "s_perp"),
                    ] {
                        // At alpha = 1, S_nT is zero: compare against the scale T.
                        let scale = if name == "s_nt" {
                            y.abs().max(f.temperature() * 1e-3)
                        } else {
                            y.abs()
                        };
                        let rel = (x - y).abs() / scale;
                        worst = worst.max(rel);
                        assert!(
                            rel < SOLVER_AGREEMENT,
                            "{name} phi={phi} alpha={alpha} kick={kick} k={k}: {x} vs {y} ({rel:.2e})"
                        );
                    }
                }
            }
        }
    }
    eprintln!("closed forms vs Lyapunov: worst relative difference {worst:.3e}");
    assert!(worst < SOLVER_AGREEMENT);
}

#[test]
fn elastic_limit_is_equilibrium() {
    for &phi in &[0.1, 0.24, 0.5, 0.66] {
        for &t in &[1.0, 2.5] {
            let point = StatePoint::new(phi, 1.0)
                .unwrap()
                .with_temperature(t)
                .unwrap();
            let f = DrivenFluid::new(&point, &ModelOptions::default()).unwrap();
            let eos = f.equation_of_state();
            let n = eos.number_density;
            for &k in &[1e-3, 0.1, 1.0, 10.0] {
                let s = f.structure_factors(k);
                assert!((s.s_nn * eos.first_derivative / n - 1.0).abs() < ELASTIC_TOLERANCE);
                assert!((s.s_tt * n / (t * t) - 1.0).abs() < ELASTIC_TOLERANCE);
                assert!((s.s_nt / t).abs() < ELASTIC_TOLERANCE);
                assert!((s.s_par / t - 1.0).abs() < ELASTIC_TOLERANCE);
                assert!((s.s_perp / t - 1.0).abs() < ELASTIC_TOLERANCE);
                assert!(f.excess_integrand(k).abs() < ELASTIC_TOLERANCE * f.equilibrium_plateau());
            }
            assert_eq!(f.density_amplitude(), 0.0);
        }
    }
}

#[test]
fn small_k_slaving_limits() {
    // docs/theory.md section 4.6. Corrections are O((k/k_a)^2) with k_a ~ 0.09 at alpha = 0.8; at k = 1e-5
    // that is ~1e-8, so 1e-6 relative is a safe stated tolerance.
    const SLAVING_TOLERANCE: f64 = 1e-6;
    let k = 1e-5;
    for &phi in &[0.24, 0.4, 0.66] {
        for &kick in &[false, true] {
            let options = ModelOptions {
                kick_temperature_noise: kick,
                ..Default::default()
            };
            let f = fluid_with(phi, 0.8, options);
            let eos = *f.equation_of_state();
            let (n, t, g_n) = (
                eos.number_density,
                f.temperature(),
                eos.collision_density_exponent,
            );
            let s = f.structure_factors(k);
            let slave = 2.0 * g_n * t / (3.0 * n);
            assert_rel(s.s_nt / s.s_nn, -slave, SLAVING_TOLERANCE, "S_nT/S_nn");
            assert_rel(
                s.s_tt / s.s_nn,
                slave * slave,
                SLAVING_TOLERANCE,
                "S_TT/S_nn",
            );
            let c_eff2 =
                t * (eos.first_derivative - (2.0 / 3.0) * g_n * eos.pressure_over_temperature / n);
            assert_rel(s.s_par, c_eff2 * s.s_nn / n, SLAVING_TOLERANCE, "S_par");
            assert_rel(
                k * k * s.s_nn,
                f.density_amplitude(),
                SLAVING_TOLERANCE,
                "k^2 S_nn",
            );
            assert_rel(
                k * k * f.integrand(k),
                f.integrand_amplitude(),
                1e-4,
                "k^2 g",
            );
        }
    }
    // Section 7.1: closed-form S2 matches the solver at k = 1e-3 to 5 digits.
    let f = fluid(0.66, 0.8);
    let s = f.structure_factors_lyapunov(1e-3).unwrap();
    assert_rel(
        1e-6 * s.s_nn,
        f.density_amplitude(),
        1e-3,
        "k^2 S_nn at 1e-3 (solver)",
    );
}

#[test]
fn transport_scaling_changes_only_the_scaled_coefficient() {
    let f = fluid(0.66, 0.8);
    let g = f.with_transport_scaling(1.0, 1.2, 0.8).unwrap();
    assert_rel(
        g.transport().longitudinal_viscosity,
        1.2 * f.transport().longitudinal_viscosity,
        1e-15,
        "nu_l",
    );
    assert_rel(
        g.transport().thermal_diffusivity,
        0.8 * f.transport().thermal_diffusivity,
        1e-15,
        "D_T",
    );
    assert_eq!(
        g.transport().kinematic_viscosity,
        f.transport().kinematic_viscosity
    );
    assert!(f.with_transport_scaling(0.0, 1.0, 1.0).is_err());
    // The identity scaling reproduces the default exactly.
    let h = f.with_transport_scaling(1.0, 1.0, 1.0).unwrap();
    assert_eq!(h.excess_integrand(0.1), f.excess_integrand(0.1));
}

#[test]
fn sonine_and_mean_free_path_switches() {
    use grancasimir::theory::MeanFreePath;
    // Section 2: at alpha = 0.8, 1 + 3 a_2/16 = 0.9975.
    let options = ModelOptions {
        sonine_correction: true,
        ..Default::default()
    };
    let f = fluid_with(0.66, 0.8, options);
    assert_rel(f.table().sonine_factor, 0.9975, 1e-4, "Sonine factor");
    assert_rel(
        f.cooling_rate(),
        0.8248 * f.table().sonine_factor,
        REFERENCE_TOLERANCE,
        "Sonine cooling",
    );
    // l_0 is 12.8 % larger than l*.
    let options = ModelOptions {
        mean_free_path: MeanFreePath::ThermalSpeed,
        ..Default::default()
    };
    let g = fluid_with(0.24, 0.8, options);
    assert_rel(
        g.mean_free_path() / fluid(0.24, 0.8).mean_free_path(),
        2.0 / std::f64::consts::PI.sqrt(),
        1e-12,
        "l_0/l*",
    );
    // phi = 0.10: r* = l* = 4.70 r (section 7.4).
    assert_rel(fluid(0.10, 0.8).cutoff_length(), 4.70, 2e-3, "r* at 0.10");
}

// ---------------------------------------------------------------------------------------------------------------
// The real binary: bad input gives a clear message and a non-zero exit; the acceptance numbers.

mod cli {
    use crate::common::run_cli;

    fn stderr_of(args: &[&str]) -> String {
        let out = run_cli(args);
        assert!(!out.status.success(), "{args:?} should fail");
        String::from_utf8_lossy(&out.stderr).into_owned()
    }

    fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("grancasimir-theory-it-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// The data row of a single-k structure CSV, by column name.
    fn structure_row(args: &[&str]) -> std::collections::HashMap<String, f64> {
        let out = run_cli(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(
            header,
            ["phi", "k", "s_nn", "s_nt", "s_tt", "s_par", "s_perp", "g", "g_ex"]
        );
        let values: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        header.iter().map(|h| h.to_string()).zip(values).collect()
    }

    #[test]
    fn structure_acceptance_numbers() {
        let n066 = 0.66 / std::f64::consts::PI;
        let row = structure_row(&["structure", "--phi", "0.66", "--alpha", "0.8", "--k", "0.1"]);
        let s_nn_over_n = row["s_nn"] / n066;
        assert!(
            (s_nn_over_n / 0.088737 - 1.0).abs() < 1e-3,
            "s_nn/n = {s_nn_over_n}"
        );
        let row = structure_row(&["structure", "--phi", "0.24", "--k", "0.01"]);
        assert!(
            (row["s_nt"] / -27.638 - 1.0).abs() < 1e-3,
            "s_nt/T = {}",
            row["s_nt"]
        );
    }

    #[test]
    fn structure_prints_normalised_values_for_short_lists() {
        let out = run_cli(&["structure", "--phi", "0.66", "--alpha", "0.8", "--k", "0.1"]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("# normalised: 0.1, 0.088737,"), "{text}");
    }

    #[test]
    fn config_file_gives_the_same_state_and_flags_override() {
        let path = temp_file(
            "state.toml",
            "phi = 0.24\nalpha = 0.8\nk = [0.01]\n[model]\nkick_t_noise = false\n",
        );
        let p = path.to_str().unwrap();
        let from_file = structure_row(&["structure", "--config", p]);
        assert!((from_file["s_nt"] / -27.638 - 1.0).abs() < 1e-3);
        let overridden =
            structure_row(&["structure", "--config", p, "--phi", "0.66", "--k", "0.1"]);
        assert!((overridden["s_nn"] / (0.66 / std::f64::consts::PI) / 0.088737 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn state_prints_the_table() {
        let out = run_cli(&["state", "--phi", "0.66", "--alpha", "0.8"]);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        for needle in [
            "chi", "g_n", "omega", "l*", "f'", "n f''", "nu_l", "D_T", "g_eq", "T_0", "xi", "S2",
            "G2", "287.19",
        ] {
            assert!(text.contains(needle), "missing {needle} in\n{text}");
        }
        let out = run_cli(&["state", "--phi", "0.75", "--alpha", "0.8"]);
        assert!(out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("warning"));
    }

    #[test]
    fn bad_packing_fraction() {
        let e = stderr_of(&["state", "--phi", "1.2", "--alpha", "0.8"]);
        assert!(
            e.contains("phi") && e.contains("1.2") && e.contains("0 < phi < 0.9069"),
            "{e}"
        );
    }

    #[test]
    fn bad_restitution() {
        let e = stderr_of(&["state", "--phi", "0.5", "--alpha", "0"]);
        assert!(e.contains("alpha") && e.contains("0 < alpha <= 1"), "{e}");
    }

    #[test]
    fn negative_wavenumber() {
        let e = stderr_of(&["structure", "--phi", "0.5", "--k", "0.1,-0.5"]);
        assert!(
            e.contains("`--k`") && e.contains("-0.5") && e.contains("1e-9 <= k <= 1e6"),
            "{e}"
        );
    }

    #[test]
    fn unknown_config_key() {
        let path = temp_file("unknown.toml", "phi = 0.5\nalpah = 0.8\n");
        let e = stderr_of(&["state", "--config", path.to_str().unwrap()]);
        assert!(e.contains("alpah") && e.contains("unknown.toml"), "{e}");
    }

    #[test]
    fn malformed_config_file() {
        let path = temp_file("malformed.toml", "phi = = 0.5\n");
        let e = stderr_of(&["structure", "--config", path.to_str().unwrap()]);
        assert!(
            e.contains("malformed.toml") && e.contains("configuration file"),
            "{e}"
        );
    }

    #[test]
    fn structure_writes_csv_and_figure() {
        let dir =
            std::env::temp_dir().join(format!("grancasimir-structure-it-{}", std::process::id()));
        let csv = dir.join("sf");
        let png = dir.join("sf.png");
        let out = run_cli(&[
            "structure",
            "--phi",
            "0.24,0.66",
            "--points",
            "30",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            png.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // One long-format table: a header, then 30 rows for each phi, the phi column first.
        let text = std::fs::read_to_string(csv.join("structure.csv")).unwrap();
        assert!(text.starts_with("# grancasimir"));
        let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(rows.len(), 61);
        assert!(rows[0].starts_with("phi,k,s_nn"), "{}", rows[0]);
        assert!(rows[1].starts_with("0.24,") && rows[60].starts_with("0.66,"));
        assert_eq!(crate::csv_files::check_every_csv_in(&csv), 1);
        // A figure format that cannot be drawn is refused before anything is computed or written.
        let bad = run_cli(&["structure", "--phi", "0.24", "--plot", "s.jpg"]);
        assert_eq!(bad.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&bad.stderr).contains("s.jpg"));
        assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The driven inelastic transport sets (docs/theory.md sections 3.4 and 9.5): at alpha = 1 the dense set gives the
/// elastic structure factors (mu = 0, the rest equal to rounding); at alpha = 0.8 it carries mu into M_Tn and the
/// closed forms still match the generic Lyapunov solver; the default stays the elastic set.
#[test]
fn driven_transport_set_reduces_to_the_elastic_one_and_keeps_the_closed_forms() {
    use grancasimir::theory::TransportModel;
    assert_eq!(
        ModelOptions::default().transport,
        TransportModel::ElasticEnskog
    );
    let driven = ModelOptions {
        transport: TransportModel::GarzoChamorroVegaReyes,
        ..Default::default()
    };
    for phi in [0.24, 0.66] {
        let elastic = fluid(phi, 1.0);
        let inelastic = fluid_with(phi, 1.0, driven);
        assert_eq!(inelastic.transport().density_heat_conductivity, 0.0);
        for k in [1e-3, 0.03, 0.3, 3.0] {
            let (a, b) = (elastic.structure_factors(k), inelastic.structure_factors(k));
            for (x, y, name) in [
                (a.s_nn, b.s_nn, "s_nn"),
                (a.s_tt, b.s_tt, "s_tt"),
                (a.s_par, b.s_par, "s_par"),
                (a.s_perp, b.s_perp, "s_perp"),
            ] {
                assert_rel(y, x, ELASTIC_TOLERANCE, name);
            }
            assert!(b.s_nt.abs() < 1e-12, "s_nt = {}", b.s_nt);
        }
        let f = fluid_with(phi, 0.8, driven);
        assert!(f.transport().density_heat_conductivity > 0.0);
        // Without density_heat_flux mu is reported, not coupled (docs/theory.md 3.4): at large k the structure
        // factors still tend to local equilibrium, g_ex -> 0, as with the elastic set.
        let far = f.excess_integrand(100.0);
        assert!(far.abs() < 1e-4, "g_ex(k r = 100) = {far}");
        assert_closed_forms_match_lyapunov(&f);
    }
}

/// The density-gradient heat flux (docs/theory.md 3.4, switch `density_heat_flux`): with the driven set at
/// alpha = 0.8 it enters M_Tn = A + (mu/n) k^2, the closed forms still match the generic Lyapunov solver, the
/// structure factors tend to the slaved large-k limit S_nT = -(mu/n)/D_T S_nn (not local equilibrium), the
/// plateau g_eq follows that limit so that g_ex still vanishes at large k, and the k -> 0 amplitudes do not move;
/// with mu = 0 (alpha = 1, or the elastic set) the switch changes nothing.
#[test]
fn density_heat_flux_couples_mu_and_moves_the_plateau_to_the_large_k_limit() {
    use grancasimir::theory::TransportModel;
    assert!(!ModelOptions::default().density_heat_flux);
    let driven = ModelOptions {
        transport: TransportModel::GarzoChamorroVegaReyes,
        ..Default::default()
    };
    let coupled = ModelOptions {
        density_heat_flux: true,
        ..driven
    };
    for phi in [0.24, 0.66] {
        let (off, on) = (fluid_with(phi, 0.8, driven), fluid_with(phi, 0.8, coupled));
        let h = on.hydrodynamics();
        let mu = on.transport().density_heat_diffusivity;
        assert!(mu > 0.0);
        assert_eq!(h.density_heat_diffusivity, mu);
        assert_eq!(off.hydrodynamics().density_heat_diffusivity, 0.0);
        assert_closed_forms_match_lyapunov(&on);
        // Large k: the slaved limit, a plateau of S_nT that local equilibrium does not have.
        let (s_nn, s_nt) = h.large_k_limit().unwrap();
        let far = on.structure_factors(1e4);
        assert_rel(far.s_nn, s_nn, 1e-6, "s_nn(k r = 1e4)");
        assert_rel(far.s_nt, s_nt, 1e-6, "s_nt(k r = 1e4)");
        assert_rel(s_nt / s_nn, -mu / h.thermal_diffusivity, 1e-12, "S_nT/S_nn");
        let n = on.state_point().number_density();
        let f1 = on.equation_of_state().first_derivative;
        assert!(
            s_nn > n / f1 * 1.01,
            "S_nn plateau {s_nn} against n/f' = {}",
            n / f1
        );
        assert!(on.equilibrium_plateau() != off.equilibrium_plateau());
        for k in [30.0, 100.0] {
            let g = on.excess_integrand(k);
            assert!(
                g.abs() < 0.02 * on.equilibrium_plateau().abs(),
                "g_ex(k r = {k}) = {g}"
            );
        }
        assert!(on.excess_integrand(1e4).abs() < 1e-6 * on.equilibrium_plateau().abs());
        // D_T c1 <= (mu/n) c2 makes the state unstable at large k: a clear error, not a negative S_nn.
        let error = on
            .with_transport_scaling(1.0, 1.0, 0.05)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("density_heat_flux") && error.contains("unstable at large k"),
            "{error}"
        );
        // k -> 0 is untouched: mu k^2 vanishes there.
        assert_eq!(on.density_amplitude(), off.density_amplitude());
        assert_eq!(on.integrand_amplitude(), off.integrand_amplitude());
        // mu = 0: nothing changes.
        for (x, y) in [
            (fluid_with(phi, 1.0, driven), fluid_with(phi, 1.0, coupled)),
            (
                fluid(phi, 0.8),
                fluid_with(
                    phi,
                    0.8,
                    ModelOptions {
                        density_heat_flux: true,
                        ..Default::default()
                    },
                ),
            ),
        ] {
            assert_eq!(x.equilibrium_plateau(), y.equilibrium_plateau());
            for k in [1e-3, 0.03, 0.3, 3.0] {
                assert_eq!(x.structure_factors(k), y.structure_factors(k));
            }
        }
    }
}

/// `--density-heat-flux` through the binary: the force on the reference pair moves with the driven set, the
/// model line names the switch, and with the elastic set it changes nothing.
#[test]
fn density_heat_flux_switch_through_the_binary() {
    use crate::common::run_cli;
    let reference = "data/configs/reference.toml";
    let pair = |extra: &[&str]| {
        let mut args = vec!["force", reference];
        args.extend_from_slice(extra);
        cli_pair_force(&args)
    };
    assert_eq!(pair(&[]), pair(&["--density-heat-flux"]));
    let driven = pair(&["--transport", "garzo-chamorro-vega-reyes"]);
    let coupled = pair(&[
        "--transport",
        "garzo-chamorro-vega-reyes",
        "--density-heat-flux",
    ]);
    // docs/theory.md 9.13: the reference pair at phi = 0.66, +0.04036 without mu and +0.04516 with it.
    assert!((driven / 0.0403589 - 1.0).abs() < 1e-3, "{driven}");
    assert!((coupled / 0.0451617 - 1.0).abs() < 1e-3, "{coupled}");
    let model_line = |extra: &[&str]| {
        let mut args = vec!["force", reference];
        args.extend_from_slice(extra);
        let out = run_cli(&args);
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .find(|l| l.starts_with("model: "))
            .unwrap()
            .to_string()
    };
    let state = run_cli(&[
        "state",
        "--phi",
        "0.66",
        "--transport",
        "garzo-chamorro-vega-reyes",
        "--density-heat-flux",
    ]);
    assert!(String::from_utf8_lossy(&state.stdout).contains("plateau (large-k limit)"));
    assert!(!model_line(&[]).contains("density_heat_flux"));
    assert!(model_line(&["--density-heat-flux"]).ends_with(" density_heat_flux=true"));
}

/// The transport switch through the binary (docs/theory.md 9.5): `--transport` on `state` and `force`, mu in the
/// state table only for the inelastic sets, and a clear error for an unknown name.
#[test]
fn transport_switch_through_the_binary() {
    use crate::common::run_cli;
    let state = |set: &str| -> serde_json::Value {
        let out = run_cli(&[
            "state",
            "--phi",
            "0.66",
            "--transport",
            set,
            "--format",
            "json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let elastic = state("elastic-enskog");
    assert!(elastic["transport"]
        .get("density_heat_conductivity")
        .is_none());
    let driven = state("garzo-chamorro-vega-reyes");
    // docs/theory.md section 3.4 table (alpha = 0.8, phi = 0.66): D_T = 19.074, mu/n = 32.19.
    let d_t = driven["transport"]["thermal_diffusivity"].as_f64().unwrap();
    assert_rel(d_t, 19.0737, 1e-4, "D_T");
    let mu_n = driven["transport"]["density_heat_diffusivity"]
        .as_f64()
        .unwrap();
    assert_rel(mu_n, 32.1889, 1e-4, "mu/n");
    let pair = |set: &str| -> f64 {
        cli_pair_force(&["force", "data/configs/reference.toml", "--transport", set])
    };
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-3;
    assert!(close(pair("elastic-enskog"), -0.0168050));
    let driven_pair = pair("garzo-chamorro-vega-reyes");
    // docs/theory.md 9.5: F_AB of the reference pair at phi = 0.66 with the dense driven set (repulsive).
    assert!(close(driven_pair, 0.0403589), "{driven_pair}");
    let bad = run_cli(&["state", "--phi", "0.5", "--transport", "garzo"]);
    assert!(!bad.status.success());
    let message = String::from_utf8_lossy(&bad.stderr);
    assert!(
        message.contains("garzo-chamorro-vega-reyes") && message.contains("garzo"),
        "{message}"
    );
}

/// Units far from 1 that take a quantity past double precision are an error naming the units, never a table
/// or CSV with inf or NaN (a radius of 1e-50 at T_0 = 1e50 printed `S2 inf`; xi = 1e50 printed `inf` in s_tt).
#[test]
fn units_past_double_precision_are_named_errors_not_inf() {
    for args in [
        &[
            "state",
            "--phi",
            "0.3",
            "--temperature",
            "1e50",
            "--radius",
            "1e-50",
        ][..],
        &[
            "structure",
            "--phi",
            "0.3",
            "--alpha",
            "0.8",
            "--xi",
            "1e50",
            "--points",
            "3",
        ][..],
        &[
            "structure",
            "--phi",
            "0.01",
            "--alpha",
            "0.1",
            "--radius",
            "1e15",
            "--xi",
            "1e15",
            "--k",
            "1e6",
        ][..],
    ] {
        let o = crate::common::run_cli(args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains("double precision") && e.contains("radius / xi / temperature"),
            "{args:?}: {e}"
        );
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            !out.contains("inf") && !out.contains("NaN"),
            "{args:?}: {out}"
        );
    }
    // The elastic fluid's infinite transverse length is not an overflow.
    let o = crate::common::run_cli(&["state", "--phi", "0.3", "--alpha", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
