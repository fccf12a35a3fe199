//! # `basins`: coexisting attractors and their basins
//!
//! Many starts at one operating point (equilibrium, kicks, seeded random
//! states, run-up and run-down continuations), grouped into attractors with
//! basin fractions; or the same starts at every point of a scan
//! ([`crate::sweep::basins`], [`crate::results::basins`]). Its units: the
//! starts of the point, or the points of the scan. The task (starts, seed,
//! axes, load limit) comes from the options and is recorded in shard files.

use super::{no_check, speed_overrides, Kind};
use crate::app::cli::{
    kind_override, option_error, out_args, parse_axis, shard_args, study_args, ArgSpec, Args,
    CommandSpec,
};
use crate::app::exec::{Analysis, Ctx, OnUnit, Runnable, Units};
use crate::app::resources::{self, Estimate};
use crate::app::Error;
use crate::progress::Progress;
use crate::results::basins::{
    write_basin_scan, write_basins, BasinScanSummary, BasinSummary, ScanRecord,
};
use crate::results::shard::fingerprint;
use crate::study::{Case, Knob, KnobError, Override, Study, StudyError};
use crate::sweep::basins::{
    assemble_basins, basin_jobs, run_basin_job, scan_case, scan_points, BasinSpec, BasinTask,
    ScanAxis, ScanPoint,
};
use crate::sweep::PointOutcome;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The kind.
pub static KIND: Kind = Kind {
    name: "basins",
    models: super::ALL_MODELS,
    uses_initial: false,
    study_kinds: &[],
    section: None,
    command,
    overrides,
    check: no_check,
    prepare,
    from_shard,
    report: &[],
};

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::float(
            "omega",
            "Mesh frequency ratio Omega = w_h / w_n (overrides the study).",
        ),
        ArgSpec::float("rpm", "Pinion speed in rpm (overrides the study)."),
        ArgSpec::int(
            "starts",
            "Seeded random starts in the box around the equilibrium (default 32).",
        ),
        ArgSpec::int(
            "seed",
            "Seed of the random starts, 0 <= seed <= 9223372036854775807 (default 1).",
        ),
        ArgSpec::flag(
            "no-neighbours",
            "Skip the continuation starts from the neighbouring speeds.",
        ),
        ArgSpec::text(
            "x",
            "Scan instead of one point: NAME:FROM:TO:POINTS (e.g. rpm:2000:6000:9).",
        ),
        ArgSpec::text(
            "y",
            "Second scan axis (a map), NAME:FROM:TO:POINTS (e.g. total_backlash:200:600:5).",
        ),
        ArgSpec::float(
            "max-dynamic-factor",
            "Dynamic factor above which a periodic attractor counts as bad (a rated study's attractors are also judged by the ISO 6336 rating's allowable dynamic factor).",
        ),
    ]);
    args.extend(shard_args(
        "Compute only shard K of N (starts of the point, or points of the scan, balanced by expected cost) into OUT/shard-K-of-N.json; `merge` joins them.",
        "Skip the starts (or scan points) an interrupted run or shard has journalled.",
    ));
    args.extend(out_args());
    CommandSpec {
        name: "basins",
        about: "Coexisting attractors at one operating point: many starts, their attractors and basin fractions.",
        args,
    }
}

fn overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    let mut o = vec![kind_override("simulate")];
    o.extend(speed_overrides(args)?);
    Ok(o)
}

/// A scan axis `NAME:FROM:TO:POINTS` of the basins command, checked
/// against the case: the knob and its values.
fn scan_axis(case: &Case, option: &str, spec: &str) -> Result<(Knob, Vec<f64>), StudyError> {
    let (name, from, to, n) = parse_axis(option, spec, "rpm:2000:6000:9")?;
    let knob = Knob::resolve(&name, case).map_err(|m| option_error(option, m.to_string()))?;
    if !(from.is_finite() && to.is_finite() && (1..=10_000).contains(&n)) {
        return Err(option_error(
            option,
            format!("`{spec}`: accepted finite FROM and TO and 1 <= POINTS <= 10000"),
        ));
    }
    let values = if n == 1 {
        vec![from]
    } else {
        crate::grid::linspace(from, to, n as usize)
    };
    for v in [from, to] {
        knob.apply(case, v)
            .map_err(|e| option_error(option, format!("{} = {v}: {e}", knob.name())))?;
    }
    Ok((knob, values))
}

