//! # Parameter sweeps and 2-D stability maps
//!
//! Owns the parameter studies: which parameter moves ([`Param`]: Omega, rpm,
//! or any numeric study key by dotted path), over which grid ([`Axis`]), in
//! which direction and from which start ([`Direction`], [`Start`]), and the
//! engine that runs them in parallel ([`run_paths`]).
//!
//! The engine is generic: anything that analyses one parameter value from an
//! optional start state implements [`Parametric`] (the gear pair through
//! [`GearSweep`], a Duffing oscillator in the tests).
//!
//! ## Parallelism and reproducibility
//! * `fresh` paths: every point starts from the same initial state, so all
//!   points run in parallel (rayon `par_iter`, collected in order).
//! * `continue` paths (run-up / run-down): each point starts from the final
//!   state of the previous one, so a path is sequential; independent paths
//!   (the two directions of `both`, the rows of a map) run in parallel.
//!
//! No point depends on which thread computes it or in which order, so results
//! are bit-identical for any thread count.
//!
//! ## Continuation across a change of scale
//! The gear state is dimensionless (lengths / b, time tau = w_n t). When the
//! swept parameter changes b or w_n (backlash, stiffness, masses), the state
//! handed to the next point is converted through physical units (m, m/s), so
//! the next point starts from the same physical state.

use crate::analysis::{analyse_point_with, ImpactRegime};
use crate::classify::MotionClass;
use crate::model::{GearState, Scale};
use crate::ode::State;
use crate::study::{Study, StudyError};
use rayon::prelude::*;
use serde::Serialize;

/// The swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Param {
    /// Mesh frequency ratio Omega.
    Omega,
    /// Pinion speed, rpm.
    Rpm,
    /// A numeric study key by dotted path.
    Key(String),
}

impl Param {
    /// Resolves a parameter name: `omega`, `rpm`, `damping` (mesh damping
    /// ratio), `backlash` (half backlash, mm) or a dotted study key.
    pub fn parse(name: &str, study: &Study) -> Result<Param, String> {
        let physical = study.physical.is_some();
        Ok(match name {
            "omega" => Param::Omega,
            "rpm" if study.rpm_per_omega().is_some() => Param::Rpm,
            "rpm" => return Err("`rpm` needs physical scales; this dimensionless study has none (use `omega`)".into()),
            "damping" if physical => Param::Key("mesh.damping_ratio".into()),
            "damping" => Param::Key("dimensionless.zeta_m".into()),
            "backlash" if physical => Param::Key("mesh.half_backlash_mm".into()),
            "backlash" => return Err("`backlash` needs a physical study (in a dimensionless one, b is the length unit)".into()),
            "dimensionless.half_backlash_mm"
            | "dimensionless.mesh_stiffness_n_per_m"
            | "dimensionless.natural_frequency_rad_s"
            | "dimensionless.teeth_pinion" => {
                return Err(format!(
                    "`{name}` only sets the physical units of a dimensionless study, not its dynamics; sweep a dimensionless group instead"
                ))
            }
            key if key.contains('.') => Param::Key(key.to_string()),
            other => {
                return Err(format!(
                    "unknown parameter `{other}`; accepted: omega, rpm, damping, backlash, or a dotted study key such as mesh.damping_ratio"
                ))
            }
        })
    }

    /// Short name for CSV headers and file names.
    pub fn name(&self) -> String {
        match self {
            Param::Omega => "omega".into(),
            Param::Rpm => "rpm".into(),
            Param::Key(k) => k.clone(),
        }
    }

    /// Axis label with unit.
    pub fn label(&self) -> String {
        match self {
            Param::Omega => "Omega = w_mesh / w_n".into(),
            Param::Rpm => "pinion speed (rpm)".into(),
            Param::Key(k) => match k.as_str() {
                "mesh.damping_ratio" | "dimensionless.zeta_m" => "mesh damping ratio zeta_m".into(),
                "mesh.half_backlash_mm" => "half backlash b (mm)".into(),
                "mesh.total_backlash_um" => "total backlash 2b (um)".into(),
                other => other.to_string(),
            },
        }
    }

