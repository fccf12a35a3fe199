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
//! Every result set read is checked against the manifest of its result
//! folder ([`crate::results::manifest`]; a 3-D map's slices and a suite's
//! members are covered by their folder's or their own): a folder without
//! one, a file missing, changed (truncated, duplicated, edited, another
//! run's) or not in it is refused the same way. Sub-folders are searched
//! down to [`DISCOVERY_DEPTH`] levels; symbolic links are not followed.
//!
//! `report.html` and `report.md` are replaced only when the report wrote
//! them (their marker line, [`REPORT_MARK`]); another file of that name is
//! refused, untouched.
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

pub mod content;
pub mod decision;
pub(crate) mod findings;
pub mod format;
pub mod parts;
pub mod pdf;
pub mod render;
pub mod sections;
mod verdict;

pub use content::Content;
pub use render::{Block, Report, Section, TableRow};
pub use verdict::Verdict;
// public for the tests in tests/units_*.rs
#[doc(hidden)]
pub use verdict::{bands_of, join_single_points, FindingBand};

use crate::results::manifest::{self, Marker, MARKER};
use crate::results::sweep::{PointRow, SweepSummary};
use crate::results::{read_json, write_atomic, ParameterRecord, ReadError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The line that marks `report.html` (its second line) and `report.md`
/// (its first) as written by the report, so that `gearchaos report`
/// replaces only its own files.
pub const REPORT_MARK: &str = "<!-- written by gearchaos report -->";

/// Dynamic factor above which findings call a periodic range heavily loaded
/// when no design study sets a limit.
pub const DEFAULT_LOAD_LIMIT: f64 = 2.0;

/// The findings flag mesh damping acting in the gap above this share of
/// the static tooth force (`gap_damping_share`): there the seed's
/// always-acting damping changes the free flight a contact-only model would
/// show (`mesh.damping = "contact"`).
pub const GAP_DAMPING_FLAG: f64 = 0.25;

/// Findings of one result set: their rank among the report's findings
/// (lower first: design answers, then speed sweeps, then the rest), the
/// heading and the items.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// Rank (0 first).
    pub rank: u8,
    /// The heading line.
    pub title: String,
    /// The items.
    pub items: Vec<String>,
}

/// How a [`Part`] reads a result folder of its kind (None when the folder
/// is not one).
pub type ReadFolder = fn(&Path) -> Result<Option<Box<dyn Content>>, ReadError>;

/// How a [`Part`] gives its evidence sections over every result set of the
/// report, each with its place.
pub type PartSections = fn(&Path, &[ResultSet]) -> Vec<(u32, Section)>;

/// What a kind of result set contributes to the report: how to read its
/// folder, its evidence sections and its findings. Each analysis kind
/// declares its parts (the registry in the application layer hands them to
/// [`write_report`]).
pub struct Part {
    /// The content kind (`sweep`, `map`, `robust`, ...): the [`ResultSet`]'s
    /// kind.
    pub kind: &'static str,
    /// Reads a result folder of this kind, or None when the folder is not
    /// one (its marker file is absent).
    pub read: ReadFolder,
    /// Its evidence sections over every result set of the report, each with
    /// its place in the report (gear pair 10, regimes 20, maps 30, design
    /// 40, robust 50, certification 60, continuation 70, run-up 80,
    /// representative motions 90, reproduction 100).
    pub sections: PartSections,
    /// The findings of one result set of this kind (given every set, for
    /// cross references).
    pub findings: fn(&ResultSet, &[ResultSet]) -> Option<Findings>,
}

/// One result folder.
pub struct ResultSet {
    /// Folder.
    pub dir: PathBuf,
    /// Folder relative to the report (`.` for the report folder itself).
    pub rel: String,
    /// The content kind ([`Part::kind`]).
    pub kind: &'static str,
    /// What it holds.
    pub content: Box<dyn Content>,
}

impl std::fmt::Debug for ResultSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ResultSet")
            .field("dir", &self.dir)
            .field("kind", &self.kind)
            .finish()
    }
}

