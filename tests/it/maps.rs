//! Integration tests: maps (issue 4): phase-diagram slices of the sign of F_AB (docs/theory.md 7.5) and the force
//! field on a test intruder around the default square (docs/theory.md 6.5, 8: SSW12 Fig. 5 / Table 1).

use crate::common::run_cli;
use grancasimir::math::fixed_points::EquilibriumKind;
use grancasimir::study::model::ModelSwitches;
use grancasimir::study::parse::GridSize;
use grancasimir::study::{field, phase};
use grancasimir::theory::maps::phase::Plane;
use grancasimir::theory::GeometryRule;
use std::path::PathBuf;

/// The brief's tolerance on phi_c against docs/theory.md 7.5 (three-digit table values).
const PHI_C_TOLERANCE: f64 = 0.005;
/// Brent tolerance used in the tests.
const ROOT_TOLERANCE: f64 = 1e-6;

/// The phase slices of docs/theory.md 7.5 were computed with SSW12's axis construction.
fn axis() -> ModelSwitches {
    ModelSwitches {
        geometry: Some(GeometryRule::Axis),
        ..Default::default()
    }
}

fn small_phase(grid: (usize, usize)) -> phase::PhaseSettings {
    phase::PhaseSettings {
        model: axis(),
        plane: Plane::PhiAlpha,
        grid: Some(GridSize {
            nx: grid.0,
            ny: grid.1,
        }),
        others: Some(Vec::new()),
        tolerance: ROOT_TOLERANCE,
        ..phase::PhaseSettings::default()
    }
}

fn phi_c(points: &[grancasimir::theory::maps::phase::InterfacePoint], row: f64) -> Vec<f64> {
    points
        .iter()
        .filter(|p| (p.y - row).abs() < 1e-12)
        .map(|p| p.x)
        .collect()
}

#[test]
fn phase_phi_alpha_interface_matches_theory_7_5_at_the_default_rows() {
    // A coarse 12 x 6 grid: the default rows alpha = 0.6, 0.7, 0.8, 0.9, 0.95 are inserted exactly.
    let out = phase::execute(&small_phase((12, 6))).unwrap();
    let slice = &out.slice;
    for (alpha, expected) in [(0.6, 0.479), (0.7, 0.497), (0.8, 0.551)] {
        let roots = phi_c(&slice.interface, alpha);
        assert_eq!(roots.len(), 1, "alpha = {alpha}: {roots:?}");
        assert!(
            (roots[0] - expected).abs() < PHI_C_TOLERANCE,
            "alpha = {alpha}: phi_c = {} vs {expected}",
            roots[0]
        );
    }
    // docs/theory.md 7.5: repulsive throughout below 0.68 at alpha = 0.9 and 0.95.
    for alpha in [0.9, 0.95] {
        assert!(phi_c(&slice.interface, alpha).is_empty());
    }
    assert_eq!(slice.ys.len(), 6 + 5);
    assert!(out.files.is_empty());
}

#[test]
fn phase_phi_d_interface_matches_theory_7_5_versus_distance() {
    let args = phase::PhaseSettings {
        model: axis(),
        plane: Plane::PhiD,
        grid: Some(GridSize { nx: 12, ny: 4 }),
        others: Some(Vec::new()),
        tolerance: ROOT_TOLERANCE,
        ..phase::PhaseSettings::default()
    };
    let out = phase::execute(&args).unwrap();
    for (d, expected) in [(30.0, 0.551), (40.0, 0.616), (50.0, 0.631), (70.0, 0.634)] {
        let roots = phi_c(&out.slice.interface, d);
        assert_eq!(roots.len(), 1, "d = {d}: {roots:?}");
        assert!(
            (roots[0] - expected).abs() < PHI_C_TOLERANCE,
            "d = {d}: {} vs {expected}",
            roots[0]
        );
    }
}

