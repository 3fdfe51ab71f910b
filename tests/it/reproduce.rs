//! Integration tests: the curves of SSW12 Figs. 1b-4e (theory::maps::curves) against the reference values of
//! docs/theory.md section 7, and `reproduce --quick` through the real binary.

use crate::common::run_cli;
use grancasimir::config::ConfigFile;
use grancasimir::theory::maps::curves::{
    chain_curve, figure_1b_curves, fit_logarithm, force_against_box_side, force_against_distance,
    force_against_packing_fraction, force_against_temperature, paper_options, square_configuration,
    test_point_forces, triple_comparison, triple_x_configuration, triple_y_configuration,
};
use grancasimir::theory::maps::models::ReferencePairModel;
use grancasimir::Configuration;
use std::path::Path;

/// theory.md section 7.5 prints F to 4 decimals (e.g. .0141): half a unit in the last digit ...
const PRINTED_DIGITS: f64 = 0.5e-4;
/// ... on top of its stated accuracy of about 1e-3 relative (section 8, "set by quadrature and interpolation"):
/// F(0.24) = 0.016950 is printed as .0170.
const REFERENCE_RELATIVE: f64 = 1e-3;

fn close(value: f64, printed: f64) -> bool {
    (value - printed).abs() <= PRINTED_DIGITS + REFERENCE_RELATIVE * printed.abs()
}
/// Forces that vanish by symmetry (D_AB = L/2): a few ulps of the largest p_f difference.
const ZERO_FORCE: f64 = 1e-12;
/// F is linear in T_0 exactly (section 6.3): rounding of the table build only.
const LINEARITY: f64 = 1e-12;
/// "a ~ 0.011" (section 7.5) is a one-digit statement about a curved ln L: the fit over L = 100..800 may differ
/// in the second digit.
const LOG_SLOPE: f64 = 0.0015;

fn model() -> ReferencePairModel {
    ReferencePairModel::reference(paper_options())
}

#[test]
fn force_against_distance_gives_the_reference_values() {
    // docs/theory.md section 7.5, L1-B at phi = 0.24.
    let expected = [
        (30.0, 0.0170),
        (40.0, 0.0141),
        (50.0, 0.0111),
        (60.0, 0.0084),
        (70.0, 0.0060),
        (80.0, 0.0039),
        (90.0, 0.0019),
    ];
    let distances: Vec<f64> = expected.iter().map(|e| e.0).chain([100.0]).collect();
    let curve = force_against_distance(&model(), 0.24, 0.8, &distances).unwrap();
    for ((d, f), (_, want)) in curve.iter().zip(expected) {
        assert!(close(*f, want), "D_AB = {d}: {f} vs {want}");
    }
    assert!(curve[7].1.abs() < ZERO_FORCE, "F(L/2) = {}", curve[7].1);
    assert!(
        curve.windows(2).all(|w| w[1].1 < w[0].1),
        "falls monotonically"
    );
}

#[test]
fn force_against_packing_fraction_gives_the_reference_row() {
    // docs/theory.md section 7.4, L1-B row.
    let expected = [
        (0.10, 0.0069),
        (0.24, 0.0170),
        (0.54, 0.0024),
        (0.66, -0.0385),
    ];
    let phis: Vec<f64> = expected.iter().map(|e| e.0).collect();
    let curve = force_against_packing_fraction(&model(), 30.0, 0.8, &phis).unwrap();
    for ((phi, f), (_, want)) in curve.iter().zip(expected) {
        assert!(close(*f, want), "phi = {phi}: {f} vs {want}");
    }
    let curves = figure_1b_curves(&[0.24, 0.66]).unwrap();
    assert_eq!(curves.len(), 9);
    assert!(!curves[0].variant && curves[1..].iter().all(|c| c.variant));
    // L0 (small-k) F(0.66) = -0.0355 (section 7.4).
    let small_k = curves.iter().find(|c| c.label.contains("small-k")).unwrap();
    assert!(close(small_k.points[1].1, -0.0355));
    // The covariant rules beside SSW12's: normal F(0.66) = -0.01681, frames -0.01776 (section 6.5; the
    // independent cross-check agrees to 1e-4, ours within 1 %).
    for (label, want) in [("normal", -0.01681), ("frames", -0.01776)] {
        let c = curves.iter().find(|c| c.label.contains(label)).unwrap();
        assert!(
            (c.points[1].1 / want - 1.0).abs() < 0.01,
            "{label}: {}",
            c.points[1].1
        );
    }
}

