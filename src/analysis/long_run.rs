//! Step 3 of the verdict, the long run: records from the settled state
//! (step *record*), confirmed by shooting (step *confirm*) and extended
//! while unresolved (step *extend*), and the result of a verdict the long
//! run decides.

use super::record::{no_spectrum, observe, Observed, Totals};
use super::verdict::{approach, confirm, periodic_verdict, stable_veto};
use super::{Evidence, LleMethod, PointContext, PointResult, Recheck, RecheckRule, Search};
use crate::classify::{decide, ClassifySettings, Decision, MotionClass};
use crate::model::MeshSystem;
use crate::ode::State;
use crate::trajectory::DynamicsError;

/// Where the next record of the long run starts and how long it runs.
pub(super) struct Schedule<const N: usize> {
    /// Start state.
    pub(super) start: State<N>,
    /// Transient mesh periods before the record.
    pub(super) transient: usize,
    /// Recorded mesh periods.
    pub(super) periods: usize,
    /// Times the record was extended.
    pub(super) extensions: usize,
}

impl<const N: usize> Schedule<N> {
    /// Step *extend*: the record so far (ending at `end`) becomes
    /// transient; the record doubles.
    fn extend(&mut self, end: State<N>, totals: &mut Totals) {
        self.start = end;
        self.transient = 0;
        totals.transient += self.periods;
        self.periods *= 2;
        self.extensions += 1;
    }
}

/// The long run from `start` with `transient_left` transient periods of the
/// plan (module docs, step 3): recorded, classified, confirmed by shooting
/// and extended while unresolved, up to `record_periods_max` (and
/// `transient_periods_max`).
pub(super) fn long_run<S: MeshSystem<N>, const N: usize>(
    p: PointContext<'_, S, N>,
    mut s: Search<'_, S, N>,
    start: State<N>,
    transient_left: usize,
) -> Result<PointResult<N>, DynamicsError> {
    let solver = p.solver;
    let use_shooting = p.use_shooting();
    let record_max = solver.record_periods_max.max(solver.record_periods);
    let periods = solver.record_periods;
    // After shooting, periodic motion is decided; the long run needs only
    // to reach a non-periodic attractor, so it keeps a short transient and
    // relies on extension when its record does not settle.
    let transient = if use_shooting {
        transient_left.min(solver.settle_periods)
    } else {
        transient_left
    };
    let mut run = Schedule {
        start,
        transient,
        periods,
        extensions: 0,
    };
    loop {
        let obs = observe(&p, &mut s, &run)?;
        let mut decision = decide(&obs.ind, p.cs);
        if let (true, MotionClass::Periodic(n)) = (use_shooting, decision.class) {
            // Confirm by shooting from the end of the record.
            match confirm(&p, &mut s, &obs.rec, n, decision) {
                Ok(orbit) => {
                    s.totals.transient += run.periods;
                    return periodic_verdict(p, s, orbit, run.extensions);
                }
                Err(revised) => decision = revised,
            }
        }
        if use_shooting
            && decision.class == MotionClass::Unresolved
            && obs.ind.repeat_period.is_none()
            && obs.ind.lle <= p.cs.lle_tolerance
        {
            if let Some(orbit) = approach(&p, &mut s, &obs.rec)? {
                s.totals.transient += run.periods;
                return periodic_verdict(p, s, orbit, run.extensions);
            }
        }
        // A stable orbit found earlier: the motion is periodic unless the
        // trajectory is shown not to approach it.
        if use_shooting && decision.class.period().is_none() && !s.stable.is_empty() {
            if let Some(orbit) = stable_veto(&p, &mut s, &obs.rec)? {
                s.totals.transient += run.periods;
                return periodic_verdict(p, s, orbit, run.extensions);
            }
        }
        let room = run.periods * 2 <= record_max
            && s.totals.transient + run.periods
                <= solver.transient_periods_max.max(p.plan.transient_periods);
        // A positive LLE whose 0-1 test lacks section samples: the record is
        // extended for them even past the transient cap (the cap bounds
        // settling; this is evidence for a verdict), up to `record_max`.
        let wants_samples = obs.ind.zero_one.is_none()
            && obs.ind.lle > p.cs.lle_tolerance
            && obs.ind.lle > 2.0 * obs.ind.lle_convergence
            && run.periods * 2 <= record_max;
        if decision.class == MotionClass::Unresolved && (room || wants_samples) && solver.lyapunov {
            run.extend(obs.rec.final_state, &mut s.totals);
            continue;
        }
        // A quasi-periodic or chaotic verdict is re-checked once on a record
        // twice as long; if the class changes the longer record decides,
        // and both records are in the evidence.
        let non_periodic = matches!(
            decision.class,
            MotionClass::QuasiPeriodic | MotionClass::Chaotic
        );
        if non_periodic && s.recheck.is_none() && solver.lyapunov {
            if solver.recheck == RecheckRule::Borderline {
                if let Some(why) = decisive_chaos(&obs, decision.class, p.cs) {
                    decision.fired.push(why);
                    return Ok(long_run_verdict(p, s, obs, decision, &run));
                }
            }
            s.recheck = Some(Recheck {
                record_periods: run.periods,
                decision: decision.clone(),
                indicators: obs.ind.clone(),
                changed: false,
            });
            run.extend(obs.rec.final_state, &mut s.totals);
            continue;
        }
        if let Some(r) = s.recheck.as_mut() {
            r.changed = r.decision.class != decision.class;
        }
        return Ok(long_run_verdict(p, s, obs, decision, &run));
    }
}

