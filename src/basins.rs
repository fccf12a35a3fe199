//! # Basins of attraction: which attractors coexist, and how often each is reached
//!
//! Owns the grouping of end states into attractors and their basin
//! fractions, for any system: a caller runs its system from many starts
//! ([`end_states`] does it for any [`OdeSystem`] with a forcing period; the
//! gear pair uses its full verdict pipeline, `sweep::basins`), hands the end
//! states here ([`EndState`]: the motion class and the Poincaré set
//! reached) and gets the attractors ([`group`]) with the starts that
//! reached each.
//!
//! Two end states belong to the same attractor when
//! * both failed (diverged), or
//! * both are `period-n` with the same `n` and their Poincaré sets coincide
//!   as sets: every point of one lies within `tolerance` (max norm, scaled
//!   by `1 + |point|`) of a point of the other (the symmetric Hausdorff
//!   distance), so the same orbit entered at another phase matches; or
//! * both are of the same non-periodic class (quasi-periodic, chaotic,
//!   unresolved) and their Poincaré clouds overlap: per coordinate, the
//!   intersection of the two ranges covers at least half of the shorter
//!   range. A chaotic attractor sampled from two starts is the same cloud,
//!   not the same points, so only its extent can be compared.
//!
//! Grouping is greedy in start order (each end state joins the first
//! attractor whose first member matches), so the result does not depend on
//! the thread that computed a start.
//!
//! A basin fraction estimated from `n` starts drawn at random has the
//! binomial standard error `sqrt(p (1 - p) / n)` ([`Attractor::standard_error`]).

use crate::classify::{classify, ClassifySettings, MotionClass};
use crate::ode::{OdeSystem, State};
use crate::trajectory::{run, RunConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Where one start ended.
#[derive(Debug, Clone, PartialEq)]
pub struct EndState<const N: usize> {
    /// The motion class reached (None: the run failed).
    pub class: Option<MotionClass>,
    /// Poincaré points of the recorded motion (the orbit's n points for a
    /// periodic one).
    pub poincare: Vec<State<N>>,
}

/// One attractor found: its class and the starts that reached it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attractor {
    /// The motion class (None: runs that failed).
    pub class: Option<MotionClass>,
    /// Indices of the starts that reached it, increasing.
    pub members: Vec<usize>,
    /// Share of all starts, 0..1.
    pub fraction: f64,
}

impl Attractor {
    /// Binomial standard error of the fraction for `starts` random starts.
    pub fn standard_error(&self, starts: usize) -> f64 {
        let p = self.fraction;
        (p * (1.0 - p) / starts.max(1) as f64).sqrt()
    }
}

/// Default tolerance of [`same_attractor`] for periodic sets (relative).
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

fn close<const N: usize>(a: &State<N>, b: &State<N>, tol: f64) -> bool {
    (a - b).amax() <= tol * (1.0 + a.amax().max(b.amax()))
}

/// Whether every point of `a` lies within `tol` of some point of `b`.
fn covered<const N: usize>(a: &[State<N>], b: &[State<N>], tol: f64) -> bool {
    a.iter().all(|p| b.iter().any(|q| close(p, q, tol)))
}

/// Per-coordinate `(min, max)` of a cloud.
fn extent<const N: usize>(pts: &[State<N>]) -> [(f64, f64); N] {
    let mut e = [(f64::INFINITY, f64::NEG_INFINITY); N];
    for p in pts {
        for (i, r) in e.iter_mut().enumerate() {
            r.0 = r.0.min(p[i]);
            r.1 = r.1.max(p[i]);
        }
    }
    e
}

/// Whether two clouds overlap on at least half the shorter range in every
/// coordinate (ranges thinner than `tol` count as points).
fn overlap<const N: usize>(a: &[State<N>], b: &[State<N>], tol: f64) -> bool {
    if a.is_empty() || b.is_empty() {
        return a.is_empty() && b.is_empty();
    }
    let (ea, eb) = (extent(a), extent(b));
    ea.iter().zip(&eb).all(|(&(a0, a1), &(b0, b1))| {
        let pad = tol * (1.0 + a0.abs().max(a1.abs()).max(b0.abs()).max(b1.abs()));
        let inter = a1.min(b1) - a0.max(b0);
        let shorter = (a1 - a0).min(b1 - b0);
        inter + pad >= 0.5 * shorter
    })
}

/// Whether `a` and `b` reached the same attractor (module docs).
pub fn same_attractor<const N: usize>(a: &EndState<N>, b: &EndState<N>, tol: f64) -> bool {
    match (a.class, b.class) {
        (None, None) => true,
        (Some(MotionClass::Periodic(n)), Some(MotionClass::Periodic(m))) => {
            n == m
                && covered(&a.poincare, &b.poincare, tol)
                && covered(&b.poincare, &a.poincare, tol)
        }
        (Some(x), Some(y)) if x == y => overlap(&a.poincare, &b.poincare, tol),
        _ => false,
    }
}

/// Groups end states into attractors, in order of first appearance.
pub fn group<const N: usize>(ends: &[EndState<N>], tol: f64) -> Vec<Attractor> {
    let mut firsts: Vec<usize> = vec![];
    let mut members: Vec<Vec<usize>> = vec![];
    for (i, e) in ends.iter().enumerate() {
        match firsts
            .iter()
            .position(|&f| same_attractor(&ends[f], e, tol))
        {
            Some(k) => members[k].push(i),
            None => {
                firsts.push(i);
                members.push(vec![i]);
            }
        }
    }
    let n = ends.len().max(1) as f64;
    firsts
        .iter()
        .zip(members)
        .map(|(&f, m)| Attractor {
            class: ends[f].class,
            fraction: m.len() as f64 / n,
            members: m,
        })
        .collect()
}

/// Runs `sys` from every start (in parallel, results in start order) as
/// `cfg` says (with the LLE) and classifies each end from its Poincaré
/// points and LLE: the end states of a basin study of any system with a
/// forcing period.
pub fn end_states<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    starts: &[State<N>],
    cfg: &RunConfig,
    settings: &ClassifySettings,
) -> Vec<EndState<N>> {
    let mut cfg = cfg.clone();
    cfg.lyapunov = true;
    starts
        .par_iter()
        .map(|x0| match run(sys, *x0, &cfg, |_| {}) {
            Ok(out) => {
                let l = out.lle.expect("asked for");
                EndState {
                    class: Some(classify(&out.poincare, l.per_time, l.convergence, settings)),
                    poincare: out.poincare,
                }
            }
            Err(_) => EndState {
                class: None,
                poincare: vec![],
            },
        })
        .collect()
}
