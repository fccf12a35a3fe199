//! # Motion classes: the decision and its evidence
//!
//! Owns the decision *periodic / quasi-periodic / chaotic / unresolved* and
//! the indicators behind it (MODEL.md section 5, now measured):
//!
//! | class | evidence required |
//! |---|---|
//! | `period-n` | a periodic orbit of period n found by shooting, every Floquet multiplier inside the unit circle, and the trajectory contracting onto it (the analysis decides this; the long-run method: Poincaré points repeating with period n and LLE <= `lle_tolerance`) |
//! | `quasi-periodic` | no periodic orbit up to `max_period`, `abs(LLE) <= lle_tolerance`, and the Poincaré points on a closed invariant curve ([`closed_curve`]) |
//! | `chaotic` | LLE > `lle_tolerance` and > 2 x its convergence, **and** a second indicator: the 0–1 test `K >= zero_one_threshold` ([`zero_one`]) or, with a time history, the broadband spectral fraction `>= broadband_threshold` |
//! | `unresolved` | anything else, with the reason (never a guess) |
//!
//! A positive LLE above the tolerance never gives `quasi-periodic`.
//!
//! "Repeat with period n" means: over the second half of the recorded section
//! points, `max_k |P_{k+n} - P_k|_inf <= poincare_tolerance * (1 + max|P|)`,
//! with n the smallest such period.
//!
//! ## The closed-curve test
//! On an invariant circle the map is a circle homeomorphism, which keeps
//! the cyclic order of points. The Poincaré points are projected on their
//! two principal axes and ordered by angle about their centroid; the images
//! of the points (point k -> point k+1), taken in that order, must be in
//! angular order again up to one wrap-around. `order_fraction` is
//! `1 - (descents - 1) / points` of the images' ranks around the cycle (1 for
//! a kept order, about 0.5 for scrambled points); the test passes at
//! `curve_order_fraction`. The rotation number is the mean angle advance per
//! iteration / 2 pi.
//!
//! ## References
//! * G. A. Gottwald, I. Melbourne, *A new test for chaos in deterministic
//!   systems*, Proc. R. Soc. A 460 (2004) 603–611; *On the implementation of
//!   the 0–1 test for chaos*, SIAM J. Appl. Dyn. Syst. 8 (2009) 129–145 (the
//!   correlation method used here).
//! * M. Herman, *Sur la conjugaison différentiable des difféomorphismes du
//!   cercle à des rotations*, Publ. Math. IHES 49 (1979) (circle maps).

use crate::ode::State;
use serde::{Serialize, Serializer};
use std::fmt;

/// Thresholds of the classification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ClassifySettings {
    /// Largest period searched for in the Poincaré points.
    pub max_period: usize,
    /// Relative tolerance for two Poincaré points to be the same.
    pub poincare_tolerance: f64,
    /// LLE (per unit time) below which the motion is not chaotic.
    pub lle_tolerance: f64,
    /// 0–1 test K at or above which the second chaos indicator fires.
    #[serde(default = "defaults::zero_one")]
    pub zero_one_threshold: f64,
    /// Broadband spectral fraction at or above which it fires.
    #[serde(default = "defaults::broadband")]
    pub broadband_threshold: f64,
    /// Share of order-preserving steps for a closed invariant curve.
    #[serde(default = "defaults::curve")]
    pub curve_order_fraction: f64,
}

mod defaults {
    pub fn zero_one() -> f64 {
        0.5
    }
    pub fn broadband() -> f64 {
        0.5
    }
    pub fn curve() -> f64 {
        0.9
    }
}

impl Default for ClassifySettings {
    fn default() -> Self {
        Self {
            max_period: 32,
            poincare_tolerance: 1e-4,
            lle_tolerance: 1e-3,
            zero_one_threshold: defaults::zero_one(),
            broadband_threshold: defaults::broadband(),
            curve_order_fraction: defaults::curve(),
        }
    }
}

/// The nature of the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    /// Period-n motion: n distinct Poincaré points.
    Periodic(usize),
    /// Quasi-periodic: LLE ~ 0, non-repeating points.
    QuasiPeriodic,
    /// Chaotic: LLE > 0, non-repeating points.
    Chaotic,
    /// Neither decided: long period or unsettled transient.
    Unresolved,
}

