//! # Trajectory runs: transient, Poincaré sampling, LLE, time history
//!
//! Owns the driver that turns an [`OdeSystem`] and an initial state into the
//! raw results of one operating point: it runs a transient of whole segments
//! (discarded), then records the Poincaré section (the state at every segment
//! end, `t_k = t_0 + k T`), a uniformly sampled time history and, when asked,
//! the largest Lyapunov exponent by Benettin's method. A caller-supplied
//! observer sees every committed step of the recorded part, which is how the
//! gear model accumulates its mesh-force statistics without this module
//! knowing about gears.
//!
//! A non-finite state, or one beyond [`OdeSystem::divergence_bound`], stops
//! the run with [`DynamicsError::Diverged`].

use crate::integrate::{IntegrateError, Rk4Events, StepOutcome};
use crate::lyapunov::{Benettin, LleEstimate};
use crate::ode::{OdeSystem, State};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Start time `t_0`.
    pub t0: f64,
    /// Segment (Poincaré period) length `T`.
    pub segment: f64,
    /// RK4 grid steps per segment.
    pub steps_per_segment: usize,
    /// Segments integrated and discarded before recording.
    pub transient_segments: usize,
    /// Segments recorded.
    pub record_segments: usize,
    /// Time-history samples per recorded segment (0: none). Must divide
    /// `steps_per_segment`.
    pub samples_per_segment: usize,
    /// Integrate the tangent vector and estimate the LLE.
    pub lyapunov: bool,
}

/// One committed step of the recorded part, as shown to an observer.
pub struct StepView<'a, S: OdeSystem<N>, const N: usize> {
    /// Start time of the step.
    pub t_start: f64,
    /// Step length.
    pub h: f64,
    /// State at the start.
    pub x_start: &'a State<N>,
    /// Forcing at the start.
    pub f_start: &'a S::Forcing,
    /// State at the end.
    pub x_end: &'a State<N>,
    /// Forcing at the end.
    pub f_end: &'a S::Forcing,
}

/// Raw results of one run.
#[derive(Debug, Clone)]
pub struct RunOutput<const N: usize> {
    /// State at every recorded section time (one per recorded segment).
    pub poincare: Vec<State<N>>,
    /// Time of the first recorded section (the others follow every `T`).
    pub poincare_t0: f64,
    /// Uniform time-history samples `(t, x)` of the recorded part.
    pub samples: Vec<(f64, State<N>)>,
    /// LLE, when asked for.
    pub lle: Option<LleEstimate>,
    /// State at the end of the run.
    pub final_state: State<N>,
    /// Time at the end of the run.
    pub final_time: f64,
    /// Committed RK4 steps (grid and sub-steps) over the whole run.
    pub steps: u64,
    /// Located switches over the whole run.
    pub switches: u64,
}

/// Errors of a dynamics run (serialisable: shard files and journals carry
/// the failed points of a sweep with their reason).
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicsError {
    /// The integrator could not be set up.
    #[error(transparent)]
    Setup(#[from] IntegrateError),
    /// The run configuration is inconsistent.
    #[error("run configuration: {0}")]
    Config(String),
    /// The trajectory left the bounded region or became non-finite.
    #[error(
        "the simulation diverged at t = {t:.6} (segment {segment}): |state| = {magnitude:e} exceeds \
         the bound {bound:e} or is not finite; reduce the excitation or check the parameters"
    )]
    Diverged {
        /// Time of detection.
        #[serde(with = "crate::grid::any_f64")]
        t: f64,
        /// Segment index of detection.
        segment: u64,
        /// Largest state magnitude seen.
        #[serde(with = "crate::grid::any_f64")]
        magnitude: f64,
        /// The system's bound.
        #[serde(with = "crate::grid::any_f64")]
        bound: f64,
    },
}

fn check_bounded<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    x: &State<N>,
    t: f64,
    segment: u64,
) -> Result<(), DynamicsError> {
    let magnitude = x.amax();
    let bound = sys.divergence_bound();
    if x.iter().all(|c| c.is_finite()) && magnitude <= bound {
        Ok(())
    } else {
        Err(DynamicsError::Diverged {
            t,
            segment,
            magnitude: if magnitude.is_finite() {
                magnitude
            } else {
                f64::INFINITY
            },
            bound,
        })
    }
}

