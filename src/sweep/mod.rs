//! # Parameter sweeps and 2-D stability maps
//!
//! Owns the parameter studies: the specifications ([`spec`]: which
//! [`Knob`] moves over which [`Axis`], in which [`Direction`], from which
//! [`Start`]), the generic engine that runs families of problems in parallel
//! ([`Parametric`], [`run_paths`]), its gear-pair implementation
//! ([`GearSweep`]), and the regime intervals of a sweep.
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

pub mod basins;
pub mod boundaries;
pub mod continuation;
mod failure;
pub mod runup;
pub mod spec;
pub mod spur;

pub use failure::PointFailure;
pub use spec::{Axis, Direction, MapSpec, Spacing, Start, SweepSpec};

use crate::analysis::{ImpactRegime, InitialState, LleMethod, ModelPoint};
use crate::classify::{MotionClass, ParseClassError};
use crate::grid::finite;
use crate::model::Scale;
use crate::study::case_model::{point, system};
use crate::study::{Case, Knob};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;

// ------------------------------------------------------------------ engine

/// A family of problems indexed by one parameter value.
pub trait Parametric: Sync {
    /// The state one point hands to the next.
    type State: Send;
    /// What one point yields.
    type Point: Send;
    /// Why a point failed (a failed point does not stop the sweep).
    type Error: Send;
    /// Analyses the point at `value`, from `x0` (None: the default start).
    fn analyse(&self, value: f64, x0: Option<&Self::State>) -> Result<Self::Point, Self::Error>;
    /// The state a continuation hands to the next point.
    fn final_state(point: &Self::Point) -> Self::State;
}

/// Runs one path of values; `tick` is called after every point.
pub fn run_path<P: Parametric>(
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
            let mut x0: Option<P::State> = None;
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
pub fn run_paths<P: Parametric>(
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

// -------------------------------------------------------------- case models

/// What a sweep keeps of one gear operating point (serialisable exactly:
/// shard files carry it between machines).
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// Largest damping force with the teeth apart over the static force.
    #[serde(default)]
    pub gap_damping_share: f64,
    /// Impact regime.
    pub impact_regime: ImpactRegime,
    /// How the LLE was obtained.
    pub lle_method: LleMethod,
    /// Floquet stability exponent `ln |mu|_max / (n T)` per tau of the
    /// periodic orbit shooting found (the attractor's, for a periodic point).
    pub stability_exponent: Option<f64>,
    /// Its largest multiplier modulus.
    pub max_multiplier: Option<f64>,
    /// Distance to grazing of a motion without impact (units of b).
    pub grazing_margin: Option<f64>,
    /// ISO 6336 safety factors `[S_H, S_F]` with this point's dynamic
    /// factor, the smaller gear of each (cases with `[rating]`).
    #[serde(default)]
    pub safety: Option<[f64; 2]>,
    /// The allowable dynamic factor of the rating at this point's speed
    /// and load.
    #[serde(default)]
    pub allowable_dynamic_factor: Option<f64>,
    /// Poincaré points `(X, X')`.
    pub poincare: Vec<(f64, f64)>,
    /// Steps per mesh period used.
    pub steps_per_period: usize,
    /// Transient mesh periods used.
    pub transient_periods: usize,
    /// Committed integration steps.
    pub steps: u64,
    /// Amplitudes of X's mesh orders 1-3, units of b (calibration's
    /// Campbell tracks; not written to result files).
    #[serde(skip)]
    pub mesh_orders: Option<[f64; crate::analysis::MESH_ORDERS]>,
    /// Final state in continuation units (physical when scales exist: the
    /// first half of the model's states in m, the second half in m/s), in
    /// the order of the model's state names.
    pub handover: Vec<f64>,
}

/// A point's result in a sweep: the point, or why it failed.
pub type PointOutcome = Result<SweepPoint, PointFailure>;

/// The model of a case as a [`Parametric`] family along one knob (any
/// model, through the erased seam; the states it hands over are
/// [`SweepPoint::handover`]s).
pub struct CaseSweep<'a> {
    /// Base case.
    pub case: &'a Case,
    /// Swept parameter.
    pub knob: Knob,
    /// Start of a point without a handed-over state (the first of a
    /// continued sweep, every point of a fresh one): the case's `[initial]`.
    pub start: InitialState,
}

/// A case of the helical pair as a [`Parametric`] family (the name the
/// helical-only API had; any model's case is a [`CaseSweep`]).
pub type GearSweep<'a> = CaseSweep<'a>;

