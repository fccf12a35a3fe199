//! # Transient runs through a speed profile (run-up, run-down)
//!
//! Owns the integration of a system whose forcing is driven by a *phase*
//! that advances at a prescribed, time-varying rate — a drive accelerating
//! through its speed range — for any [`PhaseForced`] system:
//! * [`Profile`]: a piecewise-linear forcing frequency `w(t)` through knots
//!   `(t_k, w_k)` (strictly increasing times), with the exact phase
//!   `theta(t) = integral of w` (quadratic on each piece), so the forcing
//!   follows the instantaneous speed without drift;
//! * [`Swept`]: the system with its forcing evaluated at `theta(t)`,
//!   `w(t)` — an [`OdeSystem`] with non-periodic forcing (no tabulation),
//!   integrated by the same switch-locating RK4 ([`Rk4Events`]);
//! * [`run`]: piece by piece, with the step of each piece chosen by the
//!   caller from the piece's top frequency (the fastest forcing and the
//!   fastest mode set it), committing every step to an observer.
//!
//! On a constant piece the forcing is the system's own periodic forcing at
//! that frequency, tabulated over one period with one-period segments: a
//! constant profile is exactly the steady simulation, step for step.

use crate::integrate::{IntegrateError, Rk4Events, StepOutcome};
use crate::ode::{OdeSystem, State};
use nalgebra::SMatrix;
use std::f64::consts::PI;

/// A system whose forcing is a function of a phase and its rate.
pub trait PhaseForced<const N: usize>: OdeSystem<N> {
    /// The forcing at phase `theta` (rad) advancing at `omega` (rad per unit
    /// time): what [`OdeSystem::forcing`] gives at `theta = omega t` for a
    /// constant `omega`.
    fn forcing_at(&self, theta: f64, omega: f64) -> Self::Forcing;

    /// The forcing at phase `theta`, rate `omega` and acceleration `rate`
    /// (rad per unit time squared): for a system whose forcing depends on
    /// the acceleration too (an excitation written as a second derivative
    /// of the phase); the default is [`PhaseForced::forcing_at`].
    fn forcing_at_rate(&self, theta: f64, omega: f64, rate: f64) -> Self::Forcing {
        let _ = rate;
        self.forcing_at(theta, omega)
    }

    /// The frequency of [`OdeSystem::forcing`] (rad per unit time): the
    /// constant pieces of a profile use the system's own forcing, so their
    /// frequency must be this one.
    fn frequency(&self) -> f64;
}

/// A piecewise-linear frequency profile `w(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Knots `(t, w)`, times strictly increasing, frequencies > 0.
    knots: Vec<(f64, f64)>,
    /// Phase at each knot.
    phase: Vec<f64>,
}

/// Why a profile is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Fewer than two knots.
    #[error("a profile needs at least two (time, speed) points, got {0}")]
    TooShort(usize),
    /// Times not strictly increasing.
    #[error("times must increase strictly: point {index} at t = {t} follows t = {previous}")]
    Decreasing {
        /// Knot index (0-based).
        index: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// A frequency that is not finite and > 0.
    #[error("point {index}: the frequency {w} must be finite and > 0")]
    Frequency {
        /// Knot index.
        index: usize,
        /// The value.
        w: f64,
    },
}

impl Profile {
    /// A profile through `knots` `(t, w)`.
    pub fn new(knots: Vec<(f64, f64)>) -> Result<Self, ProfileError> {
        if knots.len() < 2 {
            return Err(ProfileError::TooShort(knots.len()));
        }
        for (i, &(t, w)) in knots.iter().enumerate() {
            if !(w.is_finite() && w > 0.0) {
                return Err(ProfileError::Frequency { index: i, w });
            }
            if i > 0 && !(t > knots[i - 1].0 && t.is_finite()) {
                return Err(ProfileError::Decreasing {
                    index: i,
                    t,
                    previous: knots[i - 1].0,
                });
            }
        }
        let mut phase = vec![0.0];
        for w in knots.windows(2) {
            let ((t0, w0), (t1, w1)) = (w[0], w[1]);
            phase.push(phase[phase.len() - 1] + 0.5 * (w0 + w1) * (t1 - t0));
        }
        Ok(Self { knots, phase })
    }

