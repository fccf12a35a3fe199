//! # Result sets are all-or-nothing, and replace only results
//!
//! Owns the staging of a run's files: every run writes into a staging
//! folder beside its output folder (`.<name>.partial-<pid>`), announced to
//! the [`Progress`] observer, marks it as a result set (its kind, the tool
//! version and the manifest of its files, [`crate::results::manifest`])
//! and moves it into place when complete: an earlier result in the output
//! folder is replaced as a whole (never mixed with new files), a failed run
//! leaves the earlier result, and an interrupted one at most the clearly
//! named staging folder (which a front end removes on SIGINT / SIGTERM).
//!
//! What an output folder may be ([`check_out`], and again under the lock
//! of the move): absent, empty, holding only a marker, or a result folder
//! (marked) holding nothing its run did not write. Anything else — a file,
//! a folder without the marker, a result folder with files added or with
//! files changed since its run wrote them (size or digest against the
//! manifest: an edited file, or others under a copied marker), a folder
//! that is or contains an input of the run (the study file, a file of its
//! `extends` chain, a shard being merged) — is refused with nothing
//! touched.
//!
//! The move into place (rename the earlier result aside, rename the
//! staging folder into place, remove the earlier result) holds the
//! process's swap lock ([`crate::progress::swap_guard`]), which an
//! interrupt handler takes before it removes staging folders
//! ([`crate::progress::interrupt`]): an interrupt at any moment leaves the
//! earlier complete result or the new one. For tests, the environment
//! variable `GEARCHAOS_TEST_SWAP_PAUSE_MS` makes the move pause that long
//! between its two renames (the earlier result aside, the new one not yet
//! in place).
//!
//! Companions a killed run left beside the output (`.<name>.partial-<pid>`,
//! `.<name>.old-<pid>` of a process that no longer runs) are removed by the
//! next run towards the same output; an earlier result a run was killed
//! while replacing is put back first.

use super::Error;
use crate::progress::Progress;
use crate::results::manifest::{self, MARKER};
use crate::results::OutputError;
use std::path::{Path, PathBuf};

/// Longest name (bytes) of an output folder: its staging companion
/// `.<name>.partial-<pid>` (the longest of them, with a pid of up to 10
/// digits) must fit a file name of 255 bytes.
pub const MAX_OUT_NAME_BYTES: usize = 255 - ".".len() - ".partial-".len() - 10;

/// Longest folder name [`folder_name`] gives (bytes): room is left for a
/// kind's suffix (`-certify`) within [`MAX_OUT_NAME_BYTES`].
pub const MAX_FOLDER_NAME_BYTES: usize = 200;

/// A name as one safe path component: path separators and control
/// characters become `_`, leading dots and surrounding blanks go, and an
/// empty result is `study` — so `../../x` cannot leave the results folder.
/// A name that needed any change gets a short stable hash of the name as
/// given (`a/b` → `a_b-` and six hex digits), so distinct names never
/// share a folder; a name that needs none is kept as it is. A name longer
/// than [`MAX_FOLDER_NAME_BYTES`] is shortened (at a character boundary)
/// to that length with the hash, so its staging folder's name fits the
/// file system.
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
    if s == name && !s.is_empty() && s.len() <= MAX_FOLDER_NAME_BYTES {
        return s.to_string();
    }
    let hash = manifest::fnv1a64(name.as_bytes()) >> 40;
    let mut s = if s.is_empty() { "study" } else { s };
    // Room for `-` and six hex digits.
    let room = MAX_FOLDER_NAME_BYTES - 7;
    if s.len() > room {
        let mut end = room;
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        s = s[..end].trim_end();
    }
    format!("{s}-{hash:06x}")
}

/// Refuses an output folder whose name is too long for its staging
/// companions ([`MAX_OUT_NAME_BYTES`]), before anything is computed.
pub fn check_out_name(out: &Path) -> Result<(), Error> {
    let (_, name) = crate::results::journal::parent_and_name(out);
    if name.len() > MAX_OUT_NAME_BYTES {
        return Err(Error::Input(format!(
            "{}: option `--out`: the output folder's name has {} bytes; accepted: at most {MAX_OUT_NAME_BYTES} bytes (a run stages its files in `.<name>.partial-<pid>` beside it, and a file name has at most 255 bytes); give a shorter --out",
            out.display(),
            name.len()
        )));
    }
    Ok(())
}

