//! The optimiser in stages, for a cluster: the design search on one node
//! (`optimise --search-only`, `search.json`, checkpointed), then its window
//! scans (each variable's 1-D scan and the coarse map through the best
//! design: independent design evaluations) in shards (`optimise
//! --from-search FILE --shard K/N`), then `merge`, which re-verifies the
//! best design and every stable interval and writes exactly the files of a
//! single `optimise` run. The search itself is sequential by nature (each
//! swarm generation depends on the last) and runs in parallel inside one
//! node.

use super::{
    finish_optimise, journaled_run, resources, run_shard, staged, with_search_journal, Error,
    OptimiseOutcome, ShardJob,
};
use crate::optimise::{
    design_case, design_points, score_points, search_designs, window_designs, windows_from,
    OptimiseSpec, Scored, WindowTask,
};
use crate::progress::Progress;
use crate::results::shard::fingerprint;
use crate::study::{Knob, Study};
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A window stage may start from `task` only if its search ran with this
/// study and these settings.
fn same_search(study: &Study, spec: &OptimiseSpec, task: &WindowTask) -> Result<(), Error> {
    plain(spec)?;
    if task.fingerprint != fingerprint(study, spec) {
        return Err(Error::Input(format!(
            "the search (fingerprint {}) is of another study or settings than `{}` ({}): run the window stage with the study file and --set options the search ran with",
            task.fingerprint,
            study.name,
            fingerprint(study, spec)
        )));
    }
    Ok(())
}

fn plain(spec: &OptimiseSpec) -> Result<(), Error> {
    if spec.robust.is_some() {
        return Err(Error::Input(
            "a robust design study's search is not staged; its verification grid runs in shards as `gearchaos certify --shard K/N`".into(),
        ));
    }
    Ok(())
}

/// Runs the design search alone into `out/search.json` (checkpointed in a
/// journal beside `out`; with `resume` the journalled evaluations are
/// taken). Returns the file, the evaluations from the journal and those
/// computed.
pub fn search_only(
    study: &Study,
    spec: &OptimiseSpec,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    plain(spec)?;
    let path = crate::results::journal::journal_path(out);
    let (_, n, c) = with_search_journal(&path, &fingerprint(study, spec), resume, |cp| {
        staged(out, progress, |d| {
            progress.begin(spec.search.budget as u64, "designs");
            let search = search_designs(&study.case, spec, &|| progress.tick(), Some(cp))
                .map_err(Error::Search)?;
            progress.end();
            let task = WindowTask {
                fingerprint: fingerprint(study, spec),
                search,
            };
            crate::results::write_json(d, "search.json", &task)?;
            Ok(())
        })
    })?;
    Ok((out.join("search.json"), n, c))
}

/// Computes the window designs `todo` (indices into
/// [`window_designs`]): each design's points.
fn compute(
    study: &Study,
    spec: &OptimiseSpec,
    task: &WindowTask,
    todo: &[usize],
    on: &(dyn Fn(usize, &[PointOutcome]) + Sync),
    progress: &dyn Progress,
) -> Vec<Vec<PointOutcome>> {
    let designs = window_designs(spec, &task.search.best_detail.design);
    progress.begin(todo.len() as u64, "designs");
    let out = todo
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(k, &i)| {
            let p = design_points(&study.case, &spec.space, &designs[i]);
            progress.tick();
            on(k, &p);
            p
        })
        .collect();
    progress.end();
    out
}

/// The windows and every file from the window designs' points.
fn finish(
    study: &Study,
    spec: &OptimiseSpec,
    task: &WindowTask,
    points: &[Vec<PointOutcome>],
    out: &Path,
) -> Result<OptimiseOutcome, Error> {
    let best = &task.search.best_detail.design;
    let scores: Vec<Scored> = window_designs(spec, best)
        .iter()
        .zip(points)
        .map(|(d, p)| score_points(&spec.objective, d, p))
        .collect();
    let evaluated: Vec<Scored> = task
        .search
        .history
        .iter()
        .map(|e| e.detail.clone())
        .collect();
    let win = windows_from(&study.case, spec, best, &evaluated, &scores);
    finish_optimise(study, spec, &task.search, win, out)
}

fn window_fingerprint(study: &Study, spec: &OptimiseSpec, task: &WindowTask) -> String {
    fingerprint(study, &(spec, task))
}

/// The rest of an optimisation from a finished search, on one machine,
/// with its journal (`resume`). Returns the outcome, the window designs
/// taken from the journal and those computed.
pub fn windows_from_search(
    study: &Study,
    spec: &OptimiseSpec,
    task: &WindowTask,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(OptimiseOutcome, usize, usize), Error> {
    same_search(study, spec, task)?;
    journaled_run(
        &window_fingerprint(study, spec, task),
        window_designs(spec, &task.search.best_detail.design).len(),
        out,
        resume,
        progress,
        &|todo, on| compute(study, spec, task, todo, on, progress),
        |points, d| finish(study, spec, task, &points, d),
    )
}

/// Expected steps of each window design: its window's speeds.
fn design_costs(study: &Study, spec: &OptimiseSpec, task: &WindowTask) -> Vec<f64> {
    window_designs(spec, &task.search.best_detail.design)
        .iter()
        .map(|d| match design_case(&study.case, &spec.space, d) {
            Ok(c) => crate::grid::linspace(d.rpm_lo, d.rpm_hi, spec.space.speeds.max(2))
                .iter()
                .map(|&rpm| {
                    Knob::Rpm
                        .apply(&c, rpm)
                        .map_or(0.0, |c| resources::expected_steps(&c))
                })
                .sum(),
            Err(_) => 0.0,
        })
        .collect()
}

/// Runs shard `k` of `n` of the window stage (its window designs, balanced
/// by expected cost) into `out/shard-k-of-n.json`, journalled.
pub fn windows_shard(
    study: &Study,
    spec: &OptimiseSpec,
    task: &WindowTask,
    kn: (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    same_search(study, spec, task)?;
    let costs = design_costs(study, spec, task);
    let job = ShardJob {
        kind: "optimise",
        fingerprint: window_fingerprint(study, spec, task),
        deal: (0..costs.len()).collect(),
        costs,
        basins: None,
        certify: None,
        optimise: Some(task.clone()),
    };
    run_shard(study, job, kn, out, resume, &|todo, on| {
        compute(study, spec, task, todo, on, progress)
    })
}

/// Merges the window shards in `dirs` into `out`: exactly the files of a
/// single `optimise` run (the re-verifications run here).
pub fn merge_windows(
    study: &Study,
    spec: &OptimiseSpec,
    task: &WindowTask,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<OptimiseOutcome, Error> {
    same_search(study, spec, task)?;
    let n = window_designs(spec, &task.search.best_detail.design).len();
    let speeds = spec.space.speeds;
    let points = crate::results::shard::merge_units(
        study,
        &window_fingerprint(study, spec, task),
        dirs,
        n,
        &|_| Some(speeds),
    )
    .map_err(|e| Error::Merge(e.to_string()))?;
    finish(study, spec, task, &points, out)
}
