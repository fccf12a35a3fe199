//! Basin studies as units of work: the starts of one operating point, or
//! the points of a scan, computed whole, journalled (`--resume`) or in
//! shards (`--shard K/N`), and written from the complete set of units, so
//! that every way of running gives the same files byte for byte.

use super::{journaled_run, resources, run_shard, Error, ShardJob};
use crate::progress::Progress;
use crate::results::basins::{write_basin_scan, write_basins, BasinScanSummary, BasinSummary};
use crate::results::shard::fingerprint;
use crate::study::{Case, Knob, Study};
use crate::sweep::basins::{
    assemble_basins, basin_jobs, run_basin_job, scan_case, scan_points, BasinSpec, BasinTask,
    ScanPoint,
};
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// What a basin run wrote.
#[derive(Debug, Clone)]
pub enum BasinOutcome {
    /// One operating point (`basins.json`).
    Point(Box<BasinSummary>),
    /// A scan (`basin_scan.json`).
    Scan(Box<BasinScanSummary>),
}

/// A basin task with its knobs resolved on the study.
struct Resolved {
    x: Option<(Knob, Vec<f64>)>,
    y: Option<(Knob, Vec<f64>)>,
}

fn resolve(study: &Study, task: &BasinTask) -> Result<Resolved, Error> {
    let knob = |a: &crate::sweep::basins::ScanAxis| {
        Knob::resolve(&a.param, &study.case)
            .map(|k| (k, a.values.clone()))
            .map_err(|m| Error::Input(format!("scan axis `{}`: {m}", a.param)))
    };
    Ok(Resolved {
        x: task.x.as_ref().map(knob).transpose()?,
        y: task.y.as_ref().map(knob).transpose()?,
    })
}

impl Resolved {
    /// The scan axes, for a scan.
    fn axes(&self) -> Option<crate::sweep::basins::ScanAxes<'_>> {
        self.x.as_ref().map(|(k, v)| {
            (
                (k, v.as_slice()),
                self.y.as_ref().map(|(k, v)| (k, v.as_slice())),
            )
        })
    }

    /// The case of every scan point (or the study's case alone).
    fn cases(&self, study: &Study) -> Vec<Result<Case, String>> {
        match self.axes() {
            Some(axes) => scan_points(axes)
                .into_iter()
                .map(|at| scan_case(&study.case, axes, at))
                .collect(),
            None => vec![Ok(study.case.clone())],
        }
    }
}

/// The units of a basin task: the starts of the point, or the scan points.
fn unit_count(study: &Study, task: &BasinTask, r: &Resolved) -> usize {
    match r.axes() {
        Some(axes) => scan_points(axes).len(),
        None => basin_jobs(&study.case, &task.spec).len(),
    }
}

/// Expected steps of every unit (the shard balance).
fn unit_costs(study: &Study, task: &BasinTask, r: &Resolved) -> Vec<f64> {
    let point = |c: &Case| -> Vec<f64> {
        let each = resources::expected_steps(c);
        basin_jobs(c, &task.spec)
            .iter()
            .map(|(_, j)| match j {
                crate::sweep::basins::BasinJob::Neighbour(Some(p)) => each * p.len() as f64,
                crate::sweep::basins::BasinJob::Neighbour(None) => 0.0,
                crate::sweep::basins::BasinJob::Direct(_) => each,
            })
            .collect()
    };
    match r.axes() {
        Some(_) => r
            .cases(study)
            .iter()
            .map(|c| c.as_ref().map_or(0.0, |c| point(c).iter().sum()))
            .collect(),
        None => point(&study.case),
    }
}

/// Computes the units `units`: a start's outcome, or every start's
/// outcome of a scan point (none where the point cannot be set up), each
/// handed to `on` with its position in `units` when finished.
fn compute(
    study: &Study,
    task: &BasinTask,
    r: &Resolved,
    units: &[usize],
    tick: &(dyn Fn() + Sync),
    on: &(dyn Fn(usize, &[PointOutcome]) + Sync),
) -> Vec<Vec<PointOutcome>> {
    let cases = r.axes().map(|_| r.cases(study));
    let jobs = basin_jobs(&study.case, &task.spec);
    units
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(k, &u)| {
            let out: Vec<PointOutcome> = match &cases {
                None => vec![run_basin_job(&study.case, &jobs[u].1)],
                Some(cases) => match &cases[u] {
                    Ok(c) => {
                        let jobs = basin_jobs(c, &task.spec);
                        jobs.par_iter()
                            .with_max_len(1)
                            .map(|(_, j)| run_basin_job(c, j))
                            .collect()
                    }
                    Err(_) => vec![],
                },
            };
            tick();
            on(k, &out);
            out
        })
        .collect()
}