impl<'a> CaseSweep<'a> {
    /// The family of `case` along `knob`, started at the case's initial
    /// state.
    pub fn new(case: &'a Case, knob: Knob) -> Self {
        Self::starting(case, knob, case.initial.clone())
    }

    /// The family of `case` along `knob`, a point without a handed-over
    /// state started at `start`.
    pub fn starting(case: &'a Case, knob: Knob, start: InitialState) -> Self {
        Self { case, knob, start }
    }
}

/// The state in continuation units: positions (the first half) times b,
/// rates times b w_n.
fn to_physical(x: &[f64], scale: Option<&Scale>) -> Vec<f64> {
    rescale(x, scale, true)
}

/// A state between continuation units and the dimensionless ones of
/// `scale`: positions (the first half) times or over b, rates times or
/// over b w_n (`to_physical` or back); unchanged without scales.
fn rescale(x: &[f64], scale: Option<&Scale>, to_physical: bool) -> Vec<f64> {
    let Some(s) = scale else {
        return x.to_vec();
    };
    let half = x.len() / 2;
    let b = s.half_backlash_m;
    let bw = b * s.natural_frequency_rad_s;
    x.iter()
        .enumerate()
        .map(|(i, v)| {
            let u = if i < half { b } else { bw };
            if to_physical {
                v * u
            } else {
                v / u
            }
        })
        .collect()
}

/// A handover state (physical units when `scale`) as model units.
pub(crate) fn from_physical(x: &[f64], scale: Option<&Scale>) -> Vec<f64> {
    rescale(x, scale, false)
}

/// Analyses one case as a sweep point (no time history) from `init`.
pub fn sweep_point(case: &Case, value: f64, init: &InitialState) -> PointOutcome {
    sweep_point_of(case, value, &point(case, init, false)?)
}

/// Where a point of any model starts: an `[initial]`-style start, or a
/// state (dimensionless, in the order of the model's state names).
#[derive(Debug, Clone, PartialEq)]
pub enum PointStart {
    /// The equilibrium, a kick, or a stated helical state.
    Initial(InitialState),
    /// A state of the case's model.
    State(Vec<f64>),
}

impl PointStart {
    /// The start's observable and its rate (state 0 and `N / 2`), when it
    /// is a state.
    pub fn phase(&self) -> Option<(f64, f64)> {
        match self {
            PointStart::Initial(InitialState::State(x)) => Some((x[0], x[x.len() / 2])),
            PointStart::Initial(_) => None,
            PointStart::State(x) => Some((x[0], x[x.len() / 2])),
        }
    }
}

/// Analyses one case as a sweep point from `start`.
pub fn start_point(case: &Case, value: f64, start: &PointStart) -> PointOutcome {
    match start {
        PointStart::Initial(i) => sweep_point(case, value, i),
        PointStart::State(x) => point_at(case, value, x),
    }
}

/// Analyses one case as a sweep point from the plain state `x`
/// (dimensionless), refused when its length is not the model's.
fn point_at(case: &Case, value: f64, x: &[f64]) -> PointOutcome {
    let expected = case.model.dim();
    if x.len() != expected {
        return Err(PointFailure::StateLength {
            got: x.len(),
            expected,
        });
    }
    sweep_point(case, value, &InitialState::State(x.to_vec()))
}

/// The static equilibrium of `case`'s model (the default start), as a
/// plain state.
pub fn equilibrium(case: &Case) -> Vec<f64> {
    system(case, case.omega)
        .static_equilibrium()
        .as_slice()
        .to_vec()
}

/// The sweep point of `case`'s analysed point `r`.
fn sweep_point_of(case: &Case, value: f64, r: &ModelPoint) -> PointOutcome {
    let scale = case.groups.scale.as_ref();
    let lle = r.lle.as_ref();
    let rated = case.rate(r.rpm, r.load.dynamic_factor);
    Ok(SweepPoint {
        safety: rated.as_ref().map(|a| [a.s_h_min(), a.s_f_min()]),
        allowable_dynamic_factor: rated.as_ref().map(|a| a.allowable_dynamic_factor),
        value,
        omega: r.omega,
        rpm: r.rpm,
        lle: lle.and_then(|l| finite(l.per_time)),
        lle_per_period: lle.and_then(|l| finite(l.per_segment)),
        lle_convergence: lle.and_then(|l| finite(l.convergence)),
        class: r.class,
        dynamic_factor: r.load.dynamic_factor,
        rms_force: r.load.rms_force,
        max_force_n: scale.map(|sc| r.load.max_force * sc.force_n()),
        contact_loss_fraction: r.load.contact_loss_fraction,
        backside_contact_fraction: r.load.backside_contact_fraction,
        gap_damping_share: r.load.gap_damping_share,
        impact_regime: r.load.impact_regime,
        lle_method: r.lle_method,
        stability_exponent: r.orbit.as_ref().map(|o| o.floquet.exponent),
        max_multiplier: r.orbit.as_ref().map(|o| o.floquet.max_modulus),
        grazing_margin: r.load.grazing_margin,
        poincare: r.poincare.iter().map(|p| (p[0], p[p.len() / 2])).collect(),
        steps_per_period: r.plan.steps_per_period,
        transient_periods: r.plan.transient_periods,
        steps: r.steps,
        mesh_orders: r.load.mesh_orders,
        handover: to_physical(r.final_state.as_slice(), scale),
    })
}

