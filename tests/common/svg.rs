//! Reading the figures' SVG back for the figure tests: the text, lines and
//! rectangles plotters writes (one element per line, attributes quoted).
#![allow(dead_code)]

use std::path::Path;

/// A connected line.
#[derive(Debug, Clone)]
pub struct Polyline {
    /// `#RRGGBB`.
    pub stroke: String,
    /// Stroke width, px.
    pub width: f64,
    /// Vertices, px.
    pub points: Vec<(f64, f64)>,
}

impl Polyline {
    /// Length along the vertices, px.
    pub fn length(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum()
    }
}

/// A filled rectangle.
#[derive(Debug, Clone)]
pub struct Rect {
    /// Left, px.
    pub x: f64,
    /// Top, px.
    pub y: f64,
    /// Width, px.
    pub w: f64,
    /// Height, px.
    pub h: f64,
    /// `#RRGGBB` or `none`.
    pub fill: String,
}

/// The elements of one SVG figure.
#[derive(Debug, Clone, Default)]
pub struct Svg {
    /// Width, px.
    pub width: f64,
    /// The text of every `<text>` element, trimmed.
    pub texts: Vec<String>,
    /// Every `<polyline>` (and `<line>`, as two vertices).
    pub lines: Vec<Polyline>,
    /// Every `<rect>`.
    pub rects: Vec<Rect>,
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

/// Parses the SVG file at `path` (panics with the path when it cannot).
pub fn read(path: &Path) -> Svg {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut svg = Svg::default();
    let mut rest = text.as_str();
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        let end = rest.find('>').map_or(rest.len(), |e| e + 1);
        let tag = &rest[..end];
        if tag.starts_with("<svg") {
            svg.width = num(tag, "width");
        } else if tag.starts_with("<text") {
            let body = &rest[end..];
            let close = body.find("</text>").unwrap_or(body.len());
            svg.texts.push(body[..close].trim().to_string());
        } else if tag.starts_with("<polyline") {
            let points = attr(tag, "points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            svg.lines.push(Polyline {
                stroke: attr(tag, "stroke").unwrap_or("").to_string(),
                width: num(tag, "stroke-width"),
                points,
            });
        } else if tag.starts_with("<line") {
            svg.lines.push(Polyline {
                stroke: attr(tag, "stroke").unwrap_or("").to_string(),
                width: num(tag, "stroke-width"),
                points: vec![
                    (num(tag, "x1"), num(tag, "y1")),
                    (num(tag, "x2"), num(tag, "y2")),
                ],
            });
        } else if tag.starts_with("<rect") {
            svg.rects.push(Rect {
                x: num(tag, "x"),
                y: num(tag, "y"),
                w: num(tag, "width"),
                h: num(tag, "height"),
                fill: attr(tag, "fill").unwrap_or("").to_string(),
            });
        }
        rest = &rest[end..];
    }
    svg
}

impl Svg {
    /// Whether some text element equals `t`.
    pub fn has_text(&self, t: &str) -> bool {
        self.texts.iter().any(|x| x == t)
    }

    /// How many text elements contain `t`.
    pub fn count_containing(&self, t: &str) -> usize {
        self.texts.iter().filter(|x| x.contains(t)).count()
    }

    /// Lines of colour `stroke` no longer than `max_len` px: the dashes of a
    /// dashed line (plotters draws each dash as its own element).
    pub fn dashes(&self, stroke: &str, max_len: f64) -> usize {
        self.lines
            .iter()
            .filter(|l| l.stroke.eq_ignore_ascii_case(stroke) && l.length() <= max_len)
            .count()
    }

    /// Distinct fill colours of the rectangles right of `x` px that are at
    /// most `max_h` px high (the bands of a colour bar).
    pub fn bar_bands(&self, x: f64, max_h: f64) -> usize {
        let mut fills: Vec<&str> = self
            .rects
            .iter()
            .filter(|r| r.x >= x && r.h <= max_h && r.fill.starts_with('#'))
            .map(|r| r.fill.as_str())
            .collect();
        fills.sort_unstable();
        fills.dedup();
        fills.len()
    }
}

/// Whether `t` reads as a whole number of four or more digits written with
/// thousands separators (`1,000`, `20,000`).
pub fn is_grouped_whole(t: &str) -> bool {
    let t = t.strip_prefix('-').unwrap_or(t);
    let mut groups = t.split(',');
    let first = groups.next().unwrap_or("");
    let rest: Vec<&str> = groups.collect();
    !rest.is_empty()
        && (1..=3).contains(&first.len())
        && first.chars().all(|c| c.is_ascii_digit())
        && rest
            .iter()
            .all(|g| g.len() == 3 && g.chars().all(|c| c.is_ascii_digit()))
}

/// Whether `t` is a whole number printed with a useless decimal
/// (`1000.0`): the tick labels the figures must not have.
pub fn is_padded_whole(t: &str) -> bool {
    t.strip_suffix(".0")
        .is_some_and(|w| w.len() >= 4 && w.chars().all(|c| c.is_ascii_digit()))
}
