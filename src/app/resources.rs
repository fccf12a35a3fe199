//! # Resource bounds, checked before work starts
//!
//! Owns the estimate of what a job will hold in memory and how many
//! integration steps it will take, from the validated study alone (the grid
//! and transient rules of every point), so that a run that cannot fit is
//! refused with a clear error before it starts, and a long one is announced.
//!
//! Memory counted: per operating point of a sweep or map the Poincaré
//! points kept for `bifurcation.csv` (up to `record_periods_max`, 16 bytes
//! each, and about 60 bytes of CSV text each) and a few hundred bytes of
//! record; for `simulate` the time history (`record_periods x samples per
//! period` samples of 88 bytes, and about 230 bytes of CSV text each) and the
//! Poincaré points (80 bytes each). Steps counted: the transient and the
//! longest record of every point, doubled with the tangent, as an upper
//! bound (shooting usually needs far fewer).

use crate::analysis::plan;
use crate::study::case_model;
use crate::study::Case;
use crate::study::Knob;
use crate::sweep::{direction_paths, MapSpec, SweepSpec};

/// What a job needs, at most.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// Peak memory of the results held, bytes.
    pub memory_bytes: f64,
    /// Integration steps (an upper bound).
    pub steps: f64,
}

impl Estimate {
    fn add(&mut self, o: Estimate) {
        self.memory_bytes += o.memory_bytes;
        self.steps += o.steps;
    }
}

/// Steps and kept Poincaré points of one operating point.
fn point(case: &Case) -> (f64, f64, f64) {
    let s = &case.solver;
    let p = plan(&case_model::modes(case), case.omega, s);
    let record = s.record_periods_max.max(s.record_periods) as f64;
    let tangent = if s.lyapunov { 2.0 } else { 1.0 };
    let steps = (p.transient_periods as f64 + record) * p.steps_per_period as f64 * tangent;
    (steps, record, p.samples_per_period as f64)
}

/// One simulated point with its time history.
pub fn simulate(case: &Case) -> Estimate {
    let (steps, record, samples) = point(case);
    let history = case.solver.record_periods as f64 * samples;
    Estimate {
        memory_bytes: history * (88.0 + 230.0) + record * 80.0,
        steps,
    }
}

/// A point of a sweep or map at `v` of `knob` (the base case when `v` is
/// invalid: the sweep records it as failed).
fn sweep_point(case: &Case, knob: Knob, v: f64) -> Estimate {
    let c = knob.apply(case, v).unwrap_or_else(|_| case.clone());
    let (steps, record, _) = point(&c);
    Estimate {
        memory_bytes: 400.0 + record * (16.0 + 60.0),
        steps,
    }
}

/// Points sampled along an axis for the estimate (the ends and between).
fn sample(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    let k = n.min(16);
    (0..k)
        .map(|i| values[if k == 1 { 0 } else { i * (n - 1) / (k - 1) }])
        .collect()
}

/// Mean over sampled values, scaled to all `count` points.
fn scaled(count: usize, values: &[f64], each: impl Fn(f64) -> Estimate) -> Estimate {
    let s = sample(values);
    let mut total = Estimate::default();
    for v in &s {
        total.add(each(*v));
    }
    let f = count as f64 / s.len().max(1) as f64;
    Estimate {
        memory_bytes: total.memory_bytes * f,
        steps: total.steps * f,
    }
}

/// A calibration: every evaluation of the budget, the study's own values
/// and the sensitivity steps, each the regime table's samples and the
/// steady points; the history of every evaluation held.
pub fn calibrate(case: &Case, spec: &crate::calibrate::CalibrateSpec) -> Estimate {
    let n = spec.samples_per_interval;
    let mut one = Estimate::default();
    let mut speeds: Vec<f64> = spec.points.iter().map(|p| p.omega).collect();
    for r in &spec.regimes {
        speeds.extend(
            (0..n)
                .map(|j| r.from_omega + (j as f64 + 0.5) / n as f64 * (r.to_omega - r.from_omega)),
        );
    }
    let tracks = spec.campbell.as_ref().map_or(0, |c| c.rows.len());
    speeds.extend(
        spec.campbell
            .iter()
            .flat_map(|c| c.rows.iter().map(|r| r.omega)),
    );
    for w in speeds {
        one.add(sweep_point(case, Knob::Omega, w));
    }
    let runs = (spec.search.budget + 1 + 2 * spec.unknowns.len()) as f64;
    let record = 400.0 + 120.0 * (spec.regimes.len() * n + spec.points.len() + tracks) as f64;
    Estimate {
        memory_bytes: one.memory_bytes + runs * record,
        steps: runs * one.steps,
    }
}

