//! # Periodic orbits: the stroboscopic map, shooting, Floquet multipliers
//!
//! Owns the periodic-orbit side of the dynamics core, for any [`OdeSystem`]
//! whose forcing has period `T`:
//! * [`StrobeMap`]: the stroboscopic map `P(x)` (the state one period on,
//!   from the section time `t0`), its powers `P^n`, and with them the
//!   monodromy `dP^n/dx` — the variational equation of all `N` directions
//!   integrated by the same switch-located RK4 stages as the state, so map
//!   and derivative are consistent (saltation at switches through
//!   [`OdeSystem::saltation`]);
//! * [`shoot`]: damped Newton's method on `P^n(x) - x = 0` (the period is
//!   known — n forcing periods — so no phase condition is needed);
//! * [`Floquet`]: the multipliers (eigenvalues of the monodromy), the
//!   largest modulus, the stability exponent `ln |mu|_max / (n T)` (the exact
//!   largest Lyapunov exponent of a stable periodic orbit), and the
//!   multiplier nearest the unit circle with its kind (+1, -1, complex).
//!
//! ## References
//! * R. Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed.
//!   (Springer, 2010), ch. 7 (shooting, monodromy, multipliers).
//! * A. H. Nayfeh, B. Balachandran, *Applied Nonlinear Dynamics* (Wiley,
//!   1995), ch. 3 and 6.
//! * M. di Bernardo et al., *Piecewise-smooth Dynamical Systems* (Springer,
//!   2008), ch. 2 (saltation matrices).

use crate::integrate::{Directions, IntegrateError, Rk4Events};
use crate::ode::{OdeSystem, State};
use crate::trajectory::DynamicsError;
use nalgebra::{DMatrix, DVector, SMatrix};
use serde::{Deserialize, Serialize};

/// The stroboscopic (one-period) map of a periodically forced system.
pub struct StrobeMap<'s, S: OdeSystem<N>, const N: usize> {
    sys: &'s S,
    period: f64,
    plain: Rk4Events<'s, S, N>,
    tangent: Rk4Events<'s, S, N, Directions<N>>,
}

impl<'s, S: OdeSystem<N>, const N: usize> StrobeMap<'s, S, N> {
    /// The map of `sys` from section time `t0` over `period`, integrated
    /// with `steps` RK4 steps per period.
    pub fn new(sys: &'s S, t0: f64, period: f64, steps: usize) -> Result<Self, IntegrateError> {
        let x0 = State::<N>::zeros();
        Ok(Self {
            sys,
            period,
            plain: Rk4Events::new(sys, t0, x0, period, steps)?,
            tangent: Rk4Events::new(sys, t0, x0, period, steps)?,
        })
    }

    /// The period `T`.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// RK4 steps committed so far by every evaluation of the map.
    pub fn steps(&self) -> u64 {
        self.plain.steps() + self.tangent.steps()
    }

    fn bounded(&self, x: &State<N>, seg: u64) -> Result<(), DynamicsError> {
        let magnitude = x.amax();
        let bound = self.sys.divergence_bound();
        if x.iter().all(|c| c.is_finite()) && magnitude <= bound {
            Ok(())
        } else {
            Err(DynamicsError::Diverged {
                t: seg as f64 * self.period,
                segment: seg,
                magnitude: if magnitude.is_finite() {
                    magnitude
                } else {
                    f64::INFINITY
                },
                bound,
            })
        }
    }

    /// `P^n(x)`.
    pub fn map(&mut self, x: &State<N>, n: usize) -> Result<State<N>, DynamicsError> {
        self.plain.restart(*x, State::<N>::zeros());
        for k in 0..n {
            self.plain.advance_segment::<false>();
            self.bounded(self.plain.state(), k as u64 + 1)?;
        }
        Ok(*self.plain.state())
    }

    /// `P^n(x)` and the monodromy `dP^n/dx` at `x`.
    pub fn map_with_jacobian(
        &mut self,
        x: &State<N>,
        n: usize,
    ) -> Result<(State<N>, SMatrix<f64, N, N>), DynamicsError> {
        self.tangent.restart(*x, Directions::identity());
        for k in 0..n {
            self.tangent.advance_segment::<true>();
            self.bounded(self.tangent.state(), k as u64 + 1)?;
        }
        Ok((*self.tangent.state(), self.tangent.tangent().0))
    }