/// The basin task of the command's options.
fn task_of(study: &Study, args: &Args) -> Result<BasinTask, StudyError> {
    let mut spec = BasinSpec::default();
    if let Some(n) = args.int("starts") {
        if !(0..=100_000).contains(&n) {
            return Err(option_error(
                "--starts",
                format!("{n} random starts; accepted: whole number 0 <= starts <= 100000"),
            ));
        }
        spec.random_starts = n as usize;
    }
    if let Some(s) = args.int("seed") {
        if s < 0 {
            return Err(option_error(
                "--seed",
                format!("{s}; accepted: a whole number 0 <= seed <= {}", i64::MAX),
            ));
        }
        spec.seed = s as u64;
    }
    spec.neighbours = !args.flag("no-neighbours");
    let limit = args.float("max-dynamic-factor");
    if let Some(l) = limit {
        if !(l.is_finite() && l > 0.0) {
            return Err(option_error(
                "--max-dynamic-factor",
                format!("{l}; accepted: a dynamic factor > 0"),
            ));
        }
    }
    let (x, y) = (args.text("x"), args.text("y"));
    if y.is_some() && x.is_none() {
        return Err(option_error("--y", "a second scan axis needs --x".into()));
    }
    let mut task = BasinTask {
        spec,
        x: None,
        y: None,
        load_limit: limit,
    };
    if let Some(xs) = x {
        let ax = scan_axis(&study.case, "--x", xs)?;
        let ay = y.map(|ys| scan_axis(&study.case, "--y", ys)).transpose()?;
        if ay
            .as_ref()
            .is_some_and(|ay| crate::sweep::spec::same_quantity(&ax.0, &ay.0))
        {
            return Err(option_error(
                "--y",
                format!(
                    "`{}` and `{}` move the same quantity; a scan needs two different parameters",
                    ax.0.name(),
                    ay.as_ref().map_or("", |a| a.0.name())
                ),
            ));
        }
        let speed_axis = ax.0.is_speed() || ay.as_ref().is_some_and(|a| a.0.is_speed());
        if speed_axis {
            for opt in ["omega", "rpm"] {
                if args.float(opt).is_some() {
                    return Err(option_error(
                        &format!("--{opt}"),
                        "the scan moves the speed, so a fixed speed would be ignored; give the speed range in --x or --y, or drop this option".into(),
                    ));
                }
            }
        }
        let axis = |a: (Knob, Vec<f64>)| ScanAxis {
            param: a.0.name().to_string(),
            values: a.1,
        };
        task.x = Some(axis(ax));
        task.y = ay.map(axis);
    }
    Ok(task)
}

fn prepare(study: Study, args: &Args) -> Result<Box<dyn Runnable>, Error> {
    let task = task_of(&study, args)?;
    Ok(Box::new(Basins::new(study, task)?))
}

fn from_shard(study: Study, task: &serde_json::Value) -> Result<Box<dyn Runnable>, Error> {
    let task: BasinTask = serde_json::from_value(task.clone())
        .map_err(|e| Error::Input(format!("a basin shard without its task: {e}")))?;
    Ok(Box::new(Basins::new(study, task)?))
}

/// What a basin run wrote.
#[derive(Debug, Clone)]
pub enum BasinOutcome {
    /// One operating point (`basins.json`).
    Point(Box<BasinSummary>),
    /// A scan (`basin_scan.json`).
    Scan(Box<BasinScanSummary>),
}

/// A basin study: the task with its knobs resolved on the study.
pub struct Basins {
    study: Study,
    task: BasinTask,
    r: Resolved,
}

impl Basins {
    fn new(study: Study, task: BasinTask) -> Result<Self, Error> {
        let r = resolve(&study, &task)?;
        Ok(Basins { study, task, r })
    }
}

impl Analysis for Basins {
    type Unit = Vec<PointOutcome>;
    type Output = BasinOutcome;

    fn kind(&self) -> &'static str {
        "basins"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn default_out(&self) -> PathBuf {
        Path::new("results").join(format!(
            "{}-basins",
            crate::app::folder_name(&self.study.name)
        ))
    }
    fn estimate(&self) -> Estimate {
        let costs = unit_costs(&self.study, &self.task, &self.r);
        Estimate {
            memory_bytes: 1e6 + costs.len() as f64 * 4e3,
            steps: costs.iter().sum(),
        }
    }
    fn fingerprint(&self) -> String {
        fingerprint(&self.study, &self.task)
    }
    fn task(&self) -> serde_json::Value {
        serde_json::to_value(&self.task).expect("a basin task serialises")
    }
    fn units(&self) -> Option<Units> {
        Some(Units::in_order(unit_costs(
            &self.study,
            &self.task,
            &self.r,
        )))
    }
    fn fits(&self, _: usize, record: &Self::Unit) -> bool {
        // A start is one outcome; a scan point has one per start (none
        // where it cannot be set up).
        self.r.x.is_some() || record.len() == 1
    }
    fn compute(
        &self,
        todo: &[usize],
        on: &OnUnit<'_, Self::Unit>,
        progress: &dyn Progress,
    ) -> Vec<Self::Unit> {
        progress.begin(
            todo.len() as u64,
            if self.r.x.is_some() {
                "points"
            } else {
                "starts"
            },
        );
        let c = compute(
            &self.study,
            &self.task,
            &self.r,
            todo,
            &|| progress.tick(),
            on,
        );
        progress.end();
        c
    }
    fn write(
        &self,
        cells: Vec<Self::Unit>,
        dir: &Path,
        _: &Ctx<'_>,
    ) -> Result<BasinOutcome, Error> {
        write(&self.study, &self.task, &self.r, cells, dir)
    }
    fn summary(&self, o: &BasinOutcome, dir: &Path, seconds: f64) -> String {
        summary(o, self.task.load_limit, dir, seconds)
    }
}

