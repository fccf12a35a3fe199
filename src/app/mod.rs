//! # Library entry points: one per analysis
//!
//! Owns the top of the library: load a study file into a [`Job`] (the
//! validated study plus the validated specification of what it asks for),
//! run it ([`simulate`], [`sweep`], [`map`], [`optimise`], [`suite`]) into an
//! output folder, and return a typed outcome. Progress goes to a
//! [`Progress`] observer; nothing here prints. The command line is a thin
//! layer over these functions; so is any other front end.
//!
//! Errors are an [`Error`] whose [`Error::exit_code`] separates bad input
//! (2) from computation failures (1).
//!
//! ## Result sets are all-or-nothing
//! Every run writes into a staging folder beside its output folder
//! (`.<name>.partial-<pid>`), announced to the [`Progress`] observer, and
//! moves it into place when complete: an earlier result in the output folder
//! is replaced as a whole (never mixed with new files), a failed run leaves
//! the earlier result, and an interrupted one at most the clearly named
//! staging folder (which a front end removes on SIGINT / SIGTERM).
//!
//! ## Resource bounds
//! Before a job runs, [`resources`] estimates its memory and integration
//! steps from the validated study; a job whose memory would exceed the
//! available memory (or a given limit) is refused as bad input.

pub mod basins;
pub mod certify;
pub mod resources;
pub mod windows;

pub use basins::{basins_journaled, basins_shard, merge_basins, BasinOutcome};
pub use certify::{certify_journaled, certify_shard, merge_certify};
pub use windows::{merge_windows, search_only, windows_from_search, windows_shard};

use crate::analysis::analyse;
use crate::optimise::robust::{
    band_margins, evaluate_robust, pareto, search_robust, RobustDesign, RobustObjective,
    RobustScore,
};
use crate::optimise::search::Checkpoint;
use crate::optimise::{
    search_designs, verify, window_evaluations, windows, OptimiseSpec, Status, Windows,
};
use crate::progress::Progress;
use crate::report::{write_report_as, Report, ReportError};
use crate::results::continuation::{write_continuation, ContinuationReport};
use crate::results::optimise::{write_optimise, BestReport};
use crate::results::point::{write_point, PointSummary};
use crate::results::robust::{write_robust, RobustReport};
use crate::results::runup::{write_runup, Peak, RampResult, RunupReport};
use crate::results::sweep::{write_map, write_sweep, MapSummary, SweepSummary};
use crate::results::OutputError;
use crate::study::suite::is_suite;
use crate::study::{AnalysisKind, Document, ErrorKind, Override, Study, StudyError, Suite};
use crate::sweep::continuation::{continue_gear, ContinuationSpec};
use crate::sweep::runup::{inertia_share, run_gear, RunupSpec};
use crate::sweep::{MapSpec, SweepSpec};
use crate::trajectory::DynamicsError;
use std::path::{Path, PathBuf};

/// Any error of an entry point.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad study input (file, key, value).
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The simulation of a single point failed (diverged).
    #[error("simulating {file} at Omega = {omega}: {source}")]
    Dynamics {
        /// The study file.
        file: String,
        /// The operating point.
        omega: f64,
        /// Why.
        source: DynamicsError,
    },
    /// The design search could not run.
    #[error("design search: {0}")]
    Search(String),
    /// Result files could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The report could not be built or written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// Shards could not be merged.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// A run cannot start from what it was given (a search of another
    /// study, a study without the settings the command needs).
    #[error("{0}")]
    Input(String),
    /// A transient run failed (diverged).
    #[error("{study}: the transient run failed, so no results were written: {message}")]
    Runup {
        /// Study name.
        study: String,
        /// Why.
        message: String,
    },
    /// A continuation found no branch.
    #[error("{study}: no periodic branch could be started, so no results were written ({}); start where the motion is periodic (continuation.starts), or give the period of the orbit there (continuation.period)", reasons.join("; "))]
    NoBranch {
        /// Study name.
        study: String,
        /// Why each start failed.
        reasons: Vec<String>,
    },
    /// Every point of a sweep or map failed: there is nothing to report.
    #[error("every one of the {points} points failed, so no results were written; the first failure: {first}")]
    AllFailed {
        /// Points computed.
        points: usize,
        /// The first failure's reason.
        first: String,
    },
    /// The job needs more memory than allowed.
    #[error("{file}: the {what} would hold about {need} of results in memory, more than the {limit} {source_of_limit}; reduce the points, record_periods or samples per period")]
    TooLarge {
        /// The study file.
        file: String,
        /// What is run.
        what: String,
        /// Memory needed.
        need: String,
        /// The limit.
        limit: String,
        /// Where the limit comes from.
        source_of_limit: String,
    },
}

impl Error {
    /// Process exit status: 2 for bad input (study files, keys, values,
    /// result folders the report cannot read), 1 for a failed computation or
    /// a failed write.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Study(_) | Error::TooLarge { .. } | Error::Merge(_) | Error::Input(_) => 2,
            Error::Report(r) if r.is_input() => 2,
            _ => 1,
        }
    }
}

/// A loaded study and what it asks for.
#[derive(Debug, Clone)]
pub enum Job {
    /// One operating point.
    Simulate(Study),
    /// A sweep.
    Sweep(Study, SweepSpec),
    /// A map.
    Map(Study, MapSpec),
    /// A design optimisation.
    Optimise(Study, Box<OptimiseSpec>),
    /// A continuation of periodic branches.
    Continuation(Study, ContinuationSpec),
    /// A transient run-up / run-down.
    Runup(Study, RunupSpec),
    /// Several studies, one report (overrides apply to every member).
    Suite(Suite, Vec<Override>),
}

