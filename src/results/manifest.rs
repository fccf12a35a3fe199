//! # A result folder marks itself
//!
//! Every result set gearchaos writes carries a hidden marker file,
//! [`MARKER`] (`.gearchaos-result.json`): the kind that wrote it, the tool
//! version and a manifest of every file written with its size, its row
//! count (CSV files) and a digest (FNV-1a 64) of its bytes. The manifest
//! is taken from the staging folder just before it is moved into place
//! ([`write_marker`]); a suite member's folder has its own.
//!
//! The marker is what lets `--out` replace a folder safely (a folder that
//! is not marked is never replaced, and a marked one only when it holds
//! nothing the run did not write, [`unlisted_files`]) and what the report
//! checks the files it reads against ([`covering`], [`verify`]). The
//! report's own files (`report.html`, `report.md`, `decision.json`,
//! `report_points/`) are
//! not results: they are left out of the manifest, since `gearchaos
//! report` writes them again.
//!
//! The digest helpers ([`fnv1a64`], [`records_digest`], [`value_digest`])
//! also seal the records of shard files and journal lines.

use super::{read_json, write_json, OutputError, ReadError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The marker file of a result folder.
pub const MARKER: &str = ".gearchaos-result.json";

/// One file of a result set, as written.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Path relative to the result folder (`/`-separated).
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// Data rows of a CSV file (lines after the header).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<u64>,
    /// FNV-1a 64 of the bytes, 16 hex digits.
    pub fnv1a64: String,
}

/// The marker of a result folder ([`MARKER`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Marker {
    /// The kind of run that wrote the folder (`simulate`, `sweep`, `map`,
    /// ..., `suite`).
    pub kind: String,
    /// Tool version.
    pub gearchaos_version: String,
    /// Every file written, sorted by path.
    pub files: Vec<FileEntry>,
    /// The folder the run was started in (absolute), against which the
    /// study path its results record (relative as given) is resolved, so
    /// that a report written from another folder finds the study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_dir: Option<String>,
}

/// FNV-1a (64 bit) of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn hex(h: u64) -> String {
    format!("{h:016x}")
}

/// The digest of a JSON value: FNV-1a 64 of its compact text (keys in
/// the order serde_json keeps them), 16 hex digits.
pub fn value_digest(v: &serde_json::Value) -> String {
    hex(fnv1a64(v.to_string().as_bytes()))
}

/// The digest of records as [`value_digest`] gives it for their JSON
/// value: equal for the records written and the same records read back.
pub fn records_digest<T: Serialize + ?Sized>(records: &T) -> String {
    value_digest(&serde_json::to_value(records).expect("records serialise"))
}

/// Whether `rel` (a path relative to a result folder) is one of the
/// report's own files, which `gearchaos report` writes again.
pub fn is_report_output(rel: &Path) -> bool {
    rel.components().any(|c| c.as_os_str() == "report_points")
        || rel.file_name().is_some_and(|n| {
            n == "report.html"
                || n == "report.md"
                || n == "report.pdf"
                || n == ".gearchaos-pdf.json"
                || n == ".gearchaos-report-text.json"
                || n == REPORT_DATA_FILE
        })
}

fn rel_text(rel: &Path) -> String {
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Every entry below `dir` (not following symbolic links), relative, with
/// whether it is a regular file; sorted.
fn entries(dir: &Path) -> std::io::Result<Vec<(PathBuf, bool)>> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, bool)>) -> std::io::Result<()> {
        for e in std::fs::read_dir(dir)? {
            let e = e?;
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap_or(&p).to_path_buf();
            let t = e.file_type()?;
            if t.is_dir() {
                walk(root, &p, out)?;
            } else {
                out.push((rel, t.is_file()));
            }
        }
        Ok(())
    }
    let mut out = vec![];
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

fn is_marker(rel: &Path) -> bool {
    rel.file_name().is_some_and(|n| n == MARKER)
}

/// The entry of a file's bytes.
fn entry_of(rel: &Path, bytes: &[u8]) -> FileEntry {
    let csv = rel.extension().is_some_and(|e| e == "csv");
    FileEntry {
        path: rel_text(rel),
        bytes: bytes.len() as u64,
        rows: csv.then(|| csv_rows(bytes)),
        fnv1a64: hex(fnv1a64(bytes)),
    }
}

/// Data rows of CSV bytes: the lines after the header (a last line
/// without its newline counts; a file of a header alone has 0).
pub fn csv_rows(bytes: &[u8]) -> u64 {
    let lines = bytes.iter().filter(|b| **b == b'\n').count()
        + usize::from(!bytes.is_empty() && !bytes.ends_with(b"\n"));
    lines.saturating_sub(1) as u64
}

