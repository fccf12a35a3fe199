//! The shooting verdict of a point: step *settle* ([`settle`]), step
//! *shoot* from the settled state ([`shoot_settled`]), the confirmation of
//! a long-run record by shooting from its end (step *confirm*: [`confirm`]
//! for a repeating record, [`approach`] for a slow approach), and the
//! result of a periodic verdict ([`periodic_verdict`]).

use super::orbit::{attracted, candidates, shoot_orbit, Orbit};
use super::record::{no_spectrum, record, spectrum_of, Record, RecordSpec};
use super::{Evidence, LleMethod, PointContext, PointResult, Search};
use crate::classify::{Decision, MotionClass};
use crate::lyapunov::LleEstimate;
use crate::model::MeshSystem;
use crate::ode::State;
use crate::trajectory::DynamicsError;

/// The state after step *settle*: where shooting starts, the last
/// Poincaré points (for the candidate periods), and the transient periods
/// left to the long run.
pub(super) struct Settled<const N: usize> {
    /// The settled state.
    pub(super) state: State<N>,
    /// Its last Poincaré points (at most `2 max_period`).
    pub(super) points: Vec<State<N>>,
    /// Transient mesh periods of the plan not yet run.
    pub(super) transient_left: usize,
}

/// Step *settle*: `min(settle_periods, n_tr)` mesh periods (at least one)
/// from `x0`, keeping the last `2 max_period` Poincaré points.
pub(super) fn settle<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    x0: State<N>,
) -> Result<Settled<N>, DynamicsError> {
    let settle = p.solver.settle_periods.min(p.plan.transient_periods).max(1);
    let keep = settle.min(2 * p.cs.max_period);
    let mut pts = Vec::with_capacity(keep);
    let mut x = x0;
    for k in 0..settle {
        x = s.strobe.map(&x, 1)?;
        if k + keep >= settle {
            pts.push(x);
        }
    }
    let transient_left = p.plan.transient_periods.saturating_sub(settle);
    s.totals.transient += settle;
    Ok(Settled {
        state: x,
        points: pts,
        transient_left,
    })
}

/// Step *shoot*: Newton from the settled state for the candidate periods
/// (1 and those the settled points nearly repeat with), and 2n after an
/// unstable period-n orbit with a real multiplier below -1 (once, not down
/// a cascade). The first stable orbit the trajectory is attracted by
/// (step *attract*) is the verdict; the others are kept as evidence.
pub(super) fn shoot_settled<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    settled: &Settled<N>,
) -> Result<Option<Orbit<N>>, DynamicsError> {
    let cs = p.cs;
    let x = settled.state;
    let mut queue = candidates(&settled.points, cs.max_period);
    let first = queue.len();
    let mut tried = 0;
    while tried < queue.len() {
        let n = queue[tried];
        tried += 1;
        match shoot_orbit(
            &mut s.strobe,
            &x,
            n,
            &p.shooting,
            cs.poincare_tolerance,
            p.plan.mesh_period,
        ) {
            Ok((rep, points)) => {
                // A multiple of a period already tried finds the same orbit.
                if s.orbits.iter().any(|o| o.period == rep.period) {
                    continue;
                }
                if rep.floquet.is_stable() {
                    if attracted(
                        &mut s.strobe,
                        &x,
                        &points,
                        rep.floquet.max_modulus,
                        cs.poincare_tolerance,
                        p.solver.record_periods,
                    )? {
                        return Ok(Some(s.accept(rep, points)));
                    }
                    s.stable.push((rep.clone(), points));
                }
                // Past a period doubling (a multiplier through -1) the
                // attractor may be the doubled orbit: try it too.
                let doubled = 2 * rep.period;
                let through_minus_one = rep
                    .floquet
                    .multipliers
                    .iter()
                    .any(|m| m[1].abs() <= 1e-9 * m[0].abs() && m[0] < -1.0);
                if through_minus_one
                    && tried <= first
                    && doubled <= cs.max_period
                    && !queue.contains(&doubled)
                {
                    queue.push(doubled);
                }
                s.orbits.push(rep);
            }
            Err(e) => s.failed.push((n, e.to_string())),
        }
    }
    Ok(None)
}

