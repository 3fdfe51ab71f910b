//! Integration tests: md. Every test ends with `validate_state`.

use grancasimir::md::{KickSchedule, MdSettings, Simulation};
use grancasimir::{Configuration, Intruder, StatePoint};

/// Relative energy drift allowed at alpha = 1 over 1e6 collisions: rounding of ~1e-16 per collision
/// accumulating as a random walk (sqrt(1e6) * 1e-16 ~ 1e-13) with a wide margin.
const ENERGY_TOLERANCE: f64 = 1e-9;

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

fn elastic_energy_and_momentum(collisions_per_disk: f64) {
    let mut sim = small(0.4, 1.0, 40.0, &MdSettings::default(), 5);
    sim.engine_mut().disable_driving();
    let n = sim.engine().disk_count() as f64;
    let e0 = sim.engine().kinetic_energy();
    let p0 = sim.engine().total_momentum();
    let target = (collisions_per_disk * n / 2.0) as u64;
    sim.engine_mut().run_until(target, f64::MAX);
    let e1 = sim.engine().kinetic_energy();
    let p1 = sim.engine().total_momentum();
    let impulse: Vec<[f64; 2]> = sim.engine().intruder_impulses().to_vec();
    let total = [
        p1[0] + impulse.iter().map(|i| i[0]).sum::<f64>(),
        p1[1] + impulse.iter().map(|i| i[1]).sum::<f64>(),
    ];
    assert!(((e1 - e0) / e0).abs() < ENERGY_TOLERANCE, "{e0} -> {e1}");
    // Momentum: disks plus intruders conserved; tolerance: rounding relative to the impulses exchanged.
    let scale = impulse.iter().map(|i| i[0].abs() + i[1].abs()).sum::<f64>() + n;
    assert!(
        (total[0] - p0[0]).abs() < 1e-10 * scale,
        "{p0:?} -> {total:?}"
    );
    assert!(
        (total[1] - p0[1]).abs() < 1e-10 * scale,
        "{p0:?} -> {total:?}"
    );
    sim.engine().validate_state().unwrap();
}

#[test]
fn elastic_run_conserves_energy_and_momentum_short() {
    elastic_energy_and_momentum(400.0);
}

#[test]
#[ignore = "long: 1e6 collisions"]
fn elastic_run_conserves_energy_and_momentum_long() {
    // 480 disks: 1e6 collisions is about 4200 collisions per disk.
    elastic_energy_and_momentum(4200.0);
}

#[test]
fn no_overlap_after_driven_runs_at_both_densities() {
    for phi in [0.24, 0.66] {
        let mut sim = reference(phi, 0.8, &MdSettings::default(), 3);
        let n = sim.engine().disk_count() as f64;
        sim.engine_mut()
            .run_until((60.0 * n / 2.0) as u64, f64::MAX);
        sim.engine().validate_state().unwrap();
    }
}
