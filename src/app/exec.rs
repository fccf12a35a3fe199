//! # One analysis abstraction, one execution path
//!
//! Owns [`Analysis`], what every kind of run implements once (its
//! fingerprint, its units of work with their expected costs, computing a
//! unit, assembling and writing the result set, its console summary), and
//! the one path that runs any analysis in any [`Mode`]:
//!
//! * **whole** — every unit the journal beside the output folder lacks is
//!   computed (each finished unit appended to it, so `--resume` continues a
//!   killed run), then the result set is written into a staging folder and
//!   moved into place ([`super::staged`]); the journal goes once the
//!   results are in place;
//! * **shard K/N** — the units of shard K (balanced by expected cost,
//!   [`crate::sweep::shard_units`]), journalled inside the shard's folder,
//!   into `shard-K-of-N.json` with the kind's name and task;
//! * **merge** — the units of every shard, checked (one fingerprint, each
//!   shard and unit once), written exactly as a whole run writes them.
//!
//! A kind whose work does not split (one operating point, a continuation,
//! a transient run, a design search) declares no units: its `write`
//! computes and writes, and it runs whole only. Whatever the mode, the same
//! units give the same bytes.

use super::resources::{self, Estimate};
use super::staging::{default_out, final_name, staged};
use super::Error;
use crate::progress::Progress;
use crate::results::journal::{journal_path, Journal, JournalError};
use crate::results::shard::{merge_units, write_shard, ShardFile};
use crate::study::Study;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// What a finished unit is handed to (the journal), with its position in
/// the list being computed.
pub type TakeUnit<'a, U> = &'a (dyn Fn(usize, &U) -> Result<(), JournalError> + Sync);

/// Receives every finished unit of a computation ([`Analysis::compute`])
/// and tells it when to stop: once a unit could not be taken (the journal
/// could not be written: a full disk), [`OnUnit::stopped`] is true and the
/// units not yet started are skipped; the run then fails with the reason.
pub struct OnUnit<'a, U> {
    take: TakeUnit<'a, U>,
    stop: AtomicBool,
    taken: AtomicUsize,
    failed: Mutex<Option<JournalError>>,
}

impl<'a, U> OnUnit<'a, U> {
    /// Units handed to `take`.
    pub fn new(take: TakeUnit<'a, U>) -> Self {
        OnUnit {
            take,
            stop: AtomicBool::new(false),
            taken: AtomicUsize::new(0),
            failed: Mutex::new(None),
        }
    }

    /// Hands over the finished unit at position `k`; a failure stops the
    /// computation.
    pub fn done(&self, k: usize, unit: &U) {
        if self.stopped() {
            return;
        }
        match (self.take)(k, unit) {
            Ok(()) => {
                self.taken.fetch_add(1, Ordering::SeqCst);
            }
            Err(e) => {
                self.stop.store(true, Ordering::SeqCst);
                let mut f = self.failed.lock().unwrap_or_else(|e| e.into_inner());
                f.get_or_insert(e);
            }
        }
    }

    /// Whether the computation must stop (units not yet started are
    /// skipped, the records returned are discarded): a unit could not be
    /// taken, or the front end was interrupted
    /// ([`interrupt`](crate::progress::interrupt)), so that a front end
    /// that lives on (a notebook) gets control back at the next unit.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst) || crate::progress::interrupted()
    }

    /// Why it stopped, and how many units were taken before.
    fn failure(self) -> Option<(JournalError, usize)> {
        let taken = self.taken.load(Ordering::SeqCst);
        self.failed
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .map(|e| (e, taken))
    }
}

/// The units of work of a run: the expected cost of each (integration
/// steps, for balancing shards) and the order in which equal costs are
/// dealt.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    /// Expected cost of every unit.
    pub costs: Vec<f64>,
    /// Dealing key of every unit (equal costs are dealt in this order).
    pub deal: Vec<usize>,
}

impl Units {
    /// Units with these costs, equal costs dealt in unit order.
    pub fn in_order(costs: Vec<f64>) -> Self {
        let deal = (0..costs.len()).collect();
        Units { costs, deal }
    }
}

