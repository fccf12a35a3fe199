//! # `boundaries`: design boundaries in two parameters
//!
//! The curves of folds, period doublings, Neimark–Sacker points and
//! grazings traced in two parameters from a one-parameter continuation's
//! special points, with their codimension-two points
//! ([`crate::sweep::boundaries`], [`crate::results::boundaries`]).

use super::{missing, no_shards, Kind};
use crate::app::cli::{
    key_overrides, kind_override, out_args, study_args, ArgSpec, Args, CommandSpec, ValueKind,
};
use crate::app::exec::{Analysis, Ctx, Runnable};
use crate::app::resources::{self, Estimate};
use crate::app::Error;
use crate::results::boundaries::{write_boundaries, BoundariesReport};
use crate::study::{Override, Study};
use crate::sweep::boundaries::{trace_boundaries, BoundariesSpec};
use std::path::Path;

/// The kind.
pub static KIND: Kind = Kind {
    name: "boundaries",
    models: super::ALL_MODELS,
    uses_initial: false,
    study_kinds: &["boundaries"],
    section: Some("boundaries"),
    command,
    overrides,
    check: |s| BoundariesSpec::from_study(s).map(|_| ()),
    prepare,
    from_shard: no_shards,
    report: &[&crate::report::sections::boundaries::BOUNDARIES],
};

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::text(
            "param",
            "First parameter: omega, rpm, damping, backlash (half, mm), total_backlash (um) or a dotted study key.",
        )
        .key("boundaries.param"),
        ArgSpec::float("from", "First parameter's range start.").key("boundaries.from"),
        ArgSpec::float("to", "First parameter's range end.").key("boundaries.to"),
        ArgSpec::text("second", "Second parameter (as --param).").key("boundaries.second"),
        ArgSpec::float("second-from", "Second parameter's range start.")
            .key("boundaries.second_from"),
        ArgSpec::float("second-to", "Second parameter's range end.").key("boundaries.second_to"),
        ArgSpec::new(
            "starts",
            ValueKind::Floats,
            "First-parameter values at which branches start (comma separated; default: the range start).",
        )
        .key("boundaries.starts"),
        ArgSpec::int("period", "Period n of the orbits started (mesh periods).")
            .key("boundaries.period"),
        ArgSpec::int("max-points", "Most points per curve and direction.")
            .key("boundaries.max_points"),
    ]);
    args.extend(out_args());
    CommandSpec {
        name: "boundaries",
        about: "Trace design boundaries in two parameters: the curves of folds, period doublings, Neimark-Sacker points and grazings, with their codimension-two points (cusps, resonances).",
        args,
    }
}

fn overrides(args: &Args) -> Result<Vec<Override>, crate::study::StudyError> {
    let mut o = vec![kind_override("boundaries")];
    o.extend(key_overrides(&command(), args));
    Ok(o)
}

fn prepare(study: Study, _: &Args) -> Result<Box<dyn Runnable>, Error> {
    let spec = BoundariesSpec::from_study(&study)?.ok_or_else(|| {
        missing(
            &study,
            "boundaries",
            "param, from, to, second, second_from, second_to",
        )
    })?;
    Ok(Box::new(Boundaries { study, spec }))
}

/// A boundary study.
pub struct Boundaries {
    study: Study,
    spec: BoundariesSpec,
}

impl Analysis for Boundaries {
    type Unit = ();
    type Output = BoundariesReport;

    fn kind(&self) -> &'static str {
        "boundaries"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn estimate(&self) -> Estimate {
        resources::boundaries(&self.study.case, &self.spec)
    }
    fn fingerprint(&self) -> String {
        crate::results::shard::fingerprint(&self.study, &self.spec)
    }
    /// The continuation, then the curves; fails only when no branch is
    /// found.
    fn write(&self, _: Vec<()>, out: &Path, ctx: &Ctx<'_>) -> Result<BoundariesReport, Error> {
        let (study, spec, progress) = (&self.study, &self.spec, ctx.progress);
        progress.begin(
            (2 + 2 * 4 * spec.follow.len()) as u64,
            "branches and curves",
        );
        let t0 = std::time::Instant::now();
        let traced = trace_boundaries(&study.case, spec, &|| progress.tick());
        progress.end();
        if traced.branches.is_empty() {
            return Err(Error::NoBranch {
                study: study.name.clone(),
                reasons: traced.notes,
            });
        }
        let report = BoundariesReport::new(study, spec, &traced, t0.elapsed().as_secs_f64());
        write_boundaries(out, study, &report, &traced)?;
        Ok(report)
    }
    fn summary(&self, c: &BoundariesReport, dir: &Path, _: f64) -> String {
        format!("{}\n  results in {}\n", c.human(), dir.display())
    }
}
