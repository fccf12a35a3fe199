//! Periodic orbits by shooting: the candidate periods of settled Poincaré
//! points, shooting for an orbit (reduced to its least period, with its
//! Floquet multipliers), and whether a trajectory is attracted by a stable
//! orbit (step *attract* of the verdict).

use super::OrbitReport;
use crate::model::MeshSystem;
use crate::ode::State;
use crate::shooting::{shoot, Floquet, ShootFailure, ShootingSettings, StrobeMap};
use crate::trajectory::DynamicsError;

/// An orbit found by shooting: its report and its Poincaré points.
pub(super) type Orbit<const N: usize> = (OrbitReport, Vec<State<N>>);

/// Least period of an orbit's points (a divisor of n with which they repeat).
fn least_period<const N: usize>(points: &[State<N>], tol: f64) -> usize {
    let n = points.len();
    let scale = 1.0 + points.iter().map(|p| p.amax()).fold(0.0, f64::max);
    (1..n)
        .filter(|d| n % d == 0)
        .find(|&d| (0..n).all(|k| (points[(k + d) % n] - points[k]).amax() <= tol * scale))
        .unwrap_or(n)
}

/// Distance of `x` to the nearest of `points`.
fn distance<const N: usize>(x: &State<N>, points: &[State<N>]) -> f64 {
    points
        .iter()
        .map(|p| (x - p).amax())
        .fold(f64::INFINITY, f64::min)
}

/// Periods to try shooting with, from settled Poincaré points: 1, then the
/// (at most two) smallest periods with which the points nearly repeat
/// (return distance below 5 % of their spread).
pub(super) fn candidates<const N: usize>(points: &[State<N>], max_period: usize) -> Vec<usize> {
    let mut out = vec![1];
    let m = points.len();
    if m < 4 {
        return out;
    }
    let mean = points.iter().fold(State::<N>::zeros(), |a, p| a + p) / m as f64;
    let spread = points.iter().map(|p| (p - mean).amax()).fold(0.0, f64::max);
    for n in 2..=max_period.min(m / 2) {
        let d = (0..m - n)
            .map(|k| (points[k + n] - points[k]).amax())
            .fold(0.0, f64::max);
        if d <= 0.05 * spread && !out.iter().any(|p| n % p == 0 && *p > 1) {
            out.push(n);
            if out.len() >= 3 {
                break;
            }
        }
    }
    out
}

/// Shoots for a period-`n` orbit from `x`; on success the report (least
/// period, multipliers) and the orbit's points.
pub(super) fn shoot_orbit<S: MeshSystem<N>, const N: usize>(
    strobe: &mut StrobeMap<'_, S, N>,
    x: &State<N>,
    n: usize,
    settings: &ShootingSettings,
    tol: f64,
    mesh_period: f64,
) -> Result<Orbit<N>, ShootFailure> {
    let o = shoot(strobe, x, n, settings)?;
    let least = least_period(&o.points, tol);
    let (points, monodromy) = if least < n {
        let p = o.points[..least].to_vec();
        let (_, m) = strobe.map_with_jacobian(&p[0], least)?;
        (p, m)
    } else {
        (o.points, o.monodromy)
    };
    let floquet = Floquet::of(&monodromy, least as f64 * mesh_period);
    Ok((
        OrbitReport {
            period: least,
            floquet,
            residual: o.residual,
            iterations: o.iterations,
            attracting: false,
        },
        points,
    ))
}

/// The periods the attraction test may follow a trajectory at distance
/// `d` from an orbit of period `n` and largest multiplier `max_modulus`:
/// at least `base`, and as many as a distance shrinking at the orbit's own
/// rate `|mu|max^(1/n)` per period needs to fall to `target`, half again
/// for margin, at most `cap`. A slowly contracting stable orbit (|mu|max
/// near 1) gets the time its contraction needs (issue 22: with a fixed 200
/// periods, |mu| in (0.99, 1) ran out of budget and the decaying spiral was
/// called quasi-periodic).
pub(super) fn attraction_budget(
    base: usize,
    cap: usize,
    d: f64,
    target: f64,
    max_modulus: f64,
    n: usize,
) -> usize {
    let rate = -max_modulus.ln() / n as f64;
    if !(rate > 0.0 && d > target) {
        return base;
    }
    let need = ((d / target).ln() / rate * 1.5).ceil();
    if need.is_finite() {
        (need as usize).clamp(base, cap.max(base))
    } else {
        cap.max(base)
    }
}

/// How a followed trajectory's distance to a stable orbit is judged: the
/// natural log of the distance after each chunk of periods, fitted by a
/// straight line (least squares) over the whole record, not by its running
/// minimum. A stable orbit approached in a spiral (a focus) moves the
/// distance up and down while its trend falls; a chunk-minimum rule gave up
/// on the first rises (issue 39: the seed run-down at Omega 0.59211, |mu|
/// 0.994, distance 0.072 -> 0.132 over three chunks, then 9e-8 after 3,000
/// periods).
#[derive(Debug, Clone, Default)]
pub struct Approach {
    /// `ln` of the distance after each chunk (the first: before any).
    log_d: Vec<f64>,
}