/// Step *confirm* of a record whose Poincaré points repeat with period
/// `n`: shooting from the end of the record. A stable orbit is the
/// verdict; else the decision becomes unresolved, with the reason.
pub(super) fn confirm<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    rec: &Record<N>,
    n: usize,
    decision: Decision,
) -> Result<Orbit<N>, Decision> {
    match shoot_orbit(
        &mut s.strobe,
        &rec.final_state,
        n,
        &p.shooting,
        p.cs.poincare_tolerance,
        p.plan.mesh_period,
    ) {
        Ok((rep, points)) if rep.floquet.is_stable() => {
            let near = attracted(
                &mut s.strobe,
                &rec.final_state,
                &points,
                rep.floquet.max_modulus,
                p.cs.poincare_tolerance,
                p.solver.record_periods,
            )
            .unwrap_or(false);
            if near {
                return Ok(s.accept(rep, points));
            }
            let decision = Decision {
                class: MotionClass::Unresolved,
                fired: decision.fired,
                reason: Some(format!(
                    "the Poincaré points repeat with period {n}, and shooting finds a stable orbit there (|mu|max = {:.6}), but the trajectory is not shown to approach it",
                    rep.floquet.max_modulus
                )),
            };
            s.orbits.push(rep.clone());
            s.stable.push((rep, points));
            Err(decision)
        }
        Ok((rep, _)) => {
            let decision = Decision {
                class: MotionClass::Unresolved,
                fired: decision.fired,
                reason: Some(format!(
                    "the Poincaré points repeat with period {n}, but the orbit shooting finds there is unstable (|mu|max = {:.6})",
                    rep.floquet.max_modulus
                )),
            };
            s.orbits.push(rep);
            Err(decision)
        }
        Err(e) => {
            let decision = Decision {
                class: MotionClass::Unresolved,
                fired: decision.fired,
                reason: Some(format!(
                    "the Poincaré points repeat with period {n}, but shooting did not confirm an orbit: {e}"
                )),
            };
            s.failed.push((n, e.to_string()));
            Err(decision)
        }
    }
}

/// Step *confirm* of an unresolved record with a negative LLE that does
/// not repeat: a slow approach to a periodic orbit (a long period, or a
/// transient that has not died out), so shooting from the end of the record
/// for the periods its last points nearly repeat with. The first stable
/// orbit the trajectory is attracted by is the verdict.
pub(super) fn approach<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    rec: &Record<N>,
) -> Result<Option<Orbit<N>>, DynamicsError> {
    let cs = p.cs;
    let tail = &rec.poincare[rec.poincare.len().saturating_sub(2 * cs.max_period)..];
    for n in candidates(tail, cs.max_period).into_iter().skip(1) {
        if s.orbits.iter().any(|o| o.period == n) {
            continue;
        }
        match shoot_orbit(
            &mut s.strobe,
            &rec.final_state,
            n,
            &p.shooting,
            cs.poincare_tolerance,
            p.plan.mesh_period,
        ) {
            Ok((rep, points)) => {
                if rep.floquet.is_stable() {
                    if attracted(
                        &mut s.strobe,
                        &rec.final_state,
                        &points,
                        rep.floquet.max_modulus,
                        cs.poincare_tolerance,
                        p.solver.record_periods,
                    )? {
                        return Ok(Some(s.accept(rep, points)));
                    }
                    s.stable.push((rep.clone(), points));
                }
                s.orbits.push(rep);
            }
            Err(e) => s.failed.push((n, e.to_string())),
        }
    }
    Ok(None)
}

