//! Criterion benchmarks of the theory's hot path: `g_ex(k)` at 1000 wavenumbers (fixed inputs), and the
//! construction of a `DrivenFluid`. Run: `cargo bench --bench theory -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use grancasimir::math::grid::log_grid;
use grancasimir::theory::{DrivenFluid, ModelOptions};
use grancasimir::StatePoint;
use std::hint::black_box;

fn excess_integrand_1000(c: &mut Criterion) {
    let point = StatePoint::new(0.66, 0.8).expect("valid state point");
    let fluid = DrivenFluid::new(&point, &ModelOptions::default()).expect("stable fluid");
    let ks = log_grid(1e-3, 50.0, 1000).expect("valid grid");
    c.bench_function("g_ex at 1000 k (phi = 0.66, alpha = 0.8)", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &k in black_box(&ks) {
                sum += fluid.excess_integrand(k);
            }
            black_box(sum)
        })
    });
    c.bench_function("DrivenFluid::new (phi = 0.66, alpha = 0.8)", |b| {
        b.iter(|| DrivenFluid::new(black_box(&point), black_box(&ModelOptions::default())))
    });
    c.bench_function("Lyapunov route at one k", |b| {
        b.iter(|| fluid.structure_factors_lyapunov(black_box(0.1)))
    });
}

criterion_group!(benches, excess_integrand_1000);
criterion_main!(benches);
