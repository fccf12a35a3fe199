//! Band charts: one row per piece of evidence, each row a sequence of
//! coloured intervals along one quantity (e.g. the operating-speed verdict:
//! run-up, run-down, robust, ISO K_v region over rpm), with marked values
//! (a required window, a resonance speed) drawn across every row.

use super::axis::{tick_label, TopAxis};
use super::{with_top_axis, write_svg_png, PlotError, AXIS_PX, TICK_PX};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One row of a band chart.
#[derive(Debug, Clone, Default)]
pub struct BandRow {
    /// Row label (left of the row).
    pub label: String,
    /// `(from, to, colour)` intervals; gaps are drawn empty.
    pub bands: Vec<(f64, f64, (u8, u8, u8))>,
}

/// A value marked across every row (a vertical line with its label).
#[derive(Debug, Clone)]
pub struct BandMark {
    /// Where.
    pub at: f64,
    /// Label (in the legend, with its value).
    pub label: String,
}

/// A band chart.
#[derive(Debug, Clone, Default)]
pub struct BandChart {
    /// Title.
    pub title: String,
    /// X-axis label with unit.
    pub x_label: String,
    /// The x range drawn.
    pub x_range: (f64, f64),
    /// Rows, top to bottom.
    pub rows: Vec<BandRow>,
    /// Legend entries (category, colour), in order.
    pub legend: Vec<(String, (u8, u8, u8))>,
    /// Marked values.
    pub marks: Vec<BandMark>,
    /// A marked interval (e.g. the required window), outlined across the
    /// rows, with its label.
    pub window: Option<(f64, f64, String)>,
    /// A second scale on the top axis.
    pub top: Option<TopAxis>,
}

/// Height of the legend strip under the chart, px (two lines when the
/// legend is wider than the chart).
fn legend_height(c: &BandChart, width: u32) -> u32 {
    if legend_width(c) + 20 > width as i32 {
        72
    } else {
        44
    }
}

/// Width of one legend entry, px (swatch, gap, text at 8 px a character).
fn entry_width(label: &str) -> i32 {
    34 + 8 * label.chars().count() as i32
}

/// The legend's entries after the categories: the window (outlined) and
/// each mark (dashed), their values in the labels, since the chart itself
/// has no strip above the rows for labels.
fn extra_entries(c: &BandChart) -> Vec<(String, bool)> {
    c.window
        .iter()
        .map(|w| (w.2.clone(), true))
        .chain(c.marks.iter().map(|m| (m.label.clone(), false)))
        .collect()
}

fn legend_width(c: &BandChart) -> i32 {
    c.legend
        .iter()
        .map(|(l, _)| entry_width(l))
        .chain(extra_entries(c).iter().map(|(l, _)| entry_width(l)))
        .sum()
}

fn draw_bands<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &BandChart,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1) = c.x_range;
    let n = c.rows.len().max(1);
    let (width, height) = root.dim_in_pixel();
    let (plot, legend) = root.split_vertically(height.saturating_sub(legend_height(c, width)));
    let label_width = c
        .rows
        .iter()
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(8) as u32
        * 9
        + 16;
    let mut builder = ChartBuilder::on(&plot);
    builder
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .top_x_label_area_size(if c.top.is_some() { 48 } else { 0 })
        .y_label_area_size(label_width);
    // Row k (top to bottom) spans y in [n - 1 - k, n - k]; its label is
    // drawn left of the row's middle after the chart (no y ticks, and no
    // empty row above the rows: the window's and the marks' labels are in
    // the legend).
    let chart = builder
        .build_cartesian_2d(x0..x1, 0.0..n as f64)
        .map_err(err)?;
    let row_y = |k: usize| ((n - 1 - k) as f64, (n - k) as f64);
    let fx = move |v: &f64| tick_label(*v, x1 - x0);
    let mut label_at = vec![];
    let body = |chart: &mut ChartContext<'_, DB, _>| -> Result<(), String> {
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc(&c.x_label)
            .x_label_formatter(&fx)
            .y_labels(0)
            .label_style(("sans-serif", TICK_PX))
            .axis_desc_style(("sans-serif", AXIS_PX))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, row) in c.rows.iter().enumerate() {
            let (y0, y1) = row_y(k);
            label_at.push(chart.backend_coord(&(x0, 0.5 * (y0 + y1))));
            for &(a, b, (r, g, bl)) in &row.bands {
                let (a, b) = (a.max(x0), b.min(x1));
                if b <= a {
                    continue;
                }
                let rect = Rectangle::new([(a, y0), (b, y1)], RGBColor(r, g, bl).filled());
                chart.draw_series(std::iter::once(rect)).map_err(err)?;
            }
        }
        let (bottom, top) = (0.0, n as f64);
        if let Some((a, b, _)) = &c.window {
            let outline = Rectangle::new([(*a, top), (*b, bottom)], BLACK.stroke_width(3));
            chart.draw_series(std::iter::once(outline)).map_err(err)?;
        }
        for m in &c.marks {
            chart
                .draw_series(DashedLineSeries::new(
                    [(m.at, bottom), (m.at, top)],
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?;
        }
        Ok(())
    };
    with_top_axis(chart, c.top.as_ref(), (x0, x1), body)?;
    let style = TextStyle::from(("sans-serif", TICK_PX).into_font())
        .pos(Pos::new(HPos::Right, VPos::Center))
        .color(&BLACK);
    for (row, (px, py)) in c.rows.iter().zip(label_at) {
        root.draw(&Text::new(row.label.clone(), (px - 8, py), style.clone()))
            .map_err(err)?;
    }
    draw_legend(&legend, c, width as i32).map_err(err)?;
    root.present().map_err(err)
}

/// The legend strip: the categories' swatches, then the window (an
/// outlined box) and the marks (a dashed line), wrapping to a second line
/// when the first is full.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    c: &BandChart,
    width: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (mut x, mut y) = (20, 12);
    let mut place = |label: &str| {
        let w = entry_width(label);
        if x > 20 && x + w > width - 10 {
            (x, y) = (20, y + 28);
        }
        let at = (x, y);
        x += w;
        at
    };
    for (label, (r, g, b)) in &c.legend {
        let (x, y) = place(label);
        legend.draw(&Rectangle::new(
            [(x, y), (x + 18, y + 16)],
            RGBColor(*r, *g, *b).filled(),
        ))?;
        legend.draw(&Text::new(
            label.clone(),
            (x + 24, y + 1),
            ("sans-serif", 14),
        ))?;
    }
    for (label, outlined) in extra_entries(c) {
        let (x, y) = place(&label);
        if outlined {
            legend.draw(&Rectangle::new(
                [(x, y), (x + 18, y + 16)],
                BLACK.stroke_width(2),
            ))?;
        } else {
            for (a, b) in [(0, 3), (6, 10), (13, 16)] {
                legend.draw(&PathElement::new(
                    vec![(x + 9, y + a), (x + 9, y + b)],
                    BLACK.stroke_width(2),
                ))?;
            }
        }
        legend.draw(&Text::new(label, (x + 24, y + 1), ("sans-serif", 14)))?;
    }
    Ok(())
}

/// Writes a band chart to `<stem>.svg` and `<stem>.png`.
pub fn write_bands(stem: &Path, c: &BandChart, size: (u32, u32)) -> Result<(), PlotError> {
    write_svg_png(
        stem,
        size,
        |root| draw_bands(root, c),
        |root| draw_bands(root, c),
    )
}