/// What the distances say so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Judgement {
    /// Decaying at the orbit's own rate: attracted.
    Attracted,
    /// Not approaching: the trend over the whole record does not fall.
    Receding,
    /// Not decided yet.
    Open,
}

impl Approach {
    /// Starts from the distance before any chunk.
    pub fn new(d: f64) -> Self {
        Self {
            log_d: vec![d.ln()],
        }
    }

    /// Adds the distance after one more chunk.
    pub fn push(&mut self, d: f64) {
        self.log_d.push(d.ln());
    }

    /// Least-squares slope of `ln d` per chunk over the samples `from..`.
    fn slope(&self, from: usize) -> f64 {
        let y = &self.log_d[from..];
        let n = y.len() as f64;
        let xm = (n - 1.0) / 2.0;
        let ym = y.iter().sum::<f64>() / n;
        let (sxy, sxx) = y.iter().enumerate().fold((0.0, 0.0), |(a, b), (i, v)| {
            let dx = i as f64 - xm;
            (a + dx * (v - ym), b + dx * dx)
        });
        sxy / sxx
    }

    /// The judgement with `predicted` the decay of `ln d` per chunk the
    /// largest multiplier gives (negative), `near` whether the distance is
    /// now inside the linear regime, and `done` whether the budget is used:
    /// * attracted when near and the fit over the later half of the record
    ///   (at least 4 samples) falls at least half as fast as predicted, or
    ///   when the budget is used and the fits over the whole record and over
    ///   its later half both do (the trend, not a reached distance, decides:
    ///   a spiral still far from the orbit at the end of its budget but
    ///   falling at the orbit's rate is approaching it);
    /// * receding when, over at least 8 chunks and a quarter of the budget,
    ///   the fit over the whole record does not fall at all (a trajectory on
    ///   another attractor: stopped early so it does not cost the whole
    ///   budget), or when the budget is used otherwise;
    /// * open otherwise.
    pub fn judge(&self, predicted: f64, near: bool, quarter: bool, done: bool) -> Judgement {
        let n = self.log_d.len();
        if n < 5 {
            return if done {
                Judgement::Receding
            } else {
                Judgement::Open
            };
        }
        let half = 0.5 * predicted;
        let late = self.slope(n / 2);
        let whole = self.slope(0);
        if near && late <= half {
            return Judgement::Attracted;
        }
        if done {
            return if whole <= half && late <= half {
                Judgement::Attracted
            } else {
                Judgement::Receding
            };
        }
        if n > 8 && quarter && whole >= 0.0 {
            return Judgement::Receding;
        }
        Judgement::Open
    }
}

/// Whether the trajectory from `x` is attracted by the stable `orbit`:
/// followed in chunks of 8 periods for [`attraction_budget`] periods (at
/// least `base`, at most 50 `base`), it is attracted when it comes within
/// the Poincaré tolerance of the orbit, or when [`Approach::judge`] finds
/// its distances falling at the rate the largest multiplier predicts (a
/// log-linear fit). An unstable orbit is never attracting.
pub(super) fn attracted<S: MeshSystem<N>, const N: usize>(
    strobe: &mut StrobeMap<'_, S, N>,
    x: &State<N>,
    orbit: &[State<N>],
    max_modulus: f64,
    tol: f64,
    base: usize,
) -> Result<bool, DynamicsError> {
    // NaN counts as not stable.
    if max_modulus.is_nan() || max_modulus >= 1.0 {
        return Ok(false);
    }
    let scale = 1.0 + orbit.iter().map(|p| p.amax()).fold(0.0, f64::max);
    let chunk = 8;
    // Per chunk of periods ln d falls by ln |mu|max * chunk / n.
    let predicted = max_modulus.ln() * chunk as f64 / orbit.len() as f64;
    let mut d = distance(x, orbit);
    let budget = attraction_budget(base, 50 * base, d, 1e-3 * scale, max_modulus, orbit.len());
    let mut approach = Approach::new(d.max(f64::MIN_POSITIVE));
    let mut x = *x;
    let mut used = 0;
    loop {
        if d <= tol * scale {
            return Ok(true);
        }
        x = strobe.map(&x, chunk)?;
        used += chunk;
        d = distance(&x, orbit);
        if d <= tol * scale {
            return Ok(true);
        }
        approach.push(d);
        match approach.judge(
            predicted,
            d <= 1e-3 * scale,
            4 * used >= budget,
            used >= budget,
        ) {
            Judgement::Attracted => return Ok(true),
            Judgement::Receding => return Ok(false),
            Judgement::Open => {}
        }
    }
}