impl Job {
    /// The output folder when none is given: `results/<name>` (the name as
    /// one safe path component, [`folder_name`]).
    pub fn default_out(&self) -> PathBuf {
        let name = match self {
            Job::Simulate(s)
            | Job::Sweep(s, _)
            | Job::Map(s, _)
            | Job::Optimise(s, _)
            | Job::Continuation(s, _)
            | Job::Runup(s, _) => &s.name,
            Job::Suite(s, _) => &s.name,
        };
        Path::new("results").join(folder_name(name))
    }

    /// The study of a single job (None for a suite).
    pub fn study(&self) -> Option<&Study> {
        match self {
            Job::Simulate(s)
            | Job::Sweep(s, _)
            | Job::Map(s, _)
            | Job::Optimise(s, _)
            | Job::Continuation(s, _)
            | Job::Runup(s, _) => Some(s),
            Job::Suite(..) => None,
        }
    }

    /// What the job holds in memory and integrates, at most.
    pub fn estimate(&self) -> resources::Estimate {
        match self {
            Job::Simulate(s) => resources::simulate(&s.case),
            Job::Sweep(s, spec) => resources::sweep(&s.case, spec),
            Job::Continuation(s, spec) => resources::continuation(&s.case, spec),
            Job::Runup(s, spec) => resources::runup(&s.case, spec),
            Job::Map(s, spec) => resources::map(&s.case, spec),
            Job::Optimise(s, spec) if spec.robust.is_some() => {
                // A robust evaluation: scenarios x starts x grid speeds;
                // the re-verification about 4 times one evaluation, the
                // band margins 8 per band.
                let r = spec.robust.as_ref().expect("checked");
                let per = resources::simulate(&s.case).steps / 2.0;
                let bands: usize = spec
                    .space
                    .vars
                    .iter()
                    .map(|v| v.band.map_or(1, |b| b.samples))
                    .product();
                let grid: usize = r
                    .uncertain
                    .iter()
                    .map(|u| u.distribution.grid().len())
                    .product();
                let one = bands
                    * (grid + r.uncertain_samples)
                    * (r.starts.count() + 1)
                    * (r.scan_speeds + 2);
                let evals = spec.search.budget + 5 + 8 * spec.space.vars.len();
                resources::Estimate {
                    memory_bytes: 1e6 + (evals * one) as f64 * 64.0,
                    steps: per * (evals * one) as f64,
                }
            }
            Job::Optimise(s, spec) => {
                // A design evaluation is a fresh sweep of `speeds` points.
                let per = resources::simulate(&s.case).steps / 2.0;
                let n = (spec.search.budget + window_evaluations(spec)) * spec.space.speeds;
                resources::Estimate {
                    memory_bytes: 1e6 + n as f64 * 2e3,
                    steps: per * n as f64 * (1.0 + 2.0 * spec.verify_factor as f64),
                }
            }
            Job::Suite(..) => resources::Estimate::default(),
        }
    }

    /// Refuses the job when its memory estimate exceeds `limit` bytes (or,
    /// without a limit, the memory the system has available).
    pub fn check_memory(&self, limit: Option<f64>) -> Result<resources::Estimate, Error> {
        let e = self.estimate();
        let (cap, source) = match limit {
            Some(l) => (Some(l), "limit given (--max-memory)"),
            None => (
                resources::available_memory(),
                "memory available on this machine",
            ),
        };
        if let (Some(cap), Some(study)) = (cap, self.study()) {
            if e.memory_bytes > cap {
                let what = match self {
                    Job::Simulate(_) => "simulation",
                    Job::Sweep(..) => "sweep",
                    Job::Map(..) => "map",
                    _ => "run",
                };
                return Err(Error::TooLarge {
                    file: study.file.clone(),
                    what: what.into(),
                    need: resources::bytes(e.memory_bytes),
                    limit: resources::bytes(cap),
                    source_of_limit: source.into(),
                });
            }
        }
        Ok(e)
    }
}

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

fn out_err(path: &Path, message: impl Into<String>) -> Error {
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

/// The first failure of a run whose every point failed.
fn all_failed<'a>(
    mut points: impl Iterator<Item = &'a crate::sweep::PointOutcome>,
) -> Option<Error> {
    let mut n = 0;
    let mut first = None;
    for p in points.by_ref() {
        n += 1;
        match p {
            Ok(_) => return None,
            Err(e) if first.is_none() => first = Some(e.clone()),
            Err(_) => {}
        }
    }
    first.map(|first| Error::AllFailed { points: n, first })
}

/// Loads `path` with `overrides` and validates everything it declares: the
/// study, and its `[sweep]`, `[map]` and `[optimise]` sections whenever
/// present (so a typo fails before anything runs).
pub fn load(path: &Path, overrides: &[Override]) -> Result<Job, StudyError> {
    let doc = Document::load(path)?;
    if is_suite(&doc) {
        return Ok(Job::Suite(Suite::from_document(&doc)?, overrides.to_vec()));
    }
    job_of(Study::from_document(doc, overrides)?)
}

