//! # Progress of long runs
//!
//! Owns the observer that long analyses (sweeps, maps, optimisations)
//! report their progress to. The library never prints; a front end (the
//! CLI's progress bar) implements [`Progress`].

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
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
