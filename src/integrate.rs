//! # Fixed-grid RK4 with switch location
//!
//! Owns the time stepping of any [`OdeSystem`]: the classical fourth-order
//! Runge–Kutta method on a uniform grid of `M` steps per *segment* (the gear
//! model's segment is one mesh period, so every Poincaré section time is a grid
//! node), with the tangent (variational) equation `v' = J(t, x) v` integrated by
//! the same stages when asked.
//!
//! ## Why event location
//! The backlash makes the gear vector field only piecewise smooth: it is
//! continuous across `|Delta| = 1` but its derivative jumps. A step that
//! straddles the kink loses two orders (MODEL.md measures 1e-7 b instead of
//! 5e-10 b at 512 steps per period). So every step whose end lies on the
//! other side of a switching function is cut: the root `theta` of
//! `s(x_RK4(theta h)) = 0` is found by the Illinois (modified regula falsi)
//! method, each trial being a full RK4 sub-step from the step start, and the
//! step is committed to the bracket end just past the switch (so the next step
//! starts cleanly on the new side and no root is found twice). The rest of the
//! step to the grid node follows. Each smooth piece is then integrated at full
//! fourth order; the convergence test in `tests/` shows it.
//!
//! ## Grazing-safe stepping
//! A switch can be crossed twice inside one step (a short contact dip), so
//! equal signs at both ends do not prove that none was crossed. When the
//! system gives the rate of its switching function
//! ([`OdeSystem::switch_rate`]), the integrator models `s` over the trial
//! step by the cubic Hermite interpolant of its values and rates at both
//! ends; at an interior extremum whose sign differs, the actual RK4 sub-step
//! is evaluated there, and if its sign differs too, the first root in
//! `[0, extremum]` is located like any other switch. The dip is then entered
//! and left by two located switches whatever the step length.
//!
//! ## Tangents
//! The tangent advanced with the state is a vector (Lyapunov exponents) or
//! an `N x N` matrix (the monodromy of shooting and Floquet analysis): any
//! [`Tangent`]. At a located switch it is multiplied by the system's
//! saltation matrix ([`OdeSystem::saltation`], the identity by default).
//!
//! The forcing of a system whose forcing period equals the segment length is
//! tabulated once at the 2M+1 half-step phases of a segment, so grid steps do
//! no trigonometry; sub-steps after a switch evaluate the forcing directly.
//! No heap allocation happens per step.
//!
//! ## References
//! * Kutta (1901); Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.1.
//! * Dowell & Jarratt (1972), the Illinois algorithm.

use crate::ode::{OdeSystem, State};
use nalgebra::SMatrix;

/// What the integrator can carry along the variational equation: a tangent
/// vector or a matrix of tangent directions.
pub trait Tangent<const N: usize>: Copy + Send + Sync {
    /// The zero tangent.
    fn zero() -> Self;
    /// `(df/dx) self` at `(f, x)`, on the switching functions' sides
    /// `sides` ([`OdeSystem::jvp_on`]).
    fn apply<S: OdeSystem<N>>(&self, sys: &S, f: &S::Forcing, x: &State<N>, sides: u32) -> Self;
    /// `self + a d`.
    fn axpy(&self, a: f64, d: &Self) -> Self;
    /// `self <- s self` (a saltation jump).
    fn jump(&mut self, s: &SMatrix<f64, N, N>);
}

impl<const N: usize> Tangent<N> for State<N> {
    fn zero() -> Self {
        State::<N>::zeros()
    }
    #[inline(always)]
    fn apply<S: OdeSystem<N>>(&self, sys: &S, f: &S::Forcing, x: &State<N>, sides: u32) -> Self {
        sys.jvp_on(f, x, self, sides)
    }
    #[inline(always)]
    fn axpy(&self, a: f64, d: &Self) -> Self {
        self + d * a
    }
    fn jump(&mut self, s: &SMatrix<f64, N, N>) {
        *self = s * *self;
    }
}

/// All `N` tangent directions at once: the columns of a matrix (the
/// monodromy after one period when started from the identity). A newtype,
/// so that a 1-D system's vector and matrix tangents stay distinct types.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Directions<const N: usize>(pub SMatrix<f64, N, N>);

impl<const N: usize> Directions<N> {
    /// The identity: every direction a unit vector.
    pub fn identity() -> Self {
        Directions(SMatrix::<f64, N, N>::identity())
    }
}