    /// `P^n(x)` and the monodromy applied to one direction, `(dP^n/dx) v`:
    /// a directional derivative at the cost of two state integrations
    /// instead of the monodromy's `N + 1`.
    pub fn map_with_direction(
        &mut self,
        x: &State<N>,
        v: &State<N>,
        n: usize,
    ) -> Result<(State<N>, State<N>), DynamicsError> {
        self.plain.restart(*x, *v);
        for k in 0..n {
            self.plain.advance_segment::<true>();
            self.bounded(self.plain.state(), k as u64 + 1)?;
        }
        Ok((*self.plain.state(), *self.plain.tangent()))
    }

    /// The Lyapunov spectrum of the map over `n` iterations from `x` (the
    /// monodromy of each iteration applied to an orthonormal frame,
    /// re-orthonormalised by QR: [`crate::lyapunov::QrSpectrum`]), per unit
    /// time of the system (times the section interval: per iteration).
    pub fn spectrum(
        &mut self,
        x: &State<N>,
        n: usize,
    ) -> Result<crate::lyapunov::Spectrum, DynamicsError> {
        let mut acc = crate::lyapunov::QrSpectrum::<N>::new();
        let mut p = *x;
        for k in 0..n {
            let (next, m) = self.map_with_jacobian(&p, 1)?;
            let mq = m * acc.frame();
            if acc.record(mq, self.period).is_none() {
                return Err(DynamicsError::Config(format!(
                    "the tangent frame degenerated at iteration {} of the Lyapunov spectrum",
                    k + 1
                )));
            }
            p = next;
        }
        Ok(acc.estimate())
    }

    /// `x, P(x), ..., P^(n-1)(x)`.
    pub fn orbit(&mut self, x: &State<N>, n: usize) -> Result<Vec<State<N>>, DynamicsError> {
        let mut out = Vec::with_capacity(n);
        let mut p = *x;
        for _ in 0..n {
            out.push(p);
            p = self.map(&p, 1)?;
        }
        Ok(out)
    }
}

/// Newton settings of [`shoot`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShootingSettings {
    /// Residual `max |P^n(x) - x|` that counts as converged (state units:
    /// b and b per unit tau for the gear model).
    pub tolerance: f64,
    /// Most Newton iterations.
    pub max_iterations: usize,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 16,
        }
    }
}

/// A periodic orbit of the stroboscopic map.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit<const N: usize> {
    /// Period n (forcing periods).
    pub period: usize,
    /// The n section points, starting from the fixed point of `P^n`.
    pub points: Vec<State<N>>,
    /// Monodromy `dP^n/dx` at the first point.
    pub monodromy: SMatrix<f64, N, N>,
    /// Final residual `max |P^n(x) - x|`.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Why shooting found no orbit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShootFailure {
    /// The residual did not reach the tolerance.
    #[error("Newton did not converge: residual {residual:.3e} after {iterations} iterations")]
    NotConverged {
        /// Last residual.
        residual: f64,
        /// Iterations made.
        iterations: usize,
    },
    /// `M - I` is singular (a multiplier at +1).
    #[error("the Newton matrix M - I is singular (a Floquet multiplier at +1)")]
    Singular,
    /// The trajectory left the bounded region.
    #[error(transparent)]
    Diverged(#[from] DynamicsError),
}