impl MotionClass {
    /// Period n for periodic motion.
    pub fn period(&self) -> Option<usize> {
        match self {
            MotionClass::Periodic(n) => Some(*n),
            _ => None,
        }
    }

    /// Short class name without the period (`periodic`, `quasi-periodic`,
    /// `chaotic`, `unresolved`).
    pub fn family(&self) -> &'static str {
        match self {
            MotionClass::Periodic(_) => "periodic",
            MotionClass::QuasiPeriodic => "quasi-periodic",
            MotionClass::Chaotic => "chaotic",
            MotionClass::Unresolved => "unresolved",
        }
    }
}

impl fmt::Display for MotionClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MotionClass::Periodic(n) => write!(f, "period-{n}"),
            other => f.write_str(other.family()),
        }
    }
}

impl Serialize for MotionClass {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A word that is not a motion class (`period-n`, `quasi-periodic`,
/// `chaotic`, `unresolved`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not a motion class (period-n, quasi-periodic, chaotic, unresolved)")]
pub struct ParseClassError {
    /// The text given.
    pub text: String,
}

impl std::str::FromStr for MotionClass {
    type Err = ParseClassError;
    /// The inverse of `Display`: `period-n`, `quasi-periodic`, `chaotic`,
    /// `unresolved`.
    fn from_str(s: &str) -> Result<Self, ParseClassError> {
        match s {
            "quasi-periodic" => Ok(MotionClass::QuasiPeriodic),
            "chaotic" => Ok(MotionClass::Chaotic),
            "unresolved" => Ok(MotionClass::Unresolved),
            _ => s
                .strip_prefix("period-")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n >= 1)
                .map(MotionClass::Periodic)
                .ok_or_else(|| ParseClassError { text: s.into() }),
        }
    }
}

impl<'de> serde::Deserialize<'de> for MotionClass {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Smallest n <= `max_period` with which the second half of `points` repeats.
pub fn poincare_period<const N: usize>(
    points: &[State<N>],
    max_period: usize,
    tolerance: f64,
) -> Option<usize> {
    let tail = &points[points.len() / 2..];
    let scale = 1.0 + tail.iter().map(|p| p.amax()).fold(0.0, f64::max);
    let tol = tolerance * scale;
    (1..=max_period).find(|&n| {
        tail.len() >= 2 * n && (0..tail.len() - n).all(|k| (tail[k + n] - tail[k]).amax() <= tol)
    })
}

/// Classifies from the Poincaré points and the LLE (`lle`,
/// `lle_convergence` per unit time): the long-run rules with the 0–1 test of
/// the points as the second chaos indicator (no spectrum), for callers that
/// keep no time history (basin scans). The 0–1 test takes the larger K of
/// the first coordinate and of coordinate `N / 2` (its rate, in the
/// position-then-velocity layout of the gear model), as the long run does.
pub fn classify<const N: usize>(
    points: &[State<N>],
    lle: f64,
    lle_convergence: f64,
    settings: &ClassifySettings,
) -> MotionClass {
    let ind = Indicators {
        lle,
        lle_convergence,
        repeat_period: poincare_period(points, settings.max_period, settings.poincare_tolerance),
        zero_one: zero_one_of(points),
        broadband: None,
        curve: closed_curve(points),
    };
    decide(&ind, settings).class
}

/// The 0–1 test K of `points` (module docs of [`classify`]): the larger of
/// coordinate 0 and coordinate `N / 2`; `None` below
/// [`ZERO_ONE_MIN_SAMPLES`] points.
pub fn zero_one_of<const N: usize>(points: &[State<N>]) -> Option<f64> {
    let k_of = |i: usize| zero_one(&points.iter().map(|p| p[i]).collect::<Vec<_>>());
    match (k_of(0), k_of(N / 2)) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// The measured indicators of a recorded motion.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Indicators {
    /// LLE per unit time (NaN when not computed).
    pub lle: f64,
    /// How far the running LLE still moves.
    pub lle_convergence: f64,
    /// Smallest period with which the Poincaré points repeat.
    pub repeat_period: Option<usize>,
    /// 0–1 test K of the Poincaré X samples.
    pub zero_one: Option<f64>,
    /// Broadband spectral fraction (with a time history).
    pub broadband: Option<f64>,
    /// Closed-curve test of the Poincaré points.
    pub curve: Option<CurveTest>,
}

/// A decision with the tests that fired and, when unresolved, why.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Decision {
    /// The class.
    pub class: MotionClass,
    /// The tests that support it.
    pub fired: Vec<String>,
    /// Why nothing was decided (unresolved only).
    pub reason: Option<String>,
}

/// The long-run decision from measured indicators (module docs).
pub fn decide(ind: &Indicators, s: &ClassifySettings) -> Decision {
    let tol = s.lle_tolerance;
    let lle = ind.lle;
    let mut fired = vec![];
    if !lle.is_finite() {
        return Decision {
            class: MotionClass::Unresolved,
            fired,
            reason: Some("no Lyapunov exponent (solver.lyapunov = false)".into()),
        };
    }
    let clearly_positive = lle > tol && lle > 2.0 * ind.lle_convergence;
    if let Some(n) = ind.repeat_period {
        fired.push(format!("poincare-repeat (period {n})"));
        if lle <= tol {
            fired.push(format!("lle {lle:+.2e} <= tolerance"));
            return Decision {
                class: MotionClass::Periodic(n),
                fired,
                reason: None,
            };
        }
        return Decision {
            class: MotionClass::Unresolved,
            fired,
            reason: Some(format!(
                "the Poincaré points repeat with period {n} but the LLE {lle:+.2e} exceeds the tolerance {tol:e}"
            )),
        };
    }
    let zero_one = ind.zero_one.filter(|k| *k >= s.zero_one_threshold);
    let broad = ind.broadband.filter(|b| *b >= s.broadband_threshold);
    if clearly_positive {
        fired.push(format!(
            "lle {lle:+.2e} > tolerance and > 2 x convergence {:.1e}",
            ind.lle_convergence
        ));
        if let Some(k) = zero_one {
            fired.push(format!("zero-one K = {k:.2}"));
        }
        if let Some(b) = broad {
            fired.push(format!("broadband fraction {b:.2}"));
        }
        if zero_one.is_some() || broad.is_some() {
            return Decision {
                class: MotionClass::Chaotic,
                fired,
                reason: None,
            };
        }
        return Decision {
            class: MotionClass::Unresolved,
            fired,
            reason: Some(format!(
                "the LLE {lle:+.2e} is positive but no second chaos indicator agrees (0-1 test K = {}, broadband fraction {})",
                ind.zero_one.map_or(
                    format!("n/a: fewer than {ZERO_ONE_MIN_SAMPLES} section samples"),
                    |k| format!("{k:.2}")
                ),
                ind.broadband.map_or("n/a".into(), |b| format!("{b:.2}"))
            )),
        };
    }
    if lle.abs() <= tol {
        fired.push(format!("|lle| {:.2e} <= tolerance", lle.abs()));
        match &ind.curve {
            Some(c) if c.order_fraction >= s.curve_order_fraction => {
                fired.push(format!(
                    "closed curve (order kept {:.0} %, rotation number {:.4})",
                    100.0 * c.order_fraction,
                    c.rotation_number
                ));
                return Decision {
                    class: MotionClass::QuasiPeriodic,
                    fired,
                    reason: None,
                };
            }
            c => {
                return Decision {
                    class: MotionClass::Unresolved,
                    fired,
                    reason: Some(format!(
                        "the LLE is near 0 but the Poincaré points are not on a closed curve (order kept {})",
                        c.as_ref().map_or("n/a".into(), |c| format!("{:.0} %", 100.0 * c.order_fraction))
                    )),
                };
            }
        }
    }
    let reason = if lle > tol {
        format!(
            "the LLE {lle:+.2e} exceeds the tolerance but not twice its convergence {:.1e} (not settled)",
            ind.lle_convergence
        )
    } else {
        format!("the LLE {lle:+.2e} is negative but the Poincaré points do not repeat with a period up to {} (a longer period, or an unfinished transient)", s.max_period)
    };
    Decision {
        class: MotionClass::Unresolved,
        fired,
        reason: Some(reason),
    }
}

/// Fewest section samples the 0–1 test is computed on: on 200 samples of a
/// torus it gives K >= 0.5 in 15 % of cases, on 400 in none (issue 22), so
/// a shorter record leaves it out of the decision (and an undecided record
/// is extended).
pub const ZERO_ONE_MIN_SAMPLES: usize = 400;

/// The 0–1 test for chaos (Gottwald & Melbourne 2009, correlation method)
/// of an observable sampled once per forcing period: K near 1 for chaos,
/// near 0 for regular motion. The 100 frequencies `c` are
/// `pi/5 + (3 pi/5) frac(j g)`, j = 1..100, `g` the golden ratio conjugate
/// (deterministic, evenly spread over (pi/5, 4 pi/5)). None for fewer than
/// [`ZERO_ONE_MIN_SAMPLES`] samples.
pub fn zero_one(phi: &[f64]) -> Option<f64> {
    let n_tot = phi.len();
    if n_tot < ZERO_ONE_MIN_SAMPLES {
        return None;
    }
    let n_cut = n_tot / 10;
    let mean = phi.iter().sum::<f64>() / n_tot as f64;
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut ks: Vec<f64> = (1..=100)
        .map(|j| {
            let c = std::f64::consts::PI * (0.2 + 0.6 * (j as f64 * g).fract());
            let (mut p, mut q) = (vec![0.0; n_tot + 1], vec![0.0; n_tot + 1]);
            for (k, v) in phi.iter().enumerate() {
                let (sn, cs) = ((k + 1) as f64 * c).sin_cos();
                p[k + 1] = p[k] + v * cs;
                q[k + 1] = q[k] + v * sn;
            }
            let sums = displacement_sums(&p, &q, n_cut);
            let d: Vec<f64> = (1..=n_cut)
                .map(|n| {
                    let m = sums[n - 1] / (n_tot - n) as f64;
                    m - mean * mean * (1.0 - (n as f64 * c).cos()) / (1.0 - c.cos())
                })
                .collect();
            correlation(&d)
        })
        .filter(|k| k.is_finite())
        .collect();
    if ks.is_empty() {
        return Some(0.0);
    }
    ks.sort_by(f64::total_cmp);
    Some(ks[ks.len() / 2])
}

/// The 0–1 test's mean square displacement sums
/// `S(n) = sum_{j=1}^{N-n} (p_{j+n} - p_j)^2 + (q_{j+n} - q_j)^2` for
/// `n = 1..=n_cut` (`p`, `q` of length `N + 1`). Four lags share one pass
/// over `j` (four independent sums the processor runs side by side, where
/// one sum waits on each addition); each sum still adds its terms in the
/// order of `j`, so every `S(n)` has the bits of the one-lag loop.
pub fn displacement_sums(p: &[f64], q: &[f64], n_cut: usize) -> Vec<f64> {
    const LANES: usize = 4;
    let n_tot = p.len() - 1;
    let term = |j: usize, n: usize| (p[j + n] - p[j]).powi(2) + (q[j + n] - q[j]).powi(2);
    let mut sums = Vec::with_capacity(n_cut);
    let mut n0 = 1;
    while n0 <= n_cut {
        let lanes = LANES.min(n_cut + 1 - n0);
        let mut acc = [0.0f64; LANES];
        // The lags n0..n0 + lanes share j = 1..=N - (n0 + lanes - 1) ...
        let common = n_tot - (n0 + lanes - 1);
        if lanes == LANES {
            for j in 1..=common {
                for (l, a) in acc.iter_mut().enumerate() {
                    *a += term(j, n0 + l);
                }
            }
        } else {
            for j in 1..=common {
                for (l, a) in acc.iter_mut().enumerate().take(lanes) {
                    *a += term(j, n0 + l);
                }
            }
        }
        // ... and each smaller lag has a few more terms of its own.
        for (l, a) in acc.iter_mut().enumerate().take(lanes) {
            for j in common + 1..=n_tot - (n0 + l) {
                *a += term(j, n0 + l);
            }
        }
        sums.extend_from_slice(&acc[..lanes]);
        n0 += lanes;
    }
    sums
}

/// Correlation of `d` with its index `1, 2, ...`.
fn correlation(d: &[f64]) -> f64 {
    let n = d.len() as f64;
    let xm = (n + 1.0) / 2.0;
    let ym = d.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (i, y) in d.iter().enumerate() {
        let x = (i + 1) as f64 - xm;
        let y = y - ym;
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
    }
    if syy <= 1e-300 * sxx {
        // A constant displacement: bounded, regular.
        return 0.0;
    }
    sxy / (sxx * syy).sqrt()
}

/// Result of the closed-curve test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct CurveTest {
    /// Share of steps k -> k+1 that keep the cyclic order.
    pub order_fraction: f64,
    /// Mean angle advance per iteration / 2 pi, in [0, 1).
    pub rotation_number: f64,
}

