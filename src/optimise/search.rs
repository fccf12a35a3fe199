//! Derivative-free global search on the unit box: particle swarm (argmin's
//! `ParticleSwarm`) followed by a Nelder–Mead polish (argmin's `NelderMead`),
//! seeded, within an evaluation budget, with every evaluation cached and
//! recorded in a deterministic order.
//!
//! ## Why these solvers
//! The objective of a gear design is built from Lyapunov exponents and motion
//! classes over a speed window: it is piecewise constant in places (the
//! non-periodic fraction jumps when one speed changes class), has jumps where
//! attractors appear or vanish, and is noisy on the scale of the LLE's
//! convergence. Gradients are meaningless there. A particle swarm samples the
//! whole box and is not trapped by one jump; Nelder–Mead then refines the best
//! region using only comparisons of values, which a rough landscape does not
//! mislead as much as finite-difference gradients would. Both need only cost
//! values; the swarm evaluates a generation as one batch, which runs in
//! parallel.
//!
//! ## Budget and bounds
//! `budget` counts *distinct* evaluations (the cache serves repeats for free).
//! The swarm gets `global_fraction` of it; the polish gets the rest and its
//! iteration count is chosen so that even the worst case (a shrink step every
//! iteration) stays inside the budget. With `fill_budget` (the calibration)
//! a polish that stops at that cap with budget left restarts from the best
//! point on a simplex half as wide, until the budget is spent, a restart
//! converges or finds nothing new. The search runs on the unit box
//! `[0, 1]^d`; the swarm clamps to it, and Nelder–Mead points outside it are
//! evaluated at their projection plus a distance penalty, so no evaluation
//! ever leaves the box.
//!
//! ## What is recorded
//! Besides every evaluation, the result keeps how argmin ended each stage
//! ([`Termination`]: its termination status and iterations); a search that
//! cannot run says why ([`SearchError`]).
//!
//! ## References
//! * J. Kennedy, R. Eberhart, *Particle swarm optimization*, ICNN 1995.
//! * J. A. Nelder, R. Mead, *A simplex method for function minimization*,
//!   Computer Journal 7 (1965) 308–313.

use argmin::core::{
    CostFunction, Error as ArgminError, Executor, State, TerminationReason, TerminationStatus,
};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

/// A cost on the unit box `[0, 1]^dim` (lower is better).
pub trait Objective: Sync {
    /// What one evaluation yields besides its cost (kept in the history).
    type Detail: Clone + Send + Sync;
    /// Dimension of the box.
    fn dim(&self) -> usize;
    /// Cost and detail at `u` (every component in `[0, 1]`).
    fn evaluate(&self, u: &[f64]) -> (f64, Self::Detail);
}

/// Search settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SearchSettings {
    /// Distinct evaluations allowed.
    pub budget: usize,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
    /// Swarm size.
    pub particles: usize,
    /// Share of the budget for the swarm.
    pub global_fraction: f64,
    /// Restart the polish from the best point while it stops at its
    /// iteration cap with budget left, so the whole budget is used (the
    /// cap assumes a shrink step every iteration, d + 2 evaluations, which
    /// rarely happens). Off for the optimiser (its results as before), on
    /// for the calibration.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fill_budget: bool,
}

/// Which stage made an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Particle swarm.
    Global,
    /// Nelder–Mead polish.
    Local,
}

impl Phase {
    /// Name for files.
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Global => "global",
            Phase::Local => "local",
        }
    }
}

/// One distinct evaluation.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Evaluation<D> {
    /// Point in the unit box.
    pub u: Vec<f64>,
    /// Cost.
    pub cost: f64,
    /// Detail.
    pub detail: D,
    /// Stage.
    pub phase: Phase,
}

/// The search outcome (serialisable: a search run on its own hands it to
/// the window stage, `optimise --search-only` / `--from-search`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SearchResult<D> {
    /// Best point found.
    pub best_u: Vec<f64>,
    /// Its cost.
    pub best_cost: f64,
    /// Its detail.
    pub best_detail: D,
    /// Every distinct evaluation in a deterministic order.
    pub history: Vec<Evaluation<D>>,
    /// Requests served from the cache.
    pub cache_hits: usize,
    /// How the swarm and the polish ended, as argmin reported it (absent
    /// in a search written before it was recorded).
    #[serde(default)]
    pub termination: Termination,
}