/// What a run needs besides its units while it writes: the final output
/// folder (a staging folder is written first), whether to resume and
/// journal, the observer, and what it reports back.
pub struct Ctx<'a> {
    /// The output folder the result set moves into.
    pub out: &'a Path,
    /// Take what a journal of an interrupted run holds.
    pub resume: bool,
    /// Keep a checkpoint journal (off inside suites and merges).
    pub journal: bool,
    /// The observer.
    pub progress: &'a dyn Progress,
    counts: Mutex<Option<(usize, usize)>>,
    cleanup: Mutex<Vec<PathBuf>>,
}

impl<'a> Ctx<'a> {
    /// A context writing towards `out`.
    pub fn new(out: &'a Path, resume: bool, journal: bool, progress: &'a dyn Progress) -> Self {
        Ctx {
            out,
            resume,
            journal,
            progress,
            counts: Mutex::new(None),
            cleanup: Mutex::new(vec![]),
        }
    }

    /// Records what a kind's own journal gave: `from_journal` units taken,
    /// `computed` computed now.
    pub fn journalled(&self, from_journal: usize, computed: usize) {
        *self.counts.lock().expect("counts") = Some((from_journal, computed));
    }

    /// Removes `path` once the results are in place.
    pub fn remove_when_done(&self, path: PathBuf) {
        self.cleanup.lock().expect("cleanup").push(path);
    }

    fn counts(&self) -> Option<(usize, usize)> {
        *self.counts.lock().expect("counts")
    }

    fn done(&self) {
        let mut c = self.cleanup.lock().expect("cleanup");
        if !c.is_empty() {
            self.progress.journal(None);
        }
        for p in c.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// How a kind runs on a cluster: the sharded command, its options after
/// the study, and a first stage the shards depend on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmStages {
    /// The command of the array tasks.
    pub command: &'static str,
    /// Its options after the study.
    pub extra: Vec<String>,
    /// The options of a first stage (the same command) the array waits for.
    pub pre: Option<Vec<String>>,
}

/// One kind of analysis, prepared from a validated study (and the
/// command's options): everything the execution path needs.
pub trait Analysis: Sync {
    /// What one unit of work yields: a journal line, a shard file's cell.
    type Unit: Serialize + DeserializeOwned + Clone + Send + Sync;
    /// The typed result set it wrote.
    type Output;

    /// The kind's name: its command and the tag of its shard files.
    fn kind(&self) -> &'static str;
    /// The study it runs.
    fn study(&self) -> &Study;
    /// The output folder when none is given.
    fn default_out(&self) -> PathBuf {
        default_out(&self.study().name)
    }
    /// What it holds in memory and integrates, at most.
    fn estimate(&self) -> Estimate {
        Estimate::default()
    }
    /// How a too-large run is named in the refusal.
    fn memory_what(&self) -> &'static str {
        "run"
    }
    /// Every input of the computation, hashed ([`crate::results::shard::fingerprint`]).
    fn fingerprint(&self) -> String;
    /// What a merge needs beyond the study and its overrides (recorded in
    /// shard files).
    fn task(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    /// The units of work; None when the run does not split.
    fn units(&self) -> Option<Units> {
        None
    }
    /// What a unit is, in console lines (`units`, `scenarios`, ...).
    fn unit_name(&self) -> &'static str {
        "units"
    }
    /// Whether a merged record fits unit `unit` (its length).
    fn fits(&self, _unit: usize, _record: &Self::Unit) -> bool {
        true
    }
    /// Computes the units `todo`, handing each to `on` (with its position
    /// in `todo`) when finished; the records in `todo`'s order. Once `on`
    /// is [`OnUnit::stopped`], units not yet started are skipped (left out
    /// of the records, which the caller then discards).
    fn compute(
        &self,
        _todo: &[usize],
        _on: &OnUnit<'_, Self::Unit>,
        _progress: &dyn Progress,
    ) -> Vec<Self::Unit> {
        vec![]
    }
    /// Assembles every unit's record (in unit order; none for a run that
    /// does not split, which computes here) and writes the result set into
    /// `dir`.
    fn write(
        &self,
        units: Vec<Self::Unit>,
        dir: &Path,
        ctx: &Ctx<'_>,
    ) -> Result<Self::Output, Error>;
    /// The console paragraph of a finished run whose results are in `dir`.
    fn summary(&self, output: &Self::Output, dir: &Path, seconds: f64) -> String;
    /// How it runs as a Slurm array (None: it does not).
    fn slurm(&self, _run_dir: &Path) -> Option<SlurmStages> {
        None
    }
}

