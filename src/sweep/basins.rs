//! # Coexisting attractors of the gear pair at one operating point
//!
//! Owns the gear-pair basin study: which starts are tried at one operating
//! point ([`BasinSpec`]), running them in parallel, grouping the end states
//! into attractors ([`crate::basins::group`] on the `(X, X')` Poincaré sets)
//! and what is kept of each attractor ([`GearAttractor`]).
//!
//! ## The starts
//! 1. the static equilibrium;
//! 2. the equilibrium kicked in X' by each of `kicks` (a kick of the order
//!    of 1 opens the mesh);
//! 3. `random_starts` seeded random states in a box around the equilibrium,
//!    physically scaled: the mesh displacement X within `+-box_displacement`
//!    (units of the half backlash b) and its velocity X' within
//!    `+-box_velocity * Omega` (the velocity of a mesh vibration of that
//!    amplitude at the mesh frequency); the bearing coordinates stay at
//!    equilibrium. The random generator is ChaCha8 seeded with `seed` and
//!    the point's Omega, so a point's starts do not depend on which other
//!    points are computed, or in which order;
//! 4. with `neighbours`, continuation from the neighbouring speeds both ways:
//!    a run-up over `neighbour_points` speeds from `(1 - neighbour_span)
//!    Omega` and a run-down from `(1 + neighbour_span) Omega`, each handing
//!    its final state to this point (as a `continue` sweep does).
//!
//! Every start is analysed with the full verdict pipeline (shooting,
//! Floquet multipliers, long-run tests), so a start that lands on a stable
//! periodic orbit reports that orbit's exact points.

use super::{
    continuation_start, equilibrium, start_point, PointClass, PointFailure, PointOutcome,
    PointStart,
};
use crate::analysis::InitialState;
use crate::basins::{group, EndState};
use crate::grid::linspace;
use crate::study::{Case, Knob, KnobError, OMEGA_MAX, OMEGA_MIN};
use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which starts a basin study tries (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinSpec {
    /// Seeded random starts in the box.
    pub random_starts: usize,
    /// Kicks added to X' of the equilibrium (one start each).
    pub kicks: Vec<f64>,
    /// Seed of the random starts.
    pub seed: u64,
    /// Half width of the box in X, units of b.
    pub box_displacement: f64,
    /// Half width of the box in X', units of b Omega.
    pub box_velocity: f64,
    /// Continuation from the neighbouring speeds (run-up and run-down).
    pub neighbours: bool,
    /// Relative distance of the neighbouring speed the continuation starts at.
    pub neighbour_span: f64,
    /// Speeds of each continuation path (including this one).
    pub neighbour_points: usize,
    /// Relative tolerance for two periodic Poincaré sets to be the same orbit.
    pub tolerance: f64,
}

/// Defaults of a basin study.
pub mod defaults {
    /// Random starts.
    pub const RANDOM_STARTS: usize = 32;
    /// Kicks.
    pub const KICKS: [f64; 2] = [1.5, -1.5];
    /// Seed.
    pub const SEED: u64 = 1;
    /// Box half width in X (b).
    pub const BOX_DISPLACEMENT: f64 = 2.0;
    /// Box half width in X' (b Omega).
    pub const BOX_VELOCITY: f64 = 2.0;
    /// Neighbouring speed, relative.
    pub const NEIGHBOUR_SPAN: f64 = 0.1;
    /// Speeds per continuation path.
    pub const NEIGHBOUR_POINTS: usize = 8;
}

impl Default for BasinSpec {
    fn default() -> Self {
        BasinSpec {
            random_starts: defaults::RANDOM_STARTS,
            kicks: defaults::KICKS.to_vec(),
            seed: defaults::SEED,
            box_displacement: defaults::BOX_DISPLACEMENT,
            box_velocity: defaults::BOX_VELOCITY,
            neighbours: true,
            neighbour_span: defaults::NEIGHBOUR_SPAN,
            neighbour_points: defaults::NEIGHBOUR_POINTS,
            tolerance: crate::basins::DEFAULT_TOLERANCE,
        }
    }
}

impl BasinSpec {
    /// Number of starts per point (continuation paths count once each).
    pub fn starts(&self) -> usize {
        1 + self.kicks.len() + self.random_starts + if self.neighbours { 2 } else { 0 }
    }

    /// Point analyses per operating point (a continuation path runs all its
    /// speeds).
    pub fn analyses(&self) -> usize {
        1 + self.kicks.len()
            + self.random_starts
            + if self.neighbours {
                2 * self.neighbour_points.max(1)
            } else {
                0
            }
    }
}

/// How one start was made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", content = "value")]
pub enum StartKind {
    /// The static equilibrium.
    Equilibrium,
    /// The equilibrium with this added to X'.
    Kicked(f64),
    /// Random start number k.
    Random(usize),
    /// Continuation from the lower neighbouring speed.
    RunUp,
    /// Continuation from the upper neighbouring speed.
    RunDown,
}

impl std::fmt::Display for StartKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartKind::Equilibrium => write!(f, "equilibrium"),
            StartKind::Kicked(k) => write!(f, "kick {k:+}"),
            StartKind::Random(k) => write!(f, "random {k}"),
            StartKind::RunUp => write!(f, "run-up"),
            StartKind::RunDown => write!(f, "run-down"),
        }
    }
}