impl<const N: usize> Tangent<N> for Directions<N> {
    fn zero() -> Self {
        Directions(SMatrix::<f64, N, N>::zeros())
    }
    #[inline(always)]
    fn apply<S: OdeSystem<N>>(&self, sys: &S, f: &S::Forcing, x: &State<N>, sides: u32) -> Self {
        Directions(sys.jmp_on(f, x, &self.0, sides))
    }
    #[inline(always)]
    fn axpy(&self, a: f64, d: &Self) -> Self {
        Directions(self.0 + d.0 * a)
    }
    fn jump(&mut self, s: &SMatrix<f64, N, N>) {
        self.0 = s * self.0;
    }
}

/// Largest number of switching functions a system may declare.
pub const MAX_SWITCHES: usize = 8;

/// Why [`Rk4Events::step`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The step reached the next grid node inside the segment.
    Node,
    /// The step ended on switching function `index` (just past it).
    Switch(usize),
    /// The step reached the end of a segment (a Poincaré section time).
    SectionReached,
}

/// Errors of the integrator set-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegrateError {
    /// The grid parameters were not usable.
    #[error("integrator set-up: {0}")]
    Setup(String),
}

/// Fixed-grid RK4 integrator with switch location for one system, carrying
/// a tangent of type `V` (a vector by default).
pub struct Rk4Events<'s, S: OdeSystem<N>, const N: usize, V: Tangent<N> = State<N>> {
    sys: &'s S,
    t_start: f64,
    seg_len: f64,
    m: usize,
    h: f64,
    table: Option<Vec<S::Forcing>>,
    seg: u64,
    node: usize,
    on_grid: bool,
    /// Time since the start of the current segment: kept small so step
    /// lengths and forcing arguments do not lose digits at large t.
    tl: f64,
    x: State<N>,
    v: V,
    side: [bool; MAX_SWITCHES],
    sval: [f64; MAX_SWITCHES],
    /// Rates of the switching functions at the step start (NaN: unknown).
    srate: [f64; MAX_SWITCHES],
    n_sw: usize,
    grazing: bool,
    last_h: f64,
    last_forcing: S::Forcing,
    steps: u64,
    switches: u64,
}

impl<'s, S: OdeSystem<N>, const N: usize, V: Tangent<N>> Rk4Events<'s, S, N, V> {
    /// An integrator at `(t0, x0)` with `steps_per_segment` steps on every
    /// segment of length `segment`.
    pub fn new(
        sys: &'s S,
        t0: f64,
        x0: State<N>,
        segment: f64,
        steps_per_segment: usize,
    ) -> Result<Self, IntegrateError> {
        if !(segment.is_finite() && segment > 0.0) {
            return Err(IntegrateError::Setup(format!(
                "segment length must be finite and > 0, got {segment}"
            )));
        }
        if steps_per_segment == 0 {
            return Err(IntegrateError::Setup(
                "steps per segment must be >= 1".into(),
            ));
        }
        let n_sw = sys.num_switches();
        if n_sw > MAX_SWITCHES {
            return Err(IntegrateError::Setup(format!(
                "at most {MAX_SWITCHES} switching functions are supported, the system has {n_sw}"
            )));
        }
        let h = segment / steps_per_segment as f64;
        let table = sys.forcing_period().and_then(|p| {
            let periodic = (p - segment).abs() <= 1e-12 * segment;
            periodic.then(|| {
                (0..=2 * steps_per_segment)
                    .map(|k| sys.forcing(t0 + k as f64 * 0.5 * h))
                    .collect::<Vec<_>>()
            })
        });
        let f0 = sys.forcing(t0);
        let mut it = Self {
            sys,
            t_start: t0,
            seg_len: segment,
            m: steps_per_segment,
            h,
            table,
            seg: 0,
            node: 0,
            on_grid: true,
            tl: 0.0,
            x: x0,
            v: V::zero(),
            side: [false; MAX_SWITCHES],
            sval: [0.0; MAX_SWITCHES],
            srate: [f64::NAN; MAX_SWITCHES],
            n_sw,
            grazing: n_sw > 0 && sys.switch_rate(0, &f0, &x0).is_some(),
            last_h: 0.0,
            last_forcing: f0,
            steps: 0,
            switches: 0,
        };
        it.refresh_switches(&f0);
        Ok(it)
    }

    fn refresh_switches(&mut self, f: &S::Forcing) {
        for i in 0..self.n_sw {
            let s = self.sys.switch(i, f, &self.x);
            self.sval[i] = s;
            self.side[i] = s > 0.0;
            self.srate[i] = self.rate(i, f, &self.x);
        }
    }