/// How a run is executed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode<'a> {
    /// The whole run as one result set (with the design report when
    /// `report`), journalled; `resume` takes an interrupted run's journal.
    Whole {
        /// Take the journal.
        resume: bool,
        /// Write the design report into the result set.
        report: bool,
    },
    /// Shard `k` of `n` into `OUT/shard-k-of-n.json`.
    Shard {
        /// This shard (1-based).
        k: usize,
        /// Shard count.
        n: usize,
        /// Take the shard's journal.
        resume: bool,
    },
    /// The shard files in these folders, merged into the files of one run.
    Merge {
        /// Folders (or files).
        dirs: &'a [PathBuf],
    },
}

/// An [`Analysis`] of any kind, as the registry and front ends hold it.
pub trait Runnable: Sync {
    /// The kind's name.
    fn kind(&self) -> &'static str;
    /// The study it runs.
    fn study(&self) -> &Study;
    /// The output folder when none is given.
    fn default_out(&self) -> PathBuf;
    /// Memory and steps, at most.
    fn estimate(&self) -> Estimate;
    /// How a too-large run is named.
    fn memory_what(&self) -> &'static str;
    /// Runs in `mode` towards `out`, handing its console text to
    /// `progress`.
    fn run(&self, mode: Mode<'_>, out: &Path, progress: &dyn Progress) -> Result<(), Error>;
    /// Runs whole straight into `dir` (a member of a suite being staged),
    /// no journal; returns the summary naming `shown` as the folder.
    fn run_into(&self, dir: &Path, shown: &Path, progress: &dyn Progress) -> Result<String, Error>;
    /// How it runs as a Slurm array.
    fn slurm(&self, run_dir: &Path) -> Option<SlurmStages>;
}

impl<A: Analysis> Runnable for A {
    fn kind(&self) -> &'static str {
        Analysis::kind(self)
    }
    fn study(&self) -> &Study {
        Analysis::study(self)
    }
    fn default_out(&self) -> PathBuf {
        Analysis::default_out(self)
    }
    fn estimate(&self) -> Estimate {
        Analysis::estimate(self)
    }
    fn memory_what(&self) -> &'static str {
        Analysis::memory_what(self)
    }
    fn run(&self, mode: Mode<'_>, out: &Path, progress: &dyn Progress) -> Result<(), Error> {
        match mode {
            Mode::Whole { resume, report } => whole(self, out, resume, report, progress),
            Mode::Shard { k, n, resume } => shard(self, (k, n), out, resume, progress),
            Mode::Merge { dirs } => merge(self, dirs, out, progress),
        }
    }
    fn run_into(&self, dir: &Path, shown: &Path, progress: &dyn Progress) -> Result<String, Error> {
        let t0 = Instant::now();
        let ctx = Ctx::new(dir, false, false, progress);
        let units = match self.units() {
            Some(u) => {
                let all: Vec<usize> = (0..u.costs.len()).collect();
                self.compute(&all, &OnUnit::new(&|_, _| Ok(())), progress)
            }
            None => vec![],
        };
        let o = self.write(units, dir, &ctx)?;
        ctx.done();
        Ok(self.summary(&o, shown, t0.elapsed().as_secs_f64()))
    }
    fn slurm(&self, run_dir: &Path) -> Option<SlurmStages> {
        Analysis::slurm(self, run_dir)
    }
}

