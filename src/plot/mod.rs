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

mod axis;
mod bands;
mod colour;
mod heatmap;

pub use axis::{nice_ticks, thousands, tick_label, Note, TopAxis};
pub use bands::{write_bands, BandChart, BandMark, BandRow};
pub use colour::{diverging, sequential, ColourBar, ColourScale, PALETTE};
pub use heatmap::{cell_edges, write_heatmap, write_heatmap_grid, HeatMap};

use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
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
    /// Connected solid line of the given width (px).
    Line(u32),
    /// Connected dashed line (8 px dashes, 5 px gaps) of the given width.
    Dashed(u32),
    /// Connected dotted line (dots of the width, 4 px gaps).
    Dotted(u32),
    /// Filled dots of the given radius (px).
    Dots(u32),
    /// Hollow circles of the given radius (px): drawn under filled dots of
    /// another series, both stay visible where they coincide.
    Rings(u32),
}

/// Tick-label font size, px: 15 px in a 1,100–1,200 px wide figure prints
/// at about 6.5 pt on A4 (13 px printed at 5 pt).
pub(crate) const TICK_PX: u32 = 15;
/// Axis-description font size, px.
pub(crate) const AXIS_PX: u32 = 16;
/// Legend font size, px.
pub(crate) const LEGEND_PX: u32 = 14;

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
    /// A second scale on the top axis (e.g. Omega over rpm).
    pub top: Option<TopAxis>,
    /// Text labels at data points.
    pub notes: Vec<Note>,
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

/// The chart type every panel and heat map draws on.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one series in its mark, with a legend entry in the same mark when
/// `legend` and the series has a label. `(xr, yr)`: the chart's ranges.
fn draw_series_in<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    s: &Series,
    (xr, yr): ((f64, f64), (f64, f64)),
    legend: bool,
) -> Result<(), String> {
    let c = RGBColor(s.color.0, s.color.1, s.color.2);
    let finite: Vec<(f64, f64)> = s
        .points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let labelled = legend && !s.label.is_empty();
    let label = s.label.clone();
    match s.mark {
        Mark::Line(w) => {
            let ann = chart
                .draw_series(LineSeries::new(finite, c.stroke_width(w)))
                .map_err(err)?;
            if labelled {
                ann.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w.max(2)))
                });
            }
        }
        Mark::Dashed(w) | Mark::Dotted(w) => {
            let (dash, gap) = match s.mark {
                Mark::Dashed(_) => (8, 5),
                _ => (w.max(2) as i32, 4),
            };
            let ann = chart
                .draw_series(DashedLineSeries::new(finite, dash, gap, c.stroke_width(w)))
                .map_err(err)?;
            if labelled {
                ann.label(label).legend(move |(x, y)| {
                    let style = c.stroke_width(w.max(2));
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (dash.min(8), 0)], style)
                        + PathElement::new(vec![(dash.min(8) + gap, 0), (18, 0)], style)
                });
            }
        }
        Mark::Dots(r) | Mark::Rings(r) => {
            let style = match s.mark {
                Mark::Dots(_) => c.filled(),
                _ => c.stroke_width(1),
            };
            let ann = chart
                .draw_series(
                    dedupe_pixels(finite, xr, yr)
                        .into_iter()
                        .map(|q| Circle::new(q, r, style)),
                )
                .map_err(err)?;
            if labelled {
                ann.label(label)
                    .legend(move |(x, y)| Circle::new((x + 8, y), r.clamp(3, 5), style));
            }
        }
    }
    Ok(())
}

/// Draws text notes at their data points. Each label takes the first free
/// place among: right of its point above or below, left of it above or
/// below, then right and left a line at a time further up or down; free
/// means covering no label placed before it and no other note's point (a
/// marker, 5 px around). A label placed more than a line from its point gets
/// a thin leader line to it. The box of a label is estimated from its length
/// (0.6 em per character).
fn draw_notes<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    notes: &[Note],
) -> Result<(), String> {
    type Box4 = (i32, i32, i32, i32);
    let notes: Vec<&Note> = notes
        .iter()
        .filter(|n| n.at.0.is_finite() && n.at.1.is_finite())
        .collect();
    let points: Vec<(i32, i32)> = notes.iter().map(|n| chart.backend_coord(&n.at)).collect();
    let mut placed: Vec<Box4> = vec![];
    let overlaps = |b: Box4, placed: &[Box4], own: (i32, i32)| {
        let hits = |p: &Box4| b.0 < p.2 && p.0 < b.2 && b.1 < p.3 && p.1 < b.3;
        placed.iter().any(hits)
            || points
                .iter()
                .filter(|q| **q != own)
                .any(|&(x, y)| hits(&(x - 5, y - 5, x + 5, y + 5)))
    };
    let mut texts = vec![];
    let mut leaders = vec![];
    for (n, &(px, py)) in notes.iter().zip(&points) {
        let h = n.size as i32 + 2;
        let w = (0.6 * n.size as f64 * n.text.chars().count() as f64).ceil() as i32;
        let (right, left) = (4, -4 - w);
        let near = [(right, -h), (right, 2), (left, -h), (left, 2)];
        let far = (2..7).flat_map(|k| {
            [
                (right, -k * h),
                (right, (k - 1) * h + 2),
                (left, -k * h),
                (left, (k - 1) * h + 2),
            ]
        });
        let (dx, dy) = near
            .into_iter()
            .chain(far)
            .find(|&(dx, dy)| {
                !overlaps(
                    (px + dx, py + dy, px + dx + w, py + dy + h),
                    &placed,
                    (px, py),
                )
            })
            .unwrap_or((right, -h));
        placed.push((px + dx, py + dy, px + dx + w, py + dy + h));
        let c = RGBColor(n.color.0, n.color.1, n.color.2);
        if dy < -h || dy > 2 {
            // From the point to the label's nearer lower or upper corner.
            let ex = if dx > 0 { dx } else { dx + w };
            let ey = if dy < 0 { dy + h } else { dy };
            leaders.push(
                EmptyElement::at(n.at)
                    + PathElement::new(vec![(0, 0), (ex, ey)], c.mix(0.6).stroke_width(1)),
            );
        }
        let style = ("sans-serif", n.size).into_font().color(&c);
        texts.push(EmptyElement::at(n.at) + Text::new(n.text.clone(), (dx, dy), style));
    }
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    chart.draw_series(leaders).map_err(err)?;
    chart.draw_series(texts).map_err(err)?;
    Ok(())
}