impl SweepPoint {
    /// Whether the point's load is within `limit` (a fixed largest dynamic
    /// factor) and, for a rated case, within the ISO 6336 rating
    /// (`S_H >= S_Hmin`, `S_F >= S_Fmin`): the load side of "stable".
    pub fn load_within(&self, limit: Option<f64>) -> bool {
        let df = self.dynamic_factor;
        limit.is_none_or(|l| df <= l) && self.allowable_dynamic_factor.is_none_or(|a| df <= a)
    }
}

impl Parametric for CaseSweep<'_> {
    type State = Vec<f64>;
    type Point = SweepPoint;
    type Error = PointFailure;

    fn analyse(&self, value: f64, x0: Option<&Vec<f64>>) -> PointOutcome {
        let c = self.knob.apply(self.case, value)?;
        match x0 {
            Some(x) => point_at(&c, value, &from_physical(x, c.groups.scale.as_ref())),
            None => sweep_point(&c, value, &self.start),
        }
    }

    fn final_state(point: &SweepPoint) -> Vec<f64> {
        point.handover.clone()
    }
}

/// The start state that a continuation along `values` hands to its last
/// value (dimensionless, for that value's scales): runs the path up to the
/// last-but-one value exactly as a `continue` sweep does. None if the path is
/// shorter than two values or its last-but-one point failed.
pub fn continuation_start(case: &Case, knob: Knob, values: &[f64]) -> Option<Vec<f64>> {
    let (last, before) = values.split_last()?;
    if before.is_empty() {
        return None;
    }
    let model = CaseSweep::new(case, knob);
    let pts = run_path(&model, before, Start::Continue, &|| {});
    start_after(case, knob, &pts.last()?.as_ref().ok()?.handover, *last)
}

/// The start state at `value` (dimensionless, for that value's scales) of
/// a continuation that hands over `handover` (a [`SweepPoint::handover`]:
/// physical where the case has scales); None if `value` cannot be set.
pub fn start_after(case: &Case, knob: Knob, handover: &[f64], value: f64) -> Option<Vec<f64>> {
    let c = knob.apply(case, value).ok()?;
    Some(rescale(handover, c.groups.scale.as_ref(), false))
}