/// One start and where it went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartRecord {
    /// How it was made.
    pub kind: StartKind,
    /// Initial `(X, X')` (dimensionless; None for continuation).
    pub x0: Option<(f64, f64)>,
    /// Index of the attractor reached.
    pub attractor: usize,
    /// Class reached.
    pub class: PointClass,
    /// Dynamic factor of the motion reached.
    pub dynamic_factor: Option<f64>,
    /// LLE per tau.
    pub lle: Option<f64>,
    /// Why the run failed.
    pub error: Option<String>,
}

/// One attractor of the point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearAttractor {
    /// Class.
    pub class: PointClass,
    /// Basin fraction: share of the starts that reached it.
    pub fraction: f64,
    /// Starts that reached it.
    pub starts: usize,
    /// Largest dynamic factor among them.
    pub dynamic_factor: Option<f64>,
    /// For a rated study (`[rating]`), the largest dynamic factor the ISO
    /// 6336 rating allows at this speed (`S_H >= S_Hmin`, `S_F >= S_Fmin`
    /// for both gears); None without a rating (issue 38: the rating, not a
    /// fixed limit, judges the load where there is one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allowable_dynamic_factor: Option<f64>,
    /// Largest LLE per tau among them.
    pub lle: Option<f64>,
    /// Its Poincaré points `(X, X')` (from its first start).
    pub poincare: Vec<(f64, f64)>,
    /// The starts that reached it, by kind (e.g. `equilibrium`, `run-down`).
    pub reached_from: Vec<String>,
}

impl GearAttractor {
    /// Periodic, within the load limit (`None`: no limit) and, for a
    /// rated study, within the rating's allowable dynamic factor — the
    /// load side of "stable" as a sweep point judges it
    /// ([`crate::sweep::SweepPoint::load_within`]).
    pub fn is_good(&self, limit: Option<f64>) -> bool {
        let within = |l: f64| self.dynamic_factor.is_some_and(|d| d <= l);
        self.class.is_periodic()
            && limit.is_none_or(within)
            && self.allowable_dynamic_factor.is_none_or(within)
    }
}

/// The attractors at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointBasins {
    /// Omega.
    pub omega: f64,
    /// Pinion speed, rpm.
    pub rpm: Option<f64>,
    /// Attractors in order of first appearance.
    pub attractors: Vec<GearAttractor>,
    /// Every start.
    pub starts: Vec<StartRecord>,
}

impl PointBasins {
    /// Share of the starts that reached an attractor that is not periodic,
    /// failed, or exceeds the load limit.
    pub fn bad_fraction(&self, limit: Option<f64>) -> f64 {
        self.attractors
            .iter()
            .filter(|a| !a.is_good(limit))
            .fold(0.0, |s, a| s + a.fraction)
    }
}

/// Seed of the random starts of the point at `omega`.
fn point_seed(seed: u64, omega: f64) -> u64 {
    seed ^ omega.to_bits().rotate_left(17)
}

/// The starts of `case`'s operating point, except the continuations.
fn direct_starts(case: &Case, spec: &BasinSpec) -> Vec<(StartKind, PointStart)> {
    let eq = equilibrium(case);
    let rate = eq.len() / 2;
    let mut out = vec![(
        StartKind::Equilibrium,
        PointStart::Initial(InitialState::Equilibrium),
    )];
    for &k in &spec.kicks {
        out.push((
            StartKind::Kicked(k),
            PointStart::Initial(InitialState::Kicked(k)),
        ));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(point_seed(spec.seed, case.omega));
    for k in 0..spec.random_starts {
        let mut x = eq.clone();
        x[0] += spec.box_displacement * rng.random_range(-1.0..=1.0);
        x[rate] += spec.box_velocity * case.omega * rng.random_range(-1.0..=1.0);
        out.push((StartKind::Random(k), PointStart::State(x)));
    }
    out
}

/// A start of a basin study before it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum BasinJob {
    /// From a given state (equilibrium, kicked, random).
    Direct(PointStart),
    /// Continuation over the speeds `path` (ending at the point), its final
    /// state the start; `None` at the end of the Omega range, where that
    /// side has no neighbour.
    Neighbour(Option<Vec<f64>>),
}