    fn rate(&self, i: usize, f: &S::Forcing, x: &State<N>) -> f64 {
        if self.grazing {
            self.sys.switch_rate(i, f, x).unwrap_or(f64::NAN)
        } else {
            f64::NAN
        }
    }

    /// Restarts at the first section time (`t0`) from `x` with tangent `v`,
    /// keeping the tabulated forcing (for maps evaluated many times). The
    /// step and switch counters keep counting.
    pub fn restart(&mut self, x: State<N>, v: V) {
        self.seg = 0;
        self.node = 0;
        self.on_grid = true;
        self.tl = 0.0;
        self.x = x;
        self.v = v;
        let f0 = self.force_at(0.0);
        self.last_forcing = f0;
        self.refresh_switches(&f0);
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.seg_start() + self.tl
    }

    fn seg_start(&self) -> f64 {
        self.t_start + self.seg as f64 * self.seg_len
    }

    /// Forcing at local time `tl` of the current segment. Periodic forcing
    /// (the tabulated case) is evaluated one period from the start, so its
    /// argument stays small however long the run.
    fn force_at(&self, tl: f64) -> S::Forcing {
        if self.table.is_some() {
            self.sys.forcing(self.t_start + tl)
        } else {
            self.sys.forcing(self.seg_start() + tl)
        }
    }

    /// Current state.
    pub fn state(&self) -> &State<N> {
        &self.x
    }

    /// Current tangent.
    pub fn tangent(&self) -> &V {
        &self.v
    }

    /// Replaces the tangent (e.g. after renormalisation).
    pub fn set_tangent(&mut self, v: V) {
        self.v = v;
    }

    /// Length of the last committed (sub-)step.
    pub fn last_step(&self) -> f64 {
        self.last_h
    }

    /// Forcing at the end of the last committed step.
    pub fn last_forcing(&self) -> &S::Forcing {
        &self.last_forcing
    }

    /// Number of committed RK4 steps (grid steps and sub-steps).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of located switches.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Grid step length.
    pub fn grid_step(&self) -> f64 {
        self.h
    }

    /// Number of completed segments.
    pub fn segment_index(&self) -> u64 {
        self.seg
    }

    /// Index of the current grid node within the segment (0 at a section).
    pub fn node_index(&self) -> usize {
        self.node
    }

    /// Local time of grid node `node` of a segment.
    fn node_local(&self, node: usize) -> f64 {
        if node >= self.m {
            self.seg_len
        } else {
            node as f64 * self.h
        }
    }

    /// Stage forcings for a step from the current local time to `tb`.
    fn stage_forcings(&self, tb: f64) -> (S::Forcing, S::Forcing, S::Forcing) {
        match (&self.table, self.on_grid) {
            (Some(tab), true) => {
                let k = 2 * self.node;
                (tab[k], tab[k + 1], tab[k + 2])
            }
            _ => {
                let ta = self.tl;
                (
                    self.force_at(ta),
                    self.force_at(0.5 * (ta + tb)),
                    self.force_at(tb),
                )
            }
        }
    }

    /// Advances by one (sub-)step: to the next grid node, or to the first
    /// switch before it. With `TAN` the tangent is carried along.
    pub fn step<const TAN: bool>(&mut self) -> StepOutcome {
        let tb = self.node_local(self.node + 1);
        let hh = (tb - self.tl).max(0.0);
        let (fa, fm, fb) = self.stage_forcings(tb);
        let (xn, vn) =
            rk4::<S, N, V, TAN>(self.sys, &fa, &fm, &fb, hh, &self.x, &self.v, self.sides());

        // Switch values at the trial end: they decide whether the step crosses
        // and, if it does not, they are the new step start's values.
        let mut sb = [0.0; MAX_SWITCHES];
        let mut rb = [f64::NAN; MAX_SWITCHES];
        for i in 0..self.n_sw {
            sb[i] = self.sys.switch(i, &fb, &xn);
            rb[i] = self.rate(i, &fb, &xn);
        }
        if let Some((idx, theta)) = self.first_crossing(&sb, &rb, hh) {
            // The same sub-step the root finder tried (switch_at), with the
            // stage times it used, so the committed state is the bracket end.
            let h_sub = theta * hh;
            let (fa2, fm2, fb2) = self.sub_forcings(h_sub);
            let (xs, mut vs) = rk4::<S, N, V, TAN>(
                self.sys,
                &fa2,
                &fm2,
                &fb2,
                h_sub,
                &self.x,
                &self.v,
                self.sides(),
            );
            if TAN {
                if let Some(j) = self.sys.saltation(idx, &fb2, &xs, self.side[idx]) {
                    vs.jump(&j);
                }
            }
            self.x = xs;
            self.v = vs;
            self.last_h = h_sub;
            self.tl = (self.tl + h_sub).min(tb);
            self.on_grid = false;
            self.last_forcing = fb2;
            self.refresh_switches(&fb2);
            self.steps += 1;
            self.switches += 1;
            return StepOutcome::Switch(idx);
        }

        self.x = xn;
        self.v = vn;
        self.last_h = hh;
        self.tl = tb;
        self.on_grid = true;
        self.last_forcing = fb;
        self.steps += 1;
        for i in 0..self.n_sw {
            self.sval[i] = sb[i];
            self.side[i] = sb[i] > 0.0;
            self.srate[i] = rb[i];
        }
        self.node += 1;
        if self.node >= self.m {
            self.node = 0;
            self.seg += 1;
            self.tl = 0.0;
            StepOutcome::SectionReached
        } else {
            StepOutcome::Node
        }
    }