/// Runs one path of `case`'s model along `knob` ([`run_path`] on its
/// [`CaseSweep`]), started at the case's `[initial]`.
pub fn case_path(
    case: &Case,
    knob: Knob,
    values: &[f64],
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Vec<PointOutcome> {
    case_path_from(case, knob, case.initial.clone(), values, start, tick)
}

/// As [`case_path`], a point without a handed-over state started at
/// `initial`.
pub fn case_path_from(
    case: &Case,
    knob: Knob,
    initial: InitialState,
    values: &[f64],
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Vec<PointOutcome> {
    run_path(
        &CaseSweep::starting(case, knob, initial),
        values,
        start,
        tick,
    )
}

/// One point of `case`'s model with `knob` at `value`: from the state a
/// previous point handed over ([`SweepPoint::handover`]) when given, else
/// from `initial` (what [`CaseSweep::analyse`] does).
pub fn knob_point(
    case: &Case,
    knob: Knob,
    initial: InitialState,
    value: f64,
    handover: Option<&[f64]>,
) -> PointOutcome {
    CaseSweep::starting(case, knob, initial).analyse(value, handover.map(<[f64]>::to_vec).as_ref())
}

/// Runs independent paths of `case`'s model along `knob` in parallel.
fn case_paths(
    case: &Case,
    knob: Knob,
    paths: &[Vec<f64>],
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Vec<Vec<PointOutcome>> {
    paths
        .par_iter()
        .map(|p| case_path(case, knob, p, start, tick))
        .collect()
}

/// One direction of a sweep.
#[derive(Debug, Clone)]
pub struct DirectionRun {
    /// `up` or `down`.
    pub direction: Direction,
    /// Values in run order.
    pub values: Vec<f64>,
    /// Points in run order (a failed point keeps its error message).
    pub points: Vec<PointOutcome>,
}

/// The run order of a sweep's directions: `(direction, values)`; `up` is
/// always increasing values, whichever end the axis names first.
pub fn direction_paths(spec: &SweepSpec) -> Vec<(Direction, Vec<f64>)> {
    let mut up = spec.axis.values();
    if spec.axis.from > spec.axis.to {
        up.reverse();
    }
    let down: Vec<f64> = up.iter().rev().copied().collect();
    match spec.direction {
        Direction::Up => vec![(Direction::Up, up)],
        Direction::Down => vec![(Direction::Down, down)],
        Direction::Both => vec![(Direction::Up, up), (Direction::Down, down)],
    }
}

/// Runs a sweep of `case`; `tick` is called once per finished point.
pub fn sweep(case: &Case, spec: &SweepSpec, tick: &(dyn Fn() + Sync)) -> Vec<DirectionRun> {
    let dirs = direction_paths(spec);
    let paths: Vec<Vec<f64>> = dirs.iter().map(|(_, v)| v.clone()).collect();
    let results = case_paths(case, spec.axis.param, &paths, spec.start, tick);
    dirs.into_iter()
        .zip(results)
        .map(|((direction, values), points)| DirectionRun {
            direction,
            values,
            points,
        })
        .collect()
}

/// Runs the sweep units `units` (see [`sweep_units`]: a
/// `(direction, Some(point))` is one fresh point, `(direction, None)` a
/// whole continued path), in parallel: exactly the points a full sweep
/// computes for them.
pub fn sweep_units_run(
    case: &Case,
    spec: &SweepSpec,
    units: &[(usize, Option<usize>)],
    tick: &(dyn Fn() + Sync),
    on_unit: &(dyn Fn(usize, &[PointOutcome]) + Sync),
) -> Vec<Vec<PointOutcome>> {
    let dirs = direction_paths(spec);
    let knob = spec.axis.param;
    units
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(k, &(d, i))| {
            let r = match i {
                Some(i) => case_path(case, knob, &dirs[d].1[i..=i], Start::Fresh, tick),
                None => case_path(case, knob, &dirs[d].1, spec.start, tick),
            };
            on_unit(k, &r);
            r
        })
        .collect()
}

/// A computed map: `cells[j][i]` at `(x[i], y[j])`.
#[derive(Debug, Clone)]
pub struct MapResult {
    /// X values.
    pub x: Vec<f64>,
    /// Y values.
    pub y: Vec<f64>,
    /// Rows (one per y), cells in x order.
    pub cells: Vec<Vec<PointOutcome>>,
}

/// Runs a 2-D map: its units ([`map_units`]: fresh cells, or continued
/// rows along x) in parallel. A row whose y value makes the case invalid
/// has every cell failed with the reason.
pub fn map(case: &Case, spec: &MapSpec, tick: &(dyn Fn() + Sync)) -> MapResult {
    let units = map_units(spec, 1);
    let cells = map_units_run(std::slice::from_ref(case), spec, &units, tick, &|_, _| {});
    maps_from_units(spec, 1, cells.into_iter().enumerate())
        .pop()
        .expect("one slice")
}

/// The units of shard `k` of `n` (1-based `k`), balanced by the expected
/// cost of each unit (longest processing time first): units in decreasing
/// cost, each to the least loaded shard so far (ties to the lowest shard).
/// Units of equal cost are dealt in increasing `deal` key (distinct keys),
/// so that equal costs give every `n`-th unit in that order: interleaved
/// along a sweep, and along the diagonals of a map ([`map_deal`]), so that
/// a cost the model does not see (the motion a point turns out to have)
/// is spread over the shards rather than aliased with a grid axis.
/// Deterministic: a function of the costs and keys alone. Returned in
/// increasing order.
pub fn shard_units(costs: &[f64], deal: &[usize], k: usize, n: usize) -> Vec<usize> {
    let owner = shard_owners(costs, deal, n);
    (0..costs.len()).filter(|&u| owner[u] == k).collect()
}

/// The shard (1-based) of every unit under [`shard_units`]. Works by units:
/// time and memory grow with the number of units, not with `n` (shards
/// beyond the number of units get nothing: only the `min(n, units)` least
/// loaded shards are kept, in a heap).
pub fn shard_owners(costs: &[f64], deal: &[usize], n: usize) -> Vec<usize> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    /// A shard's load, ordered as `f64::total_cmp`, then by shard index.
    #[derive(PartialEq)]
    struct Load(f64, usize);
    impl Eq for Load {}
    impl PartialOrd for Load {
        fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Load {
        fn cmp(&self, other: &Self) -> std::cmp::Ordering {
            self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
        }
    }
    let n = n.max(1);
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(deal[a].cmp(&deal[b])));
    // The least loaded shard, ties to the lowest: only the first
    // `min(n, units)` shards can ever be chosen (all start empty).
    let mut load: BinaryHeap<Reverse<Load>> = (0..n.min(costs.len()))
        .map(|s| Reverse(Load(0.0, s)))
        .collect();
    let mut owner = vec![0; costs.len()];
    for u in order {
        let Reverse(Load(l, s)) = load.pop().expect("one shard per unit at least");
        owner[u] = s + 1;
        load.push(Reverse(Load(l + costs[u].max(0.0), s)));
    }
    owner
}

/// The dealing keys of a map's units ([`map_units`]) for [`shard_units`]:
/// row by row, each row's cells rotated by the row and slice index, so
/// that dealing equal-cost cells round-robin gives every shard cells of
/// every row *and* every column (a Latin-square pattern when the shard
/// count divides the row length) instead of whole columns.
pub fn map_deal(spec: &MapSpec, slices: usize) -> Vec<usize> {
    let nx = spec.x.points;
    map_units(spec, slices)
        .into_iter()
        .enumerate()
        .map(|(k, u)| match u.cell {
            Some(i) => (k - i) + (i + u.row + u.z) % nx,
            None => k,
        })
        .collect()
}

/// A unit of work of a map: one cell of a fresh map, or a whole row of a
/// continued one (a continuation path along x stays whole), in slice `z`
/// (0 for a 2-D map).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapUnit {
    /// Slice (index into the z values; 0 for a 2-D map).
    pub z: usize,
    /// Row (index into the y values).
    pub row: usize,
    /// Cell along x of a fresh map; `None` for a whole row.
    pub cell: Option<usize>,
}