/// How the two stages of a search ended.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Termination {
    /// The particle swarm (None when nothing was searched: a box of
    /// dimension 0).
    pub global: Option<StageEnd>,
    /// The Nelder–Mead polish (None when the swarm left it no budget).
    pub local: Option<StageEnd>,
}

/// How one argmin run ended: its termination status and the iterations
/// it made.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StageEnd {
    /// argmin's termination status.
    pub status: StopReason,
    /// Its text, as argmin words it (e.g. `Maximum number of iterations
    /// reached`).
    pub text: String,
    /// Iterations made.
    pub iterations: u64,
}

/// argmin's `TerminationStatus` / `TerminationReason`, as recorded.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The iteration budget was reached.
    MaxItersReached,
    /// The target cost was reached.
    TargetCostReached,
    /// Interrupted (SIGINT, SIGTERM, SIGHUP).
    Interrupt,
    /// The solver's own convergence test passed (Nelder–Mead: the spread
    /// of the simplex's costs is below its tolerance).
    SolverConverged,
    /// The time limit was reached.
    Timeout,
    /// The solver stopped for the reason given.
    SolverExit(String),
    /// The run ended without a termination status.
    NotTerminated,
}

impl StageEnd {
    fn of(status: &TerminationStatus, iterations: u64) -> Self {
        let status_of = |r: &TerminationReason| match r {
            TerminationReason::MaxItersReached => StopReason::MaxItersReached,
            TerminationReason::TargetCostReached => StopReason::TargetCostReached,
            TerminationReason::Interrupt => StopReason::Interrupt,
            TerminationReason::SolverConverged => StopReason::SolverConverged,
            TerminationReason::Timeout => StopReason::Timeout,
            TerminationReason::SolverExit(why) => StopReason::SolverExit(why.clone()),
        };
        StageEnd {
            status: match status {
                TerminationStatus::Terminated(r) => status_of(r),
                TerminationStatus::NotTerminated => StopReason::NotTerminated,
            },
            text: status.to_string(),
            iterations,
        }
    }
}

impl std::fmt::Display for StageEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} after {} iterations", self.text, self.iterations)
    }
}

/// Why a search could not run.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// argmin's particle swarm failed.
    #[error("particle swarm: {error}")]
    Swarm {
        /// What argmin reported.
        error: ArgminError,
    },
    /// The particle swarm ended without a best point.
    #[error("particle swarm returned no best point")]
    NoSwarmBest,
    /// The Nelder–Mead polish could not be set up from its start simplex
    /// (a bad setting).
    #[error("Nelder-Mead: {error}")]
    PolishSetup {
        /// What argmin reported.
        error: ArgminError,
    },
    /// argmin's Nelder–Mead polish failed.
    #[error("Nelder-Mead: {error}")]
    Polish {
        /// What argmin reported.
        error: ArgminError,
    },
    /// The search made no evaluation.
    #[error("no evaluation was made")]
    NoEvaluation,
}

/// Cost and detail by the exact bits of the point.
type Cache<D> = HashMap<Vec<u64>, (f64, D)>;

fn key(u: &[f64]) -> Vec<u64> {
    u.iter().map(|x| x.to_bits()).collect()
}

/// The evaluations of an interrupted search (its checkpoint journal) and
/// where new evaluations are recorded: a resumed search replays the same
/// requests (it is deterministic), takes the known evaluations instead of
/// computing them, and so ends with exactly the history, best point and
/// cache hits of an uninterrupted one.
pub struct Checkpoint<'a, D> {
    /// Known evaluations by the exact bits of the point: cost and detail.
    pub known: HashMap<Vec<u64>, (f64, D)>,
    /// Called with every evaluation computed now (point, cost, detail).
    pub record: &'a (dyn Fn(&[f64], f64, &D) + Sync),
}

/// The cache key of a point: its exact bits.
pub fn point_key(u: &[f64]) -> Vec<u64> {
    key(u)
}

/// Caches evaluations by exact coordinates and records them in request order.
pub struct Evaluator<'o, O: Objective> {
    objective: &'o O,
    checkpoint: Option<&'o Checkpoint<'o, O::Detail>>,
    cache: Mutex<Cache<O::Detail>>,
    history: Mutex<Vec<Evaluation<O::Detail>>>,
    phase: Mutex<Phase>,
    hits: Mutex<usize>,
    tick: &'o (dyn Fn() + Sync),
}