impl ResultSet {
    /// The content, when it is a `T`.
    pub fn get<T: 'static>(&self) -> Option<&T> {
        self.content.as_any().downcast_ref::<T>()
    }

    /// The study name.
    pub fn study(&self) -> &str {
        self.content.study()
    }

    /// The parameters the results were computed with.
    pub fn parameters(&self) -> &ParameterRecord {
        self.content.parameters()
    }

    /// The sweep summary and points, for a sweep.
    pub fn sweep(&self) -> Option<(&SweepSummary, &[PointRow])> {
        self.get::<content::SweepResults>()
            .map(|s| (&s.summary, s.points.as_slice()))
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
    #[error("{0}: no results found (expected summary.json, best.json, robust.json, certify.json, bifurcations.json, boundaries.json, runup.json or frf.json from simulate, sweep, map, optimise, certify, continue, boundaries, runup or frf, in the folder or its sub-folders down to {DISCOVERY_DEPTH} levels; symbolic links are not followed)")]
    Empty(String),
    /// A `report.html` or `report.md` the report did not write.
    #[error("{0}: not a report file as gearchaos wrote it (a report.html or report.md it writes carries the line `{REPORT_MARK}` and is recorded as written in {TEXT_LISTING}, so an edited report counts as yours; report_points/ holds only the files its listing {POINTS_LISTING} records), so no report was written and it was left untouched; move it away or report into another folder")]
    NotOurs(String),
    /// `report.pdf` was asked for and no browser could print it.
    #[error("report.pdf needs headless Chromium (or Chrome) to print report.html, and none was found: {0}. Install it (e.g. `apt-get install chromium`) or set {var} to its path; it is looked for before any work, so nothing was run or written", var = pdf::CHROMIUM_VAR)]
    NoBrowser(String),
    /// An environment setting of the report (the print timeout) is out of
    /// range.
    #[error("{0}")]
    Setting(String),
    /// The study a sweep ran cannot be re-loaded as it was (its
    /// representative motions need it): gone, broken or changed since.
    #[error("{0}")]
    Study(String),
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
        !matches!(self, ReportError::Io { .. } | ReportError::NoBrowser(_))
    }
}

/// The markers read so far, by their file: each manifest is verified once.
type Markers = HashMap<PathBuf, Marker>;

fn refused(path: &Path, message: impl Into<String>) -> ReportError {
    ReadError {
        path: path.display().to_string(),
        line: None,
        message: message.into(),
    }
    .into()
}

/// Checks result set `dir` against the manifest that covers it (its own
/// marker or the nearest above): every file the manifest lists as written,
/// and no JSON or CSV file in `dir` beyond them.
fn check_manifest(dir: &Path, markers: &mut Markers) -> Result<(), ReportError> {
    let Some((base, file)) = manifest::covering(dir) else {
        return Err(refused(
            dir,
            format!("no result marker ({MARKER}) in the folder or above it: not a result folder written by this gearchaos (or written before result folders carried their manifest); run the analysis again"),
        ));
    };
    if !markers.contains_key(&file) {
        let m: Marker = read_json(&file)?;
        manifest::verify(&base, &m)?;
        markers.insert(file.clone(), m);
    }
    let m = &markers[&file];
    let foreign = manifest::foreign_files(dir, &base, m).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    if let Some(f) = foreign.first() {
        return Err(refused(
            f,
            format!("not in the manifest of the result set ({}): a file its run did not write (another run's, or copied in); remove it or run the analysis again", file.display()),
        ));
    }
    Ok(())
}

fn load_dir(
    dir: &Path,
    rel: String,
    parts: &[&Part],
    markers: &mut Markers,
) -> Result<Option<ResultSet>, ReportError> {
    for p in parts {
        if let Some(content) = (p.read)(dir)? {
            check_manifest(dir, markers)?;
            return Ok(Some(ResultSet {
                dir: dir.to_path_buf(),
                rel,
                kind: p.kind,
                content,
            }));
        }
    }
    let sum = dir.join("summary.json");
    if sum.is_file() {
        // A summary no part claims: another tool's, or damaged.
        let _: serde_json::Value = read_json(&sum)?;
        return Err(ReadError {
            path: sum.display().to_string(),
            line: None,
            message: "not the summary of a simulate, sweep or map run".into(),
        }
        .into());
    }
    Ok(None)
}

/// Deepest sub-folder level searched for results.
pub const DISCOVERY_DEPTH: usize = 4;

