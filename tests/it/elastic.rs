//! The structure-factor estimators on elastic hard disks, where the answer is exact
//! (`validation::elastic`, docs/md-engine.md, "Elastic check").

use grancasimir::validation::elastic::{run_elastic, ElasticSettings};

#[test]
fn elastic_disks_give_the_exact_structure_factors_within_their_errors() {
    for (phi, box_side) in [(0.24, 100.0), (0.66, 80.0)] {
        let check = run_elastic(&ElasticSettings::new(phi, box_side, 1000)).unwrap();
        println!("{}", check.markdown());
        for row in &check.rows[..4] {
            assert!(row.passes, "phi {phi}: {row:?}");
            assert!(row.dof >= 8, "phi {phi}: {row:?}");
            // The errors are real: neither zero nor larger than the quantity itself.
            assert!(row.error > 0.0 && row.error < 0.2, "phi {phi}: {row:?}");
        }
        let s = &check.results.structure;
        assert!(s
            .decorrelation_samples
            .iter()
            .all(|d| d.is_some_and(|d| d > 0.0)));
        assert_eq!(s.wavevectors.len(), s.k.len());
        let density = &check.rows[4];
        if phi < 0.3 {
            // At phi = 0.24 the Henderson equation of state is accurate (its pressure within 1e-4 of the MD's):
            // the k -> 0 intercept of S_nn/n meets its 1/f' = 0.3484.
            assert!(density.passes, "{density:?}");
            assert!((density.expected - 0.3484).abs() < 1e-3, "{density:?}");
        } else {
            // At phi = 0.66 Henderson's 1/f' = 0.0220 is 12 % below the compressibility of the MD's own
            // pressure (0.0250, from runs at N +- 200): the estimator finds the MD's value, not Henderson's.
            assert!(!density.passes, "{density:?}");
            assert!(
                (density.measured - 0.0250).abs() < 3.0 * density.error,
                "{density:?}"
            );
        }
    }
}

/// The long elastic check of data/validation/elastic/ (phi = 0.24 and 0.66, L = 150 r): prints the tables
/// recorded there. `cargo test --release --test it elastic_long -- --ignored --nocapture`.
#[test]
#[ignore = "long: several minutes; its results are recorded in data/validation/elastic/"]
fn elastic_long() {
    for phi in [0.24, 0.66] {
        let mut settings = ElasticSettings::new(phi, 150.0, 2000);
        settings.seed = 7;
        let check = run_elastic(&settings).unwrap();
        println!("{}", check.markdown());
        for row in &check.rows[..4] {
            assert!(row.passes, "phi {phi}: {row:?}");
        }
    }
}
