//! Heat maps: one coloured cell per grid point, with a categorical legend
//! or a continuous colour bar beside it, and lines, points and notes drawn
//! over the cells (e.g. a Campbell diagram's order lines, the designs an
//! optimiser evaluated).

use super::axis::{nice_ticks, tick_label, Note, TopAxis};
use super::colour::ColourBar;
use super::{
    draw_notes, draw_series_in, with_top_axis, write_svg_png, Chart, PlotError, Series, AXIS_PX,
    TICK_PX,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A heat map: one coloured cell per grid point.
#[derive(Debug, Clone, Default)]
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
    /// Legend entries (categories).
    pub legend: Vec<(String, (u8, u8, u8))>,
    /// The continuous scale of the cells, drawn as a colour bar below the
    /// legend entries.
    pub colour_bar: Option<ColourBar>,
    /// Lines drawn over the cells (labels go to the notes, not a legend).
    pub lines: Vec<Series>,
    /// Text drawn over the cells.
    pub notes: Vec<Note>,
    /// Extra points drawn over the map (e.g. evaluated designs).
    pub overlay: Vec<(f64, f64)>,
    /// One point drawn large (e.g. the best design).
    pub highlight: Option<(f64, f64)>,
    /// A second scale on the top axis.
    pub top: Option<TopAxis>,
}

/// Cell edges of cell centres `c` (half-way between neighbours, half a
/// step beyond the ends), as a heat map draws its cells.
pub fn cell_edges(c: &[f64]) -> Vec<f64> {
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

/// Width of the legend column right of the map, px.
const LEGEND_WIDTH: u32 = 190;

fn heatmap_in<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &HeatMap,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (ex, ey) = (cell_edges(&h.x), cell_edges(&h.y));
    let span = |e: &[f64]| {
        let lo = e.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let ((x0, x1), (y0, y1)) = (span(&ex), span(&ey));
    let (area, legend_area) =
        root.split_horizontally(root.dim_in_pixel().0.saturating_sub(LEGEND_WIDTH));
    let chart = ChartBuilder::on(&area)
        .caption(&h.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .top_x_label_area_size(if h.top.is_some() { 48 } else { 0 })
        .y_label_area_size(84)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let ranges = ((x0, x1), (y0, y1));
    with_top_axis(chart, h.top.as_ref(), ranges.0, |chart| {
        cells_and_marks(chart, h, ranges)
    })?;
    let mut y = 60;
    for (label, (r, g, b)) in &h.legend {
        legend_area
            .draw(&Rectangle::new(
                [(10, y), (28, y + 16)],
                RGBColor(*r, *g, *b).filled(),
            ))
            .map_err(|e| e.to_string())?;
        legend_area
            .draw(&Text::new(label.clone(), (34, y + 1), ("sans-serif", 14)))
            .map_err(|e| e.to_string())?;
        y += 24;
    }
    if let Some(bar) = &h.colour_bar {
        let bottom = legend_area.dim_in_pixel().1 as i32 - 70;
        colour_bar(&legend_area, bar, (y + 10, bottom))?;
    }
    Ok(())
}

/// The mesh, the cells and everything drawn over them.
fn cells_and_marks<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    h: &HeatMap,
    ranges: ((f64, f64), (f64, f64)),
) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = ranges;
    let (ex, ey) = (cell_edges(&h.x), cell_edges(&h.y));
    let (fx, fy) = (
        move |v: &f64| tick_label(*v, x1 - x0),
        move |v: &f64| tick_label(*v, y1 - y0),
    );
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", TICK_PX))
        .axis_desc_style(("sans-serif", AXIS_PX))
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
    for s in &h.lines {
        draw_series_in(chart, s, ranges, false)?;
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
    draw_notes(chart, &h.notes)
}

/// Bands the colour bar is drawn with (enough for a smooth gradient, few
/// enough for a small SVG).
const BAR_BANDS: i32 = 64;

/// A vertical colour bar in `area` between pixel rows `top` and `bottom`:
/// the label above it, round tick values beside it.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bar: &ColourBar,
    (top, bottom): (i32, i32),
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.draw(&Text::new(bar.label.clone(), (10, top), ("sans-serif", 14)))
        .map_err(err)?;
    let (t, b) = (top + 24, bottom.max(top + 84));
    let (lo, hi) = (bar.lo, bar.hi);
    let y_of = |v: f64| b - ((v - lo) / (hi - lo) * (b - t) as f64).round() as i32;
    for k in 0..BAR_BANDS {
        let (y_hi, y_lo) = (
            t + (b - t) * k / BAR_BANDS,
            t + (b - t) * (k + 1) / BAR_BANDS,
        );
        let v = hi - (hi - lo) * (k as f64 + 0.5) / BAR_BANDS as f64;
        let (r, g, bl) = bar.colour(v);
        area.draw(&Rectangle::new(
            [(12, y_hi), (36, y_lo)],
            RGBColor(r, g, bl).filled(),
        ))
        .map_err(err)?;
    }
    area.draw(&Rectangle::new([(12, t), (36, b)], BLACK.stroke_width(1)))
        .map_err(err)?;
    for v in nice_ticks(lo, hi, 6) {
        let y = y_of(v);
        area.draw(&PathElement::new(
            vec![(36, y), (42, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            tick_label(v, hi - lo),
            (46, y - 7),
            ("sans-serif", TICK_PX),
        ))
        .map_err(err)?;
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
