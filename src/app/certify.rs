//! Certification of one robust design on the full grid of scenarios
//! (band samples x uncertain values, Monte Carlo samples included), starts
//! and speeds: the re-verification of a robust study as a run of its own,
//! whose scenarios are independent units of work, computed whole,
//! journalled (`--resume`) or in shards (`--shard K/N`) and assembled into
//! the same files byte for byte.

use super::{journaled_run, resources, run_shard, Error, ShardJob};
use crate::optimise::robust::{
    run_scenario, scenario_case, score_runs, speed_verdicts, CertifyTask, RobustPlan,
};
use crate::optimise::{OptimiseSpec, Status};
use crate::progress::Progress;
use crate::results::robust::{certify_answer, write_certify, CertifyReport, SpeedVerdict};
use crate::results::shard::fingerprint;
use crate::study::{Knob, Study};
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The robust settings of a study (a certification needs them).
fn robust_of(spec: &OptimiseSpec) -> Result<&crate::optimise::robust::RobustSpec, Error> {
    spec.robust.as_ref().ok_or_else(|| {
        Error::Input(
            "a certification needs a robust design study ([optimise.robust], bands or [[optimise.uncertain]])".into(),
        )
    })
}

fn plan(spec: &OptimiseSpec, task: &CertifyTask) -> Result<RobustPlan, Error> {
    let r = robust_of(spec)?;
    Ok(RobustPlan::new(
        &spec.space.vars,
        r,
        &task.design,
        task.factor,
        &task.starts(r),
    ))
}

/// The fingerprint of a certification: the study, its optimise settings
/// and the task.
fn certify_fingerprint(study: &Study, spec: &OptimiseSpec, task: &CertifyTask) -> String {
    fingerprint(study, &(spec, task))
}

/// Expected steps of each scenario: every start at every grid speed.
fn scenario_costs(study: &Study, spec: &OptimiseSpec, p: &RobustPlan) -> Vec<f64> {
    let Ok(r) = robust_of(spec) else {
        return vec![];
    };
    p.scenarios
        .iter()
        .map(
            |sc| match scenario_case(&study.case, &spec.space.vars, r, sc) {
                Ok(c) => {
                    p.grid
                        .iter()
                        .map(|&rpm| {
                            Knob::Rpm
                                .apply(&c, rpm)
                                .map_or(0.0, |c| resources::expected_steps(&c))
                        })
                        .sum::<f64>()
                        * p.starts() as f64
                }
                Err(_) => 0.0,
            },
        )
        .collect()
}

/// Runs the scenarios `todo`, each handed to `on` when finished.
fn compute(
    study: &Study,
    spec: &OptimiseSpec,
    p: &RobustPlan,
    todo: &[usize],
    on: &(dyn Fn(usize, &[PointOutcome]) + Sync),
    progress: &dyn Progress,
) -> Vec<Vec<PointOutcome>> {
    let r = robust_of(spec).expect("checked by the plan");
    progress.begin(todo.len() as u64, "scenarios");
    let out = todo
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(k, &s)| {
            let o = run_scenario(&study.case, &spec.space.vars, r, p, s);
            progress.tick();
            on(k, &o);
            o
        })
        .collect();
    progress.end();
    out
}

/// Writes the certification from every scenario's outcomes.
fn write(
    study: &Study,
    spec: &OptimiseSpec,
    task: &CertifyTask,
    p: &RobustPlan,
    per: &[Vec<PointOutcome>],
    out: &Path,
) -> Result<CertifyReport, Error> {
    let r = robust_of(spec)?;
    let limit = spec.objective.max_dynamic_factor;
    let vars = &spec.space.vars;
    let score = score_runs(&study.case, vars, r, limit, &task.design, p, per);
    if score.analyses == 0 {
        let why = per
            .iter()
            .flatten()
            .find_map(|o| o.as_ref().err().cloned())
            .unwrap_or_default();
        return Err(Error::AllFailed {
            points: p.scenarios.len(),
            first: why,
        });
    }
    let speeds = p
        .grid
        .iter()
        .zip(speed_verdicts(r, limit, p, per))
        .map(|(&rpm, (stable, bad_share, df))| SpeedVerdict {
            rpm,
            stable,
            bad_share,
            worst_dynamic_factor: df,
        })
        .collect();
    let report = CertifyReport {
        study: study.name.clone(),
        answer: certify_answer(spec, &score),
        status: Status::of(score.feasible),
        factor: task.factor,
        score,
        speeds,
        settings: spec.clone(),
        parameters: crate::results::ParameterRecord::of(study),
    };
    write_certify(out, study, &report)?;
    Ok(report)
}

/// Certifies a design into `out` (all-or-nothing) with its checkpoint
/// journal beside `out`: with `resume`, the scenarios an interrupted run
/// journalled are not recomputed. Returns the report, the scenarios taken
/// from the journal and the scenarios computed.
pub fn certify_journaled(
    study: &Study,
    spec: &OptimiseSpec,
    task: &CertifyTask,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(CertifyReport, usize, usize), Error> {
    let p = plan(spec, task)?;
    journaled_run(
        &certify_fingerprint(study, spec, task),
        p.scenarios.len(),
        out,
        resume,
        progress,
        &|todo, on| compute(study, spec, &p, todo, on, progress),
        |per, d| write(study, spec, task, &p, &per, d),
    )
}

/// Runs shard `k` of `n` of a certification (its scenarios, balanced by
/// expected cost) into `out/shard-k-of-n.json`, journalled.
pub fn certify_shard(
    study: &Study,
    spec: &OptimiseSpec,
    task: &CertifyTask,
    kn: (usize, usize),
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<(PathBuf, usize, usize), Error> {
    let p = plan(spec, task)?;
    let costs = scenario_costs(study, spec, &p);
    let job = ShardJob {
        kind: "certify",
        fingerprint: certify_fingerprint(study, spec, task),
        deal: (0..costs.len()).collect(),
        costs,
        basins: None,
        certify: Some(task.clone()),
        optimise: None,
    };
    run_shard(study, job, kn, out, resume, &|todo, on| {
        compute(study, spec, &p, todo, on, progress)
    })
}

/// Merges the shard files of a certification in `dirs` into `out`:
/// exactly the files of a single run.
pub fn merge_certify(
    study: &Study,
    spec: &OptimiseSpec,
    task: &CertifyTask,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<CertifyReport, Error> {
    let p = plan(spec, task)?;
    let per_len = p.outcomes_per_scenario();
    let per = crate::results::shard::merge_units(
        study,
        &certify_fingerprint(study, spec, task),
        dirs,
        p.scenarios.len(),
        &|_| Some(per_len),
    )
    .map_err(|e| Error::Merge(e.to_string()))?;
    write(study, spec, task, &p, &per, out)
}
