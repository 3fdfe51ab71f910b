//! The `bench md` study: collisions per CPU-second of the event-driven engine, one thread.
//!
//! Systems: the reference system (L = 200, R = 10, two intruders D = 30 apart on y = L/2, alpha = 0.8, one kick
//! per disk per Enskog collision time, per-disk schedule) at phi = 0.24 and 0.66, then a scaling series at
//! phi = 0.66 (or the packing fractions asked for, at the restitution asked for: alpha = 1 runs elastic disks
//! without driving) with the same intruder pair and the box side scaled so that N = 1000 ... 100000. Each system is
//! warmed up (not timed), then timed over a fixed number of collisions per disk. CPU time is the thread's
//! run time from /proc/thread-self/schedstat (in nanoseconds, but the kernel advances it at scheduler ticks, 4 ms
//! on the project machines: below 1 % of the 0.2-80 s timed spans; else utime + stime from
//! /proc/thread-self/stat, clock ticks of 1/100 s); on systems without either, wall time. Before the rows, the
//! dependent-load latency of the machine's memory at five working-set sizes is printed on standard error
//! ([`memory_latency_profile`]): machines of one kind run the same binary 2-3x apart, and the profile says how
//! the machine of a row serves the engine's working set (about 0.9 MB at N = 3008, 1.9 MB at N = 8271).

use crate::md::{MdSettings, Simulation};
use crate::study::replica::thread_cpu_seconds;
use crate::{Configuration, StatePoint};
use std::path::Path;

/// One benchmark row.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// Disks.
    pub n: usize,
    /// Packing fraction.
    pub phi: f64,
    /// Restitution.
    pub alpha: f64,
    /// Collisions timed.
    pub collisions: u64,
    /// CPU seconds.
    pub cpu_seconds: f64,
}

/// One system of a benchmark: packing fraction, restitution and box side (r).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct System {
    /// Packing fraction of the free area.
    pub phi: f64,
    /// Restitution (1: elastic, no driving).
    pub alpha: f64,
    /// Box side (r).
    pub box_side: f64,
}

/// Time one system: warm-up `warm` collisions per disk, then `timed` collisions per disk.
pub fn time_system(
    system: System,
    settings: &MdSettings,
    warm: f64,
    timed: f64,
    verbose: bool,
) -> anyhow::Result<Row> {
    let System {
        phi,
        alpha,
        box_side,
    } = system;
    let point = StatePoint::new(phi, alpha)?;
    let geometry = Configuration::reference_pair(box_side, 10.0, 30.0)?;
    let mut sim = Simulation::new(&point, &geometry, settings, 7)?;
    let n = sim.engine().disk_count();
    let engine = sim.engine_mut();
    let warm_target = (warm * n as f64 / 2.0) as u64;
    engine.run_until(warm_target, f64::MAX);
    engine.resort_by_cell();
    let start_collisions = engine.counters().disk_collisions;
    let target = start_collisions + (timed * n as f64 / 2.0) as u64;
    let wall = std::time::Instant::now();
    let cpu0 = thread_cpu_seconds();
    engine.run_until(target, f64::MAX);
    let c = engine.counters();
    if verbose {
        eprintln!("# n={n} counters per disk-disk collision: {:?}", c);
    }
    let cpu = match (cpu0, thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    Ok(Row {
        n,
        phi,
        alpha,
        collisions: engine.counters().disk_collisions - start_collisions,
        cpu_seconds: cpu,
    })
}

/// Box side giving about `n` disks at `phi` with the reference intruder pair (R = 10).
pub fn box_side_for(n: usize, phi: f64) -> f64 {
    let pi = std::f64::consts::PI;
    (n as f64 * pi / phi + 2.0 * pi * 100.0).sqrt()
}

/// The systems of a benchmark: the two reference systems at phi = 0.24 and 0.66 (unless `sizes` are given
/// without `reference_only`), then the scaling series at each packing fraction of `phis` (`sizes`, or the
/// default series; none with `reference_only`), all at restitution `alpha`. Every packing fraction, the
/// restitution and every size are checked before any system is timed: the ranges, then the memory each needs.
///
/// # Errors
/// A packing fraction outside (0, 0.8] (`--phi`), a restitution outside (0, 1] (`--alpha`), a size outside
/// 1000..=1e8 disks, or one whose memory is not available (named `--sizes`).
pub fn systems(
    sizes: Option<&[usize]>,
    quick: bool,
    reference_only: bool,
    phis: &[f64],
    alpha: f64,
) -> crate::Result<Vec<System>> {
    if let Some(&phi) = phis
        .iter()
        .find(|p| !(p.is_finite() && **p > 0.0 && **p <= 0.8))
    {
        return Err(crate::Error::out_of_range(
            "--phi",
            phi,
            "0 < phi <= 0.8 (the initial lattice of the engine stops there)",
        ));
    }
    if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
        return Err(crate::Error::out_of_range(
            "--alpha",
            alpha,
            "0 < alpha <= 1 (1: elastic disks without driving)",
        ));
    }
    let system = |phi: f64, box_side: f64| System {
        phi,
        alpha,
        box_side,
    };
    let mut systems: Vec<System> = Vec::new();
    if sizes.is_none() || reference_only {
        systems.extend([system(0.24, 200.0), system(0.66, 200.0)]);
    }
    if reference_only {
        return Ok(systems);
    }
    let sizes: Vec<usize> = match sizes {
        Some(s) => {
            check_sizes(s)?;
            s.to_vec()
        }
        None if quick => vec![1000, 10000, 30000],
        None => vec![1000, 3000, 10000, 30000, 100000],
    };
    for &phi in phis {
        systems.extend(sizes.iter().map(|&n| system(phi, box_side_for(n, phi))));
    }
    Ok(systems)
}

