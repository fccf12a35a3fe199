//! # The optimiser in stages, for a cluster
//!
//! The design search on one node (`optimise --search-only`, `search.json`,
//! checkpointed), then its window scans (each variable's 1-D scan and the
//! coarse map through the best design: independent design evaluations) as
//! units of work (`optimise --from-search FILE [--shard K/N]`), then
//! `merge`, which re-verifies the best design and every stable interval and
//! writes exactly the files of a single `optimise` run. The search itself
//! is sequential by nature (each swarm generation depends on the last) and
//! runs in parallel inside one node.

use super::{finish_optimise, plain_summary, with_search_journal, OptimiseOutcome};
use crate::app::cli::option_error;
use crate::app::exec::{Analysis, Ctx, OnUnit, Runnable, Units};
use crate::app::resources;
use crate::app::Error;
use crate::optimise::{
    design_case, design_points, score_points, search_designs, window_designs, windows_from,
    OptimiseSpec, Scored, WindowTask,
};
use crate::progress::Progress;
use crate::results::shard::fingerprint;
use crate::study::{Knob, Study};
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use std::path::Path;

/// A robust study's search is not staged.
fn plain(spec: &OptimiseSpec) -> Result<(), Error> {
    if spec.robust.is_some() {
        return Err(Error::Input(
            "a robust design study's search is not staged; its verification grid runs in shards as `gearchaos certify --shard K/N`".into(),
        ));
    }
    Ok(())
}

/// The search stage of a plain study.
pub(super) fn search_stage(study: Study, spec: OptimiseSpec) -> Result<Box<dyn Runnable>, Error> {
    plain(&spec)?;
    Ok(Box::new(SearchStage { study, spec }))
}

/// The window stage from the search in `file`.
pub(super) fn window_stage(
    study: Study,
    spec: OptimiseSpec,
    file: &Path,
) -> Result<Box<dyn Runnable>, Error> {
    let task: WindowTask = crate::results::read_json(file).map_err(|e| {
        option_error(
            "--from-search",
            format!("{e}; write it with `gearchaos optimise STUDY --search-only --out DIR` (DIR/search.json)"),
        )
    })?;
    Ok(Box::new(WindowStage::new(study, spec, task)?))
}

/// The window stage a shard file ran (its search is the shard's task).
pub(super) fn from_shard(
    study: Study,
    task: &serde_json::Value,
) -> Result<Box<dyn Runnable>, Error> {
    let spec = super::spec_of(&study)?;
    let task: WindowTask = serde_json::from_value(task.clone())
        .map_err(|e| Error::Input(format!("an optimise shard without its search: {e}")))?;
    Ok(Box::new(WindowStage::new(study, spec, task)?))
}

/// The design search alone, into `search.json`.
pub struct SearchStage {
    study: Study,
    spec: OptimiseSpec,
}

impl Analysis for SearchStage {
    type Unit = ();
    /// The evaluations taken from the journal and those computed.
    type Output = (usize, usize);

    fn kind(&self) -> &'static str {
        "optimise"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn estimate(&self) -> resources::Estimate {
        super::estimate(&self.study, &self.spec)
    }
    fn fingerprint(&self) -> String {
        fingerprint(&self.study, &self.spec)
    }
    fn write(&self, _: Vec<()>, d: &Path, ctx: &Ctx<'_>) -> Result<(usize, usize), Error> {
        let (study, spec, progress) = (&self.study, &self.spec, ctx.progress);
        let fp = self.fingerprint();
        let ((), n, c) = with_search_journal(ctx, &fp, |cp| {
            progress.begin(spec.search.budget as u64, "designs");
            let search = search_designs(&study.case, spec, &|| progress.tick(), cp)
                .map_err(Error::Search)?;
            progress.end();
            let task = WindowTask {
                fingerprint: fp.clone(),
                search,
            };
            crate::results::write_json(d, "search.json", &task)?;
            Ok(())
        })?;
        Ok((n, c))
    }
    fn summary(&self, &(n, c): &(usize, usize), dir: &Path, seconds: f64) -> String {
        format!(
            "{}: design search, {} evaluations ({n} from the journal) in {seconds:.1} s: {}\n",
            self.study.name,
            n + c,
            dir.join("search.json").display()
        )
    }
}

/// The window scans and re-verifications from a finished search.
pub struct WindowStage {
    study: Study,
    spec: OptimiseSpec,
    task: WindowTask,
}

impl WindowStage {
    /// A window stage may start from `task` only if its search ran with
    /// this study and these settings.
    fn new(study: Study, spec: OptimiseSpec, task: WindowTask) -> Result<Self, Error> {
        plain(&spec)?;
        if task.fingerprint != fingerprint(&study, &spec) {
            return Err(Error::Input(format!(
                "the search (fingerprint {}) is of another study or settings than `{}` ({}): run the window stage with the study file and --set options the search ran with",
                task.fingerprint,
                study.name,
                fingerprint(&study, &spec)
            )));
        }
        Ok(WindowStage { study, spec, task })
    }

    fn designs(&self) -> Vec<crate::optimise::Design> {
        window_designs(&self.spec, &self.task.search.best_detail.design)
    }
}

impl Analysis for WindowStage {
    type Unit = Vec<PointOutcome>;
    type Output = OptimiseOutcome;

    fn kind(&self) -> &'static str {
        "optimise"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn estimate(&self) -> resources::Estimate {
        super::estimate(&self.study, &self.spec)
    }
    fn fingerprint(&self) -> String {
        fingerprint(&self.study, &(&self.spec, &self.task))
    }
    fn task(&self) -> serde_json::Value {
        serde_json::to_value(&self.task).expect("a search serialises")
    }
    /// Expected steps of each window design: its window's speeds.
    fn units(&self) -> Option<Units> {
        let (study, spec) = (&self.study, &self.spec);
        let costs = self
            .designs()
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
            .collect();
        Some(Units::in_order(costs))
    }
    fn unit_name(&self) -> &'static str {
        "window designs"
    }
    fn fits(&self, _: usize, record: &Self::Unit) -> bool {
        record.len() == self.spec.space.speeds
    }
    /// Each window design's points.
    fn compute(
        &self,
        todo: &[usize],
        on: &OnUnit<'_, Self::Unit>,
        progress: &dyn Progress,
    ) -> Vec<Self::Unit> {
        let designs = self.designs();
        progress.begin(todo.len() as u64, "designs");
        let out = todo
            .par_iter()
            .enumerate()
            .with_max_len(1)
            .filter_map(|(k, &i)| {
                if on.stopped() {
                    return None;
                }
                let p = design_points(&self.study.case, &self.spec.space, &designs[i]);
                progress.tick();
                on.done(k, &p);
                Some(p)
            })
            .collect();
        progress.end();
        out
    }
    /// The windows and every file from the window designs' points.
    fn write(
        &self,
        points: Vec<Self::Unit>,
        out: &Path,
        _: &Ctx<'_>,
    ) -> Result<OptimiseOutcome, Error> {
        let (study, spec, task) = (&self.study, &self.spec, &self.task);
        let best = &task.search.best_detail.design;
        let scores: Vec<Scored> = self
            .designs()
            .iter()
            .zip(&points)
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
    fn summary(&self, o: &OptimiseOutcome, dir: &Path, seconds: f64) -> String {
        plain_summary(&self.study, o, dir, seconds)
    }
}