/// The manifest of every file below `dir`: regular files, markers (of
/// sub-folders) and the report's own files left out.
pub fn manifest(dir: &Path) -> std::io::Result<Vec<FileEntry>> {
    let mut files = vec![];
    for (rel, regular) in entries(dir)? {
        if !regular || is_marker(&rel) || is_report_output(&rel) {
            continue;
        }
        let bytes = crate::files::read_bounded(&dir.join(&rel), crate::files::MAX_RESULT_BYTES)
            .map_err(|e| match e {
                crate::files::ReadFileError::Io(e) => e,
                e => std::io::Error::other(e.message(&super::accepted_result_file())),
            })?;
        files.push(entry_of(&rel, &bytes));
    }
    Ok(files)
}

/// Writes the marker of result folder `dir` (a result of `kind`): the
/// manifest of the files in it now.
pub fn write_marker(dir: &Path, kind: &str) -> Result<(), OutputError> {
    let files = manifest(dir).map_err(|e| OutputError {
        path: dir.display().to_string(),
        message: format!("cannot list the results for their manifest: {e}"),
    })?;
    let m = Marker {
        kind: kind.to_string(),
        gearchaos_version: env!("CARGO_PKG_VERSION").to_string(),
        files,
        run_dir: std::env::current_dir()
            .ok()
            .map(|d| d.display().to_string()),
    };
    write_json(dir, MARKER, &m)
}

/// The entry of the file `dir/rel` as it is now (`rel` `/`-separated).
pub fn entry_of_file(dir: &Path, rel: &str) -> std::io::Result<FileEntry> {
    let bytes = crate::files::read_bounded(&dir.join(rel), crate::files::MAX_RESULT_BYTES)
        .map_err(|e| match e {
            crate::files::ReadFileError::Io(e) => e,
            e => std::io::Error::other(e.message(&super::accepted_result_file())),
        })?;
    Ok(entry_of(Path::new(rel), &bytes))
}

/// Whether the file `dir/rel` is as the listing `dir/listing`
/// ([`write_listing`]) records it: both readable and the entry listed.
pub fn listed_as_is(dir: &Path, listing: &str, rel: &str) -> bool {
    let listed: Option<Marker> = read_json(&dir.join(listing)).ok();
    let now = entry_of_file(dir, rel).ok();
    match (listed, now) {
        (Some(m), Some(e)) => m.files.contains(&e),
        _ => false,
    }
}

/// Writes the marker of folder `dir` (written by `kind`) listing only
/// `files` (a Slurm run folder lists its scripts; the shards and the result
/// below it are the jobs' own).
pub fn write_marker_listing(
    dir: &Path,
    kind: &str,
    files: Vec<FileEntry>,
) -> Result<(), OutputError> {
    write_listing(dir, MARKER, kind, files)
}

/// Writes `dir/name`: a marker of `kind` listing `files` (the report's
/// listing of its `report_points/` files has its own name).
pub fn write_listing(
    dir: &Path,
    name: &str,
    kind: &str,
    mut files: Vec<FileEntry>,
) -> Result<(), OutputError> {
    files.sort_by(|a, b| a.path.cmp(&b.path));
    let m = Marker {
        kind: kind.to_string(),
        gearchaos_version: env!("CARGO_PKG_VERSION").to_string(),
        files,
        run_dir: None,
    };
    write_json(dir, name, &m)
}

/// The files below `dir` (relative, `/`-separated) that the listing
/// `dir/name` ([`write_listing`]) does not list as they are now: absent,
/// unreadable, edited or not regular files.
pub fn unlisted_by(dir: &Path, name: &str) -> std::io::Result<Vec<String>> {
    let listing: Option<Marker> = read_json(&dir.join(name)).ok();
    let mut out = vec![];
    for (rel, regular) in entries(dir)? {
        let text = rel_text(&rel);
        if text == name {
            continue;
        }
        let listed = listing
            .as_ref()
            .and_then(|m| m.files.iter().find(|f| f.path == text));
        let ours =
            regular && listed.is_some_and(|f| entry_of_file(dir, &text).is_ok_and(|e| e == *f));
        if !ours {
            out.push(text);
        }
    }
    Ok(out)
}

/// The marker of `dir`, when it has one (and whether it reads).
pub fn read_marker(dir: &Path) -> Option<Result<Marker, ReadError>> {
    let p = dir.join(MARKER);
    p.is_file().then(|| read_json(&p))
}

