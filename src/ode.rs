//! # The generic ODE-system trait
//!
//! Owns the contract between the dynamics core (integrators, Poincaré sampling,
//! Lyapunov exponents, sweeps) and the systems it integrates: the helical gear
//! pair ([`crate::model::GearSystem`]) is one implementation, Lorenz, Duffing
//! and linear oscillators in `tests/` are others.
//!
//! A system is non-autonomous, `x' = f(t, x)`, but the time dependence is split
//! off into a [`OdeSystem::Forcing`] value: everything that depends on `t`
//! alone (mesh stiffness, transmission error, ...) is evaluated once per stage
//! time, and for forcing that is periodic with the sampling period the
//! integrator tabulates it once per run. This keeps trigonometric functions out
//! of the hot loop without the integrator knowing what the forcing is.
//!
//! Piecewise-smooth systems declare *switching functions* `s_i(t, x)`; the
//! vector field is smooth on each side of `s_i = 0` and the integrator ends a
//! step exactly on every sign change (see [`crate::integrate`]).

use nalgebra::{SMatrix, SVector};

/// State vector of an `N`-dimensional first-order system.
pub type State<const N: usize> = SVector<f64, N>;

/// A non-autonomous first-order ODE system `x' = f(t, x)` with its Jacobian
/// and optional switching functions.
///
/// Time `t` is whatever the system's independent variable is (the gear model
/// uses dimensionless time `tau`).
pub trait OdeSystem<const N: usize>: Sync {
    /// Everything the right-hand side needs that depends on time only.
    type Forcing: Copy + Send + Sync;

    /// The forcing at time `t`.
    fn forcing(&self, t: f64) -> Self::Forcing;

    /// Period of [`OdeSystem::forcing`] in `t`, if it is periodic.
    ///
    /// When it equals the integrator's segment length the forcing is
    /// tabulated once and looked up per step.
    fn forcing_period(&self) -> Option<f64> {
        None
    }

    /// Right-hand side `f(t, x)` with the forcing already evaluated at `t`.
    fn rhs(&self, f: &Self::Forcing, x: &State<N>) -> State<N>;

    /// Right-hand side on given sides of the switching functions (bit `i`
    /// of `sides` set: `s_i > 0`). The integrator evaluates every stage of a
    /// step on the sides of the step's start, so a field that is
    /// *discontinuous* across a switch must override this with the smooth
    /// extension of the field of those sides: then a step cut at the switch
    /// is integrated on one smooth piece, and the map and its derivative
    /// (with [`OdeSystem::saltation`]) stay consistent. The default — the
    /// field where the stage is — is right for a continuous field.
    #[inline(always)]
    fn rhs_on(&self, f: &Self::Forcing, x: &State<N>, _sides: u32) -> State<N> {
        self.rhs(f, x)
    }

    /// Jacobian `df/dx` at `(t, x)`.
    fn jacobian(&self, f: &Self::Forcing, x: &State<N>) -> SMatrix<f64, N, N>;

    /// Jacobian-vector product `(df/dx) v`; override when it is cheaper than
    /// forming the matrix (it is called four times per tangent RK4 step).
    fn jvp(&self, f: &Self::Forcing, x: &State<N>, v: &State<N>) -> State<N> {
        self.jacobian(f, x) * v
    }

    /// Matrix product `(df/dx) M` (the variational equation of all
    /// directions at once); by default one [`OdeSystem::jvp`] per column.
    fn jmp(&self, f: &Self::Forcing, x: &State<N>, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut out = *m;
        for c in 0..N {
            let col: State<N> = m.column(c).into_owned();
            out.set_column(c, &self.jvp(f, x, &col));
        }
        out
    }

    /// [`OdeSystem::jvp`] on given sides of the switching functions, as
    /// [`OdeSystem::rhs_on`] is for the field: the tangent's stages are
    /// evaluated on the sides of the step's start, so a sub-step cut at a
    /// switch carries the Jacobian of the smooth piece it integrates even
    /// where its last stage lies just past the switch. A system whose
    /// Jacobian jumps at a switch (the gear's contact stiffness, even with a
    /// continuous field) must override this; the default, the Jacobian
    /// where the stage is, is right for a smooth one.
    #[inline(always)]
    fn jvp_on(&self, f: &Self::Forcing, x: &State<N>, v: &State<N>, _sides: u32) -> State<N> {
        self.jvp(f, x, v)
    }

    /// [`OdeSystem::jmp`] on given sides (see [`OdeSystem::jvp_on`]).
    #[inline(always)]
    fn jmp_on(
        &self,
        f: &Self::Forcing,
        x: &State<N>,
        m: &SMatrix<f64, N, N>,
        _sides: u32,
    ) -> SMatrix<f64, N, N> {
        self.jmp(f, x, m)
    }

    /// Number of switching functions (0 for smooth systems).
    fn num_switches(&self) -> usize {
        0
    }

    /// Value of switching function `i` at `(t, x)`; the vector field is smooth
    /// where no switching function changes sign.
    fn switch(&self, _i: usize, _f: &Self::Forcing, _x: &State<N>) -> f64 {
        1.0
    }

    /// Rate `d s_i / dt` of switching function `i` along the flow at
    /// `(t, x)`, when the system can give it: with it the integrator also
    /// finds a switch that is crossed twice inside one step (a grazing
    /// excursion), from a cubic Hermite model of `s_i` over the step.
    fn switch_rate(&self, _i: usize, _f: &Self::Forcing, _x: &State<N>) -> Option<f64> {
        None
    }

    /// Saltation matrix applied to the tangent when switching function `i`
    /// changes sign at `(t, x)` (`from_positive`: the side before).
    /// `None` means the identity, which is exact when the vector field is
    /// continuous across `s_i = 0` (the gear model: mesh damping acts in the
    /// gap too). A discontinuous field must return
    /// `I + (f+ - f-) grad(s)^T / (grad(s) . f- + ds/dt)`.
    fn saltation(
        &self,
        _i: usize,
        _f: &Self::Forcing,
        _x: &State<N>,
        _from_positive: bool,
    ) -> Option<SMatrix<f64, N, N>> {
        None
    }

    /// A state is treated as diverged when any component exceeds this bound
    /// in magnitude (or is not finite).
    fn divergence_bound(&self) -> f64 {
        1e12
    }

    /// Convenience: `f(t, x)` with the forcing evaluated on the spot.
    fn eval(&self, t: f64, x: &State<N>) -> State<N> {
        self.rhs(&self.forcing(t), x)
    }
}