/// The whole run ([`Mode::Whole`]).
fn whole<A: Analysis>(
    a: &A,
    out: &Path,
    resume: bool,
    report: bool,
    progress: &dyn Progress,
) -> Result<(), Error> {
    let t0 = Instant::now();
    let ctx = Ctx::new(out, resume, true, progress);
    let write = |units: Vec<A::Unit>, d: &Path| -> Result<A::Output, Error> {
        let o = a.write(units, d, &ctx)?;
        if report {
            // The report reads the result set it is part of: marked first.
            crate::results::manifest::write_marker(d, a.kind())?;
            crate::report::write_report_as(d, &final_name(out), &super::kinds::report_parts())?;
        }
        Ok(o)
    };
    let output = match a.units() {
        None => staged(out, a.kind(), progress, |d| write(vec![], d))?,
        Some(u) => {
            let (o, from_journal, computed) =
                journaled_run(a, u.costs.len(), out, resume, progress, write)?;
            ctx.journalled(from_journal, computed);
            o
        }
    };
    ctx.done();
    if let (true, Some((from_journal, computed))) = (resume, ctx.counts()) {
        progress.say(&format!(
            "resumed: {from_journal} {} from the journal, {computed} computed\n",
            a.unit_name()
        ));
    }
    progress.say(&a.summary(&output, out, t0.elapsed().as_secs_f64()));
    if report {
        progress.say(&format!(
            "  report: {}\n",
            out.join("report.html").display()
        ));
    }
    Ok(())
}

/// The units of a journalled run: the journal, every unit's record with
/// its index, and how many were computed now.
struct Journaled<U> {
    journal: Journal<U>,
    rows: Vec<(usize, U)>,
    computed: usize,
}

/// The units of `units` not in the journal at `journal` computed (each
/// appended to the journal when finished); with the journalled ones, every
/// unit of `units` in order. One mechanism for whole runs and shards.
fn journaled_units<A: Analysis>(
    a: &A,
    units: &[usize],
    journal: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<Journaled<A::Unit>, Error> {
    let (j, mut done) = Journal::<A::Unit>::open(journal, &a.fingerprint(), resume)?;
    progress.journal(Some(j.path()));
    if let Some(n) = j.set_aside_note() {
        progress.note(&n);
    }
    let wanted: std::collections::HashSet<usize> = units.iter().copied().collect();
    done.retain(|r, _| wanted.contains(r));
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|r| !done.contains_key(r))
        .collect();
    let take = |k: usize, rec: &A::Unit| j.append(todo[k], rec);
    let on = OnUnit::new(&take);
    let fresh = a.compute(&todo, &on, progress);
    if let Some((e, taken)) = on.failure() {
        return Err(Error::Journal {
            path: e.path,
            message: format!(
                "{}; the run stopped at once: {} of its {} {} are in the journal, the others were not computed or not journalled (make room and run the same command with --resume to continue)",
                e.message,
                done.len() + taken,
                units.len(),
                a.unit_name()
            ),
        });
    }
    let computed = fresh.len();
    done.extend(todo.into_iter().zip(fresh));
    Ok(Journaled {
        journal: j,
        rows: done.into_iter().collect(),
        computed,
    })
}

/// A whole run of the units `0..count`, journalled beside `out`, written by
/// `write` as one result set; the journal is removed once written, or when
/// nothing can be resumed towards (any failure but one to write the files
/// or to replace the output folder).
/// Returns what `write` returned, the units taken from the journal and
/// those computed.
fn journaled_run<A: Analysis>(
    a: &A,
    count: usize,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
    write: impl FnOnce(Vec<A::Unit>, &Path) -> Result<A::Output, Error>,
) -> Result<(A::Output, usize, usize), Error> {
    let units: Vec<usize> = (0..count).collect();
    let Journaled {
        journal,
        rows,
        computed,
    } = journaled_units(a, &units, &journal_path(out), resume, progress)?;
    let cells = rows.into_iter().map(|(_, c)| c).collect();
    let written = staged(out, a.kind(), progress, |d| write(cells, d));
    // Kept for --resume when the files could not be written or the output
    // folder could not be replaced.
    if !matches!(written, Err(Error::Output(_) | Error::Input(_))) {
        journal.remove();
        progress.journal(None);
    }
    Ok((written?, count - computed, computed))
}

/// The share of the total cost `costs` of the units `mine`.
fn share(costs: &[f64], mine: &[usize]) -> f64 {
    let total: f64 = costs.iter().sum();
    if total > 0.0 {
        mine.iter().map(|&u| costs[u]).sum::<f64>() / total
    } else {
        mine.len() as f64 / costs.len().max(1) as f64
    }
}

