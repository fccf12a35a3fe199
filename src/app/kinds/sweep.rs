//! # `sweep`: one parameter over a grid
//!
//! Bifurcation diagram, LLE curve and regime intervals of one parameter
//! ([`crate::sweep`], [`crate::results::sweep`]). Its units: every point of
//! both directions when each starts fresh, every direction path when each
//! point continues from the last (a run-up stays whole).

use super::{all_failed, missing, Kind};
use crate::app::cli::{
    key_overrides, kind_override, out_args, shard_args, study_args, ArgSpec, Args, CommandSpec,
    ValueKind,
};
use crate::app::exec::{Analysis, Ctx, OnUnit, Runnable, SlurmStages, Units};
use crate::app::resources::{self, Estimate};
use crate::app::Error;
use crate::progress::Progress;
use crate::results::sweep::{write_sweep, SweepSummary};
use crate::study::{Override, Study, StudyError};
use crate::sweep::{runs_from_units, sweep_units, PointOutcome, SweepSpec};
use rayon::prelude::*;
use std::path::Path;

/// The kind.
pub static KIND: Kind = Kind {
    name: "sweep",
    models: super::ALL_MODELS,
    uses_initial: true,
    study_kinds: &["sweep"],
    section: Some("sweep"),
    command,
    overrides,
    check: |s| SweepSpec::from_study(s).map(|_| ()),
    prepare,
    from_shard: |study, _| prepare(study, &Args::new()),
    report: &[&crate::report::parts::SWEEP],
};

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::text(
            "param",
            "Parameter: omega, rpm, damping, backlash (half, mm), total_backlash (um) or a dotted study key.",
        )
        .key("sweep.param"),
        ArgSpec::float("from", "First value.").key("sweep.from"),
        ArgSpec::float("to", "Last value.").key("sweep.to"),
        ArgSpec::int("points", "Number of values (default 100).").key("sweep.points"),
        ArgSpec::new("spacing", ValueKind::Choice(&["lin", "log"]), "Grid spacing.")
            .key("sweep.spacing"),
        ArgSpec::new(
            "direction",
            ValueKind::Choice(&["up", "down", "both"]),
            "Sweep direction.",
        )
        .key("sweep.direction"),
        ArgSpec::new(
            "start",
            ValueKind::Choice(&["continue", "fresh"]),
            "Start of each point: from the previous point (run-up) or fresh.",
        )
        .key("sweep.start"),
    ]);
    args.extend(shard_args(
        "Compute only shard K of N (fresh points balanced by expected cost, continued directions whole) into OUT/shard-K-of-N.json.",
        "Skip the points (fresh) or directions (continued) an interrupted run or shard has journalled.",
    ));
    args.extend(out_args());
    CommandSpec {
        name: "sweep",
        about: "Sweep one parameter: bifurcation diagram, LLE curve, regime intervals.",
        args,
    }
}

fn overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    let mut o = vec![kind_override("sweep")];
    o.extend(key_overrides(&command(), args));
    Ok(o)
}

fn prepare(study: Study, _: &Args) -> Result<Box<dyn Runnable>, Error> {
    let spec = SweepSpec::from_study(&study)?
        .ok_or_else(|| missing(&study, "sweep", "param, from, to, points"))?;
    Ok(Box::new(Sweep { study, spec }))
}

/// A sweep of one parameter.
pub struct Sweep {
    study: Study,
    spec: SweepSpec,
}

impl Analysis for Sweep {
    type Unit = Vec<PointOutcome>;
    type Output = SweepSummary;

    fn kind(&self) -> &'static str {
        "sweep"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn estimate(&self) -> Estimate {
        resources::sweep(&self.study.case, &self.spec)
    }
    fn memory_what(&self) -> &'static str {
        "sweep"
    }
    fn fingerprint(&self) -> String {
        crate::results::shard::fingerprint(&self.study, &self.spec)
    }
    fn units(&self) -> Option<Units> {
        Some(Units::in_order(resources::sweep_unit_costs(
            &self.study.case,
            &self.spec,
        )))
    }
    fn fits(&self, unit: usize, record: &Self::Unit) -> bool {
        let u = sweep_units(&self.spec);
        let len = if u[unit].1.is_some() {
            1
        } else {
            self.spec.axis.points
        };
        record.len() == len
    }
    fn compute(
        &self,
        todo: &[usize],
        on: &OnUnit<'_, Self::Unit>,
        progress: &dyn Progress,
    ) -> Vec<Self::Unit> {
        let all = sweep_units(&self.spec);
        let units: Vec<(usize, Option<usize>)> = todo.iter().map(|&u| all[u]).collect();
        let points: usize = units
            .iter()
            .map(|u| {
                if u.1.is_some() {
                    1
                } else {
                    self.spec.axis.points
                }
            })
            .sum();
        progress.begin(points as u64, "points");
        // One unit at a time, so that units not yet started are skipped
        // once `on` stops the run (a unit's points are the same either way).
        let cells = units
            .par_iter()
            .enumerate()
            .with_max_len(1)
            .filter_map(|(k, u)| {
                if on.stopped() {
                    return None;
                }
                crate::sweep::sweep_units_run(
                    &self.study.case,
                    &self.spec,
                    std::slice::from_ref(u),
                    &|| progress.tick(),
                    &|_, c| on.done(k, &c.to_vec()),
                )
                .pop()
            })
            .collect();
        progress.end();
        cells
    }
    fn write(
        &self,
        cells: Vec<Self::Unit>,
        dir: &Path,
        _: &Ctx<'_>,
    ) -> Result<SweepSummary, Error> {
        let runs = runs_from_units(&self.spec, cells.into_iter().enumerate());
        if let Some(e) = all_failed(runs.iter().flat_map(|r| r.points.iter())) {
            return Err(e);
        }
        Ok(write_sweep(dir, &self.study, &self.spec, &runs)?)
    }
    fn summary(&self, s: &SweepSummary, dir: &Path, seconds: f64) -> String {
        format!(
            "{}  {} points in {seconds:.1} s, {:.2e} integration steps; results in {}\n",
            s.human(),
            s.sweep.size(),
            s.total_steps as f64,
            dir.display()
        )
    }
    fn slurm(&self, _: &Path) -> Option<SlurmStages> {
        Some(SlurmStages {
            command: "sweep",
            extra: vec![],
            pre: None,
        })
    }
}