/// Runs `sys` from `x0` as `cfg` says, calling `observe` on every committed
/// step of the recorded part.
pub fn run<S, const N: usize, O>(
    sys: &S,
    x0: State<N>,
    cfg: &RunConfig,
    mut observe: O,
) -> Result<RunOutput<N>, DynamicsError>
where
    S: OdeSystem<N>,
    O: FnMut(&StepView<'_, S, N>),
{
    if cfg.samples_per_segment > 0 && cfg.steps_per_segment % cfg.samples_per_segment != 0 {
        return Err(DynamicsError::Config(format!(
            "samples per segment ({}) must divide steps per segment ({})",
            cfg.samples_per_segment, cfg.steps_per_segment
        )));
    }
    check_bounded(sys, &x0, cfg.t0, 0)?;
    let mut it = Rk4Events::new(sys, cfg.t0, x0, cfg.segment, cfg.steps_per_segment)?;
    if cfg.lyapunov {
        // A fixed, deterministic start direction with a component on every axis.
        let v0 = State::<N>::from_fn(|i, _| 1.0 + 0.1 * i as f64);
        it.set_tangent(v0.normalize());
    }
    for _ in 0..cfg.transient_segments {
        advance(&mut it, cfg.lyapunov);
        check_bounded(sys, it.state(), it.time(), it.segment_index())?;
        if cfg.lyapunov {
            let mut v = *it.tangent();
            if Benettin::normalise(&mut v).is_none() {
                return Err(diverged_tangent(sys, &it));
            }
            it.set_tangent(v);
        }
    }

    let stride = cfg
        .steps_per_segment
        .checked_div(cfg.samples_per_segment)
        .unwrap_or(0);
    let mut poincare = Vec::with_capacity(cfg.record_segments);
    let mut samples = Vec::with_capacity(cfg.record_segments * cfg.samples_per_segment + 1);
    if stride > 0 {
        samples.push((it.time(), *it.state()));
    }
    let mut lle = Benettin::with_capacity(cfg.record_segments);
    let poincare_t0 = it.time() + cfg.segment;
    for _ in 0..cfg.record_segments {
        let seg_start = it.time();
        loop {
            let x_start = *it.state();
            let f_start = *it.last_forcing();
            let t_start = it.time();
            let outcome = if cfg.lyapunov {
                it.step::<true>()
            } else {
                it.step::<false>()
            };
            observe(&StepView {
                t_start,
                h: it.last_step(),
                x_start: &x_start,
                f_start: &f_start,
                x_end: it.state(),
                f_end: it.last_forcing(),
            });
            let sample_now = match outcome {
                StepOutcome::Node => stride > 0 && it.node_index() % stride == 0,
                StepOutcome::SectionReached => stride > 0,
                StepOutcome::Switch(_) => false,
            };
            if sample_now {
                samples.push((it.time(), *it.state()));
            }
            if outcome == StepOutcome::SectionReached {
                break;
            }
        }
        check_bounded(sys, it.state(), it.time(), it.segment_index())?;
        poincare.push(*it.state());
        if cfg.lyapunov {
            let mut v = *it.tangent();
            match Benettin::normalise(&mut v) {
                Some(g) => lle.record(g, it.time() - seg_start),
                None => return Err(diverged_tangent(sys, &it)),
            }
            it.set_tangent(v);
        }
    }
    Ok(RunOutput {
        poincare,
        poincare_t0,
        samples,
        lle: (cfg.lyapunov && cfg.record_segments > 0).then(|| lle.estimate(cfg.segment)),
        final_state: *it.state(),
        final_time: it.time(),
        steps: it.steps(),
        switches: it.switches(),
    })
}

fn advance<S: OdeSystem<N>, const N: usize>(it: &mut Rk4Events<'_, S, N>, tangent: bool) {
    if tangent {
        it.advance_segment::<true>();
    } else {
        it.advance_segment::<false>();
    }
}

fn diverged_tangent<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    it: &Rk4Events<'_, S, N>,
) -> DynamicsError {
    DynamicsError::Diverged {
        t: it.time(),
        segment: it.segment_index(),
        magnitude: it.tangent().amax(),
        bound: sys.divergence_bound(),
    }
}
