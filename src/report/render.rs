//! Rendering a built report: self-contained HTML (inline SVG figures, inline
//! CSS, no URL) and Markdown (figures as PNG files beside it).

use super::format::esc;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A table row: cells and HTML `(attribute, value)` pairs.
pub type TableRow = (Vec<String>, Vec<(String, String)>);

/// A block of report content.
#[derive(Debug, Clone)]
pub enum Block {
    /// A paragraph (plain text).
    Para(String),
    /// The report's verdict: a paragraph set apart at the top.
    Verdict(String),
    /// A bullet list (plain text items).
    Bullets(Vec<String>),
    /// A table; each row may carry HTML data attributes.
    Table {
        /// Column titles.
        header: Vec<String>,
        /// Rows: cells and `(attribute, value)` pairs.
        rows: Vec<TableRow>,
        /// HTML class of the rows.
        row_class: String,
    },
    /// A figure: an SVG file (inlined in HTML) with its PNG twin (for Markdown).
    Figure {
        /// The SVG file.
        svg: PathBuf,
        /// Caption.
        caption: String,
    },
    /// Several figures side by side.
    Row(Vec<(PathBuf, String)>),
}

impl Block {
    /// The figures of `dir` that exist, each `(file, caption)` in order (a
    /// result set writes only the figures its run has).
    pub fn figures_in(dir: &Path, list: &[(&str, String)]) -> Vec<Block> {
        list.iter()
            .map(|(file, caption)| (dir.join(file), caption))
            .filter(|(svg, _)| svg.is_file())
            .map(|(svg, caption)| Block::Figure {
                svg,
                caption: caption.clone(),
            })
            .collect()
    }
}