/// The closed-curve test of Poincaré points (module docs); None for fewer
/// than 16 points or points that do not spread in two directions.
pub fn closed_curve<const N: usize>(points: &[State<N>]) -> Option<CurveTest> {
    let m = points.len();
    if m < 16 {
        return None;
    }
    let mean: State<N> = points.iter().fold(State::<N>::zeros(), |a, p| a + p) / m as f64;
    let mut cov = nalgebra::DMatrix::<f64>::zeros(N, N);
    for p in points {
        let d = p - mean;
        for i in 0..N {
            for j in 0..N {
                cov[(i, j)] += d[i] * d[j];
            }
        }
    }
    let eig = cov.symmetric_eigen();
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|a, b| eig.eigenvalues[*b].total_cmp(&eig.eigenvalues[*a]));
    let (e1, e2) = (order[0], order[1]);
    if eig.eigenvalues[e2] <= 1e-24 * eig.eigenvalues[e1].max(1e-300) {
        return None;
    }
    let angle: Vec<f64> = points
        .iter()
        .map(|p| {
            let d = p - mean;
            let (u, v) = (
                (0..N)
                    .map(|i| d[i] * eig.eigenvectors[(i, e1)])
                    .sum::<f64>(),
                (0..N)
                    .map(|i| d[i] * eig.eigenvectors[(i, e2)])
                    .sum::<f64>(),
            );
            v.atan2(u)
        })
        .collect();
    let mut by_angle: Vec<usize> = (0..m).collect();
    by_angle.sort_by(|a, b| angle[*a].total_cmp(&angle[*b]).then(a.cmp(b)));
    // Dense ranks: points at the same angle (a rational rotation number
    // revisits its angles exactly) share a rank, so ties never count as
    // broken order.
    let tie = 1e-9 * std::f64::consts::TAU;
    let mut rank = vec![0usize; m];
    let mut r = 0;
    for (j, &k) in by_angle.iter().enumerate() {
        if j > 0 && angle[k] - angle[by_angle[j - 1]] > tie {
            r += 1;
        }
        rank[k] = r;
    }
    // The images (k -> k+1) of the points, taken in angular order, must be
    // in angular order again up to one wrap-around: count the descents of
    // their ranks around the cycle (exactly one when the order is kept).
    let images: Vec<usize> = by_angle
        .iter()
        .filter(|&&k| k + 1 < m)
        .map(|&k| rank[k + 1])
        .collect();
    let len = images.len();
    let descents = (0..len)
        .filter(|&j| images[(j + 1) % len] < images[j])
        .count();
    let tau = std::f64::consts::TAU;
    let advance: f64 = (0..m - 1)
        .map(|k| (angle[k + 1] - angle[k]).rem_euclid(tau))
        .sum::<f64>()
        / (m - 1) as f64;
    Some(CurveTest {
        order_fraction: 1.0 - descents.saturating_sub(1) as f64 / len as f64,
        rotation_number: advance / tau,
    })
}