/// Every unit of a map (`slices` = z values, 1 for a 2-D map), slice by
/// slice, row by row, cell by cell: the order the merge and the journal
/// index them by.
pub fn map_units(spec: &MapSpec, slices: usize) -> Vec<MapUnit> {
    let (ny, nx) = (spec.y.points, spec.x.points);
    let fresh = spec.start == Start::Fresh;
    (0..slices)
        .flat_map(|z| (0..ny).map(move |row| (z, row)))
        .flat_map(|(z, row)| {
            let cells: Vec<Option<usize>> = if fresh {
                (0..nx).map(Some).collect()
            } else {
                vec![None]
            };
            cells.into_iter().map(move |cell| MapUnit { z, row, cell })
        })
        .collect()
}

/// Runs the map units `units` in parallel, slice `z` of a unit on
/// `slices[z]` (the case at that z value; the study's case for a 2-D map),
/// each unit handed to `on_unit` with its position in `units` as soon as it
/// is finished (the checkpoint journal). A row whose y value makes the case
/// invalid has every cell failed with the reason.
pub fn map_units_run(
    slices: &[Case],
    spec: &MapSpec,
    units: &[MapUnit],
    tick: &(dyn Fn() + Sync),
    on_unit: &(dyn Fn(usize, &[PointOutcome]) + Sync),
) -> Vec<Vec<PointOutcome>> {
    let xs = spec.x.values();
    let ys = spec.y.values();
    units
        .par_iter()
        .enumerate()
        .with_max_len(1)
        .map(|(k, u)| {
            let values = match u.cell {
                Some(i) => &xs[i..=i],
                None => &xs[..],
            };
            let r = match spec.y.param.apply(&slices[u.z], ys[u.row]) {
                Ok(row) => {
                    let start = if u.cell.is_some() {
                        Start::Fresh
                    } else {
                        spec.start
                    };
                    case_path(&row, spec.x.param, values, start, tick)
                }
                Err(e) => values
                    .iter()
                    .map(|_| {
                        tick();
                        Err(PointFailure::Value(e.clone()))
                    })
                    .collect(),
            };
            on_unit(k, &r);
            r
        })
        .collect()
}