pub(crate) fn out_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output(OutputError {
        path: path.display().to_string(),
        message: message.into(),
    })
}

fn not_a_folder(out: &Path) -> Error {
    out_err(
        out,
        "exists and is not a folder; give another --out or remove the file",
    )
}

/// An input of a run that its output folder must not be or contain: the
/// path and what it is (`the study file`, `a shard being merged`, ...).
pub type Input = (PathBuf, String);

/// The study file `path` and every file of its `extends` chain, as inputs.
pub fn study_inputs(path: &Path) -> Vec<Input> {
    let mut out: Vec<Input> = vec![(path.to_path_buf(), "the study file".into())];
    let mut cur = path.to_path_buf();
    let mut seen = vec![std::fs::canonicalize(&cur).unwrap_or_else(|_| cur.clone())];
    for _ in 0..=crate::study::document::MAX_EXTENDS_DEPTH {
        let Some(ext) =
            crate::files::read_text_bounded(&cur, crate::study::document::MAX_STUDY_BYTES)
                .ok()
                .and_then(|t| t.parse::<toml::Table>().ok())
                .and_then(|t| t.get("extends").and_then(|e| e.as_str().map(String::from)))
        else {
            break;
        };
        let next = cur.parent().unwrap_or(Path::new(".")).join(ext);
        let canon = std::fs::canonicalize(&next).unwrap_or_else(|_| next.clone());
        if seen.contains(&canon) {
            break;
        }
        seen.push(canon);
        out.push((
            next.clone(),
            format!("a file of the `extends` chain of {}", path.display()),
        ));
        cur = next;
    }
    out
}

/// Whether process `pid` is running, when it can be told (Linux `/proc`).
fn running(pid: u32) -> Option<bool> {
    Path::new("/proc/self")
        .exists()
        .then(|| Path::new("/proc").join(pid.to_string()).exists())
}

/// When process `pid` started (clock ticks since boot, Linux
/// `/proc/PID/stat` field 22), if it can be told.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold blanks.
    let after = stat.rsplit_once(')')?.1;
    after.split_whitespace().nth(19)?.parse().ok()
}

/// Removes what killed runs left beside `out` (module docs): their staging
/// folders and earlier results moved aside, putting an earlier result back
/// when the output folder is missing.
fn tidy(out: &Path, progress: &dyn Progress) {
    let (parent, name) = crate::results::journal::parent_and_name(out);
    let Ok(rd) = std::fs::read_dir(&parent) else {
        return;
    };
    let me = std::process::id();
    let mut stale: Vec<(bool, PathBuf)> = rd
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            let (old, pid) = if let Some(p) = n.strip_prefix(&format!(".{name}.partial-")) {
                (false, p.to_string())
            } else {
                (true, n.strip_prefix(&format!(".{name}.old-"))?.to_string())
            };
            let pid: u32 = pid.parse().ok()?;
            (pid != me && running(pid) == Some(false) && e.file_type().ok()?.is_dir())
                .then(|| (old, e.path()))
        })
        .collect();
    // Only what a run wrote is removed or put back: a staging folder with
    // its tag, an earlier result that is still only its run's.
    stale.retain(|(old, p)| {
        // A staging folder loses its tag when its result set is complete,
        // just before the move: killed then, it holds a marked result set.
        let complete = || matches!(manifest::read_marker(p), Some(Ok(_))) && replaceable(p).is_ok();
        let ours = if *old {
            complete()
        } else {
            p.join(STAGING_TAG).is_file() || complete()
        };
        if !ours {
            progress.note(&format!(
                "note: {} has the name of a killed run's leftover but is not one (no gearchaos {}), so it is left alone\n",
                p.display(),
                if *old { "result marker, or files that are not the run's" } else { "staging tag" }
            ));
        }
        ours
    });
    // Earlier results first: one may have to go back into place.
    stale.sort_by_key(|(old, p)| (!old, p.clone()));
    for (old, p) in stale {
        if old && !out.exists() && std::fs::rename(&p, out).is_ok() {
            progress.note(&format!(
                "note: put back the earlier result {} (a run was killed while replacing it)\n",
                out.display()
            ));
            continue;
        }
        if let Err(e) = std::fs::remove_dir_all(&p) {
            progress.note(&format!(
                "warning: cannot remove {}, left by an earlier run (killed, or unable to remove it itself): {e}; it is left as it is\n",
                p.display()
            ));
        }
    }
}