/// Result folders in `dir` and its sub-folders down to [`DISCOVERY_DEPTH`]
/// levels (sorted by path; `report_points`, hidden folders and symbolic
/// links skipped), each checked against its manifest.
pub fn discover(dir: &Path, parts: &[&Part]) -> Result<Vec<ResultSet>, ReportError> {
    let mut sets = vec![];
    walk(dir, dir, 0, parts, &mut sets, &mut Markers::new())?;
    if sets.is_empty() {
        return Err(ReportError::Empty(dir.display().to_string()));
    }
    Ok(sets)
}

fn walk(
    root: &Path,
    dir: &Path,
    depth: usize,
    parts: &[&Part],
    sets: &mut Vec<ResultSet>,
    markers: &mut Markers,
) -> Result<(), ReportError> {
    let rel = if depth == 0 {
        ".".to_string()
    } else {
        dir.strip_prefix(root).unwrap_or(dir).display().to_string()
    };
    if let Some(s) = load_dir(dir, rel, parts, markers)? {
        sets.push(s);
    }
    if depth >= DISCOVERY_DEPTH {
        return Ok(());
    }
    let listing = match std::fs::read_dir(dir) {
        Ok(l) => l,
        // A sub-folder that cannot be listed holds no results we can read
        // (`report /` meets /proc); only the folder asked for must list.
        Err(_) if depth > 0 => return Ok(()),
        Err(e) => {
            return Err(ReportError::Io {
                path: dir.display().to_string(),
                message: e.to_string(),
            })
        }
    };
    let mut subs: Vec<PathBuf> = listing
        .filter_map(|e| e.ok())
        // The entry's own type: a symbolic link is not followed.
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .filter(|p| {
            p.file_name().is_some_and(|n| {
                let n = n.to_string_lossy();
                n != "report_points" && !n.starts_with('.')
            })
        })
        .collect();
    subs.sort();
    for s in subs {
        walk(root, &s, depth + 1, parts, sets, markers)?;
    }
    Ok(())
}

/// Builds the report of the result sets in `dir` titled after `folder`
/// (a result set built in a staging folder is titled after its final
/// name); representative points are simulated into `dir/report_points/`.
/// Findings first, then the gear pair, every part's sections in their
/// places, and how to reproduce the results.
pub fn build(dir: &Path, sets: &[ResultSet], folder: &str, parts: &[&Part]) -> Report {
    let mut placed: Vec<(u32, Section)> = vec![(10, sections::gear(sets))];
    for p in parts {
        placed.extend((p.sections)(dir, sets));
    }
    placed.push((100, sections::reproduce(sets)));
    // Stable: sections of one place keep the parts' order.
    placed.sort_by_key(|(at, _)| *at);
    let mut out = vec![findings::section(dir, sets, parts)];
    out.extend(placed.into_iter().map(|(_, s)| s));
    Report {
        title: format!("Dynamic design report — {folder}"),
        sections: out,
    }
}

/// Builds and writes `report.html` and `report.md` into `dir` from the
/// result sets the `parts` read there. Nothing is written when a result
/// file cannot be read.
pub fn write_report(dir: &Path, parts: &[&Part]) -> Result<Report, ReportError> {
    let folder = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "results".into());
    write_report_as(dir, &folder, parts)
}

/// Whether the file at `p` is a report file the report wrote: a regular
/// file with [`REPORT_MARK`] on one of its first two lines.
fn written_by_report(p: &Path) -> bool {
    if !std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_file()) {
        return false;
    }
    crate::files::read_head(p, 512).is_ok_and(|head| {
        String::from_utf8_lossy(&head)
            .lines()
            .take(2)
            .any(|l| l == REPORT_MARK)
    })
}

/// The listing of the files the report wrote into `report_points/`.
pub const POINTS_LISTING: &str = ".gearchaos-report.json";

