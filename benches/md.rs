//! Criterion bench of the MD engine: time per batch of collisions in the reference system (L = 200, R = 10,
//! D = 30, alpha = 0.8, one kick per disk per collision time) at phi = 0.24 and 0.66, fixed seeds.
//! The collisions-per-CPU-second figure of record comes from `grancasimir bench md` (data/benchmarks/md.md).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use grancasimir::md::{MdSettings, Simulation};
use grancasimir::{Configuration, StatePoint};

/// The reference system at `phi` (seed 7) after 20 collisions per disk, and its number of disks.
fn warmed_reference(phi: f64) -> (Simulation, u64) {
    let point = StatePoint::new(phi, 0.8).unwrap();
    let geometry = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
    let settings = MdSettings {
        samples: 0,
        ..MdSettings::default()
    };
    let mut sim = Simulation::new(&point, &geometry, &settings, 7).unwrap();
    let n = sim.engine().disk_count() as u64;
    sim.engine_mut().run_until(20 * n / 2, f64::MAX);
    (sim, n)
}

fn engine(c: &mut Criterion) {
    let mut group = c.benchmark_group("md_reference");
    group.sample_size(10);
    for phi in [0.24, 0.66] {
        let (mut sim, n) = warmed_reference(phi);
        sim.engine_mut().resort_by_cell();
        let batch = 10 * n / 2;
        group.throughput(Throughput::Elements(batch));
        group.bench_function(format!("phi_{phi}_10_collisions_per_disk"), |b| {
            b.iter(|| {
                let target = sim.engine().counters().disk_collisions + batch;
                sim.engine_mut().run_until(target, f64::MAX);
            })
        });
    }
    group.finish();
}

/// A full re-prediction (what every global kick and every re-sort costs): stream all disks, re-sort them
/// by cell, evaluate every stencil pair once, rebuild the queue.
fn full_reprediction(c: &mut Criterion) {
    let mut group = c.benchmark_group("md_full_reprediction");
    group.sample_size(20);
    for phi in [0.24, 0.66] {
        let (mut sim, n) = warmed_reference(phi);
        group.throughput(Throughput::Elements(n));
        group.bench_function(format!("phi_{phi}"), |b| {
            b.iter(|| sim.engine_mut().resort_by_cell())
        });
    }
    group.finish();
}

criterion_group!(benches, engine, full_reprediction);
criterion_main!(benches);