impl<'o, O: Objective> Evaluator<'o, O> {
    /// An empty cache over `objective`; `tick` is called per distinct evaluation.
    pub fn new(objective: &'o O, tick: &'o (dyn Fn() + Sync)) -> Self {
        Self {
            objective,
            checkpoint: None,
            cache: Mutex::new(HashMap::new()),
            history: Mutex::new(Vec::new()),
            phase: Mutex::new(Phase::Global),
            hits: Mutex::new(0),
            tick,
        }
    }

    fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
        // A poisoned lock only means another evaluation panicked; the data is
        // still consistent (inserts are single statements).
        m.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Distinct evaluations so far.
    pub fn count(&self) -> usize {
        Self::lock(&self.history).len()
    }

    /// Evaluates a batch: uncached points in parallel, recorded in input order.
    pub fn batch(&self, points: &[Vec<f64>]) -> Vec<(f64, O::Detail)> {
        let phase = *Self::lock(&self.phase);
        let mut todo: Vec<Vec<f64>> = Vec::new();
        {
            let cache = Self::lock(&self.cache);
            for p in points {
                if !cache.contains_key(&key(p)) && !todo.iter().any(|q| key(q) == key(p)) {
                    todo.push(p.clone());
                }
            }
        }
        *Self::lock(&self.hits) += points.len() - todo.len();
        let fresh: Vec<(f64, O::Detail)> = todo
            .par_iter()
            .map(|u| {
                let known = self.checkpoint.and_then(|c| c.known.get(&key(u)));
                let r = match known {
                    Some(k) => k.clone(),
                    None => {
                        let r = self.objective.evaluate(u);
                        if let Some(c) = self.checkpoint {
                            (c.record)(u, r.0, &r.1);
                        }
                        r
                    }
                };
                (self.tick)();
                r
            })
            .collect();
        {
            let mut cache = Self::lock(&self.cache);
            let mut hist = Self::lock(&self.history);
            for (u, (c, d)) in todo.into_iter().zip(fresh) {
                cache.insert(key(&u), (c, d.clone()));
                hist.push(Evaluation {
                    u,
                    cost: c,
                    detail: d,
                    phase,
                });
            }
        }
        let cache = Self::lock(&self.cache);
        points
            .iter()
            .map(|p| cache.get(&key(p)).cloned().expect("evaluated above"))
            .collect()
    }

    /// Evaluates one point (cached).
    pub fn one(&self, u: &[f64]) -> (f64, O::Detail) {
        self.batch(&[u.to_vec()]).remove(0)
    }

    fn set_phase(&self, p: Phase) {
        *Self::lock(&self.phase) = p;
    }

    /// The recorded evaluations.
    pub fn history(&self) -> Vec<Evaluation<O::Detail>> {
        Self::lock(&self.history).clone()
    }
}

struct Problem<'e, 'o, O: Objective> {
    eval: &'e Evaluator<'o, O>,
}

fn project(u: &[f64]) -> (Vec<f64>, f64) {
    let p: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    let d = u
        .iter()
        .zip(&p)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    (p, d)
}

/// Added per unit distance outside the box for Nelder–Mead trial points.
const OUTSIDE_PENALTY: f64 = 1e3;

/// One Nelder–Mead polish from `start` (its simplex `step` wide on the
/// unit box) within `remaining` distinct evaluations (its iteration cap:
/// the worst case, a shrink step every iteration, stays inside); none when
/// the budget leaves no simplex.
fn polish<O: Objective>(
    eval: &Evaluator<'_, O>,
    start: &[f64],
    remaining: usize,
    step: f64,
) -> Result<Option<StageEnd>, SearchError> {
    let d = start.len();
    if remaining <= d + 1 {
        return Ok(None);
    }
    let nm_iters = ((remaining - (d + 1)) / (d + 2)) as u64;
    let simplex: Vec<Vec<f64>> = std::iter::once(start.to_vec())
        .chain((0..d).map(|i| {
            let mut v = start.to_vec();
            // Step inwards so the start simplex lies in the box.
            v[i] = if v[i] + step <= 1.0 {
                v[i] + step
            } else {
                v[i] - step
            };
            v
        }))
        .collect();
    let nm = NelderMead::new(simplex)
        .with_sd_tolerance(1e-6)
        .map_err(|error| SearchError::PolishSetup { error })?;
    let res = Executor::new(Problem { eval }, nm)
        .configure(|st| st.max_iters(nm_iters))
        .run()
        .map_err(|error| SearchError::Polish { error })?;
    Ok(Some(StageEnd::of(
        res.state().get_termination_status(),
        res.state().get_iter(),
    )))
}