#[test]
fn sweep_quadrature_agrees_with_the_standard_tables() {
    // The documented accuracy of `--quadrature sweep` (phase::sweep_settings).
    let coarse = phase::execute(&small_phase((10, 4))).unwrap();
    let fine = phase::execute(&phase::PhaseSettings {
        quadrature: phase::Quadrature::Standard,
        ..small_phase((10, 4))
    })
    .unwrap();
    let max_difference = coarse
        .slice
        .forces
        .iter()
        .flatten()
        .zip(fine.slice.forces.iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(max_difference < 2e-6, "{max_difference}");
    for (a, b) in coarse.slice.interface.iter().zip(&fine.slice.interface) {
        assert!((a.x - b.x).abs() < 1e-5, "{a:?} {b:?}");
    }
}

#[test]
fn phase_cli_writes_grid_interface_surface_and_figure() {
    let dir = std::env::temp_dir().join(format!("grancasimir-maps-phase-{}", std::process::id()));
    let out = dir.join("p");
    let plot = dir.join("p.png");
    let output = run_cli(&[
        "phase",
        "--geometry",
        "axis",
        "--plane",
        "phi-alpha",
        "--fixed",
        "d=30",
        "--grid",
        "8x4",
        "--others",
        "40",
        "--surface",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("alpha = 0.8: phi_c = 0.551"), "{stdout}");
    let header = |suffix: &str| -> String {
        let text = std::fs::read_to_string(out.join(format!("phase-{suffix}.csv"))).unwrap();
        assert!(text.contains("# phase slice: plane phi-alpha, fixed d = 30"));
        text.lines()
            .find(|l| !l.starts_with('#'))
            .unwrap()
            .to_string()
    };
    assert_eq!(header("grid"), "phi,alpha,f");
    assert_eq!(header("interface"), "phi,d,alpha,branch");
    assert_eq!(header("surface"), "phi,d,alpha,branch");
    assert_eq!(crate::csv_files::check_every_csv_in(&out), 3);
    assert!(std::fs::metadata(&plot).unwrap().len() > 10_000);
    let bad = run_cli(&["phase", "--plane", "phi-alpha", "--fixed", "alpha=0.8"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("fixes `d`"));
    let _ = std::fs::remove_dir_all(dir);
}

/// The fixed parameter, the other interfaces' values, the box and the radius of `phase` are checked against what
/// the pair model takes, and a bad one is named as the flag with its value and range (before, `--fixed d=1000`
/// blamed "intruder A x = -400").
#[test]
fn phase_names_a_bad_fixed_value_box_or_radius_as_the_flag() {
    for (args, flag, range) in [
        (
            &["--fixed", "d=1000"][..],
            "`--fixed` = 1000",
            "d in [2R + 2, L - 2R - 2] = [22, 178]",
        ),
        (&["--others", "1000"][..], "`--others` = 1000", "[22, 178]"),
        (
            &["--box-side", "20"][..],
            "`--box-side / --radius`",
            "box_side >= 4 radius + 4 = 44",
        ),
        (&["--radius", "0"][..], "`--radius` = 0", "radius > 0"),
        (
            &["--plane", "phi-d", "--fixed", "alpha=1.5"][..],
            "`--fixed` = 1.5",
            "alpha in (0, 1]",
        ),
    ] {
        let mut all = vec!["-q", "phase", "--grid", "3x3"];
        all.extend_from_slice(args);
        let o = run_cli(&all);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(flag) && e.contains(range), "{args:?}: {e}");
        assert!(!e.contains("intruder A"), "{args:?}: {e}");
    }
}

/// `phase` and `field` warn past the fluid branch (phi above 0.70) as `state`, `structure` and `force` do; the
/// default slice does not.
#[test]
fn phase_and_field_warn_past_the_fluid_branch() {
    let warned = |args: &[&str]| {
        let o = run_cli(args);
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{args:?}: {e}");
        e.contains("warning:") && e.contains("above the fluid branch")
    };
    assert!(warned(&[
        "-q",
        "phase",
        "--grid",
        "3x3",
        "--others",
        "--phi-range",
        "0.3,0.75"
    ]));
    assert!(warned(&[
        "-q", "phase", "--plane", "d-alpha", "--fixed", "phi=0.72", "--grid", "3x3", "--others"
    ]));
    assert!(!warned(&["-q", "phase", "--grid", "3x3", "--others"]));
    assert!(warned(&[
        "-q",
        "field",
        "--phi",
        "0.75",
        "--grid",
        "5x5",
        "--trajectories",
        "none"
    ]));
}

/// What the tests pin of a field on the default square.
#[derive(Debug)]
struct FieldSummary {
    excluded: usize,
    nodes: usize,
    attracted: usize,
    force_free: usize,
    equilibria: usize,
    degenerate: usize,
    /// Degenerate equilibria whose non-zero eigenvalue is negative (stable across their segment).
    transversally_stable: usize,
    /// Largest distance of an attracted node from the nearest fixed centre (r).
    attraction_reach: f64,
    outline_segments: usize,
    table: Vec<(String, f64, f64)>,
    near_zero: f64,
    angles: [usize; 12],
}

fn square_field(phi: f64) -> FieldSummary {
    let mut args = field::FieldSettings {
        config: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/configs/square.toml"),
        ..field::FieldSettings::default()
    };
    args.model.phi = Some(phi);
    let out = field::execute(&args).unwrap();
    let map = &out.map;
    let centres = [[70.0, 70.0], [130.0, 70.0], [130.0, 130.0], [70.0, 130.0]];
    let mut summary = FieldSummary {
        excluded: 0,
        nodes: 0,
        attracted: 0,
        force_free: 0,
        equilibria: map.equilibria.len(),
        degenerate: 0,
        transversally_stable: 0,
        attraction_reach: 0.0,
        outline_segments: map.attractive_outline.len(),
        near_zero: map.near_zero_fraction(),
        angles: map.angle_histogram(),
        table: out
            .table
            .iter()
            .map(|p| (p.name.clone(), p.f_abs, p.angle_deg))
            .collect(),
    };
    for (iy, &y) in map.grid.ys.iter().enumerate() {
        for (ix, &x) in map.grid.xs.iter().enumerate() {
            summary.nodes += 1;
            match map.forces[iy][ix] {
                None => summary.excluded += 1,
                Some([0.0, 0.0]) => summary.force_free += 1,
                Some(_) => {}
            }
            if map.attraction[iy][ix].is_some_and(|a| a > 0.0) {
                summary.attracted += 1;
                let reach = centres
                    .iter()
                    .map(|c| (x - c[0]).hypot(y - c[1]))
                    .fold(f64::INFINITY, f64::min);
                summary.attraction_reach = summary.attraction_reach.max(reach);
            }
        }
    }
    for e in &map.equilibria {
        if e.kind == EquilibriumKind::Degenerate {
            summary.degenerate += 1;
            let nonzero = if e.eigenvalues[0].0 != 0.0 {
                e.eigenvalues[0].0
            } else {
                e.eigenvalues[1].0
            };
            if nonzero < 0.0 {
                summary.transversally_stable += 1;
            }
        }
    }
    summary
}

#[test]
fn square_field_at_phi_024_is_repulsive_everywhere() {
    let s = square_field(0.24);
    // Default square: L = 200, four R = 10 intruders at (70|130, 70|130), test intruder R = 10, 100 x 100 grid on
    // [30, 170]^2, exclusion within 3R = 30 of each centre.
    assert_eq!((s.nodes, s.excluded), (10_000, 5_640));
    assert_eq!(s.attracted, 0, "entirely repulsive at phi = 0.24");
    assert_eq!(s.outline_segments, 0);
    // The default (normal) rule is rotation covariant: force-free only at isolated points, never on areas, and
    // forces in every direction (the axis rule left 44 % of the nodes exactly force-free, all along x or y).
    assert_eq!(s.force_free, 0);
    assert!(s.near_zero < 0.01, "{}", s.near_zero);
    assert!(s.angles.iter().all(|&n| n > 100), "{:?}", s.angles);
    assert_eq!(s.degenerate, 0, "no lines of equilibria");
    // The square's symmetry: the four bins around each diagonal hold the same counts.
    assert_eq!(s.angles[1], s.angles[4]);
    let (a, b, c) = (&s.table[0], &s.table[1], &s.table[2]);
    // Generic points: no component vanishes, and the directions are not multiples of 90 degrees.
    for p in [a, b, c] {
        assert!(p.1 > 1e-3, "{p:?}");
        assert!((p.2 / 90.0 - (p.2 / 90.0).round()).abs() > 0.02, "{p:?}");
    }
}

#[test]
fn square_field_at_phi_054_has_attractive_subdomains() {
    let s = square_field(0.54);
    assert_eq!(s.excluded, 5_640);
    assert!(
        s.attracted > 200 && s.attracted < 800,
        "about 10 % of the free nodes: {}",
        s.attracted
    );
    assert!(s.outline_segments > 0);
    // The attractive subdomains hug the exclusion circles.
    assert!(
        s.attraction_reach > 30.0 && s.attraction_reach < 45.0,
        "{}",
        s.attraction_reach
    );
    assert!(s.near_zero < 0.01, "{}", s.near_zero);
    assert!(s.equilibria >= 1 && s.degenerate == 0, "{s:?}");
    let weak = s.table[0].1;
    let strong = square_field(0.24).table[0].1;
    assert!(
        weak < strong,
        "|F| falls from 0.24 to 0.54 at A: {weak} vs {strong}"
    );
}

#[test]
fn field_cli_writes_its_four_tables_and_the_figure() {
    let dir = std::env::temp_dir().join(format!("grancasimir-maps-field-{}", std::process::id()));
    let out = dir.join("f");
    let plot = dir.join("f.svg");
    let output = run_cli(&[
        "field",
        "--phi",
        "0.54",
        "--grid",
        "40x40",
        "--ring-count",
        "8",
        "--start",
        "35,75;165,125",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let header = |suffix: &str| -> String {
        let text = std::fs::read_to_string(out.join(format!("field-{suffix}.csv"))).unwrap();
        text.lines()
            .find(|l| !l.starts_with('#'))
            .unwrap()
            .to_string()
    };
    assert_eq!(header("grid"), "x,y,f_x,f_y,f_abs,angle_deg,attraction");
    assert_eq!(crate::csv_files::check_every_csv_in(&out), 4);
    assert_eq!(
        header("equilibria"),
        "x,y,kind,eig1_re,eig1_im,eig2_re,eig2_im"
    );
    assert_eq!(header("trajectories"), "trajectory,step,x,y,stop");
    assert_eq!(header("points"), "name,x,y,f_abs,angle_deg");
    let trajectories = std::fs::read_to_string(out.join("field-trajectories.csv")).unwrap();
    assert!(
        trajectories.lines().any(|l| l.starts_with("9,")),
        "10 trajectories"
    );
    assert!(std::fs::metadata(&plot).unwrap().len() > 10_000);
    let _ = std::fs::remove_dir_all(dir);
}