    /// Whether the value maps to a speed (so intervals get rpm bounds).
    pub fn is_speed(&self) -> bool {
        matches!(self, Param::Omega | Param::Rpm)
    }

    /// The study with this parameter set to `v`, validated.
    pub fn apply(&self, study: &Study, v: f64) -> Result<Study, StudyError> {
        match self {
            Param::Omega => {
                let mut s = study.clone();
                s.set_speed(Some(v), None)?;
                Ok(s)
            }
            Param::Rpm => {
                let mut s = study.clone();
                s.set_speed(None, Some(v))?;
                Ok(s)
            }
            Param::Key(k) => study.with_overrides(&[(k.clone(), toml::Value::Float(v))]),
        }
    }
}

/// Grid spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Uniform.
    Lin,
    /// Geometric (both ends > 0).
    Log,
}

/// Direction of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// From `from` to `to`.
    Up,
    /// From `to` to `from`.
    Down,
    /// Both, overlaid.
    Both,
}

/// Start state of each point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// From the previous point's final state (run-up / run-down).
    Continue,
    /// Every point from the same initial state.
    Fresh,
}

/// One swept axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// The parameter.
    pub param: Param,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (>= 1).
    pub points: usize,
    /// Spacing.
    pub spacing: Spacing,
}

impl Axis {
    /// Validated axis: endpoints finite, `points` in 1..=100000, log spacing
    /// with positive ends, and both ends accepted by the study validation.
    pub fn new(
        param: Param,
        from: f64,
        to: f64,
        points: usize,
        spacing: Spacing,
        study: &Study,
    ) -> Result<Axis, String> {
        if !(from.is_finite() && to.is_finite()) {
            return Err(format!("the range {from} .. {to} must be finite"));
        }
        if !(1..=100_000).contains(&points) {
            return Err(format!("{points} points; accepted: 1 <= points <= 100000"));
        }
        if spacing == Spacing::Log && !(from > 0.0 && to > 0.0) {
            return Err(format!(
                "log spacing needs both ends > 0, got {from} .. {to}"
            ));
        }
        for v in [from, to] {
            param
                .apply(study, v)
                .map_err(|e| format!("at {} = {v}: {}", param.name(), e.message))?;
        }
        Ok(Axis {
            param,
            from,
            to,
            points,
            spacing,
        })
    }

    /// The grid values from `from` to `to`.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points;
        if n == 1 {
            return vec![self.from];
        }
        (0..n)
            .map(|i| {
                let f = i as f64 / (n - 1) as f64;
                // The ends exactly as given: they are the validated values.
                if i == 0 {
                    self.from
                } else if i == n - 1 {
                    self.to
                } else {
                    match self.spacing {
                        Spacing::Lin => self.from + f * (self.to - self.from),
                        Spacing::Log => {
                            (self.from.ln() + f * (self.to.ln() - self.from.ln())).exp()
                        }
                    }
                }
            })
            .collect()
    }
}

/// A one-parameter sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSpec {
    /// The axis.
    pub axis: Axis,
    /// Direction(s).
    pub direction: Direction,
    /// Start of each point.
    pub start: Start,
}

/// A two-parameter stability map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSpec {
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// `fresh`: every cell from the same state; `continue`: each row is a
    /// run-up along x.
    pub start: Start,
}

// ------------------------------------------------------------------ engine

/// A family of problems indexed by one parameter value.
pub trait Parametric<const N: usize>: Sync {
    /// What one point yields.
    type Point: Send;
    /// Why a point failed (a failed point does not stop the sweep).
    type Error: Send;
    /// Analyses the point at `value`, from `x0` (None: the default start).
    fn analyse(&self, value: f64, x0: Option<&State<N>>) -> Result<Self::Point, Self::Error>;
    /// The state a continuation hands to the next point.
    fn final_state(point: &Self::Point) -> State<N>;
}