/// The attractors of a basin study as text.
fn basins_text(s: &BasinSummary) -> String {
    let b = &s.basins;
    let mut t = format!(
        "{}: {} attractor(s) at Omega = {:.5}{}\n",
        s.study,
        b.attractors.len(),
        b.omega,
        b.rpm.map(|r| format!(" ({r:.0} rpm)")).unwrap_or_default()
    );
    for (i, a) in b.attractors.iter().enumerate() {
        t.push_str(&format!(
            "  {}. {:<15} basin {:5.1} % ({} starts), dyn. factor {}, LLE {}, reached from {}\n",
            i + 1,
            a.class.to_string(),
            100.0 * a.fraction,
            a.starts,
            a.dynamic_factor
                .map(|d| format!("{d:.2}"))
                .unwrap_or("-".into()),
            a.lle.map(|l| format!("{l:+.4}")).unwrap_or("-".into()),
            a.reached_from.join(", ")
        ));
    }
    let rated = s
        .basins
        .attractors
        .iter()
        .filter_map(|a| a.allowable_dynamic_factor)
        .reduce(f64::min);
    let over: Vec<String> = s
        .load_limit
        .map(|l| format!("dynamic factor > {l}"))
        .into_iter()
        .chain(
            rated.map(|a| format!("above the ISO 6336 rating's allowable dynamic factor {a:.3}")),
        )
        .collect();
    t.push_str(&format!(
        "  share of starts on non-periodic{} attractors: {:.1} %\n",
        if over.is_empty() {
            String::new()
        } else {
            format!(" or overloaded ({})", over.join("; "))
        },
        100.0 * s.bad_basin_fraction
    ));
    t
}

/// The console summary of a basin run.
fn summary(o: &BasinOutcome, limit: Option<f64>, dir: &Path, seconds: f64) -> String {
    match o {
        BasinOutcome::Scan(s) => {
            let worst = s
                .points
                .iter()
                .filter_map(|p| p.found().map(|b| (p, b.bad_fraction(limit))))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            format!(
                "{}: basin scan of {} points{}\n  {seconds:.1} s; results in {}\n",
                s.study,
                s.points.len(),
                worst
                    .map(|(p, f)| format!(
                        "; largest bad basin fraction {:.1} % at {} = {}{}",
                        100.0 * f,
                        s.x_param,
                        p.x,
                        p.y.map(|v| format!(", {} = {v}", s.y_param.clone().unwrap_or_default()))
                            .unwrap_or_default()
                    ))
                    .unwrap_or_default(),
                dir.display()
            )
        }
        BasinOutcome::Point(s) => format!(
            "{}  {} starts in {seconds:.1} s; results in {}\n",
            basins_text(s),
            s.basins.starts.len(),
            dir.display()
        ),
    }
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
    fn cases(&self, study: &Study) -> Vec<Result<Case, KnobError>> {
        match self.axes() {
            Some(axes) => scan_points(axes)
                .into_iter()
                .map(|at| scan_case(&study.case, axes, at))
                .collect(),
            None => vec![Ok(study.case.clone())],
        }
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
    on: &OnUnit<'_, Vec<PointOutcome>>,
) -> Vec<Vec<PointOutcome>> {
    let cases = r.axes().map(|_| r.cases(study));
    let jobs = basin_jobs(&study.case, &task.spec);
    units
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .filter_map(|(k, &u)| {
            if on.stopped() {
                return None;
            }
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
            on.done(k, &out);
            Some(out)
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
                        first: first.to_string(),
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
                points: points.iter().map(ScanRecord::of).collect(),
                parameters: crate::results::ParameterRecord::of(study),
            };
            let yl = y.map(|y| y.0.label());
            write_basin_scan(out, study, &summary, &x.0.label(), yl.as_deref())?;
            Ok(BasinOutcome::Scan(Box::new(summary)))
        }
    }
}