/// The margin of the LLE over its convergence (how far the running
/// estimate still moves) for chaos to be decisive: twice the decision's own.
pub const DECISIVE_LLE_MARGIN: f64 = 4.0;
/// The least 0-1 test K of decisive chaos.
pub const DECISIVE_ZERO_ONE: f64 = 0.9;

/// Why a chaotic verdict needs no re-check on a doubled record, or None
/// when its evidence is not decisive (module docs of `analysis`, the
/// sequential rule): the LLE above the tolerance and
/// [`DECISIVE_LLE_MARGIN`] times its convergence, each half of the record
/// with an exponent above the tolerance within a factor of two of the
/// other's, and the 0-1 test K at least [`DECISIVE_ZERO_ONE`] on at least
/// 400 section samples.
fn decisive_chaos<const N: usize>(
    obs: &Observed<N>,
    class: MotionClass,
    cs: &ClassifySettings,
) -> Option<String> {
    if class != MotionClass::Chaotic {
        return None;
    }
    let ind = &obs.ind;
    let lle = obs.rec.lle.as_ref()?;
    let k = ind
        .zero_one
        .filter(|k| *k >= DECISIVE_ZERO_ONE.max(cs.zero_one_threshold))?;
    let clear = ind.lle > cs.lle_tolerance && ind.lle >= DECISIVE_LLE_MARGIN * ind.lle_convergence;
    // The running estimate after each segment: the first half's exponent is
    // the estimate at mid-record, the second half's what the rest adds.
    let n = lle.running.len();
    if !clear || n < 2 {
        return None;
    }
    let first = lle.running[n / 2 - 1];
    let frac = (n / 2) as f64 / n as f64;
    let second = (ind.lle - frac * first) / (1.0 - frac);
    let (lo, hi) = (first.min(second), first.max(second));
    (lo > cs.lle_tolerance && hi <= 2.0 * lo).then(|| {
        format!(
            "decisive (no re-check): LLE {:+.3e} >= {DECISIVE_LLE_MARGIN} x convergence {:.1e}, halves {first:+.3e} / {second:+.3e}, 0-1 K {k:.3}",
            ind.lle, ind.lle_convergence
        )
    })
}

/// The result of a verdict the long run decides: the record, its
/// indicators and spectrum; the plan as run (the transient and the record
/// actually integrated).
fn long_run_verdict<S: MeshSystem<N>, const N: usize>(
    p: PointContext<'_, S, N>,
    s: Search<'_, S, N>,
    obs: Observed<N>,
    decision: Decision,
    run: &Schedule<N>,
) -> PointResult<N> {
    let PointContext {
        rpm,
        omega,
        mut plan,
        modes,
        ..
    } = p;
    let Search {
        strobe,
        orbits,
        failed,
        totals,
        recheck,
        ..
    } = s;
    let Observed { rec, ind, spectrum } = obs;
    let (periods, extensions) = (run.periods, run.extensions);
    plan.transient_periods = totals.transient;
    plan.record_periods = periods;
    let (spectrum, peaks, broadband_fraction) = spectrum.unwrap_or_else(no_spectrum);
    PointResult {
        omega,
        rpm,
        plan,
        modes,
        lle_method: if rec.lle.is_some() {
            LleMethod::Benettin
        } else {
            LleMethod::None
        },
        lle: rec.lle,
        class: decision.class,
        orbit: None,
        evidence: Evidence {
            decision,
            indicators: Some(ind),
            orbits,
            failed_shooting: failed,
            extensions,
            recheck,
        },
        poincare: rec.poincare,
        poincare_tau0: rec.poincare_tau0,
        samples: rec.samples,
        load: rec.load,
        spectrum,
        peaks,
        broadband_fraction,
        final_state: rec.final_state,
        steps: totals.steps + strobe.steps(),
        switches: totals.switches,
    }
}
