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
//!
//! Every line also carries a digest of its row and records
//! ([`super::manifest::records_digest`]): a line whose records were edited
//! (or whose digest is missing) is not taken, its unit is computed again.
//! A file at the journal's place that is not a gearchaos journal (a line
//! that does not start as a journal line does) is never truncated or
//! removed: opening it is refused ([`JournalError::foreign`]).
//!
//! A failed append (a full disk) is an error: the run stops at once
//! rather than computing on without a checkpoint, and no line is appended
//! after a failed one (a torn line stays the journal's last).

use super::manifest::{records_digest, value_digest};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// A line as written.
#[derive(Serialize)]
struct Line<'a, T: ?Sized> {
    fingerprint: &'a str,
    row: usize,
    cells: &'a T,
    digest: String,
}

/// A line as read back (its records still as JSON).
#[derive(Deserialize)]
struct ReadLine {
    fingerprint: String,
    row: usize,
    cells: serde_json::Value,
    #[serde(default)]
    digest: Option<String>,
}

/// How every journal line starts (serde writes the fields in order).
const LINE_START: &str = "{\"fingerprint\":\"";

/// Why a journal could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct JournalError {
    /// The journal (or its folder).
    pub path: String,
    /// Why.
    pub message: String,
    /// The file at the journal's place is not a gearchaos journal (bad
    /// input: it was left untouched), rather than a failed read or write.
    pub foreign: bool,
}

/// An open journal of units of type `T` (a unit's points; the design
/// search journals its evaluations).
pub struct Journal<T> {
    path: PathBuf,
    fingerprint: String,
    /// Lines of another run (another fingerprint) found when resuming and
    /// not taken.
    set_aside: usize,
    file: Mutex<std::fs::File>,
    broken: AtomicBool,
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

/// The digest of a line's row and records.
fn line_digest<S: Serialize + ?Sized>(row: usize, cells: &S) -> String {
    records_digest(&(row, cells))
}

/// Whether `text` (the start of a file, or all of it) reads as a gearchaos
/// journal: every line starts as a journal line does (a torn last line at
/// least as far as it goes).
fn looks_like_a_journal(text: &str) -> bool {
    text.split_inclusive('\n').all(|l| {
        if l.ends_with('\n') {
            l.starts_with(LINE_START)
        } else {
            l.starts_with(LINE_START) || LINE_START.starts_with(l)
        }
    })
}

/// How much of an existing file is read to tell whether it is a journal
/// when nothing is resumed from it.
const PROBE_BYTES: u64 = 64 * 1024;

impl<T: Serialize + serde::de::DeserializeOwned + Clone> Journal<T> {
    /// Opens the journal at `path`: with `resume`, the rows already in it
    /// (of this fingerprint, with a matching digest) are returned and new
    /// rows appended; without, it starts empty. A file there that is not a
    /// gearchaos journal is refused and left untouched.
    pub fn open(
        path: &Path,
        fingerprint: &str,
        resume: bool,
    ) -> Result<(Journal<T>, BTreeMap<usize, T>), JournalError> {
        let fail = |p: &Path, e: std::io::Error| JournalError {
            path: p.display().to_string(),
            message: e.to_string(),
            foreign: false,
        };
        let foreign = |why: &str| JournalError {
            path: path.display().to_string(),
            message: format!("{why}, so it was not touched; move it away (or give another --out)"),
            foreign: true,
        };
        let mut done = BTreeMap::new();
        let mut set_aside = 0;
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            if !meta.file_type().is_file() {
                return Err(foreign(
                    "is at the place of the run's checkpoint journal but is not a file",
                ));
            }
            let read_fail = |e: crate::files::ReadFileError| JournalError {
                path: path.display().to_string(),
                message: e.message(&super::accepted_result_file()),
                foreign: !matches!(e, crate::files::ReadFileError::Io(_)),
            };
            let text = if resume {
                let bytes = crate::files::read_bounded(path, crate::files::MAX_RESULT_BYTES)
                    .map_err(read_fail)?;
                String::from_utf8_lossy(&bytes).into_owned()
            } else {
                let head = crate::files::read_head(path, PROBE_BYTES).map_err(read_fail)?;
                // A cut inside a character at the probe's end is no reason.
                let ok = match std::str::from_utf8(&head) {
                    Ok(t) => t.len(),
                    Err(e) => e.valid_up_to(),
                };
                String::from_utf8_lossy(&head[..ok]).into_owned()
            };
            if !looks_like_a_journal(&text) {
                return Err(foreign(
                    "has the name of the run's checkpoint journal but is not a gearchaos journal",
                ));
            }
            if resume {
                for l in text.split_inclusive('\n') {
                    // A line without its newline was torn by the kill.
                    if !l.ends_with('\n') {
                        break;
                    }
                    let Ok(line) = serde_json::from_str::<ReadLine>(l) else {
                        continue;
                    };
                    if line.fingerprint != fingerprint {
                        set_aside += 1;
                        continue;
                    }
                    if line.digest.as_deref()
                        != Some(&value_digest(&serde_json::json!([line.row, line.cells])))
                    {
                        continue;
                    }
                    if let Ok(cells) = serde_json::from_value::<T>(line.cells) {
                        done.insert(line.row, cells);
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
                fingerprint,
                row: *row,
                cells,
                digest: line_digest(*row, cells),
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
                set_aside,
                file: Mutex::new(file),
                broken: AtomicBool::new(false),
                unit: std::marker::PhantomData,
            },
            done,
        ))
    }

    /// Appends a finished unit (one write of one line, then fsync); `cells`
    /// serialises as a `T` does (a slice for a vector). A failed write (a
    /// full disk) is an error, and so is every append after it.
    pub fn append<S: Serialize + ?Sized>(&self, row: usize, cells: &S) -> Result<(), JournalError> {
        let line = Line {
            fingerprint: &self.fingerprint,
            row,
            cells,
            digest: line_digest(row, cells),
        };
        let mut text = serde_json::to_string(&line).expect("serialises");
        text.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        let fail = |e: std::io::Error| JournalError {
            path: self.path.display().to_string(),
            message: format!("cannot write a finished unit: {e}"),
            foreign: false,
        };
        if self.broken.load(Ordering::SeqCst) {
            return Err(fail(std::io::Error::other("an earlier write failed")));
        }
        let r = f.write_all(text.as_bytes()).and_then(|()| f.sync_data());
        if r.is_err() {
            self.broken.store(true, Ordering::SeqCst);
        }
        r.map_err(fail)
    }

    /// Removes the journal (the results are in place).
    pub fn remove(self) {
        let _ = std::fs::remove_file(&self.path);
    }

    /// How many finished units of another run (another study, settings or
    /// tool version) the journal held when resumed: not taken, they run
    /// again. A caller says so rather than restart silently.
    pub fn set_aside(&self) -> usize {
        self.set_aside
    }

    /// The note a resumed run gives when [`Journal::set_aside`] is not 0.
    pub fn set_aside_note(&self) -> Option<String> {
        (self.set_aside > 0).then(|| {
            format!(
                "note: --resume: the journal {} holds {} finished unit(s) of another run (another study, settings or tool version); they are not taken, and this run starts from its own units\n",
                self.path.display(),
                self.set_aside
            )
        })
    }

    /// Where the journal is.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
