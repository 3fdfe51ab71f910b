//! Speed of the maps (issue 4): a 100 x 100 phase slice in the phi-alpha plane (the worst case: one pressure table
//! per node) and a 100 x 100 force field on the default square (with its trajectories and equilibria), each
//! through the same study (`grancasimir::study`) the CLI runs. Target: each under 10 s on 2 cores.
//!
//! Run: `cargo bench --bench maps -- --noplot`.

use criterion::{criterion_group, criterion_main, Criterion};
use grancasimir::study::parse::GridSize;
use grancasimir::study::{field, phase};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("maps");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(100));
    group.measurement_time(Duration::from_secs(20));
    let slice = phase::PhaseSettings {
        grid: Some(GridSize { nx: 100, ny: 100 }),
        rows: Some(Vec::new()),
        others: Some(Vec::new()),
        ..phase::PhaseSettings::default()
    };
    group.bench_function("phase slice phi-alpha 100x100 (sweep quadrature)", |b| {
        b.iter(|| black_box(phase::execute(&slice).expect("phase slice")))
    });
    let square = field::FieldSettings {
        config: std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(field::DEFAULT_CONFIG),
        grid: Some(GridSize { nx: 100, ny: 100 }),
        ..field::FieldSettings::default()
    };
    group.bench_function("force field square 100x100", |b| {
        b.iter(|| black_box(field::execute(&square).expect("field")))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