/// The job of a validated study.
pub fn job_of(study: Study) -> Result<Job, StudyError> {
    let sweep = SweepSpec::from_study(&study)?;
    let map = MapSpec::from_study(&study)?;
    let optimise = OptimiseSpec::from_study(&study)?;
    let missing = |section: &str, what: &str| {
        study.error(
            section,
            ErrorKind::Invalid(format!(
                "analysis.kind = \"{section}\" needs a [{section}] section ({what})"
            )),
        )
    };
    Ok(match study.kind {
        AnalysisKind::Simulate => Job::Simulate(study),
        AnalysisKind::Sweep => {
            let s = sweep.ok_or_else(|| missing("sweep", "param, from, to, points"))?;
            Job::Sweep(study, s)
        }
        AnalysisKind::Map => {
            let m = map.ok_or_else(|| missing("map", "x_param, x_from, x_to, x_points, y_..."))?;
            Job::Map(study, m)
        }
        AnalysisKind::Optimise => {
            let o = optimise.ok_or_else(|| {
                missing(
                    "optimise",
                    "speed_range_rpm and [[optimise.variable]] entries",
                )
            })?;
            Job::Optimise(study, Box::new(o))
        }
        AnalysisKind::Continuation => {
            let c = ContinuationSpec::from_study(&study)?
                .ok_or_else(|| missing("continuation", "param, from, to"))?;
            Job::Continuation(study, c)
        }
        AnalysisKind::Runup => {
            let r = RunupSpec::from_study(&study)?.ok_or_else(|| {
                missing(
                    "runup",
                    "from_rpm, to_rpm, time_s or profile = [[time_s, rpm], ...]",
                )
            })?;
            Job::Runup(study, r)
        }
        AnalysisKind::Suite => unreachable!("suites are loaded by `load`"),
    })
}

/// Simulates the study's operating point into `out`.
pub fn simulate(study: &Study, out: &Path) -> Result<PointSummary, Error> {
    let c = &study.case;
    let init = crate::analysis::InitialState::Equilibrium;
    let r = analyse(&c.groups, c.omega, &init, &c.solver, &c.classify, true).map_err(|e| {
        Error::Dynamics {
            file: study.file.clone(),
            omega: c.omega,
            source: e,
        }
    })?;
    Ok(write_point(out, study, &r)?)
}

