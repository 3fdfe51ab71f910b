//! Speed of the force computation (issue 3): tabulating p_f for one state point, and the forces on every
//! intruder of a 10-intruder configuration from a built table, under each geometry rule (docs/theory.md 6.5).
//!
//! Run: `cargo bench --bench forces -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use grancasimir::theory::casimir::PressureTable;
use grancasimir::theory::{DrivenFluid, GeometryRule, KDependence, ModelOptions};
use grancasimir::{Configuration, Intruder, StatePoint};
use std::hint::black_box;

/// Ten intruders of radius 10 in L = 200: a 5 x 2 block with a staggered row, so that lines are partly cut
/// (breakpoints in the surface quadrature) in both directions.
fn ten_intruders() -> Configuration {
    let mut intruders = Vec::new();
    for i in 0..5 {
        intruders.push(Intruder::new(
            grancasimir::geometry::default_name(i),
            20.0 + 36.0 * i as f64,
            60.0,
            10.0,
        ));
        intruders.push(Intruder::new(
            grancasimir::geometry::default_name(i + 5),
            35.0 + 36.0 * i as f64,
            92.0 + 3.0 * i as f64,
            10.0,
        ));
    }
    Configuration::new(200.0, intruders, 1.0).expect("valid configuration")
}

fn bench(c: &mut Criterion) {
    let point = StatePoint::new(0.66, 0.8).unwrap();
    for (label, model) in [
        ("full", KDependence::Full),
        ("small-k", KDependence::SmallK),
    ] {
        let options = ModelOptions {
            k_dependence: model,
            ..Default::default()
        };
        let fluid = DrivenFluid::new(&point, &options).unwrap();
        c.bench_function(&format!("tabulate p_f ({label}, L = 200)"), |b| {
            b.iter(|| PressureTable::new(black_box(&fluid), 200.0).unwrap())
        });
    }
    c.bench_function("driven fluid + tabulate p_f (full, L = 200)", |b| {
        b.iter(|| {
            let fluid = DrivenFluid::new(black_box(&point), &ModelOptions::default()).unwrap();
            PressureTable::new(&fluid, 200.0).unwrap()
        })
    });
    let fluid = DrivenFluid::new(&point, &ModelOptions::default()).unwrap();
    let table = PressureTable::new(&fluid, 200.0).unwrap();
    let config = ten_intruders();
    for rule in GeometryRule::ALL {
        let table = table.clone().with_geometry(rule);
        c.bench_function(
            &format!("forces on 10 intruders ({} rule)", rule.name()),
            |b| b.iter(|| table.forces(black_box(&config)).unwrap()),
        );
    }
    let fluid_400 = DrivenFluid::new(&point, &ModelOptions::default()).unwrap();
    let table_400 = PressureTable::new(&fluid_400, 400.0).unwrap();
    let row = grancasimir::theory::casimir::chain(10, 30.0, 10.0, 400.0, 1.0).unwrap();
    c.bench_function("forces on 10 intruders in a row (L = 400)", |b| {
        b.iter(|| table_400.forces(black_box(&row)).unwrap())
    });
    let pair = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    c.bench_function("forces on the reference pair", |b| {
        b.iter(|| table.forces(black_box(&pair)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
