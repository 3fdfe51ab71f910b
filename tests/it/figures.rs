//! The figure style of `reproduce` (docs/figures.md): every legend entry is a series that is drawn, with the
//! stroke it is drawn with, and every MD point carries an error bar. Runs `reproduce --quick` through the library
//! in the repository root, so the recorded MD of `data/validation/` is on the figures.

use grancasimir::plot::lines::Stroke;
use grancasimir::study::reproduce::{execute, FigureFormat, ReproduceSettings as Args};

#[test]
fn legends_list_what_is_drawn_and_md_points_carry_error_bars() {
    let out_dir = std::env::temp_dir().join(format!("grancasimir-figures-{}", std::process::id()));
    // The MD folders are named relative to the repository root, where cargo runs integration tests.
    assert!(std::path::Path::new("data/validation").exists());
    let out = execute(&Args {
        out: Some(out_dir.clone()),
        quick: true,
        format: vec![FigureFormat::Png],
        ..Args::default()
    })
    .unwrap();
    let stems: Vec<&str> = out.line_figures.iter().map(|(s, _)| s.as_str()).collect();
    for family in [
        "fig1b-force-vs-phi",
        "fig2-control-parameters",
        "fig3-triples",
        "fig4e-chain",
    ] {
        assert!(stems.contains(&family), "{family} missing from {stems:?}");
    }
    for (stem, panels) in &out.line_figures {
        for panel in panels {
            let entries = panel.legend_entries();
            let labelled: Vec<_> = panel
                .series
                .iter()
                .filter(|s| !s.label.is_empty())
                .collect();
            // No entry without a curve: every labelled series draws something, and is listed once.
            assert_eq!(
                entries.len(),
                labelled.len(),
                "{stem} / {}: legend {:?}",
                panel.title,
                entries.iter().map(|e| &e.label).collect::<Vec<_>>()
            );
            for (entry, series) in entries.iter().zip(&labelled) {
                assert_eq!(entry.label, series.label);
                let expected = match (series.markers, series.errors.is_some(), series.dashed) {
                    (true, true, _) => Stroke::MarkersWithErrors,
                    (true, false, _) => Stroke::Markers,
                    (false, _, true) if series.dotted_line => Stroke::DashedWithMarkers,
                    (false, _, true) => Stroke::Dashed,
                    _ if series.dotted_line => Stroke::SolidWithMarkers,
                    _ => Stroke::Solid,
                };
                assert_eq!(entry.stroke, expected, "{stem}: {}", entry.label);
            }
            // Every MD series: markers with a finite, positive error bar on every point.
            for s in panel.series.iter().filter(|s| s.label.starts_with("MD")) {
                assert_eq!(s.stroke(), Stroke::MarkersWithErrors, "{stem}: {}", s.label);
                let errors = s.errors.as_ref().unwrap();
                for (segment, bars) in s.segments.iter().zip(errors) {
                    assert_eq!(segment.len(), bars.len(), "{stem}: {}", s.label);
                    assert!(
                        bars.iter()
                            .all(|e| e.iter().any(|v| v.is_finite() && *v > 0.0)),
                        "{stem}: {} has a point without an error bar: {bars:?}",
                        s.label
                    );
                }
            }
        }
    }
    // SSW12 draws simulation points on Figs. 1b, 2a and 3a-b: ours does too.
    let md_series = |stem: &str, panel: usize| {
        let (_, panels) = out.line_figures.iter().find(|(s, _)| s == stem).unwrap();
        panels[panel]
            .series
            .iter()
            .filter(|s| s.label.starts_with("MD"))
            .count()
    };
    assert!(md_series("fig1b-force-vs-phi", 0) >= 1);
    assert!(md_series("fig2-control-parameters", 0) >= 1);
    assert!(md_series("fig3-triples", 0) >= 1 && md_series("fig3-triples", 1) >= 1);
    assert!(out.files.iter().any(|f| f.ends_with("fig1b-md.csv")));
    // Every CSV it wrote loads cleanly (one field count, typed columns).
    for file in out
        .files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "csv"))
    {
        crate::csv_files::check_csv(file).unwrap();
    }
    let _ = std::fs::remove_dir_all(out_dir);
}