/// The file that marks a staging folder while its run writes (its pid):
/// what a later run may remove when the run was killed.
pub const STAGING_TAG: &str = ".gearchaos-staging";

/// Whether the folder `out` may be replaced by a result set (module docs).
fn replaceable(out: &Path) -> Result<(), Error> {
    if !out.exists() {
        return Ok(());
    }
    if !out.is_dir() {
        return Err(not_a_folder(out));
    }
    let names: Vec<std::ffi::OsString> = std::fs::read_dir(out)
        .map_err(|e| out_err(out, format!("cannot list the folder: {e}")))?
        .flatten()
        .map(|e| e.file_name())
        .collect();
    if names.is_empty() || (names.len() == 1 && names[0] == MARKER) {
        return Ok(());
    }
    let shown = out.display();
    match manifest::read_marker(out) {
        None => Err(Error::Input(format!(
            "{shown}: the output folder is not empty and is not a gearchaos result folder (it has no {MARKER}), so nothing was run or touched: a run replaces its output folder as a whole; give a new or empty folder as --out"
        ))),
        Some(Err(e)) => Err(Error::Input(format!(
            "{shown}: the result marker cannot be read ({e}), so nothing was run or touched; give another --out (or remove the folder if it holds nothing you need)"
        ))),
        Some(Ok(m)) => {
            let mut extra = manifest::unlisted_files(out, &m)
                .map_err(|e| out_err(out, format!("cannot list the folder: {e}")))?;
            // The report's own files are replaced only when it wrote them.
            extra.extend(crate::report::foreign_report_files(out, true));
            if extra.is_empty() {
                let changed = manifest::changed_files(out, &m);
                if changed.is_empty() {
                    return Ok(());
                }
                let more = if changed.len() > 3 {
                    format!(" and {} more", changed.len() - 3)
                } else {
                    String::new()
                };
                return Err(Error::Input(format!(
                    "{shown}: files of the result folder were changed since its run wrote them ({}{more}: their size or digest differs from the manifest {MARKER}), so nothing was run or touched: a run replaces its output folder as a whole, and these are no longer only its own; move them away or give another --out",
                    changed[..changed.len().min(3)].join(", ")
                )));
            }
            let more = if extra.len() > 3 {
                format!(" and {} more", extra.len() - 3)
            } else {
                String::new()
            };
            Err(Error::Input(format!(
                "{shown}: the result folder holds files its run did not write ({}{more}), so nothing was run or touched: a run replaces its output folder as a whole; move them away or give another --out",
                extra[..extra.len().min(3)].join(", ")
            )))
        }
    }
}

/// Checks the output folder of a run before anything is computed: not a
/// file, not (containing) one of `inputs`, and replaceable (module docs);
/// and removes what killed runs left beside it.
pub fn check_out(out: &Path, inputs: &[Input], progress: &dyn Progress) -> Result<(), Error> {
    check_not_symlink(out)?;
    if out.exists() && !out.is_dir() {
        return Err(not_a_folder(out));
    }
    check_out_name(out)?;
    check_inputs(out, inputs)?;
    tidy(out, progress);
    replaceable(out)
}