/// The maps of every slice from their units' points `(unit, points)`, every
/// unit of [`map_units`] once (in any order).
pub fn maps_from_units(
    spec: &MapSpec,
    slices: usize,
    cells: impl IntoIterator<Item = (usize, Vec<PointOutcome>)>,
) -> Vec<MapResult> {
    let all = map_units(spec, slices);
    let mut grid: Vec<Vec<Vec<Option<PointOutcome>>>> =
        vec![vec![vec![None; spec.x.points]; spec.y.points]; slices];
    for (k, points) in cells {
        let u = all[k];
        let first = u.cell.unwrap_or(0);
        for (i, p) in points.into_iter().enumerate() {
            grid[u.z][u.row][first + i] = Some(p);
        }
    }
    grid.into_iter()
        .map(|rows| MapResult {
            x: spec.x.values(),
            y: spec.y.values(),
            cells: rows
                .into_iter()
                .map(|r| {
                    r.into_iter()
                        .map(|c| c.expect("every unit given"))
                        .collect()
                })
                .collect(),
        })
        .collect()
}

/// The class of a sweep point: a motion class, or failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointClass {
    /// The motion class found.
    Motion(MotionClass),
    /// The point could not be computed.
    Failed,
}

impl PointClass {
    /// The class of a point outcome.
    pub fn of(p: &PointOutcome) -> PointClass {
        match p {
            Ok(p) => PointClass::Motion(p.class),
            Err(_) => PointClass::Failed,
        }
    }

    /// Whether the class is periodic motion.
    pub fn is_periodic(&self) -> bool {
        matches!(self, PointClass::Motion(MotionClass::Periodic(_)))
    }
}

impl fmt::Display for PointClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PointClass::Motion(m) => m.fmt(f),
            PointClass::Failed => f.write_str("failed"),
        }
    }
}

impl std::str::FromStr for PointClass {
    type Err = ParseClassError;
    /// `failed`, or a motion class.
    fn from_str(s: &str) -> Result<Self, ParseClassError> {
        if s == "failed" {
            Ok(PointClass::Failed)
        } else {
            s.parse().map(PointClass::Motion)
        }
    }
}

impl Serialize for PointClass {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for PointClass {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// A contiguous range of one motion class along a sweep direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeInterval {
    /// `up` or `down`.
    pub direction: Direction,
    /// Class (`period-n`, `quasi-periodic`, `chaotic`, `unresolved`, `failed`).
    pub class: PointClass,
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

/// The regime intervals of one direction.
pub fn regime_intervals(run: &DirectionRun, knob: &Knob) -> Vec<RegimeInterval> {
    let labels: Vec<PointClass> = run.points.iter().map(PointClass::of).collect();
    runs_of(&labels)
        .into_iter()
        .map(|(a, b, class)| {
            let ok: Vec<&SweepPoint> = run.points[a..=b]
                .iter()
                .filter_map(|p| p.as_ref().ok())
                .collect();
            let lles = ok.iter().filter_map(|p| p.lle);
            let fold = |init: f64, f: fn(f64, f64) -> f64| finite(lles.clone().fold(init, f));
            let omega_at = |i: usize| run.points[i].as_ref().map(|p| p.omega).ok();
            let rpm_at = |i: usize| {
                if knob.is_speed() {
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

/// The units of a sweep: every point of every direction for fresh starts
/// (`(direction, index)` flattened), every direction path for continued
/// ones.
pub fn sweep_units(spec: &SweepSpec) -> Vec<(usize, Option<usize>)> {
    let dirs = direction_paths(spec).len();
    match spec.start {
        Start::Fresh => (0..dirs)
            .flat_map(|d| (0..spec.axis.points).map(move |i| (d, Some(i))))
            .collect(),
        Start::Continue => (0..dirs).map(|d| (d, None)).collect(),
    }
}

/// The direction runs of a sweep from its units' points `(unit, points)`
/// in unit order ([`sweep_units`]): what a full sweep returns.
pub fn runs_from_units(
    spec: &SweepSpec,
    cells: impl IntoIterator<Item = (usize, Vec<PointOutcome>)>,
) -> Vec<DirectionRun> {
    let u = sweep_units(spec);
    let mut runs: Vec<DirectionRun> = direction_paths(spec)
        .into_iter()
        .map(|(direction, values)| DirectionRun {
            direction,
            values,
            points: vec![],
        })
        .collect();
    for (k, c) in cells {
        runs[u[k].0].points.extend(c);
    }
    runs
}
