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

use crate::analysis::analyse;
use crate::optimise::{search_designs, verify, window_evaluations, windows, OptimiseSpec, Windows};
use crate::progress::Progress;
use crate::report::{write_report, Report, ReportError};
use crate::results::optimise::{write_optimise, BestReport};
use crate::results::point::{write_point, PointSummary};
use crate::results::sweep::{write_map, write_sweep, MapSummary, SweepSummary};
use crate::results::OutputError;
use crate::study::suite::is_suite;
use crate::study::{AnalysisKind, Document, ErrorKind, Override, Study, StudyError, Suite};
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
}

impl Error {
    /// Process exit status: 2 for bad input (study files, keys, values,
    /// result folders the report cannot read), 1 for a failed computation or
    /// a failed write.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Study(_) => 2,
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
    /// Several studies, one report (overrides apply to every member).
    Suite(Suite, Vec<Override>),
}

impl Job {
    /// The output folder when none is given: `results/<name>`.
    pub fn default_out(&self) -> PathBuf {
        let name = match self {
            Job::Simulate(s) | Job::Sweep(s, _) | Job::Map(s, _) | Job::Optimise(s, _) => &s.name,
            Job::Suite(s, _) => &s.name,
        };
        Path::new("results").join(name)
    }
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
    Ok(write_sweep(out, study, spec, &runs)?)
}

/// Runs a map into `out`.
pub fn map(
    study: &Study,
    spec: &MapSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<MapSummary, Error> {
    progress.begin(spec.size() as u64, "cells");
    let m = crate::sweep::map(&study.case, spec, &|| progress.tick());
    progress.end();
    Ok(write_map(out, study, spec, &m)?)
}

/// What an optimisation found.
#[derive(Debug, Clone)]
pub struct OptimiseOutcome {
    /// `best.json`.
    pub best: BestReport,
    /// `windows.json`.
    pub windows: Windows,
}

/// Runs the design search, the windows and the re-verification into `out`.
pub fn optimise(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    progress: &dyn Progress,
) -> Result<OptimiseOutcome, Error> {
    let case = &study.case;
    progress.begin(
        (spec.search.budget + window_evaluations(spec)) as u64,
        "designs",
    );
    let tick = || progress.tick();
    let result = search_designs(case, spec, &tick).map_err(Error::Search)?;
    let best = result.best_detail.design.clone();
    let verification = verify(case, spec, &best);
    let evaluated: Vec<_> = result.history.iter().map(|e| e.detail.clone()).collect();
    let win = windows(case, spec, &best, &evaluated, &tick);
    progress.end();
    let best = write_optimise(out, study, spec, &result, verification, &win)?;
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
}

/// Runs one (non-suite) job into `out`.
pub fn run(job: &Job, out: &Path, progress: &dyn Progress) -> Result<Outcome, Error> {
    Ok(match job {
        Job::Simulate(s) => Outcome::Point(Box::new(simulate(s, out)?)),
        Job::Sweep(s, spec) => Outcome::Sweep(Box::new(sweep(s, spec, out, progress)?)),
        Job::Map(s, spec) => Outcome::Map(Box::new(map(s, spec, out, progress)?)),
        Job::Optimise(s, spec) => Outcome::Optimise(Box::new(optimise(s, spec, out, progress)?)),
        Job::Suite(..) => unreachable!("suites run through `suite`"),
    })
}

/// Every member of a suite run into `out/<member>/`, then one report.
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
    for job in &jobs {
        let study = match job {
            Job::Simulate(s) | Job::Sweep(s, _) | Job::Map(s, _) | Job::Optimise(s, _) => s,
            Job::Suite(s, _) => {
                return Err(StudyError::of_file(
                    &s.file,
                    ErrorKind::Invalid(format!(
                        "a suite cannot contain another suite (member of {})",
                        suite.file
                    )),
                )
                .into())
            }
        };
        let o = run(job, &out.join(&study.name), progress)?;
        each(study, &o);
    }
    Ok(write_report(out)?)
}