/// Runs a continuation into `out`: branches from every start, the
/// period-doubling cascade, bifurcations; fails only when no branch is
/// found.
pub fn continuation(
    study: &Study,
    spec: &ContinuationSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<ContinuationReport, Error> {
    let starts = spec.starts.len().max(1);
    progress.begin((2 * starts * (1 + spec.doubling_depth)) as u64, "branches");
    let t0 = std::time::Instant::now();
    let (branches, notes) = continue_gear(&study.case, spec, &|| progress.tick());
    progress.end();
    if branches.is_empty() {
        return Err(Error::NoBranch {
            study: study.name.clone(),
            reasons: notes,
        });
    }
    let report = ContinuationReport::new(study, spec, &branches, notes, t0.elapsed().as_secs_f64());
    write_continuation(out, study, &report, &branches)?;
    Ok(report)
}

/// Runs a transient run-up into `out`: the profile, then the ramp family
/// (in parallel, one ramp per task).
pub fn runup(
    study: &Study,
    spec: &RunupSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<RunupReport, Error> {
    use rayon::prelude::*;
    let case = &study.case;
    progress.begin(1 + spec.times_s.len() as u64, "runs");
    let fail = |e: crate::runup::RunError| Error::Runup {
        study: study.name.clone(),
        message: e.to_string(),
    };
    let main = run_gear(case, &spec.profile).map_err(fail)?;
    progress.tick();
    let ramps: Vec<RampResult> = spec
        .times_s
        .par_iter()
        .map(|&t| {
            let r = run_gear(case, &spec.ramp(t)).map_err(fail)?;
            progress.tick();
            let peak = Peak::of(&r.cycles).expect("a ramp has mesh cycles");
            let loss = r.cycles.iter().filter(|c| c.contact_loss).count();
            Ok(RampResult {
                time_s: t,
                peak,
                contact_loss_share: loss as f64 / r.cycles.len().max(1) as f64,
            })
        })
        .collect::<Result<_, Error>>()?;
    progress.end();
    let share = |f: &dyn Fn(&crate::sweep::runup::Cycle) -> bool| {
        main.cycles.iter().filter(|c| f(c)).count() as f64 / main.cycles.len().max(1) as f64
    };
    let report = RunupReport {
        study: study.name.clone(),
        spec: spec.clone(),
        peak: Peak::of(&main.cycles).ok_or_else(|| Error::Runup {
            study: study.name.clone(),
            message: "the run has no mesh cycle".into(),
        })?,
        cycles: main.cycles.len(),
        contact_loss_share: share(&|c| c.contact_loss),
        back_contact_share: share(&|c| c.back_contact),
        inertia_torque_share: inertia_share(case, &spec.profile),
        ramps,
        steps: main.steps,
        seconds: main.seconds,
        parameters: crate::results::ParameterRecord::of(study),
    };
    let sys = crate::model::GearSystem::new(&case.groups, case.omega);
    let wn = case
        .groups
        .scale
        .as_ref()
        .map_or(1.0, |s| s.natural_frequency_rad_s);
    let natural: Vec<f64> = sys
        .modes()
        .damped_frequencies
        .iter()
        .map(|w| w * wn / (2.0 * std::f64::consts::PI))
        .collect();
    write_runup(out, study, &report, &main, &natural)?;
    Ok(report)
}

/// Runs a sweep into `out`.
pub fn sweep(
    study: &Study,
    spec: &SweepSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<SweepSummary, Error> {
    progress.begin(spec.size() as u64, "points");
    let runs = crate::sweep::sweep(&study.case, spec, &|| progress.tick());
    progress.end();
    if let Some(e) = all_failed(runs.iter().flat_map(|r| r.points.iter())) {
        return Err(e);
    }
    Ok(write_sweep(out, study, spec, &runs)?)
}

/// Runs a map into `out` (a 3-D map as [`write_map3d`] lays it out).
pub fn map(
    study: &Study,
    spec: &MapSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<MapSummary, Error> {
    let slices = map_slices(study, spec)?;
    let cases: Vec<crate::study::Case> = slices.iter().map(|s| s.case.clone()).collect();
    let units = crate::sweep::map_units(spec, cases.len());
    progress.begin(spec.size() as u64, "cells");
    let cells = crate::sweep::map_units_run(&cases, spec, &units, &|| progress.tick(), &|_, _| {});
    progress.end();
    let maps = crate::sweep::maps_from_units(spec, cases.len(), cells.into_iter().enumerate());
    write_maps(out, study, spec, &slices, &maps)
}

/// The study of every slice of a map: the study at each z value of a 3-D
/// map, the study itself for a 2-D one.
fn map_slices(study: &Study, spec: &MapSpec) -> Result<Vec<Study>, Error> {
    let Some(z) = &spec.z else {
        return Ok(vec![study.clone()]);
    };
    z.values()
        .into_iter()
        .map(|zv| {
            study.with_knob(&z.param, zv).map_err(|m| {
                Error::Study(study.error(
                    "map.z_from",
                    ErrorKind::Invalid(format!("{} = {zv}: {m}", z.param.name())),
                ))
            })
        })
        .collect()
}

/// Writes computed maps (one per slice) into `out`: a 2-D map's files, or a
/// 3-D map ([`write_map3d`]). Refused when every cell failed.
fn write_maps(
    out: &Path,
    study: &Study,
    spec: &MapSpec,
    slices: &[Study],
    maps: &[crate::sweep::MapResult],
) -> Result<MapSummary, Error> {
    if let Some(e) = all_failed(maps.iter().flat_map(|m| m.cells.iter().flatten())) {
        return Err(e);
    }
    if spec.z.is_some() {
        write_map3d(out, study, spec, slices, maps)
    } else {
        Ok(write_map(out, study, spec, &maps[0])?)
    }
}

/// A 3-D map: one complete x-y map per z value in `out/z-KK/` (its
/// `map.csv`, class / LLE / dynamic-factor figures and `summary.json`),
/// `out/map.csv` with all three coordinates, `out/map3d.json` (the axes and
/// each slice's class counts and periodic fraction) and the figure grid of
/// the slices' classes. Returns the summary of the whole (class counts over
/// every slice).
fn write_map3d(
    out: &Path,
    study: &Study,
    spec: &MapSpec,
    slices: &[Study],
    maps: &[crate::sweep::MapResult],
) -> Result<MapSummary, Error> {
    use crate::results::sweep::{map3d_csv, Map3dSummary, SliceSummary};
    let z = spec.z.as_ref().expect("a 3-D map");
    let slice = spec.slice();
    let mut summaries = vec![];
    let mut tables = vec![];
    for (k, ((zv, sk), m)) in z.values().into_iter().zip(slices).zip(maps).enumerate() {
        let folder = format!("z-{k:02}");
        let summary = write_map(&out.join(&folder), sk, &slice, m)?;
        let (periodic, total) = summary.class_counts.iter().fold((0, 0), |(p, t), (c, n)| {
            let per = c
                .parse::<crate::sweep::PointClass>()
                .is_ok_and(|c| c.is_periodic());
            (p + if per { *n } else { 0 }, t + n)
        });
        summaries.push(SliceSummary {
            index: k,
            z: zv,
            folder,
            periodic_fraction: periodic as f64 / total.max(1) as f64,
            class_counts: summary.class_counts.clone(),
        });
        tables.push((
            zv,
            crate::results::sweep::map_cells(m, crate::results::sweep::kv_model(sk)),
        ));
    }
    let mut class_counts = std::collections::BTreeMap::new();
    for s in &summaries {
        for (c, n) in &s.class_counts {
            *class_counts.entry(c.clone()).or_insert(0) += n;
        }
    }
    crate::results::write_text(out, "map.csv", &map3d_csv(&tables))?;
    let zs = z.values();
    let figures: Vec<(f64, &Study, &crate::sweep::MapResult)> = zs
        .iter()
        .zip(slices)
        .zip(maps)
        .map(|((zv, sk), m)| (*zv, sk, m))
        .collect();
    crate::results::sweep::write_map3d_figures(out, study, spec, &figures)?;
    let summary = Map3dSummary {
        study: study.name.clone(),
        map: spec.clone(),
        class_counts: class_counts.clone(),
        slices: summaries,
        parameters: crate::results::ParameterRecord::of(study),
    };
    crate::results::write_json(out, "map3d.json", &summary)?;
    Ok(MapSummary {
        study: study.name.clone(),
        map: spec.clone(),
        class_counts,
        failed_points: vec![],
        parameters: crate::results::ParameterRecord::of(study),
    })
}

/// Units of a journalled run (map rows, or sweep points / directions).
struct JournaledRows {
    journal: crate::results::journal::Journal,
    rows: Vec<(usize, Vec<crate::sweep::PointOutcome>)>,
    computed: usize,
}

/// Appends a finished unit (by its index) to the journal.
type OnUnit<'a> = &'a (dyn Fn(usize, &[crate::sweep::PointOutcome]) + Sync);

/// Computes the given units, handing each finished one to the journal.
type Compute<'a> = &'a dyn Fn(&[usize], OnUnit<'_>) -> Vec<Vec<crate::sweep::PointOutcome>>;

/// The units of `units` not in the journal at `journal` (fingerprint
/// `fp`), computed by `compute` (which hands each finished unit to the
/// journal); with the journalled ones, every unit of `units` in order, and
/// how many were computed now. One mechanism for every journalled run and
/// shard ([`journaled_run`], [`run_shard`]).
fn journaled_units(
    fp: &str,
    units: &[usize],
    journal: &Path,
    resume: bool,
    compute: Compute<'_>,
) -> Result<JournaledRows, Error> {
    use crate::results::journal::Journal;
    let (j, mut done) =
        Journal::open(journal, fp, resume).map_err(|m| Error::Merge(format!("journal {m}")))?;
    let wanted: std::collections::HashSet<usize> = units.iter().copied().collect();
    done.retain(|r, _| wanted.contains(r));
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|r| !done.contains_key(r))
        .collect();
    let fresh = compute(&todo, &|u, cells| j.append(u, cells));
    let computed = fresh.len();
    done.extend(todo.into_iter().zip(fresh));
    Ok(JournaledRows {
        journal: j,
        rows: done.into_iter().collect(),
        computed,
    })
}

/// A whole run of the units `0..count`, journalled beside `out`: computes
/// the units the journal lacks, writes the results with `write` (from every
/// unit's points, in unit order) as one result set ([`staged`]), and
/// removes the journal once written, or when nothing can be resumed
/// towards (any failure but one to write the files). Returns what `write`
/// returned, the units taken from the journal and those computed. One
/// mechanism for every journalled analysis.
fn journaled_run<T>(
    fp: &str,
    count: usize,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
    compute: Compute<'_>,
    write: impl FnOnce(Vec<Vec<crate::sweep::PointOutcome>>, &Path) -> Result<T, Error>,
) -> Result<(T, usize, usize), Error> {
    let units: Vec<usize> = (0..count).collect();
    let journal = crate::results::journal::journal_path(out);
    let JournaledRows {
        journal: j,
        rows,
        computed,
    } = journaled_units(fp, &units, &journal, resume, compute)?;
    let cells = rows.into_iter().map(|(_, c)| c).collect();
    let written = staged(out, progress, |d| write(cells, d));
    if !matches!(written, Err(Error::Output(_))) {
        j.remove();
    }
    Ok((written?, count - computed, computed))
}

/// Computes the map units `todo` ([`crate::sweep::map_units`]; slice `z`
/// on `cases[z]`), each handed to `on` when finished.
fn map_units_compute(
    spec: &MapSpec,
    cases: &[crate::study::Case],
    todo: &[usize],
    on: OnUnit<'_>,
    progress: &dyn Progress,
) -> Vec<Vec<crate::sweep::PointOutcome>> {
    let all = crate::sweep::map_units(spec, cases.len());
    let mine: Vec<crate::sweep::MapUnit> = todo.iter().map(|&u| all[u]).collect();
    let cells: usize = mine
        .iter()
        .map(|u| if u.cell.is_some() { 1 } else { spec.x.points })
        .sum();
    progress.begin(cells as u64, "cells");
    let r = crate::sweep::map_units_run(cases, spec, &mine, &|| progress.tick(), &|i, c| {
        on(todo[i], c)
    });
    progress.end();
    r
}

/// A map run (2-D or 3-D) with its checkpoint journal beside `out`
/// ([`crate::results::journal`]): every finished unit (a fresh cell, or a
/// continued row) is journalled, and with `resume` the units journalled by
/// an interrupted run are not recomputed. Returns the summary, the units
/// taken from the journal and the units computed.
pub fn map_journaled(
    study: &Study,
    spec: &MapSpec,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(MapSummary, usize, usize), Error> {
    let slices = map_slices(study, spec)?;
    let count = crate::sweep::map_units(spec, slices.len()).len();
    let cases: Vec<crate::study::Case> = slices.iter().map(|s| s.case.clone()).collect();
    let fp = crate::results::shard::fingerprint(study, spec);
    journaled_run(
        &fp,
        count,
        out,
        resume,
        progress,
        &|todo, on| map_units_compute(spec, &cases, todo, on, progress),
        |cells, d| {
            let maps =
                crate::sweep::maps_from_units(spec, slices.len(), cells.into_iter().enumerate());
            write_maps(d, study, spec, &slices, &maps)
        },
    )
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

/// What a shard runs: its kind, the fingerprint of its inputs, the
/// expected cost and dealing key of every unit of the whole run, and the
/// task recorded for the merge (basin and certification runs).
struct ShardJob {
    kind: &'static str,
    fingerprint: String,
    costs: Vec<f64>,
    deal: Vec<usize>,
    basins: Option<crate::sweep::basins::BasinTask>,
    certify: Option<crate::optimise::robust::CertifyTask>,
    optimise: Option<crate::optimise::WindowTask>,
}

/// Runs shard `k` of `n` of `job` into `out/shard-k-of-n.json`: its units
/// balanced by expected cost ([`crate::sweep::shard_units`]), computed by
/// `compute`, journalled in `out/shard-k-of-n.journal` (with `resume`,
/// journalled units are not recomputed). Returns the file, the units of
/// the shard and the units computed now. One mechanism for every kind.
fn run_shard(
    study: &Study,
    job: ShardJob,
    (k, n): (usize, usize),
    out: &Path,
    resume: bool,
    compute: Compute<'_>,
) -> Result<(PathBuf, usize, usize), Error> {
    use crate::results::shard::{write_shard, ShardFile};
    let mine = crate::sweep::shard_units(&job.costs, &job.deal, k, n);
    let journal = out.join(format!("shard-{k}-of-{n}.journal"));
    let JournaledRows {
        journal: j,
        rows: cells,
        computed,
    } = journaled_units(&job.fingerprint, &mine, &journal, resume, compute)?;
    let file = ShardFile {
        kind: job.kind.into(),
        study: study.name.clone(),
        fingerprint: job.fingerprint,
        shard: k,
        shards: n,
        rows: job.costs.len(),
        overrides: study.overrides.clone(),
        expected_share: share(&job.costs, &mine),
        basins: job.basins,
        certify: job.certify,
        optimise: job.optimise,
        cells,
    };
    let path = write_shard(out, &file)?;
    j.remove();
    Ok((path, mine.len(), computed))
}

/// Runs shard `k` of `n` of a map (2-D or 3-D) into
/// `out/shard-k-of-n.json`: its units balanced by expected cost
/// ([`crate::sweep::shard_units`]), journalled in
/// `out/shard-k-of-n.journal`. Returns the file, the units of the shard and
/// the units computed now.
pub fn map_shard(
    study: &Study,
    spec: &MapSpec,
    kn: (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    let slices = map_slices(study, spec)?;
    let cases: Vec<crate::study::Case> = slices.iter().map(|s| s.case.clone()).collect();
    let job = ShardJob {
        kind: "map",
        fingerprint: crate::results::shard::fingerprint(study, spec),
        costs: resources::map_unit_costs(&cases, spec),
        deal: crate::sweep::map_deal(spec, cases.len()),
        basins: None,
        certify: None,
        optimise: None,
    };
    run_shard(study, job, kn, out, resume, &|todo, on| {
        map_units_compute(spec, &cases, todo, on, progress)
    })
}

/// Computes the sweep units `todo` ([`crate::results::shard::sweep_units`]),
/// each handed to `on` when finished.
fn sweep_units_compute(
    study: &Study,
    spec: &SweepSpec,
    todo: &[usize],
    on: OnUnit<'_>,
    progress: &dyn Progress,
) -> Vec<Vec<crate::sweep::PointOutcome>> {
    let all = crate::results::shard::sweep_units(spec);
    let units: Vec<(usize, Option<usize>)> = todo.iter().map(|&u| all[u]).collect();
    let points: usize = units
        .iter()
        .map(|u| if u.1.is_some() { 1 } else { spec.axis.points })
        .sum();
    progress.begin(points as u64, "points");
    let cells =
        crate::sweep::sweep_units_run(&study.case, spec, &units, &|| progress.tick(), &|k, c| {
            on(todo[k], c)
        });
    progress.end();
    cells
}

/// A sweep run with its checkpoint journal beside `out` (units as in the
/// shards: fresh points, or whole continued directions): with `resume`,
/// journalled units are not recomputed. Returns the summary, the units
/// taken from the journal and the units computed.
pub fn sweep_journaled(
    study: &Study,
    spec: &SweepSpec,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(SweepSummary, usize, usize), Error> {
    use crate::results::shard::{runs_from_units, sweep_units};
    let fp = crate::results::shard::fingerprint(study, spec);
    journaled_run(
        &fp,
        sweep_units(spec).len(),
        out,
        resume,
        progress,
        &|todo, on| sweep_units_compute(study, spec, todo, on, progress),
        |cells, d| {
            let runs = runs_from_units(spec, cells.into_iter().enumerate());
            if let Some(e) = all_failed(runs.iter().flat_map(|r| r.points.iter())) {
                return Err(e);
            }
            Ok(write_sweep(d, study, spec, &runs)?)
        },
    )
}

/// Runs shard `k` of `n` of a sweep into `out/shard-k-of-n.json`: its
/// units balanced by expected cost ([`crate::sweep::shard_units`]; fresh
/// points of both directions, continued directions whole), journalled in
/// `out/shard-k-of-n.journal`. Returns the file, the units of the shard
/// and the units computed now.
pub fn sweep_shard(
    study: &Study,
    spec: &SweepSpec,
    kn: (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    let costs = resources::sweep_unit_costs(&study.case, spec);
    let job = ShardJob {
        kind: "sweep",
        fingerprint: crate::results::shard::fingerprint(study, spec),
        deal: (0..costs.len()).collect(),
        costs,
        basins: None,
        certify: None,
        optimise: None,
    };
    run_shard(study, job, kn, out, resume, &|todo, on| {
        sweep_units_compute(study, spec, todo, on, progress)
    })
}

/// Merges the shard files of a sweep in `dirs` into `out`: exactly the
/// files a single `sweep` run writes.
pub fn merge_sweep(
    study: &Study,
    spec: &SweepSpec,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<SweepSummary, Error> {
    let runs = crate::results::shard::merge_sweep(study, spec, dirs)
        .map_err(|e| Error::Merge(e.to_string()))?;
    if let Some(e) = all_failed(runs.iter().flat_map(|r| r.points.iter())) {
        return Err(e);
    }
    Ok(write_sweep(out, study, spec, &runs)?)
}

/// Merges shard files in `dirs` into `out`: exactly the files a single
/// `map` run (2-D or 3-D) writes.
pub fn merge(
    study: &Study,
    spec: &MapSpec,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<MapSummary, Error> {
    let slices = map_slices(study, spec)?;
    let maps = crate::results::shard::merge(study, spec, slices.len(), dirs)
        .map_err(|e| Error::Merge(e.to_string()))?;
    write_maps(out, study, spec, &slices, &maps)
}

/// An optimisation (plain or robust) whose design search is checkpointed
/// in a journal beside `out` ([`crate::results::journal`]): every design
/// evaluation is one fsynced line, and with `resume` a search killed at any
/// moment replays its requests taking the journalled evaluations, so the
/// results are byte for byte those of an uninterrupted run. Everything
/// after the search (verification, windows, margins) is recomputed.
/// Returns the outcome, the evaluations taken from the journal and those
/// computed now.
pub fn optimise_journaled(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(Outcome, usize, usize), Error> {
    let path = crate::results::journal::journal_path(out);
    let fp = crate::results::shard::fingerprint(study, spec);
    if spec.robust.is_some() {
        let (r, n, c) = with_search_journal(&path, &fp, resume, |cp| {
            staged(out, progress, |d| {
                robust_with(study, spec, d, progress, Some(cp))
            })
        })?;
        Ok((Outcome::Robust(Box::new(r)), n, c))
    } else {
        let (r, n, c) = with_search_journal(&path, &fp, resume, |cp| {
            staged(out, progress, |d| {
                optimise_with(study, spec, d, progress, Some(cp))
            })
        })?;
        Ok((Outcome::Optimise(Box::new(r)), n, c))
    }
}

/// Runs `f` with a design search checkpointed in the journal at `path`
/// (fingerprint `fp`; with `resume`, the evaluations journalled before are
/// known); the journal is removed when `f` succeeds. Returns what `f`
/// returned, the evaluations known from the journal and those computed.
pub(crate) fn with_search_journal<D, R>(
    path: &Path,
    fp: &str,
    resume: bool,
    f: impl FnOnce(&Checkpoint<'_, D>) -> Result<R, Error>,
) -> Result<(R, usize, usize), Error>
where
    D: serde::Serialize + serde::de::DeserializeOwned + Clone,
{
    use crate::results::journal::Journal;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let (j, done) = Journal::<(Vec<f64>, f64, D)>::open(path, fp, resume)
        .map_err(|m| Error::Merge(format!("journal {m}")))?;
    let n = done.len();
    let known = done
        .into_values()
        .map(|(u, c, d)| (crate::optimise::search::point_key(&u), (c, d)))
        .collect();
    let count = AtomicUsize::new(0);
    let record = |u: &[f64], c: f64, d: &D| {
        j.append(count.fetch_add(1, Ordering::SeqCst) + n, &(u, c, d));
    };
    let cp = Checkpoint {
        known,
        record: &record,
    };
    let r = f(&cp)?;
    j.remove();
    Ok((r, n, count.into_inner()))
}

/// What an optimisation found.
#[derive(Debug, Clone)]
pub struct OptimiseOutcome {
    /// `best.json`.
    pub best: BestReport,
    /// `windows.json`.
    pub windows: Windows,
}

/// Runs a robust design study into `out`: the search over bands, the
/// re-verification of the recommended band (twice the speeds, uncertain
/// samples and starts), its band margins, the nominal design, the Pareto set.
pub fn robust(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<RobustReport, Error> {
    robust_with(study, spec, out, progress, None)
}

/// [`robust`] with the search's checkpoint.
fn robust_with(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    progress: &dyn Progress,
    checkpoint: Option<&Checkpoint<'_, RobustScore>>,
) -> Result<RobustReport, Error> {
    let case = &study.case;
    let rs = spec.robust.as_ref().expect("a robust study");
    let vars = &spec.space.vars;
    let limit = spec.objective.max_dynamic_factor;
    let bands = vars.iter().filter(|v| v.band.is_some()).count();
    progress.begin((spec.search.budget + 3 + 8 * bands) as u64, "designs");
    let tick = || progress.tick();
    let objective = RobustObjective {
        case,
        vars,
        robust: rs,
        limit,
    };
    let t0 = std::time::Instant::now();
    let result =
        search_robust(&objective, &spec.search, &tick, checkpoint).map_err(Error::Search)?;
    let search_seconds = t0.elapsed().as_secs_f64();
    let best = result.best_detail.clone();
    let verification =
        evaluate_robust(case, vars, rs, limit, &best.design, 2, &rs.starts.doubled());
    tick();
    let margins = if best.feasible {
        band_margins(case, vars, rs, limit, &best.design, 4)
    } else {
        vec![]
    };
    let nominal_design = RobustDesign {
        centres: crate::optimise::nominal_values(case, &spec.space),
        widths: vars
            .iter()
            .map(|v| v.band.map_or(0.0, |b| b.width_min))
            .collect(),
    };
    let nominal = evaluate_robust(case, vars, rs, limit, &nominal_design, 1, &rs.starts);
    progress.end();
    let scores: Vec<RobustScore> = result.history.iter().map(|e| e.detail.clone()).collect();
    let front = pareto(&scores);
    let status = Status::of(best.feasible && verification.feasible);
    let report = RobustReport {
        study: study.name.clone(),
        answer: crate::results::robust::answer(spec, &best, &verification, &margins),
        status,
        analyses: scores.iter().map(|s| s.analyses).sum(),
        best,
        verification,
        margins,
        nominal,
        pareto: front,
        evaluations: result.history.len(),
        cache_hits: result.cache_hits,
        settings: spec.clone(),
        parameters: crate::results::ParameterRecord::of(study),
        search_seconds,
    };
    write_robust(out, study, &report, &result)?;
    Ok(report)
}

/// Runs the design search, the windows and the re-verification into `out`.
pub fn optimise(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<OptimiseOutcome, Error> {
    optimise_with(study, spec, out, progress, None)
}

/// [`optimise`] with the search's checkpoint.
pub(crate) fn optimise_with(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    progress: &dyn Progress,
    checkpoint: Option<&Checkpoint<'_, crate::optimise::Scored>>,
) -> Result<OptimiseOutcome, Error> {
    let case = &study.case;
    progress.begin(
        (spec.search.budget + window_evaluations(spec)) as u64,
        "designs",
    );
    let tick = || progress.tick();
    let result = search_designs(case, spec, &tick, checkpoint).map_err(Error::Search)?;
    let best = result.best_detail.design.clone();
    let evaluated: Vec<_> = result.history.iter().map(|e| e.detail.clone()).collect();
    let win = windows(case, spec, &best, &evaluated, &tick);
    progress.end();
    finish_optimise(study, spec, &result, win, out)
}

/// The end of an optimisation: the best design re-verified, every file
/// written.
pub(crate) fn finish_optimise(
    study: &Study,
    spec: &OptimiseSpec,
    result: &crate::optimise::search::SearchResult<crate::optimise::Scored>,
    win: Windows,
    out: &Path,
) -> Result<OptimiseOutcome, Error> {
    let verification = verify(&study.case, spec, &result.best_detail.design);
    let best = write_optimise(out, study, spec, result, verification, &win)?;
    Ok(OptimiseOutcome { best, windows: win })
}

/// The outcome of one study of a run.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A point.
    Point(Box<PointSummary>),
    /// A sweep.
    Sweep(Box<SweepSummary>),
    /// A map.
    Map(Box<MapSummary>),
    /// An optimisation.
    Optimise(Box<OptimiseOutcome>),
    /// A robust design study.
    Robust(Box<RobustReport>),
    /// A continuation.
    Continuation(Box<ContinuationReport>),
    /// A transient run.
    Runup(Box<RunupReport>),
}

/// Runs one (non-suite) job into `out`.
pub fn run(job: &Job, out: &Path, progress: &dyn Progress) -> Result<Outcome, Error> {
    Ok(match job {
        Job::Simulate(s) => Outcome::Point(Box::new(simulate(s, out)?)),
        Job::Sweep(s, spec) => Outcome::Sweep(Box::new(sweep(s, spec, out, progress)?)),
        Job::Map(s, spec) => Outcome::Map(Box::new(map(s, spec, out, progress)?)),
        Job::Optimise(s, spec) if spec.robust.is_some() => {
            Outcome::Robust(Box::new(robust(s, spec, out, progress)?))
        }
        Job::Optimise(s, spec) => Outcome::Optimise(Box::new(optimise(s, spec, out, progress)?)),
        Job::Continuation(s, spec) => {
            Outcome::Continuation(Box::new(continuation(s, spec, out, progress)?))
        }
        Job::Runup(s, spec) => Outcome::Runup(Box::new(runup(s, spec, out, progress)?)),
        Job::Suite(..) => unreachable!("suites run through `suite`"),
    })
}

/// The name a result folder will have once moved into place.
fn final_name(out: &Path) -> String {
    crate::results::journal::parent_and_name(out).1
}

/// Runs one (non-suite) job into `out` as one result set, with the design
/// report when `report` is set.
pub fn run_staged(
    job: &Job,
    out: &Path,
    report: bool,
    progress: &dyn Progress,
) -> Result<Outcome, Error> {
    staged(out, progress, |dir| {
        let o = run(job, dir, progress)?;
        if report {
            write_report_as(dir, &final_name(out))?;
        }
        Ok(o)
    })
}

/// Every member of a suite run into `out/<member>/`, then one report, all
/// as one result set. Members with the same output folder are an error.
pub fn suite(
    suite: &Suite,
    overrides: &[Override],
    out: &Path,
    progress: &dyn Progress,
    mut each: impl FnMut(&Study, &Outcome),
) -> Result<Report, Error> {
    // Validate every member before running any, so a typo fails fast.
    let jobs: Vec<Job> = suite
        .studies
        .iter()
        .map(|p| load(p, overrides))
        .collect::<Result<_, _>>()?;
    let mut names: Vec<(String, String)> = vec![];
    for job in &jobs {
        let study = match job {
            Job::Simulate(s)
            | Job::Sweep(s, _)
            | Job::Map(s, _)
            | Job::Optimise(s, _)
            | Job::Continuation(s, _)
            | Job::Runup(s, _) => s,
            Job::Suite(s, _) => {
                return Err(StudyError::of_file(
                    &suite.file,
                    ErrorKind::Invalid(format!(
                        "key `suite.studies`: `{}` is itself a suite; a suite lists studies, not suites",
                        s.file
                    )),
                )
                .into())
            }
        };
        let folder = folder_name(&study.name);
        if let Some((_, other)) = names.iter().find(|(f, _)| *f == folder) {
            return Err(StudyError::of_file(
                &suite.file,
                ErrorKind::Invalid(format!(
                    "key `suite.studies`: `{}` and `{other}` both write into `{folder}/` (the same study name); give each member its own `name`",
                    study.file
                )),
            )
            .into());
        }
        names.push((folder, study.file.clone()));
    }
    staged(out, progress, |dir| {
        for (job, (folder, _)) in jobs.iter().zip(&names) {
            let o = run(job, &dir.join(folder), progress)?;
            if let Some(study) = job.study() {
                each(study, &o);
            }
        }
        Ok(write_report_as(dir, &final_name(out))?)
    })
}