/// Writes the run from every unit's outcomes (in unit order).
fn write(
    study: &Study,
    task: &BasinTask,
    r: &Resolved,
    cells: Vec<Vec<PointOutcome>>,
    out: &Path,
) -> Result<BasinOutcome, Error> {
    let spec: &BasinSpec = &task.spec;
    match r.axes() {
        None => {
            let jobs = basin_jobs(&study.case, spec);
            let b = assemble_basins(
                &study.case,
                spec,
                &jobs,
                cells.into_iter().flatten().collect(),
            );
            if b.starts.iter().all(|s| s.error.is_some()) {
                let why = b.starts[0].error.clone().unwrap_or_default();
                return Err(Error::AllFailed {
                    points: b.starts.len(),
                    first: why,
                });
            }
            Ok(BasinOutcome::Point(Box::new(write_basins(
                out,
                study,
                spec,
                &b,
                task.load_limit,
            )?)))
        }
        Some(axes) => {
            let points: Vec<ScanPoint> = scan_points(axes)
                .into_iter()
                .zip(r.cases(study))
                .zip(cells)
                .map(|((at, c), outcomes)| ScanPoint {
                    x: at.0,
                    y: at.1,
                    basins: c.map(|c| {
                        let jobs = basin_jobs(&c, spec);
                        assemble_basins(&c, spec, &jobs, outcomes)
                    }),
                })
                .collect();
            if let Some(first) = points.iter().find_map(|p| p.basins.as_ref().err()) {
                if points.iter().all(|p| p.basins.is_err()) {
                    return Err(Error::AllFailed {
                        points: points.len(),
                        first: first.clone(),
                    });
                }
            }
            let (x, y) = (r.x.as_ref().expect("a scan"), r.y.as_ref());
            let summary = BasinScanSummary {
                study: study.name.clone(),
                spec: spec.clone(),
                x_param: x.0.name().to_string(),
                y_param: y.map(|y| y.0.name().to_string()),
                load_limit: task.load_limit,
                points,
                parameters: crate::results::ParameterRecord::of(study),
            };
            let yl = y.map(|y| y.0.label());
            write_basin_scan(out, study, &summary, &x.0.label(), yl.as_deref())?;
            Ok(BasinOutcome::Scan(Box::new(summary)))
        }
    }
}

/// Runs a basin task into `out` (all-or-nothing, [`super::staged`]) with
/// its checkpoint journal beside `out`: with `resume`, the units (starts,
/// or scan points) an interrupted run journalled are not recomputed.
/// Returns what was written, the units taken from the journal and the
/// units computed.
pub fn basins_journaled(
    study: &Study,
    task: &BasinTask,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(BasinOutcome, usize, usize), Error> {
    let r = resolve(study, task)?;
    journaled_run(
        &fingerprint(study, task),
        unit_count(study, task, &r),
        out,
        resume,
        progress,
        &|todo, on| {
            progress.begin(
                todo.len() as u64,
                if r.x.is_some() { "points" } else { "starts" },
            );
            let c = compute(study, task, &r, todo, &|| progress.tick(), on);
            progress.end();
            c
        },
        |cells, d| write(study, task, &r, cells, d),
    )
}

/// Runs shard `k` of `n` of a basin task into `out/shard-k-of-n.json` (its
/// units balanced by expected cost), journalled in
/// `out/shard-k-of-n.journal`. Returns the file, the units of the shard and
/// the units computed now.
pub fn basins_shard(
    study: &Study,
    task: &BasinTask,
    kn: (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    let r = resolve(study, task)?;
    let costs = unit_costs(study, task, &r);
    let job = ShardJob {
        kind: "basins",
        fingerprint: fingerprint(study, task),
        deal: (0..costs.len()).collect(),
        costs,
        basins: Some(task.clone()),
        certify: None,
        optimise: None,
    };
    run_shard(study, job, kn, out, resume, &|todo, on| {
        progress.begin(todo.len() as u64, "units");
        let c = compute(study, task, &r, todo, &|| progress.tick(), on);
        progress.end();
        c
    })
}

/// Merges the shard files of a basin task in `dirs` into `out`: exactly
/// the files of a single run.
pub fn merge_basins(
    study: &Study,
    task: &BasinTask,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<BasinOutcome, Error> {
    let r = resolve(study, task)?;
    let n = unit_count(study, task, &r);
    // A start is one outcome; a scan point has one per start (none where it
    // cannot be set up).
    let scan = r.x.is_some();
    let len = |_| (!scan).then_some(1);
    let cells = crate::results::shard::merge_units(study, &fingerprint(study, task), dirs, n, &len)
        .map_err(|e| Error::Merge(e.to_string()))?;
    write(study, task, &r, cells, out)
}