#[test]
fn map_legends_list_the_interfaces_drawn_solid_or_dashed() {
    use grancasimir::plot::heatmap::legend_entries;
    use grancasimir::study::phase::{execute, overlays, GridSize, PhaseSettings as Args};
    // The phi-d slice at alpha = 0.8 with alpha = 0.7 and 0.9 dashed (Fig. 4b), on a small grid.
    let args = Args {
        grid: Some(GridSize { nx: 16, ny: 12 }),
        ..Args::default()
    };
    let out = execute(&args).unwrap();
    let drawn = overlays(args.plane, &out);
    let entries = legend_entries(&drawn);
    assert!(!entries.is_empty());
    // The slice's own interface first, solid; every other entry dashed; none without a drawn piece.
    assert!(!entries[0].1, "{entries:?}");
    assert!(entries[1..].iter().all(|e| e.1), "{entries:?}");
    for (label, _) in &entries {
        let o = drawn.iter().find(|o| &o.label == label).unwrap();
        let finite = o.points.iter().filter(|p| p.0.is_finite()).count();
        assert!(finite >= 2, "{label}: {finite} points");
    }
    // An interface that does not cross the slice has no entry.
    for o in &drawn {
        if o.points.iter().all(|p| !p.0.is_finite()) {
            assert!(!entries.iter().any(|e| e.0 == o.label), "{}", o.label);
        }
    }
}

#[test]
fn structure_figure_legend_lists_theory_and_md_and_every_md_point_has_an_error_bar() {
    use grancasimir::validation::report::{compare_structure, structure_panels};
    use grancasimir::validation::RunFolder;
    // The recorded structure run of figures/validation-structure.png.
    let folder = RunFolder::new("data/validation/structure", 0.0);
    let mut comparisons = Vec::new();
    for label in ["bulk-0.24", "bulk-0.66"] {
        let point = folder.load_finished(label).unwrap().unwrap();
        comparisons.push(compare_structure(&point).unwrap().unwrap());
    }
    let panels = structure_panels(&comparisons);
    assert_eq!(panels.len(), 2);
    for panel in &panels {
        let entries = panel.legend_entries();
        // Five factors, each a theory line and MD points, each listed once as drawn.
        assert_eq!(entries.len(), 10, "{}", panel.title);
        for (entry, series) in entries.iter().zip(panel.series.iter()) {
            assert_eq!(entry.label, series.label);
            assert_eq!(entry.stroke, series.stroke(), "{}", entry.label);
        }
        for s in panel.series.iter().filter(|s| s.label.ends_with("MD")) {
            assert_eq!(s.stroke(), Stroke::MarkersWithErrors, "{}", s.label);
            let bars = &s.errors.as_ref().unwrap()[0];
            assert_eq!(bars.len(), s.segments[0].len());
            assert!(
                bars.iter().all(|e| e[1].is_finite() && e[1] > 0.0),
                "{}",
                s.label
            );
        }
        for s in panel.series.iter().filter(|s| s.label.ends_with("theory")) {
            assert_eq!(s.stroke(), Stroke::Solid, "{}", s.label);
        }
    }
}

#[test]
fn field_legend_lists_the_lines_drawn_and_each_equilibrium_kind_is_named_once() {
    use grancasimir::plot::heatmap::legend_entries;
    use grancasimir::study::field::{execute, marked_points, overlay_lines, FieldSettings};
    use grancasimir::study::model::ModelOverrides;
    use grancasimir::study::parse::GridSize;
    // The square of Fig. 5 at phi = 0.54 (the default configuration), on a coarse grid.
    let settings = FieldSettings {
        model: ModelOverrides {
            phi: Some(0.54),
            ..ModelOverrides::default()
        },
        grid: Some(GridSize { nx: 30, ny: 30 }),
        ..FieldSettings::default()
    };
    let out = execute(&settings).unwrap();
    let lines = overlay_lines(&out.map);
    let entries = legend_entries(&lines);
    // One entry for the trajectories (solid, as drawn), one for the attractive boundary if there is one; no
    // entry for a line that draws nothing, none twice.
    assert!(
        entries
            .iter()
            .any(|e| e.0 == "trajectories (overdamped)" && !e.1),
        "{entries:?}"
    );
    for (label, dashed) in &entries {
        let drawn: Vec<_> = lines.iter().filter(|l| &l.label == label).collect();
        assert_eq!(drawn.len(), 1, "{label}");
        assert_eq!(drawn[0].dashed, *dashed, "{label}");
        assert!(
            drawn[0].points.iter().filter(|p| p.0.is_finite()).count() >= 2,
            "{label}"
        );
    }
    // The equilibria are labelled by example: the first of each kind carries its name, the others none.
    let points = marked_points(&out.map, &out.table);
    let kinds: std::collections::BTreeSet<String> = out
        .map
        .equilibria
        .iter()
        .map(|e| e.kind.to_string())
        .collect();
    assert!(!kinds.is_empty());
    for kind in &kinds {
        let named = points
            .iter()
            .filter(|p| p.text == format!(" {kind} equilibrium"))
            .count();
        assert_eq!(named, 1, "{kind}");
    }
}
