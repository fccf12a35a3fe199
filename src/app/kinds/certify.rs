//! # `certify`: one robust design on the full grid
//!
//! The re-verification of a robust design study as a run of its own: every
//! scenario (band samples x uncertain values, Monte Carlo samples
//! included) x every start x every speed. Its units: the scenarios. The task
//! (design and factor) comes from the options and is recorded in shard
//! files.

use super::{no_check, Kind};
use crate::app::cli::{
    kind_override, option_error, out_args, shard_args, study_args, ArgSpec, Args, CommandSpec,
    ValueKind,
};
use crate::app::exec::{Analysis, Ctx, OnUnit, Runnable, Units};
use crate::app::resources::{self, Estimate};
use crate::app::Error;
use crate::optimise::robust::{
    run_scenario, scenario_case, score_runs, speed_verdicts, CertifyTask, RobustDesign, RobustPlan,
};
use crate::optimise::{OptimiseSpec, Status};
use crate::progress::Progress;
use crate::results::robust::{certify_answer, write_certify, CertifyReport, SpeedVerdict};
use crate::results::shard::fingerprint;
use crate::study::{Knob, Study, StudyError};
use crate::sweep::{PointFailure, PointOutcome};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The kind.
pub static KIND: Kind = Kind {
    name: "certify",
    models: super::ALL_MODELS,
    uses_initial: false,
    study_kinds: &[],
    section: None,
    command,
    overrides: |_| Ok(vec![kind_override("optimise")]),
    check: no_check,
    prepare,
    from_shard,
    report: &[&crate::report::parts::CERTIFY],
};

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::new(
            "design",
            ValueKind::Texts,
            "Band centre (or value) of a design variable, NAME=VALUE in the key's unit (default: the study's value); repeat per variable.",
        )
        .value_name("NAME=VALUE"),
        ArgSpec::new(
            "width",
            ValueKind::Texts,
            "Band width of a band variable, NAME=VALUE (default: its least width).",
        )
        .value_name("NAME=VALUE"),
        ArgSpec::int(
            "factor",
            "Multiplier of the speeds and uncertain samples; from 2 the starts are doubled too (default 2, the robust study's re-verification).",
        ),
    ]);
    args.extend(shard_args(
        "Compute only shard K of N (scenarios balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.",
        "Skip the scenarios an interrupted run or shard has journalled.",
    ));
    args.extend(out_args());
    CommandSpec {
        name: "certify",
        about: "Certify one design of a robust study on the full grid: every case of band and uncertain values (Monte Carlo samples included) x every start x every speed.",
        args,
    }
}

/// The optimise settings of a robust design study, or why not.
fn robust_spec(study: &Study) -> Result<OptimiseSpec, Error> {
    let spec = OptimiseSpec::from_study(study)?.ok_or_else(|| {
        super::missing(
            study,
            "optimise",
            "speed_range_rpm and [[optimise.variable]] entries",
        )
    })?;
    if spec.robust.is_none() {
        return Err(Error::Study(option_error(
            "certify",
            format!(
                "{} is not a robust design study: give a band (`width`) or [[optimise.uncertain]] and [optimise.robust]",
                study.file
            ),
        )));
    }
    Ok(spec)
}

/// The design and factor of `gearchaos certify` from its options: every
/// variable at the study's value (bands of their least width) unless set.
fn certify_task(
    study: &Study,
    spec: &OptimiseSpec,
    args: &Args,
) -> Result<CertifyTask, StudyError> {
    let vars = &spec.space.vars;
    let names = vars.iter().map(|v| v.key()).collect::<Vec<_>>().join(", ");
    let mut d = RobustDesign {
        centres: crate::optimise::nominal_values(&study.case, &spec.space),
        widths: vars
            .iter()
            .map(|v| v.band.map_or(0.0, |b| b.width_min))
            .collect(),
    };
    let find = |option: &str, item: &str| -> Result<(usize, f64), StudyError> {
        let (name, value) = item.split_once('=').ok_or_else(|| {
            option_error(
                option,
                format!("`{item}` must be NAME=VALUE (variables: {names})"),
            )
        })?;
        let key = Knob::resolve(name.trim(), &study.case)
            .map(|k| k.name().to_string())
            .unwrap_or_else(|_| name.trim().to_string());
        let i = vars.iter().position(|v| v.key() == key).ok_or_else(|| {
            option_error(
                option,
                format!("`{name}` is not a design variable of this study (variables: {names})"),
            )
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| option_error(option, format!("`{value}` is not a finite number")))?;
        Ok((i, v))
    };
    let mut seen: Vec<(&str, usize)> = vec![];
    let mut once = |option: &'static str, i: usize, item: &str| {
        if seen.contains(&(option, i)) {
            return Err(option_error(
                option,
                format!(
                    "`{item}`: {} is given twice; give each variable once",
                    vars[i].key()
                ),
            ));
        }
        seen.push((option, i));
        Ok(())
    };
    for item in args.texts("design") {
        let (i, v) = find("--design", item)?;
        once("--design", i, item)?;
        let var = &vars[i];
        // The search box (raised by the study's minimum-backlash constraint):
        // a design the study does not allow is not certified.
        if !(var.min..=var.max).contains(&v) {
            return Err(option_error(
                "--design",
                format!(
                    "`{item}` is outside the study's design box; accepted: {} <= {} <= {} (the optimise bounds, with the study's constraints)",
                    var.min,
                    var.key(),
                    var.max
                ),
            ));
        }
        d.centres[i] = v;
    }
    for item in args.texts("width") {
        let (i, v) = find("--width", item)?;
        once("--width", i, item)?;
        let Some(band) = vars[i].band else {
            return Err(option_error(
                "--width",
                format!("`{item}`: accepted only for a band variable (one with `width`)"),
            ));
        };
        if !(band.width_min..=band.width_max).contains(&v) {
            return Err(option_error(
                "--width",
                format!(
                    "`{item}`: accepted: {} <= width <= {} (the study's band widths)",
                    band.width_min, band.width_max
                ),
            ));
        }
        d.widths[i] = v;
    }
    let factor = args.int("factor").unwrap_or(2);
    if !(1..=16).contains(&factor) {
        return Err(option_error(
            "--factor",
            format!("{factor}; accepted: whole number 1 <= factor <= 16"),
        ));
    }
    Ok(CertifyTask {
        design: d,
        factor: factor as usize,
    })
}