/// Runs `body` on the chart's primary coordinates, with the second scale
/// `top` on the top axis when given. The secondary coordinates must be set
/// before the primary mesh is drawn: they take the top label area over, so
/// the primary labels stay on the bottom.
fn with_top_axis<'a, DB: DrawingBackend + 'a, Y: Ranged>(
    chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    top: Option<&TopAxis>,
    (x0, x1): (f64, f64),
    body: impl FnOnce(&mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>) -> Result<(), String>,
) -> Result<(), String> {
    let Some(t) = top else {
        let mut chart = chart;
        return body(&mut chart);
    };
    // The secondary y is never drawn (no right label area): any range.
    let mut dual = chart.set_secondary_coord(x0 / t.per..x1 / t.per, 0.0..1.0);
    body(&mut dual)?;
    let ft = move |v: &f64| tick_label(*v, (x1 - x0) / t.per);
    dual.configure_secondary_axes()
        .x_desc(&t.label)
        .x_label_formatter(&ft)
        .label_style(("sans-serif", TICK_PX))
        .axis_desc_style(("sans-serif", AXIS_PX))
        .draw()
        .map_err(|e| e.to_string())
}

/// The corner of a panel with the fewest data points under a legend-sized
/// box (30 % of the width, 35 % of the height), upper right on a tie: the
/// legend covers as little of the data as the corners allow.
fn legend_corner(p: &Panel, ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64))) -> SeriesLabelPosition {
    let count = |right: bool, upper: bool| {
        p.series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| {
                let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
                let in_x = if right { u > 0.7 } else { u < 0.3 };
                let in_y = if upper { v > 0.65 } else { v < 0.35 };
                in_x && in_y
            })
            .count()
    };
    [
        (SeriesLabelPosition::UpperRight, count(true, true)),
        (SeriesLabelPosition::UpperLeft, count(false, true)),
        (SeriesLabelPosition::LowerRight, count(true, false)),
        (SeriesLabelPosition::LowerLeft, count(false, false)),
    ]
    .into_iter()
    .min_by_key(|(_, n)| *n)
    .map_or(SeriesLabelPosition::UpperRight, |(c, _)| c)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let pts = || p.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = p.x_range.unwrap_or_else(|| data_range(pts().map(|q| q.0)));
    let (y0, y1) = data_range(pts().map(|q| q.1));
    let chart = ChartBuilder::on(area)
        .caption(&p.caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(48)
        .top_x_label_area_size(if p.top.is_some() { 48 } else { 0 })
        .y_label_area_size(84)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let ranges = ((x0, x1), (y0, y1));
    with_top_axis(chart, p.top.as_ref(), ranges.0, |chart| {
        let (fx, fy) = (
            move |v: &f64| tick_label(*v, x1 - x0),
            move |v: &f64| tick_label(*v, y1 - y0),
        );
        chart
            .configure_mesh()
            .x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", TICK_PX))
            .axis_desc_style(("sans-serif", AXIS_PX))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        for s in &p.series {
            draw_series_in(chart, s, ranges, true)?;
        }
        draw_notes(chart, &p.notes)?;
        if p.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .label_font(("sans-serif", LEGEND_PX))
                .position(legend_corner(p, ranges))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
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
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    png_draw(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area()).map_err(draw(&png))?;
    encode_png(&rgb, size, &png_tmp).map_err(draw(&png))?;
    std::fs::rename(&svg_tmp, &svg).map_err(io(&svg))?;
    std::fs::rename(&png_tmp, &png).map_err(io(&png))?;
    Ok(())
}

/// Writes an RGB buffer as PNG, losslessly: with a palette when the figure
/// has at most 256 colours (most have: flat colours, few anti-aliased
/// edges), at the best compression. A figure's PNG is what a report embeds
/// for dense scatter, so its size is the report's size. `rgb`: 3 bytes
/// (red, green, blue) per pixel, rows top to bottom; `(w, h)`: the size in
/// pixels; the error is the encoder's or the file's message.
pub fn encode_png(rgb: &[u8], (w, h): (u32, u32), path: &Path) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    let mut palette: Vec<[u8; 3]> = vec![];
    let mut index = std::collections::HashMap::new();
    let mut indexed = Vec::with_capacity(rgb.len() / 3);
    for px in rgb.chunks_exact(3) {
        let c = [px[0], px[1], px[2]];
        let next = palette.len();
        let k = *index.entry(c).or_insert(next);
        if k == next {
            if next == 256 {
                break;
            }
            palette.push(c);
        }
        indexed.push(k as u8);
    }
    let data: std::borrow::Cow<[u8]> = if indexed.len() * 3 == rgb.len() {
        enc.set_color(png::ColorType::Indexed);
        enc.set_palette(palette.concat());
        enc.set_filter(png::FilterType::NoFilter);
        indexed.into()
    } else {
        enc.set_color(png::ColorType::Rgb);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        rgb.into()
    };
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&data).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}