/// Every start of the operating point of `case`, in the order of the
/// records: the direct starts, then the run-up and run-down continuations.
/// A function of the case and the spec alone (a shard recomputes it).
pub fn basin_jobs(case: &Case, spec: &BasinSpec) -> Vec<(StartKind, BasinJob)> {
    let mut jobs: Vec<(StartKind, BasinJob)> = direct_starts(case, spec)
        .into_iter()
        .map(|(k, s)| (k, BasinJob::Direct(s)))
        .collect();
    if spec.neighbours {
        let w = case.omega;
        let n = spec.neighbour_points.max(2);
        let lo = ((1.0 - spec.neighbour_span) * w).max(OMEGA_MIN);
        let hi = ((1.0 + spec.neighbour_span) * w).min(OMEGA_MAX);
        for (kind, from) in [(StartKind::RunUp, lo), (StartKind::RunDown, hi)] {
            let path = ((from - w).abs() > 1e-12 * w).then(|| linspace(from, w, n));
            jobs.push((kind, BasinJob::Neighbour(path)));
        }
    }
    jobs
}

/// Runs one start at the operating point of `case`.
pub fn run_basin_job(case: &Case, job: &BasinJob) -> PointOutcome {
    let start = match job {
        BasinJob::Direct(s) => Some(s.clone()),
        BasinJob::Neighbour(path) => path
            .as_ref()
            .and_then(|p| continuation_start(case, Knob::Omega, p))
            .map(PointStart::State),
    };
    match start {
        Some(s) => start_point(case, case.omega, &s),
        None => Err(PointFailure::NoContinuation),
    }
}

/// Runs the starts `jobs` in parallel (one task each: a continuation start
/// costs several points).
pub fn run_basin_jobs(case: &Case, jobs: &[&BasinJob]) -> Vec<PointOutcome> {
    jobs.par_iter()
        .with_max_len(1)
        .map(|j| run_basin_job(case, j))
        .collect()
}

/// A start's kind, its initial `(X, X')` and its outcome.
type Run = (StartKind, Option<(f64, f64)>, PointOutcome);

/// Runs every start of the operating point of `case` and groups the ends.
pub fn point_basins(case: &Case, spec: &BasinSpec) -> PointBasins {
    let jobs = basin_jobs(case, spec);
    let refs: Vec<&BasinJob> = jobs.iter().map(|j| &j.1).collect();
    let outcomes = run_basin_jobs(case, &refs);
    assemble_basins(case, spec, &jobs, outcomes)
}

/// The attractors of the operating point of `case` from the outcomes of its
/// starts `jobs` ([`basin_jobs`], one outcome each, in order): the end
/// states grouped, each start's record, each attractor's basin.
pub fn assemble_basins(
    case: &Case,
    spec: &BasinSpec,
    jobs: &[(StartKind, BasinJob)],
    outcomes: Vec<PointOutcome>,
) -> PointBasins {
    let runs: Vec<Run> = jobs
        .iter()
        .zip(outcomes)
        .map(|((kind, job), r)| {
            let x0 = match job {
                BasinJob::Direct(s) => s.phase(),
                BasinJob::Neighbour(_) => None,
            };
            (*kind, x0, r)
        })
        .collect();
    let ends: Vec<EndState<2>> = runs
        .iter()
        .map(|(_, _, r)| match r {
            Ok(p) => EndState {
                class: Some(p.class),
                poincare: p
                    .poincare
                    .iter()
                    .map(|&(x, v)| SVector::from([x, v]))
                    .collect(),
            },
            Err(_) => EndState {
                class: None,
                poincare: vec![],
            },
        })
        .collect();
    let groups = group(&ends, spec.tolerance);
    let mut index = vec![0; runs.len()];
    for (a, g) in groups.iter().enumerate() {
        for &m in &g.members {
            index[m] = a;
        }
    }
    let starts: Vec<StartRecord> = runs
        .iter()
        .zip(&index)
        .map(|((kind, x0, r), &a)| StartRecord {
            kind: *kind,
            x0: *x0,
            attractor: a,
            class: match r {
                Ok(p) => PointClass::Motion(p.class),
                Err(_) => PointClass::Failed,
            },
            dynamic_factor: r.as_ref().ok().map(|p| p.dynamic_factor),
            lle: r.as_ref().ok().and_then(|p| p.lle),
            error: r.as_ref().err().map(PointFailure::to_string),
        })
        .collect();
    let attractors = groups
        .iter()
        .map(|g| {
            let members: Vec<&StartRecord> = g.members.iter().map(|&m| &starts[m]).collect();
            let first = &runs[g.members[0]].2;
            let mut reached_from: Vec<String> = vec![];
            for s in &members {
                let name = match s.kind {
                    StartKind::Random(_) => "random".to_string(),
                    k => k.to_string(),
                };
                if !reached_from.contains(&name) {
                    reached_from.push(name);
                }
            }
            GearAttractor {
                class: g.class.map_or(PointClass::Failed, PointClass::Motion),
                fraction: g.fraction,
                starts: g.members.len(),
                dynamic_factor: members
                    .iter()
                    .filter_map(|s| s.dynamic_factor)
                    .reduce(f64::max),
                allowable_dynamic_factor: g
                    .members
                    .iter()
                    .filter_map(|&m| runs[m].2.as_ref().ok()?.allowable_dynamic_factor)
                    .reduce(f64::min),
                lle: members.iter().filter_map(|s| s.lle).reduce(f64::max),
                poincare: first
                    .as_ref()
                    .map(|p| p.poincare.clone())
                    .unwrap_or_default(),
                reached_from,
            }
        })
        .collect();
    let rpm = case.groups.scale.as_ref().map(|s| s.rpm(case.omega));
    PointBasins {
        omega: case.omega,
        rpm,
        attractors,
        starts,
    }
}