/// Refuses an output folder that is or contains one of `inputs`.
fn check_inputs(out: &Path, inputs: &[Input]) -> Result<(), Error> {
    if let Ok(cout) = std::fs::canonicalize(out) {
        for (p, what) in inputs {
            let Ok(cp) = std::fs::canonicalize(p) else {
                continue;
            };
            if cp.starts_with(&cout) {
                let how = if cp == cout { "is" } else { "contains" };
                return Err(Error::Input(format!(
                    "{}: the output folder {how} {} ({what}), which replacing the folder would delete, so nothing was run or touched; give another --out",
                    out.display(),
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// Refuses an output folder given as a symbolic link (dangling or not),
/// before anything is computed: a run replaces its output folder as a
/// whole, which would replace the link rather than write where it points.
pub fn check_not_symlink(out: &Path) -> Result<(), Error> {
    let (parent, name) = crate::results::journal::parent_and_name(out);
    let Ok(meta) = std::fs::symlink_metadata(parent.join(&name)) else {
        return Ok(());
    };
    if !meta.file_type().is_symlink() {
        return Ok(());
    }
    let target = std::fs::read_link(parent.join(&name))
        .map(|t| t.display().to_string())
        .unwrap_or_else(|_| "?".into());
    Err(Error::Input(format!(
        "{}: option `--out` is a symbolic link (to {target}), so nothing was run or touched; accepted: a folder path that is not a symbolic link (a run replaces its output folder as a whole, which would replace the link, not write where it points); give the folder itself as --out",
        out.display()
    )))
}

/// The lock of an output folder held by a run ([`lock_out`]): the file
/// `.<name>.lock` beside it holding the run's pid, removed when dropped.
#[derive(Debug)]
pub struct OutLock {
    path: PathBuf,
}

impl Drop for OutLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Takes the lock of output folder `out` (of shard `shard`, which has its
/// own), so that no two runs write into one output folder or share its
/// journal: the lock file is created exclusively (`O_EXCL`) with this
/// process's pid; one whose pid no longer runs (a killed run) is stale and
/// taken over. Another run holding it is refused with exit status 2,
/// naming its pid.
pub fn lock_out(out: &Path, shard: Option<(usize, usize)>) -> Result<OutLock, Error> {
    use std::io::Write as _;
    let (parent, name) = crate::results::journal::parent_and_name(out);
    let file = match shard {
        Some((k, n)) => format!(".{name}.shard-{k}-of-{n}.lock"),
        None => format!(".{name}.lock"),
    };
    let path = parent.join(file);
    std::fs::create_dir_all(&parent)
        .map_err(|e| out_err(&parent, format!("cannot create the folder: {e}")))?;
    let me = std::process::id();
    for _ in 0..4 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(mut f) => {
                // The start time tells this process from a later one that
                // reuses its pid.
                let stamp = start_time(me).map_or(String::new(), |t| format!(" {t}"));
                f.write_all(format!("{me}{stamp}\n").as_bytes())
                    .and_then(|()| f.sync_all())
                    .map_err(|e| out_err(&path, format!("cannot write the lock file: {e}")))?;
                return Ok(OutLock { path });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(out_err(&path, format!("cannot create the lock file: {e}"))),
        }
        let meta = std::fs::symlink_metadata(&path).ok();
        if meta.as_ref().is_some_and(|m| !m.file_type().is_file()) {
            return Err(Error::Input(format!(
                "{}: is at the place of the lock file of --out {} but is not a file, so nothing was run or touched; move it away or give another --out",
                path.display(),
                out.display()
            )));
        }
        let text = crate::files::read_head(&path, 64)
            .ok()
            .map(|b| String::from_utf8_lossy(&b).into_owned());
        let mut words = text.as_deref().unwrap_or("").split_whitespace();
        let pid: Option<u32> = words.next().and_then(|w| w.parse().ok());
        let stamp: Option<u64> = words.next().and_then(|w| w.parse().ok());
        let pid = pid.filter(|_| words.next().is_none());
        let young = meta
            .and_then(|m| m.modified().ok())
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|a| a < std::time::Duration::from_secs(5));
        // A lock holds the pid of its run (empty for a moment while it is
        // written); anything else at its place is not the tool's to remove.
        let just_made = text.as_deref().is_some_and(str::is_empty) && young;
        if pid.is_none() && !just_made {
            return Err(Error::Input(format!(
                "{}: is at the place of the lock file of --out {} but is not a gearchaos lock (it holds no process id), so nothing was run or touched; move it away or give another --out",
                path.display(),
                out.display()
            )));
        }
        let live = match pid {
            // A process of that pid started at another time reuses it.
            Some(p) => {
                p != me
                    && running(p) != Some(false)
                    && stamp.is_none_or(|t| start_time(p).is_none_or(|now| now == t))
            }
            // Being written by a run that has just created it.
            None => young,
        };
        if live {
            let who = pid.map_or("a run starting".to_string(), |p| format!("pid {p}"));
            return Err(Error::Input(format!(
                "{}: option `--out`: another gearchaos run ({who}) is running into this output folder (it holds the lock file {}), so nothing was run or touched; accepted: one run at a time per --out (and per shard); wait for it to finish, or give another --out",
                out.display(),
                path.display()
            )));
        }
        // Stale: the run that held it is gone.
        let _ = std::fs::remove_file(&path);
    }
    Err(out_err(
        &path,
        "cannot take the lock file (it keeps reappearing)",
    ))
}

/// The kind a Slurm run folder's marker records.
pub const SLURM_KIND: &str = "slurm";

/// Checks the run folder of `gearchaos slurm` before anything is written:
/// not a symbolic link or a file, not (containing) one of `inputs`, and
/// absent, empty or a run folder an earlier `gearchaos slurm` marked
/// (module docs: the same rules as every `--out`).
pub fn check_run_folder(dir: &Path, inputs: &[Input]) -> Result<(), Error> {
    check_not_symlink(dir)?;
    if dir.exists() && !dir.is_dir() {
        return Err(not_a_folder(dir));
    }
    check_inputs(dir, inputs)?;
    if !dir.exists() {
        return Ok(());
    }
    let empty = std::fs::read_dir(dir)
        .map_err(|e| out_err(dir, format!("cannot list the folder: {e}")))?
        .next()
        .is_none();
    if empty {
        return Ok(());
    }
    let shown = dir.display();
    match manifest::read_marker(dir) {
        None => Err(Error::Input(format!(
            "{shown}: option `--out`: the run folder is not empty and is not a gearchaos Slurm run folder (it has no {MARKER}), so nothing was written or touched; accepted: a new or empty folder, or one an earlier `gearchaos slurm` wrote; give another --out"
        ))),
        Some(Err(e)) => Err(Error::Input(format!(
            "{shown}: option `--out`: the marker cannot be read ({e}), so nothing was written or touched; give another --out"
        ))),
        Some(Ok(m)) if m.kind != SLURM_KIND => Err(Error::Input(format!(
            "{shown}: option `--out`: the folder is a result folder of a `{}` run, not a Slurm run folder, so nothing was written or touched; accepted: a new or empty folder, or one an earlier `gearchaos slurm` wrote; give another --out",
            m.kind
        ))),
        Some(Ok(_)) => Ok(()),
    }
}

/// Checks the folder of a shard before anything is computed: not a file.
pub fn check_shard_out(out: &Path) -> Result<(), Error> {
    check_not_symlink(out)?;
    if out.exists() && !out.is_dir() {
        return Err(not_a_folder(out));
    }
    Ok(())
}

/// Moves the complete staging folder `stage` into place at `out`, holding
/// the swap lock (module docs).
fn swap(out: &Path, stage: &Path, old: &Path, progress: &dyn Progress) -> Result<(), Error> {
    let Some(guard) = crate::progress::swap_guard() else {
        return Err(out_err(out, "interrupted"));
    };
    replaceable(out)?;
    let had = out.exists();
    if had {
        std::fs::rename(out, old)
            .map_err(|e| out_err(out, format!("cannot replace the earlier result: {e}")))?;
    }
    if let Some(ms) = std::env::var("GEARCHAOS_TEST_SWAP_PAUSE_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
    if let Err(e) = std::fs::rename(stage, out) {
        if had {
            let _ = std::fs::rename(old, out);
        }
        return Err(out_err(
            out,
            format!("cannot move the results into place: {e}"),
        ));
    }
    progress.staging(None);
    crate::progress::installed(out);
    if had {
        if let Err(e) = std::fs::remove_dir_all(old) {
            progress.note(&format!(
                "warning: the results are in place, but the earlier result moved aside to {} cannot be removed ({e}); the next run towards {} removes it\n",
                old.display(),
                out.display()
            ));
        }
    }
    drop(guard);
    Ok(())
}

/// Runs `write` into a fresh staging folder beside `out`, marks the result
/// set (a result of `kind`, with the manifest of its files) and moves it
/// into place (module docs).
pub fn staged<T>(
    out: &Path,
    kind: &str,
    progress: &dyn Progress,
    write: impl FnOnce(&Path) -> Result<T, Error>,
) -> Result<T, Error> {
    check_not_symlink(out)?;
    if out.exists() && !out.is_dir() {
        return Err(not_a_folder(out));
    }
    check_out_name(out)?;
    tidy(out, progress);
    replaceable(out)?;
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
    let tag = stage.join(STAGING_TAG);
    std::fs::write(&tag, format!("{pid}\n"))
        .map_err(|e| out_err(&tag, format!("cannot write the staging tag: {e}")))?;
    progress.staging(Some(&stage));
    let old = parent.join(format!(".{name}.old-{pid}"));
    let result = write(&stage).and_then(|t| {
        // The tag marks a staging folder until the result is complete.
        std::fs::remove_file(&tag)
            .map_err(|e| out_err(&tag, format!("cannot remove the staging tag: {e}")))?;
        manifest::write_marker(&stage, kind)?;
        swap(out, &stage, &old, progress)?;
        Ok(t)
    });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
        progress.staging(None);
    }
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