#[test]
fn force_is_proportional_to_temperature() {
    let curve =
        force_against_temperature(&model(), 0.24, 0.8, 30.0, &[0.5, 1.0, 2.0, 3.0]).unwrap();
    let f1 = curve[1].1;
    for (t, f) in curve {
        assert!(
            (f / (t * f1) - 1.0).abs() < LINEARITY,
            "T_0 = {t}: {f} vs {}",
            t * f1
        );
    }
}

#[test]
fn force_against_box_side_fits_a_logarithm() {
    // docs/theory.md section 7.5: the box sides it lists, a ~ 0.011.
    let sides = [100.0, 150.0, 200.0, 300.0, 400.0, 600.0, 800.0];
    let fit = force_against_box_side(&model(), 0.24, 0.8, 30.0, &sides).unwrap();
    assert!((fit.slope - 0.011).abs() < LOG_SLOPE, "a = {}", fit.slope);
    for ((l, f), want) in fit
        .points
        .iter()
        .zip([0.0075, 0.0133, 0.0170, 0.0217, 0.0249, 0.0293, 0.0324])
    {
        assert!(close(*f, want), "L = {l}: {f} vs {want}");
    }
    // The fit helper itself on the same points.
    let again = fit_logarithm(&fit.points).unwrap();
    assert_eq!(again.slope, fit.slope);
    assert!(fit.rms_residual < 0.1 * fit.points[0].1);
}

#[test]
fn triples_match_ssw12s_statements() {
    let t = triple_comparison(0.24, 0.8, &paper_options(), &[30.0, 70.0, 100.0]).unwrap();
    // Triple on the x axis: the force on A is below the pair force A-B (SSW12 Fig. 3b).
    let f_ab = t.triple_x.pairs[0].force[0].abs();
    assert!(t.triple_x.full[0].abs() < f_ab, "{:?}", t.triple_x);
    assert!(t.triple_x.deviation > 0.05);
    // Triple on the y axis: the force on A is the vector sum (the chords of D and B do not cross; section 6.5).
    let y = &t.triple_y;
    let mismatch = (y.full[0] - y.pair_sum[0]).hypot(y.full[1] - y.pair_sum[1]);
    assert!(mismatch < ZERO_FORCE, "{y:?}");
    // C at D_AC = 30 mirrors B: the force on A vanishes by symmetry.
    assert!(t.sweep[0].1.full[0].abs() < ZERO_FORCE);
    assert!(
        (t.sweep[1].1.deviation - t.triple_x.deviation).abs() < ZERO_FORCE,
        "D_AC = 70 is the triple-x file"
    );
}

#[test]
fn built_in_configurations_match_the_data_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/configs");
    for (file, built) in [
        ("triple-x.toml", triple_x_configuration().unwrap()),
        ("triple-y.toml", triple_y_configuration().unwrap()),
        ("square.toml", square_configuration().unwrap()),
    ] {
        let loaded: Configuration = ConfigFile::load(&root.join(file))
            .unwrap()
            .configuration(1.0)
            .unwrap()
            .unwrap();
        assert_eq!(loaded.box_side(), built.box_side(), "{file}");
        assert_eq!(loaded.intruders(), built.intruders(), "{file}");
    }
}

#[test]
fn chain_force_falls_below_the_pairwise_sum() {
    let chain = chain_curve(0.24, 0.8, &paper_options(), 400.0, 5).unwrap();
    assert_eq!(chain.len(), 4);
    assert!(
        (chain[0].force[0] - chain[0].pair_sum[0]).abs() < ZERO_FORCE,
        "n = 2 is the pair"
    );
    let deviation: Vec<f64> = chain
        .iter()
        .map(|p| (p.force[0] - p.pair_sum[0]).abs())
        .collect();
    assert!(deviation.windows(2).all(|w| w[1] > w[0]), "{deviation:?}");
}