/// Runs one path of values; `tick` is called after every point.
pub fn run_path<P: Parametric<N>, const N: usize>(
    model: &P,
    values: &[f64],
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<P::Point, P::Error>> {
    match start {
        // One task per point: point costs differ tenfold (low Omega needs
        // more steps per mesh period), so coarse chunks would leave a thread idle.
        Start::Fresh => values
            .par_iter()
            .with_max_len(1)
            .map(|&v| {
                let r = model.analyse(v, None);
                tick();
                r
            })
            .collect(),
        Start::Continue => {
            let mut out = Vec::with_capacity(values.len());
            let mut x0: Option<State<N>> = None;
            for &v in values {
                let r = model.analyse(v, x0.as_ref());
                // After a failed point the path restarts from the default state.
                x0 = r.as_ref().ok().map(P::final_state);
                out.push(r);
                tick();
            }
            out
        }
    }
}

/// Runs independent paths in parallel (each as [`run_path`]).
pub fn run_paths<P: Parametric<N>, const N: usize>(
    model: &P,
    paths: &[Vec<f64>],
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Vec<Vec<Result<P::Point, P::Error>>> {
    paths
        .par_iter()
        .map(|p| run_path(model, p, start, tick))
        .collect()
}

/// Contiguous runs of equal labels: `(first index, last index, label)`.
pub fn runs_of<T: PartialEq + Clone>(labels: &[T]) -> Vec<(usize, usize, T)> {
    let mut out: Vec<(usize, usize, T)> = Vec::new();
    for (i, l) in labels.iter().enumerate() {
        match out.last_mut() {
            Some((_, end, last)) if last == l => *end = i,
            _ => out.push((i, i, l.clone())),
        }
    }
    out
}

// -------------------------------------------------------------- gear model

/// What a sweep keeps of one gear operating point.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// Swept value.
    pub value: f64,
    /// Omega of the point.
    pub omega: f64,
    /// Pinion speed, rpm.
    pub rpm: Option<f64>,
    /// LLE per tau.
    pub lle: Option<f64>,
    /// LLE per mesh period.
    pub lle_per_period: Option<f64>,
    /// LLE convergence figure.
    pub lle_convergence: Option<f64>,
    /// Motion class.
    pub class: MotionClass,
    /// Dynamic factor.
    pub dynamic_factor: f64,
    /// RMS mesh force / (k_m b).
    pub rms_force: f64,
    /// Largest mesh force, N.
    pub max_force_n: Option<f64>,
    /// Fraction of time in contact loss.
    pub contact_loss_fraction: f64,
    /// Fraction of time in back-side contact.
    pub backside_contact_fraction: f64,
    /// Impact regime.
    pub impact_regime: ImpactRegime,
    /// Poincaré points `(X, X')`.
    #[serde(skip)]
    pub poincare: Vec<(f64, f64)>,
    /// Steps per mesh period used.
    pub steps_per_period: usize,
    /// Transient mesh periods used.
    pub transient_periods: usize,
    /// Committed integration steps.
    pub steps: u64,
    /// Final state in continuation units (physical when scales exist).
    #[serde(skip)]
    pub handover: GearState,
}

/// The gear pair of a study as a [`Parametric`] family.
pub struct GearSweep<'a> {
    /// Base study.
    pub study: &'a Study,
    /// Swept parameter.
    pub param: &'a Param,
    /// Default start: the static equilibrium with this added to X' (0: the
    /// equilibrium itself). A kick of the order of 1 opens the mesh, so the
    /// kicked start can land on another attractor where several coexist.
    pub kick: f64,
}

impl<'a> GearSweep<'a> {
    /// The family of `study` along `param`, started at equilibrium.
    pub fn new(study: &'a Study, param: &'a Param) -> Self {
        Self {
            study,
            param,
            kick: 0.0,
        }
    }
}

fn to_physical(x: &GearState, scale: Option<&Scale>) -> GearState {
    match scale {
        Some(s) => {
            let b = s.half_backlash_m;
            let bw = b * s.natural_frequency_rad_s;
            GearState::from_fn(|i, _| if i < 5 { x[i] * b } else { x[i] * bw })
        }
        None => *x,
    }
}

fn from_physical(x: &GearState, scale: Option<&Scale>) -> GearState {
    match scale {
        Some(s) => {
            let b = s.half_backlash_m;
            let bw = b * s.natural_frequency_rad_s;
            GearState::from_fn(|i, _| if i < 5 { x[i] / b } else { x[i] / bw })
        }
        None => *x,
    }
}