/// A report section.
#[derive(Debug, Clone)]
pub struct Section {
    /// Anchor id.
    pub id: String,
    /// Title.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

/// A built report.
#[derive(Debug, Clone)]
pub struct Report {
    /// Title.
    pub title: String,
    /// Sections in order.
    pub sections: Vec<Section>,
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;max-width:1180px;margin:2em auto;padding:0 1.2em;color:#1d2330;line-height:1.45}
h1{font-size:1.7em;border-bottom:3px solid #0072b2;padding-bottom:.3em}h2{margin-top:2em;color:#0b3d66;border-bottom:1px solid #d6dde8;padding-bottom:.2em}
nav a{margin-right:1em;color:#0072b2;text-decoration:none}table{border-collapse:collapse;margin:1em 0;font-size:.92em;width:100%}
th,td{border:1px solid #d6dde8;padding:.35em .6em;text-align:left;vertical-align:top}th{background:#eef3f9}tr:nth-child(even) td{background:#f8fafc}
td.num{text-align:right;font-variant-numeric:tabular-nums}figure{margin:1.2em 0}figure svg,figure img.raster{width:100%;height:auto;border:1px solid #e3e8ef}
figcaption{font-size:.9em;color:#4a5568;margin-top:.3em}.row{display:grid;grid-template-columns:repeat(3,1fr);gap:.8em}
.findings li{margin:.45em 0}.findings{background:#f3f8fd;border-left:4px solid #0072b2;padding:.6em 1.2em .6em 2em}
.badge{display:inline-block;padding:0 .45em;border-radius:.6em;color:#fff;font-size:.85em}.b-period{background:#0072b2}.b-chaotic{background:#d52828}
.b-quasi-periodic{background:#e69f00}.b-unresolved,.b-failed{background:#777}.b-assumed{background:#cc79a7}.b-given{background:#009e73}.b-verified{background:#009e73}
.verdict{font-size:1.08em;background:#fff8e6;border-left:5px solid #e69f00;padding:.7em 1.2em}
@page{size:A4;margin:14mm 12mm 16mm;@bottom-center{content:\"page \" counter(page) \" of \" counter(pages);font-size:9pt;color:#555}}
@media print{body{max-width:none;margin:0;padding:0;font-size:10pt}nav{font-size:9pt;margin:.2em 0 .8em}nav::before{content:\"Contents: \";font-weight:600}nav a{margin-right:.7em}section{break-before:page}section:first-of-type{break-before:auto}
figure{break-inside:avoid}figure svg,figure img.raster{max-height:230mm;width:auto;max-width:100%}tr{break-inside:avoid}h2,h3{break-after:avoid}
.row{grid-template-columns:1fr}}";

fn svg_inline(path: &Path) -> String {
    match crate::files::read_text_bounded(path, crate::files::MAX_RESULT_BYTES) {
        Ok(t) => {
            let t = t.trim_start();
            let t = if t.starts_with("<?xml") {
                t.split_once("?>").map_or(t, |x| x.1)
            } else {
                t
            };
            // The namespace URI is not needed inline; dropping it keeps the
            // file free of any URL.
            t.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
        }
        Err(e) => format!(
            "<p>figure {} missing: {}</p>",
            esc(&path.display().to_string()),
            esc(&e.message("a regular SVG file the run wrote"))
        ),
    }
}

/// A figure in the page: the run wrote it twice, as SVG and as PNG at the
/// figure's full size (about 160 dpi across a printed A4 page), and the page
/// holds whichever is smaller. Line plots stay vector graphics; dense
/// scatter (bifurcation diagrams with tens of thousands of Poincaré points,
/// basins, run-up envelopes) becomes an image, which keeps the report a few
/// MB instead of tens. The PNG is inlined as a `data:` URI: the report stays
/// one self-contained file with no external resource. Returns the HTML of
/// the figure `svg` (its PNG beside it, same name), `caption` its alt text.
pub fn figure_inline(svg: &Path, caption: &str) -> String {
    let png = svg.with_extension("png");
    let svg_len = std::fs::metadata(svg).map_or(u64::MAX, |m| m.len());
    let png_len = std::fs::metadata(&png).map_or(u64::MAX, |m| m.len());
    // Base64 writes 4 characters per 3 bytes.
    if png_len.saturating_mul(4) / 3 < svg_len {
        if let Ok(bytes) = crate::files::read_bounded(&png, crate::files::MAX_RESULT_BYTES) {
            if let Some((w, h)) = png_size(&bytes) {
                return format!(
                    "<img class=\"raster\" width=\"{w}\" height=\"{h}\" alt=\"{}\" src=\"data:image/png;base64,{}\">",
                    esc(caption),
                    base64(&bytes)
                );
            }
        }
    }
    svg_inline(svg)
}

/// Width and height of a PNG from its header (None: not a PNG).
fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if bytes.len() < 24 || bytes[..8] != SIGNATURE || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    Some((be(16), be(20)))
}

/// Standard base64 (RFC 4648, with padding).
// public for the tests in tests/units_*.rs
#[doc(hidden)]
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn badge(cell: &str) -> String {
    let c = cell.trim();
    let cls = if c.starts_with("period-") {
        Some("b-period")
    } else {
        match c {
            "chaotic" => Some("b-chaotic"),
            "quasi-periodic" => Some("b-quasi-periodic"),
            "unresolved" => Some("b-unresolved"),
            "failed" => Some("b-failed"),
            "assumed" => Some("b-assumed"),
            "given" => Some("b-given"),
            "verified" => Some("b-verified"),
            _ => None,
        }
    };
    match cls {
        Some(k) => format!("<span class=\"badge {k}\">{}</span>", esc(c)),
        None => esc(c),
    }
}

/// The self-contained HTML.
pub fn render_html(r: &Report) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n{}\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width,initial-scale=1\"><title>{}</title><style>{CSS}</style></head><body>\n<h1>{}</h1>\n<nav>",
        super::REPORT_MARK,
        esc(&r.title),
        esc(&r.title)
    );
    for s in &r.sections {
        let _ = write!(h, "<a href=\"#{}\">{}</a>", s.id, esc(&s.title));
    }
    h.push_str("</nav>\n");
    for s in &r.sections {
        let _ = writeln!(h, "<section id=\"{}\"><h2>{}</h2>", s.id, esc(&s.title));
        for b in &s.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(h, "<p>{}</p>", esc(t));
                }
                Block::Verdict(t) => {
                    let _ = writeln!(
                        h,
                        "<p class=\"verdict\" id=\"verdict\"><strong>Verdict.</strong> {}</p>",
                        t.lines().map(esc).collect::<Vec<_>>().join("<br>\n")
                    );
                }
                Block::Bullets(items) => {
                    let cls = if s.id == "findings" {
                        " class=\"findings\""
                    } else {
                        ""
                    };
                    let _ = write!(h, "<ul{cls}>");
                    for i in items {
                        let _ = write!(h, "<li>{}</li>", esc(i));
                    }
                    h.push_str("</ul>\n");
                }
                Block::Table {
                    header,
                    rows,
                    row_class,
                } => {
                    h.push_str("<table><thead><tr>");
                    for c in header {
                        let _ = write!(h, "<th>{}</th>", esc(c));
                    }
                    h.push_str("</tr></thead><tbody>\n");
                    for (cells, attrs) in rows {
                        let _ = write!(h, "<tr class=\"{row_class}\"");
                        for (k, v) in attrs {
                            let _ = write!(h, " {k}=\"{}\"", esc(v));
                        }
                        h.push('>');
                        for c in cells {
                            let _ = write!(h, "<td>{}</td>", badge(c));
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</tbody></table>\n");
                }
                Block::Figure { svg, caption } => {
                    let _ = writeln!(
                        h,
                        "<figure>{}<figcaption>{}</figcaption></figure>",
                        figure_inline(svg, caption),
                        esc(caption)
                    );
                }
                Block::Row(figs) => {
                    h.push_str("<div class=\"row\">");
                    for (svg, caption) in figs {
                        let _ = write!(
                            h,
                            "<figure>{}<figcaption>{}</figcaption></figure>",
                            figure_inline(svg, caption),
                            esc(caption)
                        );
                    }
                    h.push_str("</div>\n");
                }
            }
        }
        h.push_str("</section>\n");
    }
    h.push_str("</body></html>\n");
    h
}

fn rel_png(base: &Path, svg: &Path) -> String {
    let png = svg.with_extension("png");
    png.strip_prefix(base).unwrap_or(&png).display().to_string()
}

/// The Markdown form (figures referenced as PNG files relative to `base`).
pub fn render_md(r: &Report, base: &Path) -> String {
    let mut m = format!("{}\n# {}\n\n", super::REPORT_MARK, md(&r.title));
    for s in &r.sections {
        let _ = writeln!(m, "## {}\n", md(&s.title));
        for b in &s.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(m, "{}\n", md(t));
                }
                Block::Verdict(t) => {
                    // One line per statement: a Markdown hard break.
                    let lines: Vec<String> = t.lines().map(md).collect();
                    let _ = writeln!(m, "**Verdict.** {}\n", lines.join("  \n"));
                }
                Block::Bullets(items) => {
                    for i in items {
                        let _ = writeln!(m, "* {}", md(i));
                    }
                    m.push('\n');
                }
                Block::Table { header, rows, .. } => {
                    let header: Vec<String> = header.iter().map(|h| md(h)).collect();
                    let _ = writeln!(m, "| {} |", header.join(" | "));
                    let _ = writeln!(m, "|{}", "---|".repeat(header.len()));
                    for (cells, _) in rows {
                        let _ = writeln!(
                            m,
                            "| {} |",
                            cells
                                .iter()
                                .map(|c| md(c).replace('|', "\\|"))
                                .collect::<Vec<_>>()
                                .join(" | ")
                        );
                    }
                    m.push('\n');
                }
                Block::Figure { svg, caption } => {
                    let caption = md(caption);
                    let _ = writeln!(m, "![{caption}]({})\n\n*{caption}*\n", rel_png(base, svg));
                }
                Block::Row(figs) => {
                    for (svg, caption) in figs {
                        let _ = write!(m, "![{}]({}) ", md(caption), rel_png(base, svg));
                    }
                    m.push_str("\n\n");
                }
            }
        }
    }
    m
}

/// Text for Markdown: HTML markup characters escaped, so user text (a
/// study name) cannot inject raw HTML into the rendered Markdown.
fn md(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