    /// Runs steps until the next section time (end of the current segment).
    /// Returns the number of switches located on the way.
    pub fn advance_segment<const TAN: bool>(&mut self) -> u64 {
        let before = self.switches;
        while self.step::<TAN>() != StepOutcome::SectionReached {}
        self.switches - before
    }

    /// The earliest switching function that changes sign over the trial step
    /// (at its end, or twice inside it), with the step fraction (bracket end
    /// past the root) at which it does.
    fn first_crossing(
        &self,
        sb: &[f64; MAX_SWITCHES],
        rb: &[f64; MAX_SWITCHES],
        hh: f64,
    ) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for i in 0..self.n_sw {
            let theta = if (sb[i] > 0.0) != self.side[i] {
                Some(self.locate(i, self.sval[i], 1.0, sb[i], hh))
            } else {
                self.inner_crossing(i, sb[i], rb[i], hh)
            };
            if let Some(theta) = theta {
                if best.is_none_or(|(_, b)| theta < b) {
                    best = Some((i, theta));
                }
            }
        }
        best
    }

    /// A double crossing of switch `i` inside the trial step (equal signs at
    /// both ends): the cubic Hermite model of `s` over the step has an
    /// interior extremum of the other sign, and so does the RK4 sub-step
    /// there. Returns the bracket end past the first root.
    fn inner_crossing(&self, i: usize, sb: f64, rb: f64, hh: f64) -> Option<f64> {
        let (sa, ra) = (self.sval[i], self.srate[i]);
        if !(ra.is_finite() && rb.is_finite()) || hh <= 0.0 {
            return None;
        }
        let theta = hermite_extremum(sa, hh * ra, sb, hh * rb)?;
        let side = sa > 0.0;
        let st = self.switch_at(i, theta * hh);
        ((st > 0.0) != side).then(|| self.locate(i, sa, theta, st, hh))
    }

    /// Illinois iteration for the root of switch `i` along the RK4 sub-step
    /// in the bracket `[0, hi]` of step fractions (values `sa`, `shi`);
    /// returns the bracket end on the far side of the root.
    fn locate(&self, i: usize, sa: f64, hi: f64, shi: f64, hh: f64) -> f64 {
        let side_a = sa > 0.0;
        let (mut lo, mut flo, mut hi, mut fhi) = (0.0_f64, sa, hi, shi);
        let mut last_moved: i8 = 0;
        for _ in 0..100 {
            if fhi.abs() <= 1e-13 || (hi - lo) <= 1e-15 {
                break;
            }
            let denom = fhi - flo;
            let mut theta = if denom != 0.0 {
                (lo * fhi - hi * flo) / denom
            } else {
                0.5 * (lo + hi)
            };
            if !(theta > lo && theta < hi) {
                theta = 0.5 * (lo + hi);
            }
            let ft = self.switch_at(i, theta * hh);
            if (ft > 0.0) == side_a {
                lo = theta;
                flo = ft;
                if last_moved == -1 {
                    fhi *= 0.5;
                }
                last_moved = -1;
            } else {
                hi = theta;
                fhi = ft;
                if last_moved == 1 {
                    flo *= 0.5;
                }
                last_moved = 1;
            }
        }
        hi
    }

    fn sub_forcings(&self, h_sub: f64) -> (S::Forcing, S::Forcing, S::Forcing) {
        let ta = self.tl;
        (
            self.force_at(ta),
            self.force_at(ta + 0.5 * h_sub),
            self.force_at(ta + h_sub),
        )
    }

    fn switch_at(&self, i: usize, h_sub: f64) -> f64 {
        let (fa, fm, fb) = self.sub_forcings(h_sub);
        let (x1, _) = rk4::<S, N, V, false>(
            self.sys,
            &fa,
            &fm,
            &fb,
            h_sub,
            &self.x,
            &self.v,
            self.sides(),
        );
        self.sys.switch(i, &fb, &x1)
    }

    /// The sides of the switching functions at the step start, as bits.
    #[inline(always)]
    fn sides(&self) -> u32 {
        let mut b = 0;
        for i in 0..self.n_sw {
            if self.side[i] {
                b |= 1 << i;
            }
        }
        b
    }
}