impl Parametric<10> for GearSweep<'_> {
    type Point = SweepPoint;
    type Error = String;

    fn analyse(&self, value: f64, x0: Option<&GearState>) -> Result<SweepPoint, String> {
        let s = self
            .param
            .apply(self.study, value)
            .map_err(|e| e.to_string())?;
        let scale = s.groups.scale.as_ref();
        let start = match x0 {
            Some(x) => Some(from_physical(x, scale)),
            None if self.kick != 0.0 => {
                let mut x = crate::model::GearSystem::new(&s.groups, s.omega).static_equilibrium();
                x[5] += self.kick;
                Some(x)
            }
            None => None,
        };
        let r = analyse_point_with(&s.groups, s.omega, start, &s.solver, &s.classify, false)
            .map_err(|e| e.to_string())?;
        let lle = r.lle.as_ref();
        let fin = |v: f64| v.is_finite().then_some(v);
        Ok(SweepPoint {
            value,
            omega: r.omega,
            rpm: r.rpm,
            lle: lle.and_then(|l| fin(l.per_time)),
            lle_per_period: lle.and_then(|l| fin(l.per_segment)),
            lle_convergence: lle.and_then(|l| fin(l.convergence)),
            class: r.class,
            dynamic_factor: r.load.dynamic_factor,
            rms_force: r.load.rms_force,
            max_force_n: scale.map(|sc| r.load.max_force * sc.force_n()),
            contact_loss_fraction: r.load.contact_loss_fraction,
            backside_contact_fraction: r.load.backside_contact_fraction,
            impact_regime: r.load.impact_regime,
            poincare: r.poincare.iter().map(|p| (p[0], p[5])).collect(),
            steps_per_period: r.plan.steps_per_period,
            transient_periods: r.plan.transient_periods,
            steps: r.steps,
            handover: to_physical(&r.final_state, scale),
        })
    }

    fn final_state(point: &SweepPoint) -> GearState {
        point.handover
    }
}

/// The start state that a continuation along `values` hands to its last
/// value (dimensionless, for that value's scales): runs the path up to the
/// last-but-one value exactly as a `continue` sweep does. None if the path is
/// shorter than two values or its last-but-one point failed.
pub fn continuation_start(study: &Study, param: &Param, values: &[f64]) -> Option<GearState> {
    let (last, before) = values.split_last()?;
    if before.is_empty() {
        return None;
    }
    let model = GearSweep::new(study, param);
    let pts = run_path(&model, before, Start::Continue, &|| {});
    let handover = pts.last()?.as_ref().ok()?.handover;
    let s = param.apply(study, *last).ok()?;
    Some(from_physical(&handover, s.groups.scale.as_ref()))
}

/// One direction of a sweep.
#[derive(Debug, Clone)]
pub struct DirectionRun {
    /// `up` or `down`.
    pub direction: Direction,
    /// Values in run order.
    pub values: Vec<f64>,
    /// Points in run order (a failed point keeps its error message).
    pub points: Vec<Result<SweepPoint, String>>,
}

/// Runs a sweep of `study`; `tick` is called once per finished point.
pub fn sweep(study: &Study, spec: &SweepSpec, tick: &(dyn Fn() + Sync)) -> Vec<DirectionRun> {
    let up = spec.axis.values();
    let down: Vec<f64> = up.iter().rev().copied().collect();
    let dirs: Vec<(Direction, Vec<f64>)> = match spec.direction {
        Direction::Up => vec![(Direction::Up, up)],
        Direction::Down => vec![(Direction::Down, down)],
        Direction::Both => vec![(Direction::Up, up), (Direction::Down, down)],
    };
    let model = GearSweep::new(study, &spec.axis.param);
    let paths: Vec<Vec<f64>> = dirs.iter().map(|(_, v)| v.clone()).collect();
    let results = run_paths(&model, &paths, spec.start, tick);
    dirs.into_iter()
        .zip(results)
        .map(|((direction, values), points)| DirectionRun {
            direction,
            values,
            points,
        })
        .collect()
}