/// Damped Newton on `P^n(x) - x = 0` from `x0`: the step `-(M - I)^-1 r` is
/// halved (up to 8 times) until the residual decreases; when no step
/// decreases it, the next iterate is `P^n(x)` itself.
pub fn shoot<S: OdeSystem<N>, const N: usize>(
    map: &mut StrobeMap<'_, S, N>,
    x0: &State<N>,
    n: usize,
    settings: &ShootingSettings,
) -> Result<Orbit<N>, ShootFailure> {
    let mut x = *x0;
    let mut iterations = 0;
    loop {
        let (p, m) = map.map_with_jacobian(&x, n)?;
        let r = p - x;
        let res = r.amax();
        if res <= settings.tolerance {
            let points = map.orbit(&x, n)?;
            return Ok(Orbit {
                period: n,
                points,
                monodromy: m,
                residual: res,
                iterations,
            });
        }
        if iterations >= settings.max_iterations {
            return Err(ShootFailure::NotConverged {
                residual: res,
                iterations,
            });
        }
        iterations += 1;
        // Dynamic storage: decompositions of a generic-size static matrix
        // need type-level bounds; one allocation per Newton step is nothing.
        let j =
            DMatrix::from_iterator(N, N, (m - SMatrix::<f64, N, N>::identity()).iter().copied());
        let rhs = DVector::from_iterator(N, (-r).iter().copied());
        let d = j.lu().solve(&rhs).ok_or(ShootFailure::Singular)?;
        if !d.iter().all(|v| v.is_finite()) {
            return Err(ShootFailure::Singular);
        }
        let dx = State::<N>::from_iterator(d.iter().copied());
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..8 {
            let trial = x + dx * lambda;
            if let Ok(pt) = map.map(&trial, n) {
                if (pt - trial).amax() < res {
                    x = trial;
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            // No decrease along the Newton direction (the linearisation of
            // a piecewise-smooth map can point across a switch): iterate the
            // map instead, which moves towards a stable orbit, and
            // re-linearise there.
            x = p;
        }
    }
}

/// The kind of a Floquet multiplier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MultiplierKind {
    /// Real and positive (a fold / saddle-node crosses at +1).
    PlusOne,
    /// Real and negative (a period doubling crosses at -1).
    MinusOne,
    /// A complex pair (Neimark–Sacker crosses at |mu| = 1).
    Complex,
}

impl MultiplierKind {
    /// The kind in words, as reports write it.
    pub fn words(self) -> &'static str {
        match self {
            MultiplierKind::PlusOne => "real, positive",
            MultiplierKind::MinusOne => "real, negative",
            MultiplierKind::Complex => "a complex pair",
        }
    }

    /// The kind of multiplier `[re, im]` (complex when its imaginary part
    /// exceeds 1e-9 of its modulus).
    pub fn of(mu: [f64; 2]) -> Self {
        if mu[1].abs() > 1e-9 * mu[0].hypot(mu[1]).max(1e-300) {
            MultiplierKind::Complex
        } else if mu[0] >= 0.0 {
            MultiplierKind::PlusOne
        } else {
            MultiplierKind::MinusOne
        }
    }
}

/// Floquet multipliers of a periodic orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Floquet {
    /// Every multiplier `[re, im]`, by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Largest modulus `|mu|_max`.
    pub max_modulus: f64,
    /// `ln |mu|_max / (n T)`: per unit time, the exact largest Lyapunov
    /// exponent of a stable orbit.
    pub exponent: f64,
    /// The multiplier nearest the unit circle `[re, im]`.
    pub nearest: [f64; 2],
    /// Its kind.
    pub nearest_kind: MultiplierKind,
    /// Its distance `| |mu| - 1 |` from the unit circle.
    pub nearest_distance: f64,
}

impl Floquet {
    /// The multipliers of `monodromy`, an orbit of total time `orbit_time`
    /// (`n T`).
    pub fn of<const N: usize>(monodromy: &SMatrix<f64, N, N>, orbit_time: f64) -> Floquet {
        let dynamic = DMatrix::from_iterator(N, N, monodromy.iter().copied());
        let mut mu: Vec<[f64; 2]> = dynamic
            .complex_eigenvalues()
            .iter()
            .map(|c| [c.re, c.im])
            .collect();
        let modulus = |m: &[f64; 2]| m[0].hypot(m[1]);
        // Deterministic order: modulus, then argument.
        mu.sort_by(|a, b| {
            modulus(b)
                .total_cmp(&modulus(a))
                .then(a[1].total_cmp(&b[1]))
                .then(a[0].total_cmp(&b[0]))
        });
        let max_modulus = mu.first().map_or(0.0, modulus);
        let nearest = mu
            .iter()
            .copied()
            .min_by(|a, b| {
                (modulus(a) - 1.0)
                    .abs()
                    .total_cmp(&(modulus(b) - 1.0).abs())
            })
            .unwrap_or([0.0, 0.0]);
        let m = modulus(&nearest);
        let nearest_kind = MultiplierKind::of(nearest);
        Floquet {
            multipliers: mu,
            max_modulus,
            exponent: max_modulus.ln() / orbit_time,
            nearest,
            nearest_kind,
            nearest_distance: (m - 1.0).abs(),
        }
    }

    /// Whether every multiplier lies inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.max_modulus < 1.0
    }
}