fn prepare(study: Study, args: &Args) -> Result<Box<dyn Runnable>, Error> {
    let spec = robust_spec(&study)?;
    let task = certify_task(&study, &spec, args)?;
    Ok(Box::new(Certify::new(study, spec, task)?))
}

fn from_shard(study: Study, task: &serde_json::Value) -> Result<Box<dyn Runnable>, Error> {
    let spec = robust_spec(&study)?;
    let task: CertifyTask = serde_json::from_value(task.clone())
        .map_err(|e| Error::Input(format!("a certification shard without its task: {e}")))?;
    Ok(Box::new(Certify::new(study, spec, task)?))
}

/// A certification of one design.
pub struct Certify {
    study: Study,
    spec: OptimiseSpec,
    task: CertifyTask,
    plan: RobustPlan,
}

impl Certify {
    fn new(study: Study, spec: OptimiseSpec, task: CertifyTask) -> Result<Self, Error> {
        let plan = plan(&spec, &task)?;
        Ok(Certify {
            study,
            spec,
            task,
            plan,
        })
    }
}

impl Analysis for Certify {
    type Unit = Vec<PointOutcome>;
    type Output = CertifyReport;

    fn kind(&self) -> &'static str {
        "certify"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn default_out(&self) -> PathBuf {
        Path::new("results").join(format!(
            "{}-certify",
            crate::app::folder_name(&self.study.name)
        ))
    }
    fn estimate(&self) -> Estimate {
        let costs = scenario_costs(&self.study, &self.spec, &self.plan);
        Estimate {
            memory_bytes: 1e6 + (costs.len() * self.plan.outcomes_per_scenario()) as f64 * 2e3,
            steps: costs.iter().sum(),
        }
    }
    fn fingerprint(&self) -> String {
        certify_fingerprint(&self.study, &self.spec, &self.task)
    }
    fn task(&self) -> serde_json::Value {
        serde_json::to_value(&self.task).expect("a certification task serialises")
    }
    fn units(&self) -> Option<Units> {
        Some(Units::in_order(scenario_costs(
            &self.study,
            &self.spec,
            &self.plan,
        )))
    }
    fn unit_name(&self) -> &'static str {
        "scenarios"
    }
    fn fits(&self, _: usize, record: &Self::Unit) -> bool {
        record.len() == self.plan.outcomes_per_scenario()
    }
    fn compute(
        &self,
        todo: &[usize],
        on: &OnUnit<'_, Self::Unit>,
        progress: &dyn Progress,
    ) -> Vec<Self::Unit> {
        compute(&self.study, &self.spec, &self.plan, todo, on, progress)
    }
    fn write(&self, per: Vec<Self::Unit>, dir: &Path, _: &Ctx<'_>) -> Result<CertifyReport, Error> {
        write(&self.study, &self.spec, &self.task, &self.plan, &per, dir)
    }
    fn summary(&self, r: &CertifyReport, dir: &Path, seconds: f64) -> String {
        format!(
            "{}: {}\n  {} point analyses in {seconds:.1} s; results in {}\n",
            r.study,
            r.answer,
            r.score.analyses,
            dir.display()
        )
    }
}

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
    on: &OnUnit<'_, Vec<PointOutcome>>,
    progress: &dyn Progress,
) -> Vec<Vec<PointOutcome>> {
    let r = robust_of(spec).expect("checked by the plan");
    progress.begin(todo.len() as u64, "scenarios");
    let out = todo
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .filter_map(|(k, &s)| {
            if on.stopped() {
                return None;
            }
            let o = run_scenario(&study.case, &spec.space.vars, r, p, s);
            progress.tick();
            on.done(k, &o);
            Some(o)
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
            .find_map(|o| o.as_ref().err().map(PointFailure::to_string))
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
