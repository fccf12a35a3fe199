//! Step 3 of the verdict, the long run: records from the settled state
//! (step *record*), confirmed by shooting (step *confirm*) and extended
//! while unresolved (step *extend*), and the result of a verdict the long
//! run decides.

use super::record::{no_spectrum, observe, Observed, Totals};
use super::verdict::{approach, confirm, periodic_verdict, stable_veto};
use super::{Evidence, LleMethod, PointContext, PointResult, Recheck, RecheckRule, Search};
use crate::classify::{decide, ClassifySettings, Decision, MotionClass};
use crate::lyapunov::LleEstimate;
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
    /// The exponent a long record of a borderline verdict carries from
    /// the record before it (its own run integrates no tangent: the 0-1
    /// test, not the exponent, is in doubt, and the tangent doubles the
    /// cost).
    pub(super) exponent: Option<LleEstimate>,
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

    /// The record so far (ending at `end`, with the exponent `lle`)
    /// becomes transient; the next record is `periods` long and carries
    /// that exponent.
    fn lengthen(
        &mut self,
        end: State<N>,
        lle: Option<LleEstimate>,
        periods: usize,
        totals: &mut Totals,
    ) {
        self.exponent = lle;
        self.start = end;
        self.transient = 0;
        totals.transient += self.periods;
        self.periods = periods;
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
        exponent: None,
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
        if non_periodic && s.recheck.is_none() && s.lengthened.is_none() && solver.lyapunov {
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
        // Weak chaos: decided again, once, on a record long enough for a
        // 0-1 test that no longer flips with round-off.
        if solver.lyapunov && s.lengthened.is_none() && borderline(&obs, &decision, p.cs) {
            // One section sample per mesh period.
            let samples = BORDERLINE_SAMPLES;
            if run.periods < samples {
                s.lengthened = Some(Recheck {
                    record_periods: run.periods,
                    decision: decision.clone(),
                    indicators: obs.ind.clone(),
                    changed: false,
                });
                run.lengthen(
                    obs.rec.final_state,
                    obs.rec.lle.clone(),
                    samples,
                    &mut s.totals,
                );
                continue;
            }
        }
        if let Some(r) = s.recheck.as_mut() {
            r.changed = r.decision.class != decision.class;
        }
        if let Some(r) = s.lengthened.as_mut() {
            r.changed = r.decision.class != decision.class;
            decision = ambiguous_on_the_long_record(decision, &obs, p.cs);
        }
        return Ok(long_run_verdict(p, s, obs, decision, &run));
    }
}

/// Section samples of the long record a borderline verdict is decided on
/// (issue 39: weak chaos at the seed's run-down Omega 0.63245 flipped
/// between chaotic and unresolved with a 1e-12 change of its start on the
/// 800-period record).
pub const BORDERLINE_SAMPLES: usize = 4000;

/// The 0-1 test band that stays ambiguous on the long record: K in it
/// leaves a chaotic verdict unresolved. On 4,000 samples of the seed's
/// sweep sustained chaos gave K 0.95-0.996 and weak chaos 0.52-0.80, with
/// nothing between 0.80 and 0.95: the band's top sits in that gap, so a
/// round-off change of the start does not move a point across it.
pub const AMBIGUOUS_ZERO_ONE: (f64, f64) = (0.2, 0.9);

/// Whether a long-run verdict is borderline weak chaos: chaotic with its
/// 0-1 test K below the top of [`AMBIGUOUS_ZERO_ONE`] (0.9), or unresolved
/// with a clearly positive LLE (above the tolerance and twice its
/// convergence) that no second indicator confirms. Tori, orbits and chaos
/// with K >= 0.9 are not borderline; nor is an exponent that has not
/// settled (the long record does not re-measure it). One threshold serves
/// both records: with a lower one here (0.8 was tried) a point whose K sits
/// near it on the short record was chaotic from one start and, lengthened,
/// unresolved from a start 1e-12 away.
fn borderline<const N: usize>(
    obs: &Observed<N>,
    decision: &Decision,
    cs: &ClassifySettings,
) -> bool {
    let ind = &obs.ind;
    match decision.class {
        MotionClass::Chaotic => ind.zero_one.is_none_or(|k| k < AMBIGUOUS_ZERO_ONE.1),
        MotionClass::Unresolved => {
            ind.lle > cs.lle_tolerance && ind.lle > 2.0 * ind.lle_convergence
        }
        _ => false,
    }
}

/// The long record's chaotic verdict with its 0-1 test K inside
/// [`AMBIGUOUS_ZERO_ONE`] becomes unresolved, saying so.
fn ambiguous_on_the_long_record<const N: usize>(
    decision: Decision,
    obs: &Observed<N>,
    cs: &ClassifySettings,
) -> Decision {
    let (lo, hi) = AMBIGUOUS_ZERO_ONE;
    match obs.ind.zero_one {
        Some(k) if decision.class == MotionClass::Chaotic && k > lo && k < hi.max(cs.zero_one_threshold) => {
            Decision {
                class: MotionClass::Unresolved,
                fired: decision.fired,
                reason: Some(format!(
                    "weak chaos: the LLE {:+.2e} is positive but the 0-1 test K = {k:.2} on {} section samples lies in the ambiguous band {lo}-{hi}",
                    obs.ind.lle,
                    obs.rec.poincare.len()
                )),
            }
        }
        _ => decision,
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
        lengthened,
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
            lengthened,
        },
        poincare: rec.poincare,
        poincare_tau0: rec.poincare_tau0,
        samples: rec.samples,
        load: rec.load.governing,
        meshes: rec.load.meshes,
        governing_mesh: rec.load.governing_mesh,
        spectrum,
        peaks,
        broadband_fraction,
        final_state: rec.final_state,
        steps: totals.steps + strobe.steps(),
        switches: totals.switches,
    }
}