#[test]
fn table_1_points_feel_axis_aligned_forces_under_the_axis_rule() {
    let square = square_configuration().unwrap();
    let points = vec![
        ("A".to_string(), [165.0, 80.0]),
        ("D".to_string(), [160.0, 160.0]),
        ("X".to_string(), [75.0, 75.0]),
    ];
    let f = test_point_forces(&square, 0.24, 0.8, &paper_options(), 10.0, 1.5, &points).unwrap();
    let a = f[0].force.unwrap();
    assert!(
        a[0] > 0.0 && a[1].abs() < ZERO_FORCE,
        "A is pushed away from B along +x: {a:?}"
    );
    assert_eq!(f[1].magnitude(), 0.0, "no obstacle in line on the diagonal");
    assert!(
        f[2].force.is_none(),
        "inside the 3R zone of the corner (70, 70)"
    );
}

#[test]
fn reproduce_quick_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("grancasimir-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = run_cli(&["reproduce", "--quick", "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    for figure in [
        "fig1b-force-vs-phi.png",
        "fig2-control-parameters.png",
        "fig3-triples.png",
        "fig4a-interface-surface.png",
        "fig4b-phi-d.png",
        "fig4c-phi-alpha.png",
        "fig4d-d-alpha.png",
        "fig4e-chain.png",
        "fig5-field-phi0.24-normal.png",
        "fig5-field-phi0.24-frames.png",
        "fig5-field-phi0.24-axis.png",
        "fig5-field-phi0.54-normal.png",
        "fig5-field-phi0.54-frames.png",
        "fig5-field-phi0.54-axis.png",
    ] {
        let path = dir.join("figures").join(figure);
        assert!(
            std::fs::metadata(&path)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{}",
            path.display()
        );
    }
    for data in [
        "fig1b-force-vs-phi.csv",
        "fig2a-force-vs-distance.csv",
        "fig2b-force-vs-temperature.csv",
        "fig2c-force-vs-box-side.csv",
        "fig3ab-triples.csv",
        "fig3c-sweep-c.csv",
        "fig4b-phi-d-grid.csv",
        "fig4b-phi-d-interface.csv",
        "fig4b-phi-d-surface.csv",
        "fig4c-phi-alpha-grid.csv",
        "fig4d-d-alpha-interface.csv",
        "fig4e-chain.csv",
        "fig5-field-phi0.24-normal-grid.csv",
        "fig5-field-phi0.54-axis-points.csv",
        "table1.csv",
        "summary.md",
    ] {
        assert!(dir.join("data").join(data).is_file(), "{data}");
    }
    assert!(
        stdout.contains("phi_c of the reference pair") && stdout.contains("0.5512"),
        "{stdout}"
    );
    let summary = std::fs::read_to_string(dir.join("data/summary.md")).unwrap();
    assert!(summary.contains("| statement | SSW12 | ours |"));
    // The folder is reproduce's now: a second run needs --force (refused before any work); a user's
    // folder is refused even with it.
    let again = run_cli(&["reproduce", "--quick", "--out", dir.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let users = dir.join("data");
    let refused = run_cli(&[
        "reproduce",
        "--quick",
        "--force",
        "--out",
        users.to_str().unwrap(),
    ]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("did not write it"));
    assert!(!summary.contains("Not produced"), "{summary}");
    // Table 1 in long format: every rule at both state points, four points each, numeric columns.
    let table = std::fs::read_to_string(dir.join("data/table1.csv")).unwrap();
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(table.as_bytes());
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    for rule in ["normal", "frames", "axis"] {
        assert_eq!(rows.iter().filter(|r| &r[1] == rule).count(), 8, "{rule}");
    }
    for r in &rows {
        for column in [0, 3, 4, 5, 6, 7, 8, 9] {
            assert!(r[column].parse::<f64>().is_ok(), "{r:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
