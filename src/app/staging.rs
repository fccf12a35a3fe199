//! # Result sets are all-or-nothing
//!
//! Owns the staging of a run's files: every run writes into a staging
//! folder beside its output folder (`.<name>.partial-<pid>`), announced to
//! the [`Progress`] observer, and moves it into place when complete: an
//! earlier result in the output folder is replaced as a whole (never mixed
//! with new files), a failed run leaves the earlier result, and an
//! interrupted one at most the clearly named staging folder (which a front
//! end removes on SIGINT / SIGTERM).

use super::Error;
use crate::progress::Progress;
use crate::results::OutputError;
use std::path::{Path, PathBuf};

/// A name as one safe path component: path separators and control
/// characters become `_`, leading dots and surrounding blanks go, and an
/// empty result is `study` — so `../../x` cannot leave the results folder.
pub fn folder_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_control() || matches!(c, '/' | '\\' | ':') {
                '_'
            } else {
                c
            }
        })
        .collect();
    let s = s.trim().trim_start_matches('.').trim();
    if s.is_empty() {
        "study".into()
    } else {
        s.to_string()
    }
}

pub(crate) fn out_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output(OutputError {
        path: path.display().to_string(),
        message: message.into(),
    })
}

/// Runs `write` into a fresh staging folder beside `out` and moves the
/// complete result into place (module docs).
pub fn staged<T>(
    out: &Path,
    progress: &dyn Progress,
    write: impl FnOnce(&Path) -> Result<T, Error>,
) -> Result<T, Error> {
    if out.exists() && !out.is_dir() {
        return Err(out_err(
            out,
            "exists and is not a folder; give another --out or remove the file",
        ));
    }
    let (parent, name) = crate::results::journal::parent_and_name(out);
    std::fs::create_dir_all(&parent)
        .map_err(|e| out_err(&parent, format!("cannot create the folder: {e}")))?;
    let pid = std::process::id();
    let stage = parent.join(format!(".{name}.partial-{pid}"));
    if stage.exists() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    std::fs::create_dir(&stage)
        .map_err(|e| out_err(&stage, format!("cannot create the staging folder: {e}")))?;
    progress.staging(Some(&stage));
    let result = write(&stage).and_then(|t| {
        let old = parent.join(format!(".{name}.old-{pid}"));
        if out.exists() {
            std::fs::rename(out, &old)
                .map_err(|e| out_err(out, format!("cannot replace the earlier result: {e}")))?;
        }
        match std::fs::rename(&stage, out) {
            Ok(()) => {
                let _ = std::fs::remove_dir_all(&old);
                Ok(t)
            }
            Err(e) => {
                let _ = std::fs::rename(&old, out);
                Err(out_err(
                    out,
                    format!("cannot move the results into place: {e}"),
                ))
            }
        }
    });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    progress.staging(None);
    result
}

/// The name a result folder will have once moved into place.
pub fn final_name(out: &Path) -> String {
    crate::results::journal::parent_and_name(out).1
}

/// `results/<name>`: the output folder of a study when none is given (the
/// name as one safe path component, [`folder_name`]).
pub fn default_out(name: &str) -> PathBuf {
    Path::new("results").join(folder_name(name))
}