/// Check the sizes of a scaling series: the range, then the memory each needs.
fn check_sizes(s: &[usize]) -> crate::Result<()> {
    let gib = |n: usize| crate::md::engine::memory_for_disks(n as f64) / (1u64 << 30) as f64;
    // From 1000 disks the box (73 r at phi = 0.66) holds the reference pair at D_AB = 30 r with its
    // images; 100 disks gave a 33 r box and an overlap error that named no flag.
    if let Some(&n) = s.iter().find(|&&n| !(1000..=100_000_000).contains(&n)) {
        let why = if n < 1000 {
            "the box of a smaller system cannot hold the reference pair".to_string()
        } else {
            format!("{n} disks would need about {:.3} GiB of memory", gib(n))
        };
        return Err(crate::Error::out_of_range(
            "--sizes",
            n as f64,
            format!("1000 <= size <= 1e8 disks ({why})"),
        ));
    }
    for &n in s {
        crate::md::engine::check_memory(
            "--sizes",
            &format!("{n} disks"),
            crate::md::engine::memory_for_disks(n as f64),
        )?;
    }
    Ok(())
}

/// Time one system `repeat` times (at least once) and return the row of the median rate.
///
/// # Errors
/// As [`time_system`].
pub fn median_row(
    system: System,
    settings: &MdSettings,
    (warm, timed): (f64, f64),
    repeat: usize,
    verbose: bool,
) -> anyhow::Result<Row> {
    let mut rows = Vec::new();
    for _ in 0..repeat.max(1) {
        rows.push(time_system(system, settings, warm, timed, verbose)?);
    }
    rows.sort_by(|a, b| {
        (a.collisions as f64 / a.cpu_seconds).total_cmp(&(b.collisions as f64 / b.cpu_seconds))
    });
    Ok(rows[rows.len() / 2])
}

/// The size bar of the MD engine (docs/md-engine.md, "Performance"): the cost per collision at N = 100000
/// within 2x of the one at N = 1000, for each packing fraction of the rows `(n, phi, rate)` measured that has
/// both ends of the series (a ratio measured in one run, so that the machine's day does not count).
pub fn bar_summary(rates: &[(usize, f64, f64)]) -> Vec<String> {
    const SIZE_BAR: f64 = 2.0;
    let mut phis: Vec<f64> = rates.iter().map(|r| r.1).collect();
    phis.sort_by(f64::total_cmp);
    phis.dedup();
    let mut lines = Vec::new();
    for phi in phis {
        let small = rates.iter().find(|(n, p, _)| *n <= 1100 && *p == phi);
        let large = rates.iter().find(|(n, p, _)| *n >= 90_000 && *p == phi);
        if let (Some(s), Some(l)) = (small, large) {
            let ratio = s.2 / l.2;
            lines.push(format!(
                "# bar: cost per collision at phi = {phi}, N = {} -> {}: x{ratio:.2} (within 2x means <= {SIZE_BAR:.2}) -> {}",
                s.0,
                l.0,
                if ratio <= SIZE_BAR { "met" } else { "not met" }
            ));
        }
    }
    lines
}

/// Working-set sizes of the memory-latency profile (bytes): within the first-level cache, the second level, the
/// reference systems' working set (1-4 MB), the edge of the last-level cache (8 and 16 MB: on the machines
/// measured the latency rises from about 30 to 125 ns between them, where the engine's working set passes
/// N = 30 000 to 60 000 disks at phi = 0.24), and main memory.
pub const PROFILE_SIZES: [usize; 7] = [
    16 << 10,
    256 << 10,
    1 << 20,
    4 << 20,
    8 << 20,
    16 << 20,
    64 << 20,
];

