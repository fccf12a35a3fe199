//! # Progress of long runs
//!
//! Owns the observer that long analyses (sweeps, maps, optimisations)
//! report their progress to, and through which a run hands over its console
//! text. The library never prints; a front end (the CLI's progress bar and
//! terminal) implements [`Progress`].
//!
//! Also owns the process-wide interrupt state: a front end that catches
//! SIGINT / SIGTERM calls [`interrupt`] before it removes the staging
//! folders, which waits for a result set being moved into place
//! ([`swap_guard`]) and from then on makes every result write fail, so an
//! interrupt leaves either the earlier complete result or the new one.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static SWAP: Mutex<()> = Mutex::new(());

static INSTALLED: Mutex<Option<std::path::PathBuf>> = Mutex::new(None);

/// Records that the result set `out` was moved into place (called under
/// the swap lock), so that an interrupt handler that ran after it can say
/// the result is complete rather than "no results were kept".
pub fn installed(out: &std::path::Path) {
    *INSTALLED.lock().unwrap_or_else(|e| e.into_inner()) = Some(out.to_path_buf());
}

/// The result set this process last moved into place, if any.
pub fn last_installed() -> Option<std::path::PathBuf> {
    INSTALLED.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// Marks the process as interrupted (every later result write fails) and
/// waits until a result set being moved into place is in place; the guard
/// keeps any further move out while the caller removes the staging folders
/// and exits.
pub fn interrupt() -> MutexGuard<'static, ()> {
    INTERRUPTED.store(true, Ordering::SeqCst);
    SWAP.lock().unwrap_or_else(|e| e.into_inner())
}

/// Ends the interrupted state of a front end that lives on after an
/// interrupt (a notebook: the CLI exits instead), once the interrupted run
/// has returned and its staging folders are removed; result writes work
/// again from here.
pub fn clear_interrupt() {
    let _g = SWAP.lock().unwrap_or_else(|e| e.into_inner());
    INTERRUPTED.store(false, Ordering::SeqCst);
}

/// Whether [`interrupt`] was called (and not cleared).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The lock of moving a result set into place, or None once interrupted
/// (the move must not start: the staging folder is being removed).
pub fn swap_guard() -> Option<MutexGuard<'static, ()>> {
    let g = SWAP.lock().unwrap_or_else(|e| e.into_inner());
    (!interrupted()).then_some(g)
}

/// Receives progress of a long run.
pub trait Progress: Sync {
    /// A stage of `total` units (points, designs) begins.
    fn begin(&self, _total: u64, _what: &str) {}
    /// One unit is done.
    fn tick(&self) {}
    /// The stage ended.
    fn end(&self) {}
    /// Results are being written into this staging folder (`Some`) until it
    /// is moved into place (`None`): a front end that is interrupted should
    /// remove it, so no partial result set is left.
    fn staging(&self, _dir: Option<&std::path::Path>) {}
    /// The checkpoint journal of the run (`Some`) until it is removed
    /// (`None`): an interrupted front end can say that it is kept and that
    /// `--resume` continues from it.
    fn journal(&self, _path: Option<&std::path::Path>) {}
    /// Text for the user's console (the run's summary; `text` carries its
    /// own line ends): a terminal front end prints it on stdout.
    fn say(&self, _text: &str) {}
    /// A remark before or while running (a long run announced): a terminal
    /// front end prints it on stderr.
    fn note(&self, _text: &str) {}
}

/// Forwards everything but the progress bar (`begin`, `tick`, `end`) to
/// the observer it wraps: for quiet runs, which still hand over their
/// console text and staging folders.
#[derive(Clone, Copy)]
pub struct NoBar<'a>(pub &'a dyn Progress);

impl Progress for NoBar<'_> {
    fn staging(&self, dir: Option<&std::path::Path>) {
        self.0.staging(dir)
    }
    fn journal(&self, path: Option<&std::path::Path>) {
        self.0.journal(path)
    }
    fn say(&self, text: &str) {
        self.0.say(text)
    }
    fn note(&self, text: &str) {
        self.0.note(text)
    }
}

/// Keeps the console text and remarks of a run that runs beside others
/// (a member of a suite), to be handed on in order when it is done
/// ([`Buffered::into_parts`]); staging folders and journals are forwarded
/// at once (an interrupted front end must see them), progress bars dropped.
pub struct Buffered<'a> {
    inner: &'a dyn Progress,
    said: std::sync::Mutex<(String, Vec<String>)>,
}

impl<'a> Buffered<'a> {
    /// Nothing kept yet; staging and journals go to `inner`.
    pub fn new(inner: &'a dyn Progress) -> Self {
        Self {
            inner,
            said: std::sync::Mutex::new((String::new(), vec![])),
        }
    }

    /// The console text and the remarks, in the order given.
    pub fn into_parts(self) -> (String, Vec<String>) {
        self.said.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

impl Progress for Buffered<'_> {
    fn staging(&self, dir: Option<&std::path::Path>) {
        self.inner.staging(dir)
    }
    fn journal(&self, path: Option<&std::path::Path>) {
        self.inner.journal(path)
    }
    fn say(&self, text: &str) {
        self.said
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .0
            .push_str(text)
    }
    fn note(&self, text: &str) {
        self.said
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .1
            .push(text.to_string())
    }
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
