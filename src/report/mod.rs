//! # Automated design reports
//!
//! Owns `report.html` (one self-contained file: inline SVG figures, inline
//! CSS, no network) and `report.md` (figures as PNG files beside it) built
//! from the result folders of `simulate`, `sweep`, `map` and `optimise` runs
//! found in a directory (the directory itself and its sub-folders).
//!
//! Results are read through the typed results schema ([`crate::results`]):
//! a folder whose files are missing, truncated or from another schema
//! version is an error naming the file (and line), and no report is written.
//!
//! Order: plain-language findings first, then the evidence — the gear pair
//! (assumed values flagged), the motion-regime table over speed, the
//! bifurcation diagram with the LLE, the stability maps, the design windows
//! and the recommended design, one representative motion per regime (phase
//! portrait, Poincaré map, spectrum; simulated afresh from the study file
//! through the library's analysis entry points), and how to reproduce the
//! results (solver settings, tool version).
//!
//! "Heavily loaded" in the findings means a dynamic factor above the
//! optimisation's `max_dynamic_factor` when a design study is part of the
//! report, else above [`DEFAULT_LOAD_LIMIT`].

mod findings;
pub mod format;
pub mod render;
mod sections;

pub use render::{Block, Report, Section, TableRow};

use crate::optimise::Windows;
use crate::results::optimise::BestReport;
use crate::results::point::PointSummary;
use crate::results::sweep::{MapCell, MapSummary, PointRow, SweepSummary};
use crate::results::{read_csv, read_json, write_atomic, ParameterRecord, ReadError};
use std::path::{Path, PathBuf};

/// Dynamic factor above which findings call a periodic range heavily loaded
/// when no design study sets a limit.
pub const DEFAULT_LOAD_LIMIT: f64 = 2.0;

/// Kind of a result folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `simulate`.
    Point,
    /// `sweep`.
    Sweep,
    /// `map`.
    Map,
    /// `optimise`.
    Optimise,
    /// `optimise` of a robust study.
    Robust,
    /// `continuation`.
    Continuation,
    /// `runup`.
    Runup,
    /// `certify`.
    Certify,
}

/// What a result folder holds, typed.
#[derive(Debug, Clone)]
pub enum Content {
    /// `summary.json` of one point.
    Point(Box<PointSummary>),
    /// `summary.json` and `points.csv` of a sweep.
    Sweep {
        /// The summary.
        summary: Box<SweepSummary>,
        /// Every point, in run order per direction.
        points: Vec<PointRow>,
    },
    /// `summary.json` and `map.csv` of a map.
    Map {
        /// The summary.
        summary: Box<MapSummary>,
        /// Every cell.
        cells: Vec<MapCell>,
    },
    /// `robust.json` of a robust design study.
    Robust(Box<crate::results::robust::RobustReport>),
    /// `certify.json` of a certification.
    Certify(Box<crate::results::robust::CertifyReport>),
    /// `bifurcations.json` of a continuation.
    Continuation(Box<crate::results::continuation::ContinuationReport>),
    /// `runup.json` and `runup.csv` of a transient run.
    Runup {
        /// The summary.
        report: Box<crate::results::runup::RunupReport>,
        /// Every mesh cycle.
        cycles: Vec<crate::sweep::runup::Cycle>,
    },
    /// `best.json` and `windows.json` of an optimisation.
    Optimise {
        /// The best design.
        best: Box<BestReport>,
        /// The stable windows.
        windows: Box<Windows>,
    },
}

/// One result folder.
#[derive(Debug, Clone)]
pub struct ResultSet {
    /// Folder.
    pub dir: PathBuf,
    /// Folder relative to the report (`.` for the report folder itself).
    pub rel: String,
    /// What it holds.
    pub content: Content,
}