/// Nanoseconds per dependent load in a random cyclic chain of 64-byte lines spread over `bytes` of memory
/// (each load's address is the value of the previous one, so no two overlap): the latency an event of the engine
/// pays for each cache line it has to fetch from a working set of that size. `loads` loads are timed, after one
/// untimed pass through the chain; the fastest of three timed passes counts.
pub fn dependent_load_latency(bytes: usize, loads: usize) -> f64 {
    use rand::{RngExt, SeedableRng};
    const STRIDE: usize = 16; // u32 per 64-byte line
    let lines = (bytes / 64).max(2);
    // Sattolo's algorithm: a uniformly random permutation with one cycle through all lines.
    let mut order: Vec<u32> = (0..lines as u32).collect();
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
    for i in (1..lines).rev() {
        let j = rng.random_range(0..i);
        order.swap(i, j);
    }
    let mut chain = vec![0u32; lines * STRIDE];
    for k in 0..lines {
        chain[order[k] as usize * STRIDE] = order[(k + 1) % lines] * STRIDE as u32;
    }
    let mut at = 0u32;
    for _ in 0..lines {
        at = chain[at as usize];
    }
    // Wall time, the fastest of three passes: the thread's CPU time advances in scheduler ticks (4 ms here),
    // too coarse for a pass of a few milliseconds, and the fastest pass is the least disturbed by other work.
    let mut seconds = f64::INFINITY;
    for _ in 0..3 {
        let wall = std::time::Instant::now();
        for _ in 0..loads {
            at = chain[at as usize];
        }
        std::hint::black_box(at);
        seconds = seconds.min(wall.elapsed().as_secs_f64());
    }
    seconds * 1e9 / loads as f64
}

/// The dependent-load latency (ns) at each of [`PROFILE_SIZES`]. Machines of one kind differ by a factor of
/// 2-3 in collisions per CPU-second for the same binary; this profile says how the machine a row was measured
/// on serves a working set of each size.
pub fn memory_latency_profile() -> Vec<(usize, f64)> {
    PROFILE_SIZES
        .iter()
        .map(|&bytes| (bytes, dependent_load_latency(bytes, 1_000_000)))
        .collect()
}

/// The comment line of a memory-latency profile.
pub fn memory_profile_line(profile: &[(usize, f64)]) -> String {
    let parts: Vec<String> = profile
        .iter()
        .map(|&(bytes, ns)| {
            let size = if bytes >= 1 << 20 {
                format!("{} MB", bytes >> 20)
            } else {
                format!("{} KB", bytes >> 10)
            };
            format!("{size} {ns:.1} ns")
        })
        .collect();
    format!(
        "# memory: latency of a dependent load from a random working set of {}",
        parts.join(", ")
    )
}

/// The processor's model name from /proc/cpuinfo.
pub fn cpu_model() -> Option<String> {
    let text = crate::io::fs::read_to_string(Path::new("/proc/cpuinfo")).ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map(|v| v.trim().to_string())
}

/// The 1-, 5- and 15-minute load averages from /proc/loadavg.
pub fn load_average() -> Option<String> {
    let text = crate::io::fs::read_to_string(Path::new("/proc/loadavg")).ok()?;
    let parts: Vec<&str> = text.split_whitespace().take(3).collect();
    (parts.len() == 3).then(|| parts.join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_summary_gives_the_size_ratio_of_each_packing_fraction() {
        let rows = [
            (3008, 0.24, 3.1e6),
            (8271, 0.66, 2.0e6),
            (1000, 0.66, 4.0e6),
            (100000, 0.66, 3.2e6),
            (1000, 0.24, 3.0e6),
            (100000, 0.24, 0.5e6),
        ];
        let lines = bar_summary(&rows);
        assert_eq!(lines.len(), 2, "{lines:?}");
        assert!(
            lines[0].contains("phi = 0.24")
                && lines[0].contains("x6.00")
                && lines[0].ends_with("not met")
        );
        assert!(
            lines[1].contains("phi = 0.66")
                && lines[1].contains("x1.25")
                && lines[1].ends_with("-> met")
        );
        assert!(bar_summary(&[(1000, 0.66, 1.0)]).is_empty());
    }

    #[test]
    fn systems_run_the_series_at_each_phi_and_check_phi_and_alpha_first() {
        let s = systems(Some(&[1000, 3000]), false, false, &[0.24, 0.66], 1.0).unwrap();
        assert_eq!(s.len(), 4, "no reference systems when sizes are given");
        assert!(s.iter().all(|x| x.alpha == 1.0));
        assert_eq!((s[0].phi, s[2].phi), (0.24, 0.66));
        assert!((s[1].box_side - box_side_for(3000, 0.24)).abs() < 1e-12);
        let r = systems(None, true, true, &[0.66], 0.8).unwrap();
        assert_eq!(
            r.iter().map(|x| x.box_side).collect::<Vec<_>>(),
            [200.0, 200.0]
        );
        let e = systems(None, true, false, &[0.85], 0.8)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--phi") && e.contains("0.85"), "{e}");
        let e = systems(None, true, false, &[0.66], 1.2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--alpha") && e.contains("1.2"), "{e}");
    }

    #[test]
    fn memory_latency_is_positive_and_named_per_size() {
        let small = dependent_load_latency(32 << 10, 200_000);
        assert!(small.is_finite() && small > 0.0 && small < 1e3, "{small}");
        let line = memory_profile_line(&[(32 << 10, 2.25), (4 << 20, 118.04)]);
        assert_eq!(
            line,
            "# memory: latency of a dependent load from a random working set of 32 KB 2.2 ns, 4 MB 118.0 ns"
        );
    }
}
