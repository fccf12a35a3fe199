//! # Figures (SVG and PNG)
//!
//! Owns the drawing of result figures with `plotters`: a [`Figure`] is a stack
//! of [`Panel`]s sharing a width; each panel holds line and point series.
//! Every figure is written twice, as SVG and PNG, each through a temporary
//! file renamed into place, so a crash never leaves a half-drawn figure.
//!
//! Text needs a font, and plotters' default font stack needs fontconfig and
//! freetype system libraries; instead DejaVu Sans (permissive licence, text in
//! `assets/fonts/LICENSE-DejaVu.txt`) is embedded and registered with
//! plotters' `ab_glyph` backend, so figures build and draw text on a machine
//! with no system packages.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn ensure_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; a failure here would be a build defect.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The drawing backend failed (its error's text: plotters' backend
    /// errors are a distinct type per backend).
    #[error("{path}: {message}")]
    Draw {
        /// The figure file.
        path: String,
        /// What the backend reported.
        message: String,
    },
    /// The drawn file could not be moved into place.
    #[error("{path}: {source}")]
    Io {
        /// The figure file.
        path: String,
        /// The i/o error.
        source: std::io::Error,
    },
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// Connected line of the given width (px).
    Line(u32),
    /// Filled dots of the given radius (px).
    Dots(u32),
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Points `(x, y)`; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// Line or dots.
    pub mark: Mark,
}

/// A plot panel.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Panel caption (empty: none).
    pub caption: String,
    /// X-axis label with unit.
    pub x_label: String,
    /// Y-axis label with unit.
    pub y_label: String,
    /// Data.
    pub series: Vec<Series>,
    /// Fixed x range (default: the data range).
    pub x_range: Option<(f64, f64)>,
    /// Relative height of this panel in the figure.
    pub weight: f64,
}

/// A figure: panels stacked top to bottom.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title over the whole figure.
    pub title: String,
    /// Panels.
    pub panels: Vec<Panel>,
    /// Size in px.
    pub size: (u32, u32),
}

/// Colour palette (colour-blind friendly, Okabe–Ito).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

fn data_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    // A spread far below the values' size (e.g. the Poincaré points of a
    // settled periodic orbit) is shown as what it is: one spot.
    let min_span = 1e-2 * lo.abs().max(hi.abs()).max(1.0);
    if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        return (mid - 0.5 * min_span, mid + 0.5 * min_span);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Drops dots that would land on the same spot (1/2000 of the x range,
/// 1/1000 of the y range): a periodic orbit's hundreds of identical Poincaré
/// points become one element, which keeps SVG files small.
fn dedupe_pixels(
    points: Vec<(f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<(f64, f64)> {
    let (sx, sy) = (
        2000.0 / (x1 - x0).max(1e-300),
        1000.0 / (y1 - y0).max(1e-300),
    );
    let mut seen = std::collections::HashSet::new();
    points
        .into_iter()
        .filter(|(x, y)| {
            seen.insert((
                ((x - x0) * sx).round() as i64,
                ((y - y0) * sy).round() as i64,
            ))
        })
        .collect()
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let pts = || p.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = p.x_range.unwrap_or_else(|| data_range(pts().map(|q| q.0)));
    let (y0, y1) = data_range(pts().map(|q| q.1));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut any_label = false;
    for s in &p.series {
        let c = RGBColor(s.color.0, s.color.1, s.color.2);
        let finite: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let ann = match s.mark {
            Mark::Line(w) => chart
                .draw_series(LineSeries::new(finite, c.stroke_width(w)))
                .map_err(|e| e.to_string())?,
            Mark::Dots(r) => chart
                .draw_series(
                    dedupe_pixels(finite, (x0, x1), (y0, y1))
                        .into_iter()
                        .map(|q| Circle::new(q, r, c.filled())),
                )
                .map_err(|e| e.to_string())?,
        };
        if !s.label.is_empty() {
            any_label = true;
            ann.label(s.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 14, y + 4)], c.filled()));
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&fig.title, ("sans-serif", 22))
        .map_err(|e| e.to_string())?;
    let mut rest = root;
    for (i, p) in fig.panels.iter().enumerate() {
        if i + 1 == fig.panels.len() {
            draw_panel(&rest, p)?;
        } else {
            let h = rest.dim_in_pixel().1 as f64;
            let remaining: f64 = fig.panels[i..].iter().map(|q| q.weight.max(0.1)).sum();
            let cut = (h * p.weight.max(0.1) / remaining) as u32;
            let (top, bottom) = rest.split_vertically(cut);
            draw_panel(&top, p)?;
            rest = bottom;
        }
    }
    rest.present().map_err(|e| e.to_string())
}

/// Writes `fig` to `<stem>.svg` and `<stem>.png`.
pub fn write_figure(stem: &Path, fig: &Figure) -> Result<(), PlotError> {
    write_svg_png(
        stem,
        fig.size,
        |root| draw_figure(root, fig),
        |root| draw_figure(root, fig),
    )
}

/// Draws into `<stem>.svg` and `<stem>.png` through temporary files renamed
/// into place (one closure per backend: plotters' backends are distinct types).
fn write_svg_png(
    stem: &Path,
    size: (u32, u32),
    svg_draw: impl FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
    png_draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    ensure_font();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let svg_tmp = stem.with_extension("svg.tmp");
    let png_tmp = stem.with_extension("tmp.png");
    let draw = |file: &Path| {
        let path = file.display().to_string();
        move |message| PlotError::Draw { path, message }
    };
    let io = |file: &Path| {
        let path = file.display().to_string();
        move |source| PlotError::Io { path, source }
    };
    svg_draw(SVGBackend::new(&svg_tmp, size).into_drawing_area()).map_err(draw(&svg))?;
    png_draw(BitMapBackend::new(&png_tmp, size).into_drawing_area()).map_err(draw(&png))?;
    std::fs::rename(&svg_tmp, &svg).map_err(io(&svg))?;
    std::fs::rename(&png_tmp, &png).map_err(io(&png))?;
    Ok(())
}

/// A heat map: one coloured cell per grid point.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// X-axis label with unit.
    pub x_label: String,
    /// Y-axis label with unit.
    pub y_label: String,
    /// Cell centres along x (ascending or descending).
    pub x: Vec<f64>,
    /// Cell centres along y.
    pub y: Vec<f64>,
    /// `cells[j][i]`: colour at `(x[i], y[j])`, None for no data.
    pub cells: Vec<Vec<Option<(u8, u8, u8)>>>,
    /// Legend entries.
    pub legend: Vec<(String, (u8, u8, u8))>,
    /// Extra points drawn over the map (e.g. evaluated designs).
    pub overlay: Vec<(f64, f64)>,
    /// One point drawn large (e.g. the best design).
    pub highlight: Option<(f64, f64)>,
}

fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        let h = 0.5 * c[0].abs().max(1e-9);
        return vec![c[0] - h, c[0] + h];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for i in 0..n - 1 {
        e.push(0.5 * (c[i] + c[i + 1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

fn draw_heatmap<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    h: &HeatMap,
) -> Result<(), String> {
    heatmap_in(&root, h)?;
    root.present().map_err(|e| e.to_string())
}

fn heatmap_in<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &HeatMap,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (ex, ey) = (edges(&h.x), edges(&h.y));
    let span = |e: &[f64]| {
        let lo = e.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let ((x0, x1), (y0, y1)) = (span(&ex), span(&ey));
    let (area, legend_area) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(190));
    let mut chart = ChartBuilder::on(&area)
        .caption(&h.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for (j, row) in h.cells.iter().enumerate() {
        for (i, c) in row.iter().enumerate() {
            if let Some((r, g, b)) = c {
                let rect = Rectangle::new(
                    [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                    RGBColor(*r, *g, *b).filled(),
                );
                chart
                    .draw_series(std::iter::once(rect))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    if !h.overlay.is_empty() {
        chart
            .draw_series(h.overlay.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))
            .map_err(|e| e.to_string())?;
    }
    if let Some(p) = h.highlight {
        chart
            .draw_series([
                Circle::new(p, 9, RGBColor(213, 40, 40).stroke_width(3)),
                Circle::new(p, 3, WHITE.filled()),
            ])
            .map_err(|e| e.to_string())?;
    }
    for (k, (label, (r, g, b))) in h.legend.iter().enumerate() {
        let y = 60 + 24 * k as i32;
        legend_area
            .draw(&Rectangle::new(
                [(10, y), (28, y + 16)],
                RGBColor(*r, *g, *b).filled(),
            ))
            .map_err(|e| e.to_string())?;
        legend_area
            .draw(&Text::new(label.clone(), (34, y + 1), ("sans-serif", 14)))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Writes a heat map to `<stem>.svg` and `<stem>.png`.
pub fn write_heatmap(stem: &Path, h: &HeatMap, size: (u32, u32)) -> Result<(), PlotError> {
    write_svg_png(
        stem,
        size,
        |root| draw_heatmap(root, h),
        |root| draw_heatmap(root, h),
    )
}

/// Heat maps side by side under one title, `cols` to a row, each panel
/// `panel` px (e.g. the slices of a 3-D map), written to `<stem>.svg` and
/// `<stem>.png`.
pub fn write_heatmap_grid(
    stem: &Path,
    title: &str,
    maps: &[HeatMap],
    cols: usize,
    panel: (u32, u32),
) -> Result<(), PlotError> {
    let cols = cols.clamp(1, maps.len().max(1));
    let rows = maps.len().div_ceil(cols).max(1);
    let size = (panel.0 * cols as u32, panel.1 * rows as u32 + 40);
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        title: &str,
        maps: &[HeatMap],
        (rows, cols): (usize, usize),
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?;
        for (area, h) in root.split_evenly((rows, cols)).iter().zip(maps) {
            heatmap_in(area, h)?;
        }
        root.present().map_err(|e| e.to_string())
    }
    write_svg_png(
        stem,
        size,
        |root| draw(root, title, maps, (rows, cols)),
        |root| draw(root, title, maps, (rows, cols)),
    )
}

/// Colour of `v` on a sequential scale over `[lo, hi]` (dark blue -> yellow).
pub fn sequential(v: f64, lo: f64, hi: f64) -> (u8, u8, u8) {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let f = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = f * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + t * (q - p)).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Colour of `v` on a diverging scale symmetric about 0 over `[-a, a]`
/// (blue negative, white zero, red positive).
pub fn diverging(v: f64, a: f64) -> (u8, u8, u8) {
    let f = if a > 0.0 {
        (v / a).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix = |p: f64, q: f64, t: f64| (p + t * (q - p)).round() as u8;
    if f < 0.0 {
        let t = -f;
        (
            mix(247.0, 33.0, t),
            mix(247.0, 102.0, t),
            mix(247.0, 172.0, t),
        )
    } else {
        (
            mix(247.0, 178.0, f),
            mix(247.0, 24.0, f),
            mix(247.0, 43.0, f),
        )
    }
}
