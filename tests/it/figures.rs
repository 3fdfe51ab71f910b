//! The figure style of `reproduce` (docs/figures.md): every legend entry is a series that is drawn, with the
//! stroke it is drawn with, and every MD point carries an error bar. Runs `reproduce --quick` through the library
//! in the repository root, so the recorded MD of `data/validation/` is on the figures.

use grancasimir::cli::reproduce::{execute, Args, FigureFormat};
use grancasimir::plot::lines::Stroke;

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
    let _ = std::fs::remove_dir_all(out_dir);
}