/// Total number of points a sweep computes.
pub fn sweep_size(spec: &SweepSpec) -> usize {
    spec.axis.points
        * if spec.direction == Direction::Both {
            2
        } else {
            1
        }
}

/// A computed map: `cells[j][i]` at `(x[i], y[j])`.
#[derive(Debug, Clone)]
pub struct MapResult {
    /// X values.
    pub x: Vec<f64>,
    /// Y values.
    pub y: Vec<f64>,
    /// Rows (one per y), cells in x order.
    pub cells: Vec<Vec<Result<SweepPoint, String>>>,
}

/// Runs a 2-D map: rows over y (in parallel), cells along x.
pub fn map(
    study: &Study,
    spec: &MapSpec,
    tick: &(dyn Fn() + Sync),
) -> Result<MapResult, StudyError> {
    let xs = spec.x.values();
    let ys = spec.y.values();
    let row_studies: Vec<Study> = ys
        .iter()
        .map(|&y| spec.y.param.apply(study, y))
        .collect::<Result<_, _>>()?;
    let cells: Vec<Vec<Result<SweepPoint, String>>> = row_studies
        .par_iter()
        .map(|s| {
            let model = GearSweep::new(s, &spec.x.param);
            run_path(&model, &xs, spec.start, tick)
        })
        .collect();
    Ok(MapResult {
        x: xs,
        y: ys,
        cells,
    })
}

/// A contiguous range of one motion class along a sweep direction.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeInterval {
    /// `up` or `down`.
    pub direction: Direction,
    /// Class (`period-n`, `quasi-periodic`, `chaotic`, `unresolved`, `failed`).
    pub class: String,
    /// First value (in run order).
    pub from: f64,
    /// Last value (in run order).
    pub to: f64,
    /// The same bounds in rpm, for speed sweeps (or sweeps at one speed: null).
    pub from_rpm: Option<f64>,
    /// See `from_rpm`.
    pub to_rpm: Option<f64>,
    /// Omega bounds (null for a failed interval).
    pub from_omega: Option<f64>,
    /// See `from_omega`.
    pub to_omega: Option<f64>,
    /// Points in the interval.
    pub points: usize,
    /// Smallest LLE per tau in the interval.
    pub lle_min: Option<f64>,
    /// Largest LLE per tau in the interval.
    pub lle_max: Option<f64>,
    /// Largest dynamic factor in the interval.
    pub max_dynamic_factor: Option<f64>,
}

/// Class label of a point result (`failed` for an error).
pub fn class_label(p: &Result<SweepPoint, String>) -> String {
    match p {
        Ok(p) => p.class.to_string(),
        Err(_) => "failed".into(),
    }
}

/// The regime intervals of one direction.
pub fn regime_intervals(run: &DirectionRun, param: &Param) -> Vec<RegimeInterval> {
    let labels: Vec<String> = run.points.iter().map(class_label).collect();
    runs_of(&labels)
        .into_iter()
        .map(|(a, b, class)| {
            let ok: Vec<&SweepPoint> = run.points[a..=b]
                .iter()
                .filter_map(|p| p.as_ref().ok())
                .collect();
            let lles = ok.iter().filter_map(|p| p.lle);
            let fold = |init: f64, f: fn(f64, f64) -> f64| {
                let v = lles.clone().fold(init, f);
                v.is_finite().then_some(v)
            };
            let omega_at = |i: usize| run.points[i].as_ref().map(|p| p.omega).ok();
            let rpm_at = |i: usize| {
                if param.is_speed() {
                    run.points[i].as_ref().ok().and_then(|p| p.rpm)
                } else {
                    None
                }
            };
            RegimeInterval {
                direction: run.direction,
                class,
                from: run.values[a],
                to: run.values[b],
                from_rpm: rpm_at(a),
                to_rpm: rpm_at(b),
                from_omega: omega_at(a),
                to_omega: omega_at(b),
                points: b - a + 1,
                lle_min: fold(f64::INFINITY, f64::min),
                lle_max: fold(f64::NEG_INFINITY, f64::max),
                max_dynamic_factor: ok.iter().map(|p| p.dynamic_factor).reduce(f64::max),
            }
        })
        .collect()
}
