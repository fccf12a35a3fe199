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

/// Whether the trajectory from `x` is attracted by the stable `orbit`:
/// followed in chunks of 8 periods (for [`attraction_budget`] periods from
/// `base`, at most 50 `base`), it must come within the Poincaré tolerance of
/// the orbit, or within 1e-3 of it while shrinking at least as fast as half
/// the rate the largest multiplier predicts (the linear regime, where a
/// stable orbit's attraction is certain). It fails when the distance makes
/// no new minimum for three chunks, or the budget runs out. An unstable
/// orbit is never attracting.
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
    // Per chunk of periods the distance shrinks by |mu|max^(chunk / n).
    let predicted = max_modulus.powf(chunk as f64 / orbit.len() as f64);
    let mut d = distance(x, orbit);
    let budget = attraction_budget(base, 50 * base, d, 1e-3 * scale, max_modulus, orbit.len());
    let mut best = d;
    let mut stale = 0;
    let mut x = *x;
    let mut used = 0;
    loop {
        if d <= tol * scale {
            return Ok(true);
        }
        if used >= budget || stale >= 3 {
            return Ok(false);
        }
        x = strobe.map(&x, chunk)?;
        used += chunk;
        let dn = distance(&x, orbit);
        if dn <= 1e-3 * scale && dn <= (0.5 + 0.5 * predicted) * d {
            return Ok(true);
        }
        if dn < best {
            best = dn;
            stale = 0;
        } else {
            stale += 1;
        }
        d = dn;
    }
}
