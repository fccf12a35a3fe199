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

#[test]
fn a_band_chart_has_no_empty_row_and_names_its_window_and_marks_in_the_legend() {
    use gearchaos::plot::{write_bands, BandChart, BandMark, BandRow};
    let dir = tempfile::tempdir().unwrap();
    let (green, red) = ((0, 158, 115), (213, 40, 40));
    let c = BandChart {
        title: "bands".into(),
        x_label: "pinion speed (rpm)".into(),
        x_range: (0.0, 6000.0),
        rows: vec![
            BandRow {
                label: "top row".into(),
                bands: vec![(0.0, 6000.0, green)],
            },
            BandRow {
                label: "bottom row".into(),
                bands: vec![(0.0, 3000.0, green), (3000.0, 6000.0, red)],
            },
        ],
        legend: vec![("safe".into(), green), ("avoid".into(), red)],
        marks: vec![BandMark {
            at: 3270.0,
            label: "n_E1 3,270 rpm".into(),
        }],
        window: Some((2000.0, 4000.0, "required 2,000–4,000 rpm".into())),
        top: Some(TopAxis {
            label: "Omega".into(),
            per: 7400.0,
        }),
    };
    let stem = dir.path().join("bands");
    write_bands(&stem, &c, (1100, 262)).unwrap();
    let s = svg::read(&stem.with_extension("svg"));
    for t in [
        "top row",
        "bottom row",
        "n_E1 3,270 rpm",
        "required 2,000–4,000 rpm",
    ] {
        assert!(s.has_text(t), "{t} missing: {:?}", s.texts);
    }
    // The rows fill the plot from its top to its bottom: the outline of
    // the window (drawn over every row) spans exactly the painted rows.
    let painted: Vec<&svg::Rect> = s
        .rects
        .iter()
        .filter(|r| (r.fill == "#009E73" || r.fill == "#D52828") && r.w > 100.0)
        .collect();
    let top = painted.iter().map(|r| r.y).fold(f64::INFINITY, f64::min);
    let bottom = painted.iter().map(|r| r.y + r.h).fold(0.0, f64::max);
    let outline = s
        .rects
        .iter()
        .find(|r| r.fill == "none" && (r.h - (bottom - top)).abs() < 3.0)
        .unwrap_or_else(|| panic!("no window outline over rows {top}..{bottom}: {:?}", s.rects));
    assert!((outline.y - top).abs() < 3.0, "{} vs {top}", outline.y);
    // Two rows of equal height: nothing above the first.
    let heights: Vec<f64> = painted.iter().map(|r| r.h).collect();
    assert!(
        heights
            .iter()
            .all(|h| (h - (bottom - top) / 2.0).abs() < 2.0),
        "{heights:?}"
    );
}

#[test]
fn a_backlash_sweep_draws_the_motion_in_micrometres_and_both_directions_visible() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(dir.path(), "seed-backlash", "[sweep]\npoints = 4\n");
    let s = svg::read(&out.join("bifurcation.svg"));
    assert!(
        s.has_text("dynamic transmission error x = X·b (µm)"),
        "{:?}",
        s.texts
    );
    for t in ["Poincaré points, sweep up", "Poincaré points, sweep down"] {
        assert!(s.has_text(t), "{t}: {:?}", s.texts);
    }
    // The drawn x = X·b in µm of the recorded section points: the range
    // of X·b over bifurcation.csv, not of X (which rises as b falls).
    let (head, rows) = cli::csv(&out.join("bifurcation.csv"));
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n}: {head:?}"))
    };
    let (b, x) = (col("value"), col("X"));
    let num = |v: &str| v.parse::<f64>().unwrap_or(f64::NAN);
    let xb: Vec<f64> = rows
        .iter()
        .map(|f| num(&f[x]) * num(&f[b]) * 1e3)
        .filter(|v| v.is_finite())
        .collect();
    let hi = xb.iter().copied().fold(f64::MIN, f64::max);
    assert!(hi > 50.0 && hi < 2000.0, "x·b up to {hi} µm");
}

#[test]
fn a_run_up_and_down_names_both_legs_in_its_legends() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(
        dir.path(),
        "seed-runup",
        "[runup]\nto_rpm = 3000\ntime_s = 0.5\nback = true\ntimes_s = [0.5]\n",
    );
    let s = svg::read(&out.join("runup.svg"));
    for t in [
        "run-up (per mesh cycle)",
        "run-down (per mesh cycle)",
        "X max, run-up",
        "X min, run-down",
    ] {
        assert!(s.has_text(t), "{t}: {:?}", s.texts);
    }
}

#[test]
fn the_reports_dynamic_factor_map_outlines_the_cells_over_the_load_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(
        dir.path(),
        "seed-map",
        "[map]\nx_points = 8\ny_points = 3\n",
    );
    let o = cli::gearchaos(dir.path(), &["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", cli::stderr(&o));
    let s = svg::read(&out.join("report_points/seed-map-dynamic-factor.svg"));
    // The contour from map.csv independently: one cell edge per pair of
    // neighbours on either side of the default load limit 2 (no design
    // study in the report).
    let (head, rows) = cli::csv(&out.join("map.csv"));
    let df = head.iter().position(|h| h == "dynamic_factor").unwrap();
    let over: Vec<bool> = rows
        .iter()
        .map(|f| f[df].parse::<f64>().unwrap() > 2.0)
        .collect();
    assert_eq!(over.len(), 24);
    let (nx, ny) = (8, 3);
    let mut edges = 0;
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            edges += usize::from(i + 1 < nx && over[k] != over[k + 1]);
            edges += usize::from(j + 1 < ny && over[k] != over[k + nx]);
        }
    }
    assert!(
        over.iter().any(|o| *o) && over.iter().any(|o| !*o),
        "{over:?}"
    );
    let drawn = s
        .lines
        .iter()
        .filter(|l| l.stroke == "#000000" && l.width == 2.0 && l.points.len() == 2)
        .count();
    assert_eq!(drawn, edges, "contour segments");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("cells over dynamic factor 2"), "caption");
}