/// The report's own files below `dir` that the report did not write
/// (relative paths): a `report.html` / `report.md` without
/// [`REPORT_MARK`], a file in `report_points/` its listing
/// ([`POINTS_LISTING`]) does not hold as it is now. With `deep`, in every
/// sub-folder too (what replacing `dir` would delete); else only the
/// files a report of `dir` writes.
pub fn foreign_report_files(dir: &Path, deep: bool) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, deep: bool, out: &mut Vec<String>) {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return;
        };
        let mut names: Vec<_> = rd.flatten().collect();
        names.sort_by_key(|e| e.file_name());
        for e in names {
            let p = e.path();
            let rel = p
                .strip_prefix(root)
                .unwrap_or(&p)
                .to_string_lossy()
                .into_owned();
            let name = e.file_name();
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            if name == "report_points" {
                if !is_dir {
                    out.push(rel);
                    continue;
                }
                match manifest::unlisted_by(&p, POINTS_LISTING) {
                    Ok(v) => out.extend(v.into_iter().map(|f| format!("{rel}/{f}"))),
                    Err(_) => out.push(rel),
                }
            } else if name == "report.html" || name == "report.md" {
                if !written_by_report(&p) || !text_as_written(dir, &name.to_string_lossy()) {
                    out.push(rel);
                }
            } else if name == decision::DECISION_FILE {
                // No marker line in JSON: ours only as the listing has it.
                if !manifest::listed_as_is(dir, TEXT_LISTING, decision::DECISION_FILE) {
                    out.push(rel);
                }
            } else if name == "report.pdf" {
                if !pdf::pdf_is_ours(dir) {
                    out.push(rel);
                }
            } else if deep && is_dir {
                walk(root, &p, deep, out);
            }
        }
    }
    let mut out = vec![];
    walk(dir, dir, deep, &mut out);
    out
}

/// The listing that records `report.html` and `report.md` as the report
/// wrote them (digests), so that a user's edit of either is seen.
pub const TEXT_LISTING: &str = ".gearchaos-report-text.json";

/// Whether `dir/name` (`report.html` or `report.md`) is as the report's
/// listing [`TEXT_LISTING`] records it. A folder without the listing
/// (written before it existed) is judged by [`REPORT_MARK`] alone.
fn text_as_written(dir: &Path, name: &str) -> bool {
    std::fs::symlink_metadata(dir.join(TEXT_LISTING)).is_err()
        || manifest::listed_as_is(dir, TEXT_LISTING, name)
}

/// [`write_report`] titled after `folder` (the final name of a result set
/// being built in a staging folder).
pub fn write_report_as(dir: &Path, folder: &str, parts: &[&Part]) -> Result<Report, ReportError> {
    if let Some(f) = foreign_report_files(dir, false).first() {
        return Err(ReportError::NotOurs(dir.join(f).display().to_string()));
    }
    let sets = discover(dir, parts)?;
    sections::represented_study(&sets).map_err(ReportError::Study)?;
    let report = build(dir, &sets, folder, parts);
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
    let mut names = vec!["report.html", "report.md"];
    if let Some(d) = decision::Decision::of(&sets, findings::load_limit(&sets)) {
        let file = dir.join(decision::DECISION_FILE);
        let text = serde_json::to_string_pretty(&d).expect("a decision serialises") + "\n";
        write_atomic(&file, text.as_bytes()).map_err(io(file.clone()))?;
        names.push(decision::DECISION_FILE);
    } else if std::fs::symlink_metadata(dir.join(decision::DECISION_FILE)).is_ok() {
        // An earlier report's record (ours: checked above) that this
        // report has no answer for would be stale.
        let file = dir.join(decision::DECISION_FILE);
        std::fs::remove_file(&file).map_err(io(file.clone()))?;
    }
    let listed = names
        .into_iter()
        .map(|n| manifest::entry_of_file(dir, n))
        .collect::<std::io::Result<Vec<_>>>()
        .map_err(io(dir.join(TEXT_LISTING)))?;
    manifest::write_listing(dir, TEXT_LISTING, "report", listed).map_err(|e| ReportError::Io {
        path: e.path,
        message: e.message,
    })?;
    let points = dir.join("report_points");
    if points.is_dir() {
        let files = manifest::manifest(&points)
            .map_err(io(points.clone()))?
            .into_iter()
            .filter(|f| f.path != POINTS_LISTING)
            .collect();
        manifest::write_listing(&points, POINTS_LISTING, "report", files).map_err(|e| {
            ReportError::Io {
                path: e.path,
                message: e.message,
            }
        })?;
    }
    Ok(report)
}