/// A sweep.
pub fn sweep(case: &Case, spec: &SweepSpec) -> Estimate {
    let mut e = Estimate::default();
    for (_, values) in direction_paths(spec) {
        e.add(scaled(values.len(), &values, |v| {
            sweep_point(case, spec.axis.param, v)
        }));
    }
    e
}

/// A map (the y values sampled, each row's x values sampled).
pub fn map(case: &Case, spec: &MapSpec) -> Estimate {
    let xs = spec.x.values();
    let ys = spec.y.values();
    let per_row = |y: f64| {
        let row = spec.y.param.apply(case, y).unwrap_or_else(|_| case.clone());
        scaled(xs.len(), &xs, |x| sweep_point(&row, spec.x.param, x))
    };
    let mut e = scaled(ys.len(), &ys, per_row);
    // The cell table itself.
    e.memory_bytes += (xs.len() * ys.len()) as f64 * 200.0;
    // A 3-D map: the slices one after another (the memory of one slice
    // held at a time, plus the combined table).
    if let Some(z) = &spec.z {
        e.steps *= z.points as f64;
        e.memory_bytes += (xs.len() * ys.len() * z.points) as f64 * 200.0;
    }
    e
}

/// Expected integration steps of one operating point: the cost model of
/// shard balancing. The motion a point turns out to have sets most of its
/// cost (a non-periodic record costs several times a shooting verdict) and
/// is not known before the run, so the model counts the periods every
/// point integrates plus half the long record: with shooting (the default)
/// the settling `min(settle_periods, n_tr)`, about four Newton iterations
/// of the orbit with its `DIM + 1` tangent directions, and half of the
/// second settle and the record (with its tangent); with the long-run
/// method the transient and the record. Periods times the point's steps per
/// mesh period, which is what varies from point to point (a low speed
/// takes more steps per period). The bench `benches/shard_overhead.py`
/// measures it against the shard times.
pub fn expected_steps(case: &Case) -> f64 {
    let s = &case.solver;
    let p = plan(&modes_of(case), case.omega, s);
    let tangent = if s.lyapunov { 2.0 } else { 1.0 };
    let record = s.record_periods as f64 * tangent;
    let periods = match s.method {
        crate::analysis::Method::Shooting => {
            let settle = s.settle_periods.min(p.transient_periods) as f64;
            let shooting = 4.0 * (case.model.dim() + 1) as f64;
            settle + shooting + 0.5 * (settle + record)
        }
        crate::analysis::Method::LongRun => p.transient_periods as f64 + record,
    };
    periods * p.steps_per_period as f64
}

/// The modes of the pair (they do not depend on the speed), remembered
/// for the last parameters seen on this thread: a cost model evaluates a
/// whole row of speeds of one pair, and the eigenvalues are most of its
/// cost.
fn modes_of(case: &Case) -> crate::model::Modes {
    use crate::model::{Groups, ModelKind, Modes};
    use std::cell::RefCell;
    thread_local! {
        static LAST: RefCell<Option<(ModelKind, Groups, Modes)>> = const { RefCell::new(None) };
    }
    LAST.with(|last| {
        let mut last = last.borrow_mut();
        match &*last {
            Some((k, g, m)) if *k == case.model && *g == case.groups => m.clone(),
            _ => {
                let m = case_model::modes_at(case, 1.0);
                *last = Some((case.model, case.groups.clone(), m.clone()));
                m
            }
        }
    })
}

/// [`expected_steps`] at `v` of `knob` (0 where the value is invalid: the
/// point fails at once).
fn expected_at(case: &Case, knob: Knob, v: f64) -> f64 {
    knob.apply(case, v).map_or(0.0, |c| expected_steps(&c))
}

/// Expected steps of each unit of a map ([`crate::sweep::map_units`]; slice
/// `z` of a unit on `slices[z]`): a fresh cell, or every cell of a
/// continued row.
pub fn map_unit_costs(slices: &[Case], spec: &MapSpec) -> Vec<f64> {
    let xs = spec.x.values();
    let ys = spec.y.values();
    crate::sweep::map_units(spec, slices.len())
        .into_iter()
        .map(|u| match spec.y.param.apply(&slices[u.z], ys[u.row]) {
            Ok(row) => match u.cell {
                Some(i) => expected_at(&row, spec.x.param, xs[i]),
                None => xs.iter().map(|&x| expected_at(&row, spec.x.param, x)).sum(),
            },
            Err(_) => 0.0,
        })
        .collect()
}