impl ResultSet {
    /// The kind of analysis.
    pub fn kind(&self) -> Kind {
        match self.content {
            Content::Point(_) => Kind::Point,
            Content::Sweep { .. } => Kind::Sweep,
            Content::Map { .. } => Kind::Map,
            Content::Optimise { .. } => Kind::Optimise,
            Content::Robust(_) => Kind::Robust,
            Content::Certify(_) => Kind::Certify,
            Content::Continuation(_) => Kind::Continuation,
            Content::Runup { .. } => Kind::Runup,
        }
    }

    /// The study name.
    pub fn study(&self) -> &str {
        match &self.content {
            Content::Point(p) => &p.study,
            Content::Sweep { summary, .. } => &summary.study,
            Content::Map { summary, .. } => &summary.study,
            Content::Optimise { best, .. } => &best.study,
            Content::Robust(r) => &r.study,
            Content::Certify(r) => &r.study,
            Content::Continuation(c) => &c.study,
            Content::Runup { report, .. } => &report.study,
        }
    }

    /// The parameters the results were computed with.
    pub fn parameters(&self) -> &ParameterRecord {
        match &self.content {
            Content::Point(p) => &p.parameters,
            Content::Sweep { summary, .. } => &summary.parameters,
            Content::Map { summary, .. } => &summary.parameters,
            Content::Optimise { best, .. } => &best.parameters,
            Content::Robust(r) => &r.parameters,
            Content::Certify(r) => &r.parameters,
            Content::Continuation(c) => &c.parameters,
            Content::Runup { report, .. } => &report.parameters,
        }
    }

    /// The sweep summary, for a sweep.
    pub fn sweep(&self) -> Option<(&SweepSummary, &[PointRow])> {
        match &self.content {
            Content::Sweep { summary, points } => Some((summary, points)),
            _ => None,
        }
    }

    /// Whether this is a sweep over speed.
    pub fn is_speed_sweep(&self) -> bool {
        self.sweep()
            .is_some_and(|(s, _)| s.sweep.axis.param.is_speed())
    }
}

/// Report errors.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Nothing to report.
    #[error("{0}: no results found (expected summary.json, best.json, robust.json, certify.json, bifurcations.json or runup.json from simulate, sweep, map, optimise, certify, continue or runup, in the folder or its sub-folders)")]
    Empty(String),
    /// A result file is missing, truncated, damaged or of another version.
    #[error(transparent)]
    Results(#[from] ReadError),
    /// The folder could not be listed, or the report not written.
    #[error("{path}: {message}")]
    Io {
        /// File or folder.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl ReportError {
    /// Whether the error is in the input (result files the report cannot
    /// read) rather than in writing the report.
    pub fn is_input(&self) -> bool {
        !matches!(self, ReportError::Io { .. })
    }
}

fn load_dir(dir: &Path, rel: String) -> Result<Option<ResultSet>, ReportError> {
    let best = dir.join("best.json");
    let robust = dir.join("robust.json");
    let bifurcations = dir.join("bifurcations.json");
    let runup = dir.join("runup.json");
    let certify = dir.join("certify.json");
    let content = if certify.is_file() {
        Content::Certify(Box::new(read_json(&certify)?))
    } else if runup.is_file() {
        Content::Runup {
            report: Box::new(read_json(&runup)?),
            cycles: read_csv(&dir.join("runup.csv"))?,
        }
    } else if bifurcations.is_file() {
        Content::Continuation(Box::new(read_json(&bifurcations)?))
    } else if robust.is_file() {
        Content::Robust(Box::new(read_json(&robust)?))
    } else if best.is_file() {
        Content::Optimise {
            best: Box::new(read_json(&best)?),
            windows: Box::new(read_json(&dir.join("windows.json"))?),
        }
    } else {
        let sum = dir.join("summary.json");
        if !sum.is_file() {
            return Ok(None);
        }
        let probe: serde_json::Value = read_json(&sum)?;
        if probe.get("regime_intervals").is_some() {
            Content::Sweep {
                summary: Box::new(read_json(&sum)?),
                points: read_csv(&dir.join("points.csv"))?,
            }
        } else if probe.get("map").is_some() {
            Content::Map {
                summary: Box::new(read_json(&sum)?),
                cells: read_csv(&dir.join("map.csv"))?,
            }
        } else if probe.get("plan").is_some() {
            Content::Point(Box::new(read_json(&sum)?))
        } else {
            return Err(ReadError {
                path: sum.display().to_string(),
                line: None,
                message: "not the summary of a simulate, sweep or map run".into(),
            }
            .into());
        }
    };
    Ok(Some(ResultSet {
        dir: dir.to_path_buf(),
        rel,
        content,
    }))
}

/// Deepest sub-folder level searched for results.
pub const DISCOVERY_DEPTH: usize = 4;

/// Result folders in `dir` and its sub-folders down to [`DISCOVERY_DEPTH`]
/// levels (sorted by path; `report_points` and hidden folders skipped).
pub fn discover(dir: &Path) -> Result<Vec<ResultSet>, ReportError> {
    let mut sets = vec![];
    walk(dir, dir, 0, &mut sets)?;
    if sets.is_empty() {
        return Err(ReportError::Empty(dir.display().to_string()));
    }
    Ok(sets)
}

fn walk(
    root: &Path,
    dir: &Path,
    depth: usize,
    sets: &mut Vec<ResultSet>,
) -> Result<(), ReportError> {
    let rel = if depth == 0 {
        ".".to_string()
    } else {
        dir.strip_prefix(root).unwrap_or(dir).display().to_string()
    };
    if let Some(s) = load_dir(dir, rel)? {
        sets.push(s);
    }
    if depth >= DISCOVERY_DEPTH {
        return Ok(());
    }
    let mut subs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ReportError::Io {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_dir()
                && p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n != "report_points" && !n.starts_with('.')
                })
        })
        .collect();
    subs.sort();
    for s in subs {
        walk(root, &s, depth + 1, sets)?;
    }
    Ok(())
}