impl<O: Objective> CostFunction for Problem<'_, '_, O> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        let (p, d) = project(u);
        Ok(self.eval.one(&p).0 + OUTSIDE_PENALTY * d)
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        let proj: Vec<(Vec<f64>, f64)> = params.iter().map(|p| project(p.borrow())).collect();
        let pts: Vec<Vec<f64>> = proj.iter().map(|(p, _)| p.clone()).collect();
        let costs = self.eval.batch(&pts);
        Ok(costs
            .iter()
            .zip(&proj)
            .map(|((c, _), (_, d))| c + OUTSIDE_PENALTY * d)
            .collect())
    }
}

/// Runs the global search and the local polish on `objective`.
pub fn search<O: Objective>(
    objective: &O,
    s: &SearchSettings,
    tick: &(dyn Fn() + Sync),
) -> Result<SearchResult<O::Detail>, SearchError> {
    search_with(objective, s, tick, None)
}

/// [`search`] with a checkpoint: known evaluations are taken, new ones
/// recorded.
pub fn search_with<'o, O: Objective>(
    objective: &'o O,
    s: &SearchSettings,
    tick: &'o (dyn Fn() + Sync),
    checkpoint: Option<&'o Checkpoint<'o, O::Detail>>,
) -> Result<SearchResult<O::Detail>, SearchError> {
    let d = objective.dim();
    let mut eval = Evaluator::new(objective, tick);
    eval.checkpoint = checkpoint;
    if d == 0 {
        let (c, det) = eval.one(&[]);
        return Ok(SearchResult {
            best_u: vec![],
            best_cost: c,
            best_detail: det.clone(),
            history: eval.history(),
            cache_hits: 0,
            termination: Termination::default(),
        });
    }
    // A budget smaller than the swarm shrinks the swarm: the budget is a cap.
    let particles = s.particles.min(s.budget).max(1);
    let global_budget = ((s.budget as f64 * s.global_fraction).floor() as usize).max(particles);
    let iters = (global_budget / particles).saturating_sub(1) as u64;
    let problem = Problem { eval: &eval };
    let rng = rand_chacha::ChaCha8Rng::seed_from_u64(s.seed);
    let pso = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), particles).with_rng_generator(rng);
    let res = Executor::new(problem, pso)
        .configure(|st| st.max_iters(iters))
        .run()
        .map_err(|error| SearchError::Swarm { error })?;
    let global = StageEnd::of(res.state().get_termination_status(), res.state().get_iter());
    let global_best = res
        .state()
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or(SearchError::NoSwarmBest)?;

    eval.set_phase(Phase::Local);
    let used = eval.count();
    let remaining = s.budget.saturating_sub(used);
    let mut local = polish(&eval, &global_best, remaining, 0.1)?;
    let mut step = 0.1;
    while s.fill_budget
        && local
            .as_ref()
            .is_some_and(|l| l.status == StopReason::MaxItersReached)
    {
        let before = eval.count();
        let Some(best) = Evaluator::<O>::lock(&eval.history)
            .iter()
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .map(|e| e.u.clone())
        else {
            break;
        };
        // Each restart's simplex is half the last one's: a restart from an
        // unchanged best point would otherwise meet only cached points.
        step *= 0.5;
        let again = polish(&eval, &best, s.budget.saturating_sub(before), step)?;
        if again.is_none() || eval.count() == before {
            break;
        }
        local = again;
    }
    let history = eval.history();
    let best = history
        .iter()
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .ok_or(SearchError::NoEvaluation)?;
    let hits = *Evaluator::<O>::lock(&eval.hits);
    Ok(SearchResult {
        best_u: best.u.clone(),
        best_cost: best.cost,
        best_detail: best.detail.clone(),
        history: history.clone(),
        cache_hits: hits,
        termination: Termination {
            global: Some(global),
            local,
        },
    })
}