/// The cubic Hermite interpolant on `[0, 1]` with values `a`, `b` and
/// scaled slopes `da = h s'(0)`, `db = h s'(1)`, at `t`.
#[inline]
pub fn hermite(a: f64, da: f64, b: f64, db: f64, t: f64) -> f64 {
    let t2 = t * t;
    let t3 = t2 * t;
    a * (2.0 * t3 - 3.0 * t2 + 1.0)
        + da * (t3 - 2.0 * t2 + t)
        + b * (-2.0 * t3 + 3.0 * t2)
        + db * (t3 - t2)
}

/// The critical points of [`hermite`] inside (0, 1) (NaN where none).
pub fn hermite_critical(a: f64, da: f64, b: f64, db: f64) -> [f64; 2] {
    // p'(t) = c2 t^2 + c1 t + c0.
    let c2 = 6.0 * a + 3.0 * da - 6.0 * b + 3.0 * db;
    let c1 = -6.0 * a - 4.0 * da + 6.0 * b - 2.0 * db;
    let c0 = da;
    let mut roots = [f64::NAN; 2];
    if c2.abs() > 1e-300 {
        let disc = c1 * c1 - 4.0 * c2 * c0;
        if disc >= 0.0 {
            let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
            roots = [q / c2, if q != 0.0 { c0 / q } else { f64::NAN }];
        }
    } else if c1.abs() > 1e-300 {
        roots[0] = -c0 / c1;
    }
    roots.map(|t| if t > 0.0 && t < 1.0 { t } else { f64::NAN })
}

/// The first interior extremum `theta` in (0, 1) of [`hermite`] at which the
/// interpolant has the other sign than `a`, if any.
pub fn hermite_extremum(a: f64, da: f64, b: f64, db: f64) -> Option<f64> {
    let side = a > 0.0;
    hermite_critical(a, da, b, db)
        .into_iter()
        .filter(|t| t.is_finite() && (hermite(a, da, b, db, *t) > 0.0) != side)
        .min_by(f64::total_cmp)
}

/// One classical RK4 step of length `h` with stage forcings at the start,
/// middle and end; with `TAN` the tangent `v` is advanced by the same stages
/// (so it is the exact derivative of the discrete step).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rk4<S: OdeSystem<N>, const N: usize, V: Tangent<N>, const TAN: bool>(
    sys: &S,
    fa: &S::Forcing,
    fm: &S::Forcing,
    fb: &S::Forcing,
    h: f64,
    x: &State<N>,
    v: &V,
    sides: u32,
) -> (State<N>, V) {
    let h2 = 0.5 * h;
    let k1 = sys.rhs_on(fa, x, sides);
    let x2 = x + k1 * h2;
    let k2 = sys.rhs_on(fm, &x2, sides);
    let x3 = x + k2 * h2;
    let k3 = sys.rhs_on(fm, &x3, sides);
    let x4 = x + k3 * h;
    let k4 = sys.rhs_on(fb, &x4, sides);
    let xn = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
    if TAN {
        // Every stage on the step start's sides, as the field's stages: the
        // exact derivative of the step on its smooth piece.
        let l1 = v.apply(sys, fa, x, sides);
        let l2 = v.axpy(h2, &l1).apply(sys, fm, &x2, sides);
        let l3 = v.axpy(h2, &l2).apply(sys, fm, &x3, sides);
        let l4 = v.axpy(h, &l3).apply(sys, fb, &x4, sides);
        // l1 + (l2 + l3) 2 + l4, in this order (bit-identical to the vector form).
        let sum = l1.axpy(2.0, &l2.axpy(1.0, &l3)).axpy(1.0, &l4);
        (xn, v.axpy(h / 6.0, &sum))
    } else {
        (xn, *v)
    }
}