/// Builds the report of the result sets in `dir`; representative points are
/// simulated into `dir/report_points/`.
pub fn build(dir: &Path, sets: &[ResultSet]) -> Report {
    let folder = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "results".into());
    build_named(dir, sets, &folder)
}

/// [`build`] with the report titled after `folder` (a result set built in
/// a staging folder is titled after its final name).
pub fn build_named(dir: &Path, sets: &[ResultSet], folder: &str) -> Report {
    let mut sections = vec![findings::section(dir, sets)];
    sections.push(sections::gear(sets));
    sections.extend(sections::regimes(sets));
    sections.extend(sections::maps(sets));
    sections.extend(sections::design(sets));
    sections.extend(sections::robust(sets));
    sections.extend(sections::certify(sets));
    sections.extend(sections::continuation(dir, sets));
    sections.extend(sections::runup(dir, sets));
    sections.extend(sections::representatives(dir, sets));
    sections.push(sections::reproduce(sets));
    Report {
        title: format!("Dynamic design report — {folder}"),
        sections,
    }
}

/// Builds and writes `report.html` and `report.md` into `dir`. Nothing is
/// written when a result file cannot be read.
pub fn write_report(dir: &Path) -> Result<Report, ReportError> {
    write_report_inner(dir, None)
}

/// [`write_report`] titled after `folder` (the final name of a result set
/// being built in a staging folder).
pub fn write_report_as(dir: &Path, folder: &str) -> Result<Report, ReportError> {
    write_report_inner(dir, Some(folder))
}

fn write_report_inner(dir: &Path, folder: Option<&str>) -> Result<Report, ReportError> {
    let sets = discover(dir)?;
    let report = match folder {
        Some(f) => build_named(dir, &sets, f),
        None => build(dir, &sets),
    };
    let io = |p: PathBuf| {
        move |e: std::io::Error| ReportError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        }
    };
    let html = dir.join("report.html");
    write_atomic(&html, render::render_html(&report).as_bytes()).map_err(io(html.clone()))?;
    let md = dir.join("report.md");
    write_atomic(&md, render::render_md(&report, dir).as_bytes()).map_err(io(md.clone()))?;
    Ok(report)
}