/// Expected steps of each unit of a sweep
/// ([`crate::sweep::sweep_units`]: a fresh point, or a whole
/// continued direction).
pub fn sweep_unit_costs(case: &Case, spec: &SweepSpec) -> Vec<f64> {
    let paths = direction_paths(spec);
    crate::sweep::sweep_units(spec)
        .into_iter()
        .map(|(d, i)| match i {
            Some(i) => expected_at(case, spec.axis.param, paths[d].1[i]),
            None => paths[d]
                .1
                .iter()
                .map(|&v| expected_at(case, spec.axis.param, v))
                .sum(),
        })
        .collect()
}

/// Memory the system has available, bytes (Linux `MemAvailable`), if known.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Integration steps above which a run is announced as long (about 20
/// minutes on one core at 1e7 steps per second).
pub const LONG_RUN_STEPS: f64 = 1.2e10;

/// Human form of a byte count.
pub fn bytes(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = b;
    let mut i = 0;
    while v >= 1000.0 && i + 1 < units.len() {
        v /= 1000.0;
        i += 1;
    }
    format!("{v:.1} {}", units[i])
}

/// A continuation: every branch point costs a few corrector iterations of
/// `P^n` with its monodromy (N + 1 tangent directions) and two
/// parameter-difference maps, about 40 n periods; counted at the most
/// steps per period of the range ends, for every branch the starts and the
/// doubling cascade can give (2 per start, doubled per level), each of at
/// most `max_steps` points and at most 400 (the largest arclength step is
/// 1/100 of the range: a branch crossing it with a few turns).
pub fn continuation(case: &Case, spec: &crate::sweep::continuation::ContinuationSpec) -> Estimate {
    let steps_at = |v: f64| {
        spec.param.apply(case, v).map_or(0.0, |c| {
            plan(&case_model::modes(&c), c.omega, &c.solver).steps_per_period as f64
        })
    };
    let per_period = steps_at(spec.from).max(steps_at(spec.to));
    let starts = spec.starts.len().max(1) as f64;
    let branches = 2.0 * starts * 2f64.powi(spec.doubling_depth as i32);
    let points = branches * spec.max_steps.min(400) as f64;
    let periods = 40.0 * spec.period as f64 * 2f64.powi(spec.doubling_depth as i32);
    Estimate {
        memory_bytes: points * 600.0,
        steps: points * periods * per_period,
    }
}

/// A transient run: steps per mesh cycle at the top speed of the profile,
/// scaled to the time at each speed (the step is set by the top speed of
/// each piece), over the profile and the ramp family; per mesh cycle a
/// record of about 200 bytes of CSV and 120 in memory, and 6 samples of X
/// per top-speed mesh period for the Campbell diagram.
pub fn runup(case: &Case, spec: &crate::sweep::runup::RunupSpec) -> Estimate {
    let Some(per_rpm) = case.rpm_per_omega() else {
        return Estimate::default();
    };
    let wn = case
        .groups
        .scale
        .as_ref()
        .map_or(1.0, |s| s.natural_frequency_rad_s);
    let modes = case_model::modes(case);
    let mut e = Estimate::default();
    let mut add = |profile: &[(f64, f64)]| {
        let top = profile.iter().map(|k| k.1).fold(0.0, f64::max) / per_rpm;
        let p = plan(&modes, top, &case.solver);
        let h = p.mesh_period / p.steps_per_period as f64;
        let span = (profile[profile.len() - 1].0 - profile[0].0) * wn;
        let samples = span / (p.mesh_period / 6.0);
        e.add(Estimate {
            memory_bytes: samples * 8.0,
            steps: span / h,
        });
    };
    add(&spec.profile);
    for &t in &spec.times_s {
        add(&spec.ramp(t));
    }
    e.memory_bytes += spec.cycles(case) * 320.0;
    e
}

/// A boundary study: its one-parameter continuation, then per followed
/// special point two curves of up to `max_points` points, each point a few
/// Newton iterations of `N + 7` orbit integrations (the monodromy, four
/// parameter differences, and the defining function's differences), the
/// dimension taken as 10.
pub fn boundaries(case: &Case, spec: &crate::sweep::boundaries::BoundariesSpec) -> Estimate {
    let cont = spec.continuation();
    let mut e = continuation(case, &cont);
    let steps_at = |v: f64| {
        spec.param.apply(case, v).map_or(0.0, |c| {
            plan(&case_model::modes(&c), c.omega, &c.solver).steps_per_period as f64
        })
    };
    let per_period = steps_at(spec.from).max(steps_at(spec.to));
    let curves = 2.0 * 4.0 * spec.follow.len() as f64;
    let points = curves * spec.max_points.min(400) as f64;
    e.add(Estimate {
        memory_bytes: points * 800.0,
        steps: points * 3.0 * 17.0 * spec.period as f64 * per_period,
    });
    e
}
