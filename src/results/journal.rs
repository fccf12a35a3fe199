//! The checkpoint journal of a run: every finished unit of work (a map
//! cell or row, a sweep point or direction, a basin start, a certification
//! scenario, a design evaluation) is appended as one JSON line and flushed
//! to disk, so a run killed at any moment (SIGKILL included) and started
//! again with `--resume` skips the journalled units and recomputes only the
//! rest. The final files are written only from the complete set of units,
//! so a resumed run's files are byte for byte those of an uninterrupted
//! run.
//!
//! The journal is `.<out name>.journal` beside the output folder (the
//! staging folder of a run is per process; the journal must outlive it),
//! or `shard-K-of-N.journal` inside a shard's folder. Lines carry the
//! study fingerprint; lines of another study, and a torn last line, are
//! ignored. It is removed once the results are in place.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

#[derive(Serialize, Deserialize)]
struct Line<T> {
    fingerprint: String,
    row: usize,
    cells: T,
}

/// Why a journal could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct JournalError {
    /// The journal (or its folder).
    pub path: String,
    /// Why.
    pub message: String,
}

/// An open journal of units of type `T` (a unit's points; the design
/// search journals its evaluations).
pub struct Journal<T> {
    path: PathBuf,
    fingerprint: String,
    file: Mutex<std::fs::File>,
    unit: std::marker::PhantomData<fn() -> T>,
}

/// The folder holding output folder `out` (`.` for a bare name) and
/// `out`'s name (`results` when it has none): where the run's hidden
/// companions (staging folder, journal) live.
pub fn parent_and_name(out: &Path) -> (PathBuf, String) {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "results".into());
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    (parent, name)
}

/// The journal beside output folder `out`.
pub fn journal_path(out: &Path) -> PathBuf {
    let (parent, name) = parent_and_name(out);
    parent.join(format!(".{name}.journal"))
}

impl<T: Serialize + serde::de::DeserializeOwned + Clone> Journal<T> {
    /// Opens the journal at `path`: with `resume`, the rows already in it
    /// (of this fingerprint) are returned and new rows appended; without,
    /// it starts empty.
    pub fn open(
        path: &Path,
        fingerprint: &str,
        resume: bool,
    ) -> Result<(Journal<T>, BTreeMap<usize, T>), JournalError> {
        let fail = |p: &Path, e: std::io::Error| JournalError {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        let mut done = BTreeMap::new();
        if resume {
            if let Ok(text) = std::fs::read_to_string(path) {
                for l in text.split_inclusive('\n') {
                    // A line without its newline was torn by the kill.
                    if !l.ends_with('\n') {
                        break;
                    }
                    if let Ok(line) = serde_json::from_str::<Line<T>>(l) {
                        if line.fingerprint == fingerprint {
                            done.insert(line.row, line.cells);
                        }
                    }
                }
            }
        }
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p).map_err(|e| fail(p, e))?;
        }
        // Rewrite the valid lines (dropping a torn tail), then append.
        let mut file = std::fs::File::create(path).map_err(|e| fail(path, e))?;
        for (row, cells) in &done {
            let line = Line {
                fingerprint: fingerprint.to_string(),
                row: *row,
                cells: cells.clone(),
            };
            writeln!(
                file,
                "{}",
                serde_json::to_string(&line).expect("serialises")
            )
            .map_err(|e| fail(path, e))?;
        }
        file.sync_all().map_err(|e| fail(path, e))?;
        Ok((
            Journal {
                path: path.to_path_buf(),
                fingerprint: fingerprint.to_string(),
                file: Mutex::new(file),
                unit: std::marker::PhantomData,
            },
            done,
        ))
    }

    /// Appends a finished unit (one write of one line, then fsync); `cells`
    /// serialises as a `T` does (a slice for a vector).
    pub fn append<S: Serialize + ?Sized>(&self, row: usize, cells: &S) {
        let line = Line {
            fingerprint: self.fingerprint.clone(),
            row,
            cells,
        };
        let mut text = serde_json::to_string(&line).expect("serialises");
        text.push('\n');
        let mut f = self.file.lock().expect("journal lock");
        // A failed append only costs the recomputation of this row.
        if f.write_all(text.as_bytes()).is_ok() {
            let _ = f.sync_data();
        }
    }

    /// Removes the journal (the results are in place).
    pub fn remove(self) {
        let _ = std::fs::remove_file(&self.path);
    }

    /// Where the journal is.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
