//! The figures a design review reads, checked in their SVG: line styles,
//! colour bars, labels and the rpm / Omega axes. Each kind is rendered
//! (through the library for the plot primitives, through the binary on
//! short versions of the bundled studies for the result figures) and its
//! SVG read back.

use crate::common::cli;
use crate::common::svg;

use gearchaos::plot::{
    write_figure, write_heatmap, ColourBar, ColourScale, Figure, HeatMap, Mark, Note, Panel,
    Series, TopAxis,
};
use std::path::Path;

fn run(dir: &Path, study: &str, extra: &str) -> std::path::PathBuf {
    let file = dir.join(format!("{study}.toml"));
    std::fs::write(
        &file,
        format!(
            "extends = \"{}\"\nname = \"{study}\"\n{extra}",
            cli::studies().join(format!("{study}.toml")).display()
        ),
    )
    .unwrap();
    let out = dir.join(study);
    let o = cli::gearchaos(
        dir,
        &[
            "run",
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{study}: {}", cli::stderr(&o));
    out
}

/// Tick labels: whole numbers of four digits and more grouped (`2,000`),
/// none printed as `2000.0`.
fn assert_ticks_read_well(s: &svg::Svg, what: &str) {
    assert!(
        s.texts.iter().any(|t| svg::is_grouped_whole(t)),
        "{what}: no tick label with a thousands separator in {:?}",
        s.texts
    );
    let padded: Vec<&String> = s.texts.iter().filter(|t| svg::is_padded_whole(t)).collect();
    assert!(padded.is_empty(), "{what}: padded tick labels {padded:?}");
}

#[test]
fn line_styles_notes_the_top_axis_and_the_colour_bar_reach_the_svg() {
    let dir = tempfile::tempdir().unwrap();
    let line = |mark, color| Series {
        label: format!("{mark:?}"),
        points: (0..=100)
            .map(|k| (80.0 * k as f64, (k % 7) as f64))
            .collect(),
        color,
        mark,
    };
    let fig = Figure {
        title: "styles".into(),
        size: (1000, 600),
        panels: vec![Panel {
            x_label: "pinion speed (rpm)".into(),
            y_label: "y".into(),
            series: vec![
                line(Mark::Line(2), (10, 20, 30)),
                line(Mark::Dashed(2), (40, 50, 60)),
                line(Mark::Dotted(1), (70, 80, 90)),
            ],
            weight: 1.0,
            top: Some(TopAxis {
                label: "Omega on top".into(),
                per: 8000.0,
            }),
            notes: vec![Note {
                at: (4000.0, 3.0),
                text: "F 4,000 rpm".into(),
                color: (0, 0, 0),
                size: 12,
            }],
            ..Default::default()
        }],
    };
    let stem = dir.path().join("styles");
    write_figure(&stem, &fig).unwrap();
    let s = svg::read(&stem.with_extension("svg"));
    // The solid line is drawn whole; the dashed and dotted ones in many
    // short pieces (8 px dashes, 2 px dots) along the same path.
    let solid: Vec<&svg::Polyline> = s.lines.iter().filter(|l| l.stroke == "#0A141E").collect();
    assert_eq!(solid.len(), 2, "solid line and its legend sample");
    assert!(solid.iter().any(|l| l.length() > 2000.0));
    let dashes = s.dashes("#28323C", 10.0);
    let dots = s.dashes("#46505A", 4.0);
    assert!(
        dashes > 100 && dots > 2 * dashes,
        "{dashes} dashes, {dots} dots"
    );
    assert!(s.has_text("F 4,000 rpm") && s.has_text("Omega on top"));
    // The top axis is the bottom one over 8,000: 0 .. 1 in round steps,
    // while the bottom keeps its rpm ticks.
    assert!(s.has_text("0.2") && s.has_text("1.0") && s.has_text("8,000"));
    assert_ticks_read_well(&s, "styles");

    let bar = ColourBar {
        label: "amplitude, dB re 1 µm".into(),
        lo: -61.0,
        hi: -1.0,
        scale: ColourScale::Sequential,
    };
    let h = HeatMap {
        title: "bar".into(),
        x: vec![1.0, 2.0, 3.0],
        y: vec![1.0, 2.0],
        cells: vec![vec![Some(bar.colour(-50.0)); 3]; 2],
        colour_bar: Some(bar),
        ..Default::default()
    };
    let stem = dir.path().join("bar");
    write_heatmap(&stem, &h, (900, 600)).unwrap();
    let s = svg::read(&stem.with_extension("svg"));
    assert!(s.has_text("amplitude, dB re 1 µm"));
    assert!(
        s.bar_bands(s.width - 190.0, 20.0) >= 48,
        "a continuous bar, not a few boxes"
    );
    for t in ["-60", "-50", "-10"] {
        assert!(s.has_text(t), "bar tick {t} missing: {:?}", s.texts);
    }
}

/// Period 2 in a run-up as the figure module defines it (20 cycles in a
/// row returning after two), recomputed from `runup.csv`.
fn period_two_in(csv: &str) -> bool {
    let x: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    let mut run = 0;
    x.windows(3).any(|w| {
        let (one, two) = ((w[2] - w[1]).abs(), (w[2] - w[0]).abs());
        run = if one > 1e-3 && two < 0.1 * one {
            run + 1
        } else {
            0
        };
        run >= 20
    })
}

#[test]
fn the_campbell_diagram_has_a_db_colour_bar_and_labelled_thin_lines() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(
        dir.path(),
        "seed-runup",
        "[runup]\nto_rpm = 9000\ntime_s = 3\nback = false\ntimes_s = [3]\n",
    );
    let s = svg::read(&out.join("campbell.svg"));
    assert!(s.has_text("amplitude, dB re 1 µm"), "{:?}", s.texts);
    assert!(s.bar_bands(s.width - 190.0, 20.0) >= 48);
    // Orders 1x-3x as thin white lines with their labels; no thick dotted
    // bands.
    for t in ["1x", "2x", "3x"] {
        assert!(s.has_text(t), "order label {t} missing");
    }
    let orders = s
        .lines
        .iter()
        .filter(|l| l.stroke == "#FFFFFF" && l.width <= 1.0 && l.length() > 200.0)
        .count();
    assert!(orders >= 3, "{orders} order lines");
    assert!(s.lines.iter().all(|l| l.width < 3.0));
    // The half orders exactly when the run passes through period 2.
    let p2 = period_two_in(&std::fs::read_to_string(out.join("runup.csv")).unwrap());
    assert_eq!(s.has_text("0.5x"), p2, "half orders drawn: {}", !p2);
    // Natural frequencies labelled with their mode, dashed.
    assert!(
        s.texts
            .iter()
            .any(|t| t.starts_with("mesh (torsional)") && t.ends_with(" Hz")),
        "{:?}",
        s.texts
    );
    assert!(s.dashes("#FFAAAA", 10.0) > 50);
    assert!(s.has_text("pinion speed (rpm)") && s.has_text("Omega = w_mesh / w_n"));
    assert_ticks_read_well(&s, "campbell");
}

#[test]
fn speed_figures_of_a_physical_study_read_in_rpm_with_omega_on_top() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = run(
        dir.path(),
        "seed-speed",
        "[sweep]\npoints = 12\ndirection = \"up\"\n",
    );
    for f in ["bifurcation.svg", "dynamic_factor.svg"] {
        let s = svg::read(&sweep.join(f));
        assert!(s.has_text("pinion speed (rpm)"), "{f}: {:?}", s.texts);
        assert!(s.has_text("Omega = w_mesh / w_n"), "{f}");
        assert_ticks_read_well(&s, f);
    }
    let map = run(
        dir.path(),
        "seed-map",
        "[map]\nx_points = 6\ny_points = 4\n",
    );
    for (f, label) in [
        ("map_lle.svg", "LLE (per tau)"),
        ("map_dynamic_factor.svg", "dynamic factor"),
    ] {
        let s = svg::read(&map.join(f));
        assert!(s.has_text(label), "{f}: {:?}", s.texts);
        assert!(s.bar_bands(s.width - 190.0, 20.0) >= 48, "{f}: colour bar");
        assert!(s.has_text("pinion speed (rpm)") && s.has_text("Omega = w_mesh / w_n"));
        assert_ticks_read_well(&s, f);
    }
}