    /// The knots.
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }

    /// Start and end time.
    pub fn span(&self) -> (f64, f64) {
        (self.knots[0].0, self.knots[self.knots.len() - 1].0)
    }

    fn piece(&self, t: f64) -> usize {
        let k = self.knots.partition_point(|&(tk, _)| tk <= t);
        k.clamp(1, self.knots.len() - 1) - 1
    }

    /// `w(t)` (held constant outside the span).
    pub fn omega(&self, t: f64) -> f64 {
        let i = self.piece(t);
        let ((t0, w0), (t1, w1)) = (self.knots[i], self.knots[i + 1]);
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        w0 + (w1 - w0) * s
    }

    /// `theta(t)`: the exact integral of `w` from the start.
    pub fn phase(&self, t: f64) -> f64 {
        self.phase_and_omega(t).0
    }

    /// `w'(t)`: the slope of the piece at `t`.
    pub fn rate(&self, t: f64) -> f64 {
        let i = self.piece(t);
        let ((t0, w0), (t1, w1)) = (self.knots[i], self.knots[i + 1]);
        (w1 - w0) / (t1 - t0)
    }

    /// `(theta(t), w(t))` from one look-up of the piece (as [`Profile::phase`]
    /// and [`Profile::omega`], bit for bit).
    pub fn phase_and_omega(&self, t: f64) -> (f64, f64) {
        let i = self.piece(t);
        let ((t0, w0), (t1, w1)) = (self.knots[i], self.knots[i + 1]);
        let d = t - t0;
        let slope = (w1 - w0) / (t1 - t0);
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        (
            self.phase[i] + w0 * d + 0.5 * slope * d * d,
            w0 + (w1 - w0) * s,
        )
    }
}

/// A [`PhaseForced`] system driven through a [`Profile`].
pub struct Swept<'a, S> {
    /// The system.
    pub sys: &'a S,
    /// The profile.
    pub profile: &'a Profile,
    /// Set on a constant piece at the system's own frequency: its periodic
    /// forcing is used as is.
    constant: bool,
    /// `w'` of the piece being integrated (None: the piece at each time),
    /// fixed per piece so that a stage a rounding past the piece's end
    /// still takes the piece's own rate.
    rate: Option<f64>,
}

impl<'a, S> Swept<'a, S> {
    /// `sys` driven through `profile`.
    pub fn new(sys: &'a S, profile: &'a Profile) -> Self {
        Self {
            sys,
            profile,
            constant: false,
            rate: None,
        }
    }
}

impl<S: PhaseForced<N>, const N: usize> OdeSystem<N> for Swept<'_, S> {
    type Forcing = S::Forcing;
    fn forcing(&self, t: f64) -> S::Forcing {
        if self.constant {
            self.sys.forcing(t)
        } else {
            let (theta, w) = self.profile.phase_and_omega(t);
            let rate = self.rate.unwrap_or_else(|| self.profile.rate(t));
            self.sys.forcing_at_rate(theta, w, rate)
        }
    }
    fn forcing_period(&self) -> Option<f64> {
        if self.constant {
            self.sys.forcing_period()
        } else {
            None
        }
    }
    #[inline(always)]
    fn rhs(&self, f: &S::Forcing, x: &State<N>) -> State<N> {
        self.sys.rhs(f, x)
    }
    #[inline(always)]
    fn rhs_on(&self, f: &S::Forcing, x: &State<N>, sides: u32) -> State<N> {
        self.sys.rhs_on(f, x, sides)
    }
    fn jacobian(&self, f: &S::Forcing, x: &State<N>) -> SMatrix<f64, N, N> {
        self.sys.jacobian(f, x)
    }
    fn jvp(&self, f: &S::Forcing, x: &State<N>, v: &State<N>) -> State<N> {
        self.sys.jvp(f, x, v)
    }
    fn jmp(&self, f: &S::Forcing, x: &State<N>, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        self.sys.jmp(f, x, m)
    }
    fn jvp_on(&self, f: &S::Forcing, x: &State<N>, v: &State<N>, sides: u32) -> State<N> {
        self.sys.jvp_on(f, x, v, sides)
    }
    fn jmp_on(
        &self,
        f: &S::Forcing,
        x: &State<N>,
        m: &SMatrix<f64, N, N>,
        sides: u32,
    ) -> SMatrix<f64, N, N> {
        self.sys.jmp_on(f, x, m, sides)
    }
    fn saltation(
        &self,
        i: usize,
        f: &S::Forcing,
        x: &State<N>,
        from_positive: bool,
    ) -> Option<SMatrix<f64, N, N>> {
        self.sys.saltation(i, f, x, from_positive)
    }
    fn num_switches(&self) -> usize {
        self.sys.num_switches()
    }
    #[inline(always)]
    fn switch(&self, i: usize, f: &S::Forcing, x: &State<N>) -> f64 {
        self.sys.switch(i, f, x)
    }
    #[inline(always)]
    fn switch_rate(&self, i: usize, f: &S::Forcing, x: &State<N>) -> Option<f64> {
        self.sys.switch_rate(i, f, x)
    }
    fn divergence_bound(&self) -> f64 {
        self.sys.divergence_bound()
    }
}