/// The files below marked folder `dir` that its manifest does not list
/// (relative paths; markers and the report's own files aside): what
/// replacing the folder would delete beyond the earlier result.
pub fn unlisted_files(dir: &Path, m: &Marker) -> std::io::Result<Vec<String>> {
    let listed: std::collections::HashSet<&str> = m.files.iter().map(|f| f.path.as_str()).collect();
    Ok(entries(dir)?
        .into_iter()
        .filter(|(rel, _)| !is_marker(rel) && !is_report_output(rel))
        .map(|(rel, _)| rel_text(&rel))
        .filter(|r| !listed.contains(r.as_str()))
        .collect())
}

/// The nearest marked folder at or above `dir` and its marker file.
pub fn covering(dir: &Path) -> Option<(PathBuf, PathBuf)> {
    let start = std::fs::canonicalize(dir).ok()?;
    start
        .ancestors()
        .map(|a| (a.to_path_buf(), a.join(MARKER)))
        // Anything at the marker's place counts (a FIFO or a folder there is
        // then refused by the reader as not a regular file, not taken for
        // "no marker").
        .find(|(_, m)| std::fs::symlink_metadata(m).is_ok())
}

fn changed(path: &Path, message: String) -> ReadError {
    ReadError {
        path: path.display().to_string(),
        line: None,
        message,
    }
}

/// Checks every file the manifest of the result folder `base` lists: each
/// present, with its size, rows and digest as written.
pub fn verify(base: &Path, m: &Marker) -> Result<(), ReadError> {
    for f in &m.files {
        let p = base.join(&f.path);
        let bytes = match crate::files::read_bounded(&p, crate::files::MAX_RESULT_BYTES) {
            Ok(b) => b,
            Err(e) if e.not_found() => {
                return Err(changed(
                    &p,
                    format!(
                        "missing: the result set's manifest ({MARKER}) lists it (the result folder is incomplete: run the analysis again)"
                    ),
                ))
            }
            Err(e) => return Err(changed(&p, e.message(&super::accepted_result_file()))),
        };
        let now = entry_of(Path::new(&f.path), &bytes);
        if now == *f {
            continue;
        }
        let what = match (now.rows, f.rows) {
            (Some(a), Some(b)) if a != b => format!("{a} rows, written with {b}"),
            _ if now.bytes != f.bytes => format!("{} bytes, written with {}", now.bytes, f.bytes),
            _ => "the same size, other bytes".to_string(),
        };
        return Err(changed(
            &p,
            format!(
                "changed since it was written ({what}; the result set's manifest {MARKER} records its size and digest): a truncated, duplicated, edited or foreign file; run the analysis again"
            ),
        ));
    }
    Ok(())
}

/// The files the manifest of the result folder `base` lists that are
/// present but no longer as written (size, rows or digest): edited since
/// the run wrote them, or put there under a copied marker. Missing files
/// are not listed (what is left is still the run's).
pub fn changed_files(base: &Path, m: &Marker) -> Vec<String> {
    m.files
        .iter()
        .filter(|f| {
            match crate::files::read_bounded(&base.join(&f.path), crate::files::MAX_RESULT_BYTES) {
                Ok(bytes) => entry_of(Path::new(&f.path), &bytes) != **f,
                Err(e) => !e.not_found(),
            }
        })
        .map(|f| f.path.clone())
        .collect()
}

/// The data file a report writes beside its `report.html` (the decision
/// record): the report's own, guarded by the report's listing, not a
/// result file of the folder's run.
pub const REPORT_DATA_FILE: &str = "decision.json";

/// The JSON and CSV files directly in `dir` (below marked folder `base`)
/// that the manifest does not list: result files the run did not write
/// (the report's [`REPORT_DATA_FILE`] aside).
pub fn foreign_files(dir: &Path, base: &Path, m: &Marker) -> std::io::Result<Vec<PathBuf>> {
    let here = std::fs::canonicalize(dir)?;
    let prefix = here
        .strip_prefix(base)
        .unwrap_or(Path::new(""))
        .to_path_buf();
    let listed: std::collections::HashSet<&str> = m.files.iter().map(|f| f.path.as_str()).collect();
    let mut out = vec![];
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name();
        let rel = prefix.join(&name);
        let data = Path::new(&name)
            .extension()
            .is_some_and(|x| x == "json" || x == "csv");
        if data
            && !is_marker(&rel)
            && name != REPORT_DATA_FILE
            && !name.to_string_lossy().starts_with('.')
            && !listed.contains(rel_text(&rel).as_str())
        {
            out.push(e.path());
        }
    }
    out.sort();
    Ok(out)
}

/// The folder the run of result set `dir` was started in, as the marker
/// covering it records (None for a folder written before markers held it).
pub fn run_dir_of(dir: &Path) -> Option<PathBuf> {
    let (_, file) = covering(dir)?;
    let m: Marker = read_json(&file).ok()?;
    m.run_dir.map(PathBuf::from)
}
