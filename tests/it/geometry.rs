//! Integration tests: the geometry rules of the force (docs/theory.md section 6.5), through the public API.

use grancasimir::theory::casimir::{pair_force, PressureTable, TableSettings, TABLE_TOLERANCE};
use grancasimir::theory::{DrivenFluid, GeometryRule, ModelOptions};
use grancasimir::{Configuration, Intruder, StatePoint};

/// The cross-check values of docs/theory.md section 6.5 come from an independent implementation that agrees with
/// itself to 1e-4 over 4000-32000 nodes; ours must agree with them within 1 %.
const CROSS_CHECK_RELATIVE: f64 = 0.01;
/// Rotating a pair in the periodic box changes its images' positions: forces agree within 0.5 % in magnitude and
/// 0.5 degrees in direction (box effects at D = 30, L = 200).
const ROTATION_RELATIVE: f64 = 0.005;
const ROTATION_DEGREES: f64 = 0.5;
/// Forces that vanish by symmetry: a few ulps of the largest pressure difference times the surface.
const ZERO_FORCE: f64 = 1e-11;
/// Forces of translated configurations: the same sums in another order.
const TRANSLATION_RELATIVE: f64 = 1e-9;

fn table(phi: f64, rule: GeometryRule) -> PressureTable {
    let point = StatePoint::new(phi, 0.8).unwrap();
    let options = ModelOptions {
        geometry: rule,
        ..Default::default()
    };
    let fluid = DrivenFluid::new(&point, &options).unwrap();
    PressureTable::new(&fluid, 200.0).unwrap()
}

fn pair_at(distance: f64, degrees: f64, centre: [f64; 2]) -> Configuration {
    let (s, c) = degrees.to_radians().sin_cos();
    let h = 0.5 * distance;
    let wrap = |v: f64| v.rem_euclid(200.0);
    Configuration::new(
        200.0,
        vec![
            Intruder::new("A", wrap(centre[0] - h * c), wrap(centre[1] - h * s), 10.0),
            Intruder::new("B", wrap(centre[0] + h * c), wrap(centre[1] + h * s), 10.0),
        ],
        1.0,
    )
    .unwrap()
}

#[test]
fn covariant_rules_match_the_independent_cross_check_values() {
    let along_x = pair_at(30.0, 0.0, [100.0, 100.0]);
    let far = pair_at(42.42640687119285, 0.0, [100.0, 100.0]);
    for (rule, phi, config, expected) in [
        (GeometryRule::Normal, 0.24, &along_x, 0.00626),
        (GeometryRule::Normal, 0.66, &along_x, -0.01681),
        (GeometryRule::Frames, 0.24, &along_x, 0.00784),
        (GeometryRule::Frames, 0.66, &along_x, -0.01776),
        (GeometryRule::Normal, 0.24, &far, 0.00365),
        (GeometryRule::Frames, 0.24, &far, 0.00452),
        (GeometryRule::Axis, 0.24, &far, 0.01338),
    ] {
        let f = pair_force(&table(phi, rule), config).unwrap();
        assert!(
            (f / expected - 1.0).abs() < CROSS_CHECK_RELATIVE,
            "{rule:?} phi {phi}: {f} vs {expected}"
        );
    }
}

#[test]
fn axis_rule_keeps_the_reference_value() {
    let f = pair_force(
        &table(0.66, GeometryRule::Axis),
        &pair_at(30.0, 0.0, [100.0, 100.0]),
    )
    .unwrap();
    assert!((f / -0.0385 - 1.0).abs() < 1e-3, "{f}");
}

#[test]
fn lone_intruder_and_half_box_pair_feel_nothing_under_every_rule() {
    let lone = Configuration::new(200.0, vec![Intruder::new("A", 37.0, 150.0, 10.0)], 1.0).unwrap();
    let half = pair_at(100.0, 0.0, [100.0, 100.0]);
    for rule in GeometryRule::ALL {
        let t = table(0.24, rule);
        let f = t.forces(&lone).unwrap();
        assert!(f[0].magnitude() < ZERO_FORCE, "{rule:?}: {:?}", f[0]);
        let f = t.forces(&half).unwrap();
        assert!(
            f[0].magnitude() < ZERO_FORCE && f[1].magnitude() < ZERO_FORCE,
            "{rule:?}: {f:?}"
        );
    }
}

#[test]
fn pair_forces_are_equal_and_opposite_under_every_rule() {
    for rule in GeometryRule::ALL {
        let t = table(0.24, rule);
        for degrees in [0.0, 20.0, 45.0] {
            let f = t.forces(&pair_at(30.0, degrees, [93.0, 117.0])).unwrap();
            let scale = f[0].magnitude().max(1e-300);
            for axis in 0..2 {
                assert!(
                    (f[0].force[axis] + f[1].force[axis]).abs() < 1e-9 * scale,
                    "{rule:?} {degrees}: {f:?}"
                );
            }
        }
    }
}