/// One point of a basin scan: where, and its attractors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanPoint {
    /// Value of the first (x) parameter.
    pub x: f64,
    /// Value of the second (y) parameter, for a map.
    pub y: Option<f64>,
    /// The attractors (or why the point could not be set up).
    pub basins: Result<PointBasins, KnobError>,
}

/// The axes of a basin scan: `x`, and `y` for a grid.
pub type ScanAxes<'a> = ((&'a Knob, &'a [f64]), Option<(&'a Knob, &'a [f64])>);

/// The points of a scan, y-major: `(x, y)` of point `p = j * nx + i`.
pub fn scan_points(axes: ScanAxes<'_>) -> Vec<(f64, Option<f64>)> {
    let (x, y) = axes;
    let ys: Vec<Option<f64>> = match y {
        Some((_, v)) => v.iter().map(|&v| Some(v)).collect(),
        None => vec![None],
    };
    ys.into_iter()
        .flat_map(|yv| x.1.iter().map(move |&xv| (xv, yv)))
        .collect()
}

/// The case at a scan point (why not, if the parameters cannot be set).
pub fn scan_case(
    case: &Case,
    axes: ScanAxes<'_>,
    at: (f64, Option<f64>),
) -> Result<Case, KnobError> {
    let (x, y) = axes;
    let c = match (y, at.1) {
        (Some((k, _)), Some(v)) => k.apply(case, v)?,
        _ => case.clone(),
    };
    x.0.apply(&c, at.0)
}

/// Basin studies along one axis, or over a grid of two (`y`), each point
/// from the case with the parameters set. Points run one after the other,
/// each with its starts in parallel.
pub fn basin_scan(
    case: &Case,
    x: (&Knob, &[f64]),
    y: Option<(&Knob, &[f64])>,
    spec: &BasinSpec,
    tick: &(dyn Fn() + Sync),
) -> Vec<ScanPoint> {
    scan_points((x, y))
        .into_iter()
        .map(|at| {
            let p = ScanPoint {
                x: at.0,
                y: at.1,
                basins: scan_case(case, (x, y), at).map(|c| point_basins(&c, spec)),
            };
            tick();
            p
        })
        .collect()
}

/// A scan axis by name (as `gearchaos basins --x NAME:FROM:TO:N` gives it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanAxis {
    /// The knob's name (dotted key, `omega` or `rpm`).
    pub param: String,
    /// Its values.
    pub values: Vec<f64>,
}

/// Everything a basin run computes from, besides the study: the starts,
/// the scan axes (none: the study's operating point) and the load limit.
/// Recorded in the shard files, so that `merge` rebuilds the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinTask {
    /// The starts tried at each point.
    pub spec: BasinSpec,
    /// The first scan axis.
    pub x: Option<ScanAxis>,
    /// The second scan axis (a grid).
    pub y: Option<ScanAxis>,
    /// Dynamic factor above which a periodic attractor counts as bad.
    pub load_limit: Option<f64>,
}