/// One committed step, as the observer sees it.
pub struct Step<'a, F, const N: usize> {
    /// Time at the step end.
    pub t: f64,
    /// Step length.
    pub h: f64,
    /// State at the step end.
    pub x: &'a State<N>,
    /// Forcing at the step end.
    pub f: &'a F,
    /// Phase at the step end.
    pub theta: f64,
    /// Frequency at the step end.
    pub omega: f64,
}

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The integrator could not be set up.
    #[error(transparent)]
    Setup(#[from] IntegrateError),
    /// The state left the bounded region.
    #[error("the response diverged at t = {t:.6e} (|x| = {magnitude:.3e} > {bound:.1e})")]
    Diverged {
        /// Time.
        t: f64,
        /// Largest component.
        magnitude: f64,
        /// The bound.
        bound: f64,
    },
}

/// Runs `sys` through `profile` from `x0`. Each piece is cut into segments
/// of `plan(w_top)` = (segment length, RK4 steps per segment) at its top
/// frequency, stretched to fit the piece exactly; a constant piece at the
/// system's own frequency uses whole periods of its own forcing (the
/// steady path). Every committed step goes to `observe`. Returns the final
/// state and the RK4 steps taken.
pub fn run<S: PhaseForced<N>, const N: usize>(
    sys: &S,
    profile: &Profile,
    x0: State<N>,
    plan: &dyn Fn(f64) -> (f64, usize),
    observe: &mut dyn FnMut(&Step<'_, S::Forcing, N>),
) -> Result<(State<N>, u64), RunError> {
    let mut x = x0;
    let mut steps = 0;
    let knots = profile.knots();
    for piece in knots.windows(2) {
        let ((t0, w0), (t1, w1)) = (piece[0], piece[1]);
        // The system's own forcing is the profile's only where the phase is
        // w t exactly: a constant piece at its frequency, in phase with t.
        let own = sys.frequency();
        let constant = w0.to_bits() == w1.to_bits()
            && w0.to_bits() == own.to_bits()
            && (profile.phase(t0) - w0 * t0).abs() <= 1e-12 * (1.0 + w0 * t0.abs());
        let (nominal, m) = plan(w0.max(w1));
        let (len, segments) = if constant {
            let period = 2.0 * PI / w0;
            (period, ((t1 - t0) / period).round().max(1.0) as usize)
        } else {
            let k = ((t1 - t0) / nominal).ceil().max(1.0) as usize;
            ((t1 - t0) / k as f64, k)
        };
        let swept = Swept {
            sys,
            profile,
            constant,
            rate: Some((w1 - w0) / (t1 - t0)),
        };
        let mut it = Rk4Events::<_, N>::new(&swept, t0, x, len, m)?;
        let bound = sys.divergence_bound();
        let mut done = 0;
        while done < segments {
            let outcome = it.step::<false>();
            let t = it.time();
            let xs = it.state();
            let magnitude = xs.amax();
            if !magnitude.is_finite() || magnitude > bound {
                return Err(RunError::Diverged {
                    t,
                    magnitude: if magnitude.is_finite() {
                        magnitude
                    } else {
                        f64::INFINITY
                    },
                    bound,
                });
            }
            observe(&Step {
                t,
                h: it.last_step(),
                x: xs,
                f: it.last_forcing(),
                theta: profile.phase(t),
                omega: profile.omega(t),
            });
            if outcome == StepOutcome::SectionReached {
                done += 1;
            }
        }
        steps += it.steps();
        x = *it.state();
    }
    Ok((x, steps))
}