#[test]
fn covariant_rules_do_not_depend_on_the_orientation_of_the_pair() {
    for rule in [GeometryRule::Normal, GeometryRule::Frames] {
        let t = table(0.24, rule);
        let reference = t.forces(&pair_at(30.0, 0.0, [100.0, 100.0])).unwrap()[0].clone();
        for degrees in [15.0, 30.0, 45.0] {
            let f = t.forces(&pair_at(30.0, degrees, [100.0, 100.0])).unwrap()[0].clone();
            assert!(
                (f.magnitude() / reference.magnitude() - 1.0).abs() < ROTATION_RELATIVE,
                "{rule:?} {degrees}: |F| {} vs {}",
                f.magnitude(),
                reference.magnitude()
            );
            // A is the intruder at -e_theta: repulsion pushes it along -e_theta, i.e. at theta + 180 degrees.
            let expected = degrees - 180.0;
            let off = (f.angle_degrees() - expected + 540.0).rem_euclid(360.0) - 180.0;
            assert!(
                off.abs() < ROTATION_DEGREES,
                "{rule:?} {degrees}: angle {}",
                f.angle_degrees()
            );
        }
    }
}

#[test]
fn axis_rule_leaves_a_diagonal_pair_without_force_and_the_covariant_rules_do_not() {
    let diagonal = pair_at(42.42640687119285, 45.0, [100.0, 115.0]);
    let axis = table(0.24, GeometryRule::Axis).forces(&diagonal).unwrap();
    assert!(axis[0].magnitude() < ZERO_FORCE);
    for rule in [GeometryRule::Normal, GeometryRule::Frames] {
        let f = pair_force(&table(0.24, rule), &diagonal).unwrap();
        assert!(f > 1e-3, "{rule:?}: {f}");
    }
}

#[test]
fn translating_a_configuration_periodically_changes_nothing() {
    let square = |shift: [f64; 2]| {
        let at = |x: f64, y: f64, name: &str, radius: f64| {
            Intruder::new(
                name,
                (x + shift[0]).rem_euclid(200.0),
                (y + shift[1]).rem_euclid(200.0),
                radius,
            )
        };
        Configuration::new(
            200.0,
            vec![
                at(70.0, 70.0, "A", 10.0),
                at(130.0, 70.0, "B", 10.0),
                at(130.0, 130.0, "C", 10.0),
                at(70.0, 130.0, "D", 10.0),
                at(42.0, 57.0, "T", 8.0),
            ],
            1.0,
        )
        .unwrap()
    };
    for rule in GeometryRule::ALL {
        let t = table(0.54, rule);
        let here = t.forces(&square([0.0, 0.0])).unwrap();
        let there = t.forces(&square([137.5, -61.25])).unwrap();
        let scale = here.iter().map(|f| f.magnitude()).fold(0.0, f64::max);
        for (a, b) in here.iter().zip(&there) {
            for axis in 0..2 {
                assert!(
                    (a.force[axis] - b.force[axis]).abs() < TRANSLATION_RELATIVE * scale,
                    "{rule:?} {}: {:?} vs {:?}",
                    a.name,
                    a.force,
                    b.force
                );
            }
        }
    }
}

#[test]
fn covariant_rules_converge_when_every_node_count_doubles() {
    let point = StatePoint::new(0.54, 0.8).unwrap();
    let fluid = DrivenFluid::new(&point, &ModelOptions::default()).unwrap();
    let config = Configuration::new(
        200.0,
        vec![
            Intruder::new("A", 70.0, 70.0, 10.0),
            Intruder::new("B", 130.0, 70.0, 10.0),
            Intruder::new("C", 130.0, 130.0, 12.0),
            Intruder::new("T", 103.0, 88.0, 10.0),
        ],
        1.0,
    )
    .unwrap();
    let default = TableSettings::default();
    let forces = |settings: TableSettings, rule| {
        PressureTable::with_settings(&fluid, 200.0, settings)
            .unwrap()
            .with_geometry(rule)
            .forces(&config)
            .unwrap()
    };
    for (rule, angular) in [(GeometryRule::Normal, 1e-6), (GeometryRule::Frames, 1e-4)] {
        let coarse = forces(default, rule);
        // The angular (and, for frames, offset) quadrature alone: every force to `angular` of its own size.
        let surface = TableSettings {
            surface_nodes: 2 * default.surface_nodes,
            ..default
        };
        for (a, b) in coarse.iter().zip(&forces(surface, rule)) {
            for axis in 0..2 {
                assert!(
                    (a.force[axis] - b.force[axis]).abs() < angular * b.magnitude(),
                    "{rule:?} {}: {:?} vs {:?}",
                    a.name,
                    a.force,
                    b.force
                );
            }
        }
        // Every node count, the table's too: within the table's tolerance of the largest force (a small force
        // is a difference of pressures each known to TABLE_TOLERANCE, so it is not held to its own size).
        let fine = forces(default.refined(), rule);
        let scale = fine.iter().map(|f| f.magnitude()).fold(0.0, f64::max);
        for (a, b) in coarse.iter().zip(&fine) {
            for axis in 0..2 {
                assert!(
                    (a.force[axis] - b.force[axis]).abs()
                        < angular.max(10.0 * TABLE_TOLERANCE) * scale,
                    "{rule:?} {}: {:?} vs {:?}",
                    a.name,
                    a.force,
                    b.force
                );
            }
        }
    }
}