/// The result of a periodic verdict: load over the orbit (exact), its
/// Poincaré points, and with `history` a record started on the orbit.
/// `extensions`: the times the long run was extended before the orbit was
/// found.
pub(super) fn periodic_verdict<S: MeshSystem<N>, const N: usize>(
    p: PointContext<'_, S, N>,
    s: Search<'_, S, N>,
    orbit: Orbit<N>,
    extensions: usize,
) -> Result<PointResult<N>, DynamicsError> {
    let PointContext {
        sys,
        rpm,
        omega,
        mut plan,
        modes,
        history,
        ..
    } = p;
    let Search {
        strobe,
        orbits,
        failed,
        mut totals,
        recheck,
        lengthened,
        ..
    } = s;
    let (rep, points) = orbit;
    let n = rep.period;
    let t = plan.mesh_period;
    // With a history the record runs on the orbit for record_periods (the
    // spectrum needs it); else one pass of the orbit gives the load exactly.
    let periods = if history {
        plan.record_periods.max(n)
    } else {
        n
    };
    let transient = totals.transient;
    let rec = record(
        sys,
        points[0],
        &plan,
        RecordSpec {
            transient: 0,
            periods,
            samples: history,
            lyapunov: false,
        },
        &mut totals,
    )?;
    plan.transient_periods = transient;
    plan.record_periods = periods;
    let (spectrum, peaks, broadband_fraction) = if history {
        spectrum_of(&rec, &plan)
    } else {
        no_spectrum()
    };
    let exponent = rep.floquet.exponent;
    let lle = LleEstimate {
        per_time: exponent,
        per_segment: exponent * t,
        convergence: 0.0,
        averaging_time: n as f64 * t,
        running: vec![],
    };
    let decision = Decision {
        class: MotionClass::Periodic(n),
        fired: vec![
            format!(
                "shooting converged (period {n}, residual {:.1e}, {} Newton iterations)",
                rep.residual, rep.iterations
            ),
            format!(
                "all Floquet multipliers inside the unit circle (|mu|max = {:.6})",
                rep.floquet.max_modulus
            ),
            "trajectory contracts onto the orbit".into(),
        ],
        reason: None,
    };
    Ok(PointResult {
        omega,
        rpm,
        plan,
        modes,
        lle: Some(lle),
        lle_method: LleMethod::Floquet,
        class: MotionClass::Periodic(n),
        orbit: Some(rep),
        evidence: Evidence {
            decision,
            indicators: None,
            orbits,
            failed_shooting: failed,
            extensions,
            recheck,
            lengthened,
        },
        poincare: if history {
            rec.poincare
        } else {
            points.clone()
        },
        poincare_tau0: if history { rec.poincare_tau0 } else { 0.0 },
        samples: rec.samples,
        load: rec.load.governing,
        meshes: rec.load.meshes,
        governing_mesh: rec.load.governing_mesh,
        spectrum,
        peaks,
        broadband_fraction,
        final_state: points[0],
        steps: totals.steps + strobe.steps(),
        switches: totals.switches,
    })
}

/// The veto of a stable orbit: before the long run calls the motion
/// anything but periodic, every stable orbit found earlier is tested from
/// the end of the record (with the attraction budget of its multipliers);
/// the first the trajectory approaches is the verdict. A stable orbit is
/// never called quasi-periodic or chaotic unless the trajectory is shown
/// not to approach it.
pub(super) fn stable_veto<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    rec: &Record<N>,
) -> Result<Option<Orbit<N>>, DynamicsError> {
    let stable = std::mem::take(&mut s.stable);
    for (i, (rep, points)) in stable.iter().enumerate() {
        if attracted(
            &mut s.strobe,
            &rec.final_state,
            points,
            rep.floquet.max_modulus,
            p.cs.poincare_tolerance,
            p.solver.record_periods,
        )? {
            // The orbit is already among the reports: mark it there.
            if let Some(r) = s
                .orbits
                .iter_mut()
                .find(|o| o.period == rep.period && o.floquet == rep.floquet)
            {
                r.attracting = true;
            }
            s.stable = stable[i + 1..].to_vec();
            let mut rep = rep.clone();
            rep.attracting = true;
            return Ok(Some((rep, points.clone())));
        }
    }
    Ok(None)
}
