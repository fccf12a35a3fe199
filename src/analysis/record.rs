//! The record of a motion and what it shows: running `transient` +
//! `periods` mesh periods and gathering the Poincaré points, time history,
//! load and LLE ([`record`]); the spectrum of X; and, for the long run, the
//! indicators the classification decides on (step *record* of the verdict,
//! [`observe`]).

use super::load::{LoadAccumulator, Loads};
use super::long_run::Schedule;
use super::{PointContext, PointPlan, Search};
use crate::classify::{closed_curve, poincare_period, zero_one_of, Indicators};
use crate::lyapunov::LleEstimate;
use crate::model::MeshSystem;
use crate::ode::State;
use crate::spectrum::{power_spectrum, Peak, Spectrum};
use crate::trajectory::{run, DynamicsError, RunConfig};

/// Running totals of a point's integration.
pub(super) struct Totals {
    pub(super) steps: u64,
    pub(super) switches: u64,
    pub(super) transient: usize,
}

/// The record of a motion: Poincaré points, samples, load, LLE.
pub(super) struct Record<const N: usize> {
    pub(super) poincare: Vec<State<N>>,
    pub(super) poincare_tau0: f64,
    pub(super) samples: Vec<(f64, State<N>)>,
    pub(super) load: Loads,
    pub(super) lle: Option<LleEstimate>,
    pub(super) final_state: State<N>,
}

/// What a record run integrates.
pub(super) struct RecordSpec {
    pub(super) transient: usize,
    pub(super) periods: usize,
    pub(super) samples: bool,
    pub(super) lyapunov: bool,
}

/// Runs `transient` + `periods` mesh periods from `x0` and gathers the record.
pub(super) fn record<S: MeshSystem<N>, const N: usize>(
    sys: &S,
    x0: State<N>,
    plan: &PointPlan,
    spec: RecordSpec,
    totals: &mut Totals,
) -> Result<Record<N>, DynamicsError> {
    let RecordSpec {
        transient,
        periods,
        samples,
        lyapunov,
    } = spec;
    let cfg = RunConfig {
        t0: 0.0,
        segment: plan.mesh_period,
        steps_per_segment: plan.steps_per_period,
        transient_segments: transient,
        record_segments: periods,
        samples_per_segment: if samples { plan.samples_per_period } else { 0 },
        lyapunov,
    };
    let mut acc = LoadAccumulator::new(sys);
    let out = run(sys, x0, &cfg, |st| acc.step(sys, st))?;
    totals.steps += out.steps;
    totals.switches += out.switches;
    totals.transient += transient;
    Ok(Record {
        poincare: out.poincare,
        poincare_tau0: out.poincare_t0,
        samples: out.samples,
        load: acc.finish(&sys.meshes(), periods),
        lle: out.lle,
        final_state: out.final_state,
    })
}

/// Spectrum, peaks and broadband fraction of X in a record's time history.
pub(super) fn spectrum_of<const N: usize>(
    rec: &Record<N>,
    plan: &PointPlan,
) -> (Spectrum, Vec<Peak>, f64) {
    // The first sample is the record start; without it the record spans whole
    // mesh periods and the mesh harmonics fall on FFT bins.
    let x: Vec<f64> = rec.samples.iter().skip(1).map(|(_, x)| x[0]).collect();
    let dt = plan.mesh_period / plan.samples_per_period as f64;
    let spectrum = power_spectrum(&x, dt, plan.mesh_period);
    let peaks = spectrum.peaks(12, 1e-8);
    let broadband = spectrum.broadband_fraction(16);
    (spectrum, peaks, broadband)
}

/// No spectrum (a point without time history).
pub(super) fn no_spectrum() -> (Spectrum, Vec<Peak>, f64) {
    (
        Spectrum {
            frequency: vec![],
            power: vec![],
        },
        vec![],
        0.0,
    )
}

/// A long-run record and what it shows.
pub(super) struct Observed<const N: usize> {
    /// The record.
    pub(super) rec: Record<N>,
    /// Its indicators.
    pub(super) ind: Indicators,
    /// Spectrum, peaks and broadband fraction (with a time history).
    pub(super) spectrum: Option<(Spectrum, Vec<Peak>, f64)>,
}

/// Step *record*: the long run's record from `schedule.start` (its transient,
/// then its record periods) with the Benettin LLE, the 0–1 test of X and of
/// X' at the sections, the closed-curve test, the repeat period and (with a
/// time history) the broadband fraction.
pub(super) fn observe<S: MeshSystem<N>, const N: usize>(
    p: &PointContext<'_, S, N>,
    s: &mut Search<'_, S, N>,
    schedule: &Schedule<N>,
) -> Result<Observed<N>, DynamicsError> {
    let cs = p.cs;
    let rec = record(
        p.sys,
        schedule.start,
        &p.plan,
        RecordSpec {
            transient: schedule.transient,
            periods: schedule.periods,
            samples: p.history,
            lyapunov: p.solver.lyapunov && schedule.exponent.is_none(),
        },
        &mut s.totals,
    )?;
    let rec = Record {
        lle: schedule.exponent.clone().or(rec.lle),
        ..rec
    };
    let (lle, conv) = rec
        .lle
        .as_ref()
        .map_or((f64::NAN, 0.0), |l| (l.per_time, l.convergence));
    // The 0-1 test of X and of X' at the sections; the larger K counts
    // (any generic observable tends to K = 0 for regular motion, and a
    // short record of weak chaos shows in either first).
    let k = zero_one_of(&rec.poincare);
    let spectrum = p.history.then(|| spectrum_of(&rec, &p.plan));
    let ind = Indicators {
        lle,
        lle_convergence: conv,
        repeat_period: poincare_period(&rec.poincare, cs.max_period, cs.poincare_tolerance),
        zero_one: k,
        broadband: spectrum.as_ref().map(|s| s.2),
        curve: closed_curve(&rec.poincare),
    };
    Ok(Observed { rec, ind, spectrum })
}

/// The load of the motion from `x0` at `omega` over `periods` mesh periods
/// with no transient, gathered step by step as a recorded point's is: a
/// periodic orbit's load from its section state (a continuation branch's
/// points, issue 38). The grid is the point analysis's ([`super::plan`]).
pub fn orbit_load<S: MeshSystem<N>, const N: usize>(
    sys: &S,
    x0: State<N>,
    omega: f64,
    periods: usize,
    solver: &super::SolverSettings,
) -> Result<super::LoadStats, DynamicsError> {
    let plan = super::plan(&sys.modes(), omega, solver);
    let cfg = RunConfig {
        t0: 0.0,
        segment: plan.mesh_period,
        steps_per_segment: plan.steps_per_period,
        transient_segments: 0,
        record_segments: periods,
        samples_per_segment: 0,
        lyapunov: false,
    };
    let mut acc = LoadAccumulator::new(sys);
    run(sys, x0, &cfg, |st| acc.step(sys, st))?;
    Ok(acc.finish(&sys.meshes(), periods).governing)
}