/// Shard `k` of `n` ([`Mode::Shard`]).
fn shard<A: Analysis>(
    a: &A,
    (k, n): (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(), Error> {
    let t0 = Instant::now();
    let u = a.units().ok_or_else(|| {
        Error::Input(format!(
            "this kind of run (`{}`) does not split into shards; run it whole",
            a.kind()
        ))
    })?;
    super::staging::check_shard_out(out)?;
    crate::results::shard::check_shard_place(out, k, n)
        .map_err(|e| Error::Input(format!("{}: {}", e.path, e.message)))?;
    let mine = crate::sweep::shard_units(&u.costs, &u.deal, k, n);
    let journal = out.join(format!("shard-{k}-of-{n}.journal"));
    let Journaled {
        journal,
        rows,
        computed,
    } = journaled_units(a, &mine, &journal, resume, progress)?;
    let study = a.study();
    let file = ShardFile {
        kind: a.kind().into(),
        study: study.name.clone(),
        fingerprint: a.fingerprint(),
        shard: k,
        shards: n,
        rows: u.costs.len(),
        overrides: study.overrides.clone(),
        expected_share: share(&u.costs, &mine),
        task: a.task(),
        cells: rows,
        digest: String::new(),
    };
    let path = write_shard(out, file)?;
    journal.remove();
    progress.journal(None);
    let empty = if mine.is_empty() {
        format!(
            " (empty: the run has {} {} for {n} shards)",
            u.costs.len(),
            a.unit_name()
        )
    } else {
        String::new()
    };
    progress.say(&format!(
        "{}: shard {k} of {n}, {} {} ({computed} computed now){empty} in {:.1} s: {}\n",
        study.name,
        mine.len(),
        a.unit_name(),
        t0.elapsed().as_secs_f64(),
        path.display()
    ));
    Ok(())
}

/// The merge of shard files ([`Mode::Merge`]).
fn merge<A: Analysis>(
    a: &A,
    dirs: &[PathBuf],
    out: &Path,
    progress: &dyn Progress,
) -> Result<(), Error> {
    let t0 = Instant::now();
    let count = a.units().map(|u| u.costs.len()).ok_or_else(|| {
        Error::Input(format!(
            "this kind of run (`{}`) does not split into shards, so there is nothing to merge",
            a.kind()
        ))
    })?;
    let cells = merge_units::<A::Unit>(a.study(), &a.fingerprint(), dirs, count, &|j, r| {
        a.fits(j, r)
    })?;
    let ctx = Ctx::new(out, false, false, progress);
    let o = staged(out, a.kind(), progress, |d| a.write(cells, d, &ctx))?;
    ctx.done();
    progress.say(&a.summary(&o, out, t0.elapsed().as_secs_f64()));
    Ok(())
}

/// Refuses a run whose memory estimate exceeds `limit` bytes (or, without
/// a limit, the memory the system has available), and announces a long
/// one.
pub fn check_resources(
    r: &dyn Runnable,
    limit: Option<f64>,
    progress: &dyn Progress,
) -> Result<(), Error> {
    let e = r.estimate();
    let (cap, source) = match limit {
        Some(l) => (Some(l), "limit given (--max-memory)"),
        None => (
            resources::available_memory(),
            "memory available on this machine",
        ),
    };
    if let Some(cap) = cap {
        if e.memory_bytes > cap {
            return Err(Error::TooLarge {
                file: r.study().file.clone(),
                what: r.memory_what().into(),
                need: resources::bytes(e.memory_bytes),
                limit: resources::bytes(cap),
                source_of_limit: source.into(),
            });
        }
    }
    if e.steps > resources::LONG_RUN_STEPS {
        progress.note(&format!(
            "note: this run integrates up to {:.1e} RK4 steps (about {:.0} core-minutes at 1e7 steps/s); it can be interrupted with Ctrl-C without leaving partial results\n",
            e.steps,
            e.steps / 1e7 / 60.0
        ));
    }
    Ok(())
}
