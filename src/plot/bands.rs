//! Band charts: one row per piece of evidence, each row a sequence of
//! coloured intervals along one quantity (e.g. the operating-speed verdict:
//! run-up, run-down, robust, ISO K_v region over rpm), with marked values
//! (a required window, a resonance speed) drawn across every row.

use super::axis::{tick_label, TopAxis};
use super::{with_top_axis, write_svg_png, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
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
    /// Label over the rows.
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

fn draw_bands<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &BandChart,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1) = c.x_range;
    let n = c.rows.len().max(1) as i32;
    let (plot, legend) = root.split_vertically(root.dim_in_pixel().1.saturating_sub(44));
    let label_width = c
        .rows
        .iter()
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(8) as u32
        * 8
        + 16;
    let mut builder = ChartBuilder::on(&plot);
    builder
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .top_x_label_area_size(if c.top.is_some() { 44 } else { 0 })
        .y_label_area_size(label_width);
    let chart = builder
        .build_cartesian_2d(x0..x1, (0..n).into_segmented())
        .map_err(err)?;
    // Rows are drawn top to bottom: row k sits in segment n - 1 - k; the
    // segment above the rows (n) holds the labels of the marks and the
    // window.
    let seg = |k: usize| n - 1 - k as i32;
    let fx = move |v: &f64| tick_label(*v, x1 - x0);
    let labels: Vec<String> = c.rows.iter().map(|r| r.label.clone()).collect();
    let fy = move |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) => labels
            .get((n - 1 - i) as usize)
            .cloned()
            .unwrap_or_default(),
        _ => String::new(),
    };
    let body = |chart: &mut ChartContext<'_, DB, _>| -> Result<(), String> {
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc(&c.x_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .y_labels(n as usize)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, row) in c.rows.iter().enumerate() {
            for &(a, b, (r, g, bl)) in &row.bands {
                let (a, b) = (a.max(x0), b.min(x1));
                if b <= a {
                    continue;
                }
                let rect = Rectangle::new(
                    [
                        (a, SegmentValue::Exact(seg(k))),
                        (b, SegmentValue::Exact(seg(k) + 1)),
                    ],
                    RGBColor(r, g, bl).filled(),
                );
                chart.draw_series(std::iter::once(rect)).map_err(err)?;
            }
        }
        let (bottom, top) = (SegmentValue::Exact(0), SegmentValue::Exact(n));
        if let Some((a, b, label)) = &c.window {
            let outline = Rectangle::new(
                [(*a, top.clone()), (*b, bottom.clone())],
                BLACK.stroke_width(3),
            );
            chart.draw_series(std::iter::once(outline)).map_err(err)?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((*a, top.clone()))
                        + Text::new(label.clone(), (4, -18), ("sans-serif", 13)),
                ))
                .map_err(err)?;
        }
        for m in &c.marks {
            chart
                .draw_series(DashedLineSeries::new(
                    [(m.at, bottom.clone()), (m.at, top.clone())],
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((m.at, top.clone()))
                        + Text::new(m.label.clone(), (4, -34), ("sans-serif", 13)),
                ))
                .map_err(err)?;
        }
        Ok(())
    };
    with_top_axis(chart, c.top.as_ref(), (x0, x1), body)?;
    let mut x = 20;
    for (label, (r, g, b)) in &c.legend {
        legend
            .draw(&Rectangle::new(
                [(x, 12), (x + 18, 28)],
                RGBColor(*r, *g, *b).filled(),
            ))
            .map_err(err)?;
        legend
            .draw(&Text::new(label.clone(), (x + 24, 13), ("sans-serif", 14)))
            .map_err(err)?;
        x += 34 + 8 * label.chars().count() as i32;
    }
    root.present().map_err(err)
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
