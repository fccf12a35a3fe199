//! # Two-parameter continuation: the curves of codimension-one points
//!
//! Owns the continuation of a fold, period doubling, Neimark–Sacker point
//! or grazing of a period-`n` orbit — one point of a one-parameter branch
//! ([`super::continue_branch`]) — in a second parameter `q`: the curve in
//! the plane `(p, q)` along which that special point moves, for any
//! [`PlaneFamily`] of periodically forced systems. These curves bound the
//! regions of the plane in which an orbit exists, is stable, or keeps its
//! contact pattern; their codimension-two points change the boundaries'
//! structure and are detected and located on the way.
//!
//! ## The augmented system
//! The unknowns are `z = (x, p / p_scale, q / q_scale)` (`N + 2`), the
//! equations `P^n(x; p, q) - x = 0` (`N`) and one *defining function*
//! `g(x, p, q) = 0` (a minimally augmented system; Govaerts, Khoshsiar
//! Ghaziani, Kuznetsov & Meijer 2007):
//! * **fold** (a multiplier at +1): `g` from the bordered system
//!   `[[M - I, b], [c^T, 0]] [v; g] = [0; 1]`, `b` and `c` the left and
//!   right singular vectors of the smallest singular value of `M - I` at
//!   the last curve point (refreshed after each point, so the bordered
//!   matrix stays well conditioned; `g = 0` exactly where `M - I` is
//!   singular);
//! * **period doubling** (a multiplier at −1): the same with `M + I`;
//! * **Neimark–Sacker**: `g = |mu| - 1` of the complex pair nearest the unit
//!   circle (simple along the curve; where the pair becomes real the curve
//!   ends — a 1:1 or 1:2 strong resonance — and the end says so);
//! * **grazing**: `g` = the orbit's extreme value of the switching function
//!   (its minimum or maximum over the orbit, refined inside each step by the
//!   Hermite model of [`super::switch_extrema`]): the extreme value reaches
//!   0 and, being an extremum, is stationary there.
//!
//! The curve is followed by pseudo-arclength in `z` with Newton on the
//! augmented system. The rows of `P^n - x` use the variational monodromy
//! and central differences in `p` and `q` (as the one-parameter
//! corrector); the row of `g` is a forward difference of `g` in each of the
//! `N + 2` unknowns (Newton converges to the exact zero of the exact
//! residual; the difference only sets its rate).
//!
//! ## Codimension-two points
//! Between consecutive curve points the test functions below are watched
//! for a sign change and each change is located by the Illinois method in
//! the arclength (every trial corrected onto the curve):
//! * on every curve: another multiplier (not the curve's own critical one)
//!   passes +1 (`Re prod (mu_i - 1)`), −1 (`Re prod (mu_i + 1)`) or a
//!   complex pair crosses the unit circle: fold–flip, fold–Neimark–Sacker,
//!   flip–Neimark–Sacker, the 1:1 resonance on a fold curve (double +1) and
//!   the 1:2 on a flip curve (double −1), the double Neimark–Sacker; on a
//!   grazing curve, where it meets a fold, a flip or a Neimark–Sacker curve;
//! * an orbit's extreme value of a switching function passes 0: the curve
//!   meets a grazing curve (the boundary changes from smooth to
//!   nonsmooth);
//! * on a fold curve, a **cusp** (two fold curves meet; their projection
//!   on the plane reverses): the plane tangent `(dp, dq)` reverses through
//!   zero;
//! * on a Neimark–Sacker curve, the strong resonances 1:3 and 1:4 (the
//!   rotation number `arg mu / 2 pi` passes 1/3 or 1/4).
//!
//! ## References
//! * W. Govaerts, R. Khoshsiar Ghaziani, Yu. A. Kuznetsov, H. G. E. Meijer,
//!   "Numerical methods for two-parameter local bifurcation analysis of
//!   maps", SIAM J. Sci. Comput. 29 (2007): minimally augmented systems
//!   and test functions of codimension-two points of maps.
//! * Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.
//!   (Springer, 2004), ch. 9–10.
//! * J. F. Mason, P. T. Piiroinen, "The effect of codimension-two
//!   bifurcations on the global dynamics of a gear model", SIAM J. Appl.
//!   Dyn. Syst. 8 (2009).

mod codim2;

use codim2::critical_pair;
pub use codim2::{Codim2, Codim2Kind, Codim2Of};

use super::{switch_extrema, Bifurcation, BifurcationKind, ContinuationError, Family};
use crate::ode::{OdeSystem, State};
use crate::shooting::{Floquet, StrobeMap};
use nalgebra::{DMatrix, DVector, SMatrix};
use serde::{Deserialize, Serialize};

/// A two-parameter family of periodically forced systems.
pub trait PlaneFamily<const N: usize>: Sync {
    /// The system type.
    type System: OdeSystem<N>;
    /// Why a parameter pair is not admissible.
    type Error: std::fmt::Display;
    /// The system at `(p, q)`.
    fn system(&self, p: f64, q: f64) -> Result<Self::System, Self::Error>;
    /// The forcing period at `(p, q)`.
    fn period(&self, p: f64, q: f64) -> f64;
    /// RK4 steps per period to use at `(p, q)`.
    fn steps(&self, p: f64, q: f64) -> usize;
}

/// A plane family with its second parameter held at `q`: the
/// one-parameter family in `p` whose branches give the curves' starts.
pub struct AtSecond<'a, F> {
    /// The plane family.
    pub family: &'a F,
    /// The second parameter's value.
    pub q: f64,
}

impl<F: PlaneFamily<N>, const N: usize> Family<N> for AtSecond<'_, F> {
    type System = F::System;
    type Error = F::Error;
    fn system(&self, p: f64) -> Result<F::System, F::Error> {
        self.family.system(p, self.q)
    }
    fn period(&self, p: f64) -> f64 {
        self.family.period(p, self.q)
    }
    fn steps(&self, p: f64) -> usize {
        self.family.steps(p, self.q)
    }
}

/// Settings of [`follow_curve`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurveSettings {
    /// Range of the first parameter (either order): the curve ends when it
    /// leaves it.
    pub p_range: (f64, f64),
    /// Range of the second parameter.
    pub q_range: (f64, f64),
    /// First arclength step.
    pub ds: f64,
    /// Smallest step before the curve is declared ended.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most curve points.
    pub max_steps: usize,
    /// Scale of `p` in the arclength norm.
    pub p_scale: f64,
    /// Scale of `q` in the arclength norm.
    pub q_scale: f64,
    /// Corrector residual: `max |P^n(x) - x|` (state units) and `|g|`.
    pub tolerance: f64,
    /// Most corrector iterations per step.
    pub max_iterations: usize,
    /// Tolerance of the located codimension-two points (in the scaled
    /// arclength, times the larger scale: a bound of their error in `p`
    /// and `q`).
    pub locate_tolerance: f64,
    /// Residual accepted where Newton stalls (state units): the fixed-step
    /// map's own jump at a grazing orbit (see the one-parameter corrector).
    pub floor: f64,
}

impl CurveSettings {
    /// Defaults for a box: scales the ranges' widths, first step 1/200 of
    /// the scaled box, at most 1/50.
    pub fn for_box(p_range: (f64, f64), q_range: (f64, f64)) -> Self {
        let w = |r: (f64, f64)| (r.1 - r.0).abs().max(1e-300);
        Self {
            p_range,
            q_range,
            ds: 0.005,
            ds_min: 1e-6,
            ds_max: 0.02,
            max_steps: 400,
            p_scale: w(p_range),
            q_scale: w(q_range),
            tolerance: 1e-10,
            max_iterations: 10,
            locate_tolerance: 1e-8,
            floor: 1e-6,
        }
    }
}

/// One point of a curve of a system of dimension `N`.
pub type CurvePoint<const N: usize> = CurvePointOf<State<N>>;

/// One point of a curve, its state of type `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePointOf<X> {
    /// First parameter.
    pub p: f64,
    /// Second parameter.
    pub q: f64,
    /// The orbit's section point.
    pub x: X,
    /// Arclength from the curve's start (scaled norm).
    pub s: f64,
    /// Floquet multipliers.
    pub floquet: Floquet,
    /// Per switching function, the orbit's `[min, max]` of `s_i`.
    pub extrema: Vec<[f64; 2]>,
    /// Unit tangent in `(x, p / p_scale, q / q_scale)`.
    tangent: DVector<f64>,
}

/// Why a curve ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum CurveEnd {
    /// A parameter left its range.
    LeftBox {
        /// `first` or `second`.
        parameter: String,
        /// The range end it passed.
        at: f64,
    },
    /// The step budget is spent.
    MaxSteps,
    /// The curve came back to its start.
    ClosedLoop,
    /// The corrector failed at the smallest step.
    CorrectorFailed {
        /// Why.
        message: String,
    },
}

impl std::fmt::Display for CurveEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LeftBox { parameter, at } => {
                write!(f, "left the {parameter} parameter's range at {at}")
            }
            Self::MaxSteps => write!(f, "step budget spent"),
            Self::ClosedLoop => write!(f, "closed loop (back at its start)"),
            Self::CorrectorFailed { message } => write!(f, "corrector failed: {message}"),
        }
    }
}

/// A curve of codimension-one points of a system of dimension `N`.
pub type Curve<const N: usize> = CurveOf<State<N>>;

/// A curve of codimension-one points, its states of type `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOf<X> {
    /// The kind of the points along it.
    pub kind: BifurcationKind,
    /// Period n of the orbits (forcing periods).
    pub period: usize,
    /// Points in arclength order (the first is the corrected start).
    pub points: Vec<CurvePointOf<X>>,
    /// Codimension-two points, in arclength order.
    pub special: Vec<Codim2Of<X>>,
    /// Why it ended.
    pub end: CurveEnd,
    /// RK4 steps spent (all map evaluations).
    pub rk4_steps: u64,
    /// Codimension-two points detected but not located (with the reason).
    pub warnings: Vec<String>,
}

/// A curve with its states as plain vectors (above the model seam).
pub type ModelCurve = CurveOf<DVector<f64>>;

fn plain<const N: usize>(x: &State<N>) -> DVector<f64> {
    DVector::from_column_slice(x.as_slice())
}

impl<const N: usize> Curve<N> {
    /// The curve with its states as plain vectors.
    pub fn erase(self) -> ModelCurve {
        CurveOf {
            kind: self.kind,
            period: self.period,
            points: self
                .points
                .into_iter()
                .map(|c| CurvePointOf {
                    p: c.p,
                    q: c.q,
                    x: plain(&c.x),
                    s: c.s,
                    floquet: c.floquet,
                    extrema: c.extrema,
                    tangent: c.tangent,
                })
                .collect(),
            special: self
                .special
                .into_iter()
                .map(|c| Codim2Of {
                    kind: c.kind,
                    p: c.p,
                    q: c.q,
                    x: plain(&c.x),
                    floquet: c.floquet,
                    after_point: c.after_point,
                    bracket: c.bracket,
                    located: c.located,
                })
                .collect(),
            end: self.end,
            rk4_steps: self.rk4_steps,
            warnings: self.warnings,
        }
    }
}

/// The curve problem: the family, the followed kind and the borders.
struct Plane<'f, F, const N: usize> {
    family: &'f F,
    n: usize,
    kind: BifurcationKind,
    sp: f64,
    sq: f64,
    steps: u64,
    /// `(b, c)` of the bordered system (fold and period doubling).
    border: Option<(DVector<f64>, DVector<f64>)>,
}

/// The augmented residual and its Jacobian at one `z`.
#[derive(Clone)]
struct Lin<const N: usize> {
    residual: DVector<f64>,
    jacobian: DMatrix<f64>,
    monodromy: SMatrix<f64, N, N>,
}

/// A curve point with what continuing from it needs.
struct Node<const N: usize> {
    point: CurvePoint<N>,
    z: DVector<f64>,
}

/// The sign (+1 fold, −1 period doubling) of the bordered matrix `M ∓ I`.
fn bordered_sign(kind: BifurcationKind) -> Option<f64> {
    match kind {
        BifurcationKind::Fold => Some(-1.0),
        BifurcationKind::PeriodDoubling => Some(1.0),
        _ => None,
    }
}

fn shifted<const N: usize>(m: &SMatrix<f64, N, N>, sign: f64) -> DMatrix<f64> {
    let mut a = DMatrix::from_iterator(N, N, m.iter().copied());
    for i in 0..N {
        a[(i, i)] += sign;
    }
    a
}

/// The left and right singular vectors of the smallest singular value.
fn null_vectors(a: &DMatrix<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
    let svd = a.clone().svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let k = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))?
        .0;
    Some((u.column(k).into_owned(), vt.row(k).transpose()))
}

/// `g` of `[[A, b], [c^T, 0]] [v; g] = [0; 1]`.
fn bordered_g(a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>) -> Option<f64> {
    let n = a.nrows();
    let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((0, n), (n, 1)).copy_from(b);
    m.view_mut((n, 0), (1, n)).copy_from(&c.transpose());
    let mut rhs = DVector::<f64>::zeros(n + 1);
    rhs[n] = 1.0;
    let sol = m.lu().solve(&rhs)?;
    sol[n].is_finite().then_some(sol[n])
}

impl<F: PlaneFamily<N>, const N: usize> Plane<'_, F, N> {
    fn grazing(&self) -> bool {
        matches!(self.kind, BifurcationKind::Grazing { .. })
    }

    fn pack(&self, x: &State<N>, p: f64, q: f64) -> DVector<f64> {
        let mut z = DVector::<f64>::zeros(N + 2);
        z.rows_mut(0, N).copy_from(x);
        z[N] = p / self.sp;
        z[N + 1] = q / self.sq;
        z
    }

    fn unpack(&self, z: &DVector<f64>) -> (State<N>, f64, f64) {
        (
            State::<N>::from_iterator(z.rows(0, N).iter().copied()),
            z[N] * self.sp,
            z[N + 1] * self.sq,
        )
    }

    fn strobe(&self, p: f64, q: f64) -> Result<F::System, String> {
        self.family.system(p, q).map_err(|e| e.to_string())
    }

    fn map(&mut self, x: &State<N>, p: f64, q: f64, steps: usize) -> Result<State<N>, String> {
        let sys = self.strobe(p, q)?;
        let mut m = StrobeMap::new(&sys, 0.0, self.family.period(p, q), steps)
            .map_err(|e| e.to_string())?;
        let r = m.map(x, self.n).map_err(|e| e.to_string());
        self.steps += m.steps();
        r
    }

    fn monodromy(
        &mut self,
        x: &State<N>,
        p: f64,
        q: f64,
        steps: usize,
    ) -> Result<(State<N>, SMatrix<f64, N, N>), String> {
        let sys = self.strobe(p, q)?;
        let mut m = StrobeMap::new(&sys, 0.0, self.family.period(p, q), steps)
            .map_err(|e| e.to_string())?;
        let r = m.map_with_jacobian(x, self.n).map_err(|e| e.to_string());
        self.steps += m.steps();
        r
    }

    fn extrema(
        &mut self,
        x: &State<N>,
        p: f64,
        q: f64,
        steps: usize,
    ) -> Result<Vec<[f64; 2]>, String> {
        let sys = self.strobe(p, q)?;
        self.steps += (steps * self.n) as u64;
        switch_extrema(&sys, self.family.period(p, q), steps, x, self.n)
    }

    /// The defining function at `(x, p, q)` (`mono`: its monodromy when
    /// known).
    fn defining(
        &mut self,
        x: &State<N>,
        p: f64,
        q: f64,
        steps: usize,
        mono: Option<&SMatrix<f64, N, N>>,
    ) -> Result<f64, String> {
        if let BifurcationKind::Grazing { switch, minimum } = self.kind {
            let e = self.extrema(x, p, q, steps)?;
            let v = e
                .get(switch)
                .ok_or("the system has no such switching function")?;
            return Ok(v[if minimum { 0 } else { 1 }]);
        }
        let m = match mono {
            Some(m) => *m,
            None => self.monodromy(x, p, q, steps)?.1,
        };
        match bordered_sign(self.kind) {
            Some(sign) => {
                let (b, c) = self.border.as_ref().ok_or("no border")?;
                bordered_g(&shifted(&m, sign), b, c)
                    .ok_or_else(|| "singular bordered system".into())
            }
            None => {
                let f = Floquet::of(&m, 1.0);
                critical_pair(&f)
                    .map(|c| c[0].hypot(c[1]) - 1.0)
                    .ok_or_else(|| {
                        "no complex multiplier pair (the Neimark–Sacker curve ends at a 1:1 or 1:2 \
                         resonance)"
                            .into()
                    })
            }
        }
    }

    /// The forward-difference step of unknown `k` at `z`.
    fn step_of(z: &DVector<f64>, k: usize) -> f64 {
        if k < N {
            1e-7 * z[k].abs().max(1.0)
        } else {
            1e-6
        }
    }

    /// `dg/dz` by forward differences of the defining function (one
    /// monodromy or orbit per unknown).
    fn difference_gradient(
        &mut self,
        z: &DVector<f64>,
        g: f64,
        steps: usize,
    ) -> Result<DVector<f64>, String> {
        let mut out = DVector::<f64>::zeros(N + 2);
        for k in 0..N + 2 {
            let mut zk = z.clone();
            let h = Self::step_of(z, k);
            zk[k] += h;
            let (xk, pk, qk) = self.unpack(&zk);
            out[k] = (self.defining(&xk, pk, qk, steps, None)? - g) / h;
        }
        Ok(out)
    }

    /// The right and left vectors `v`, `w` of the bordered system of a fold
    /// or flip curve: `[[A, b], [c^T, 0]] [v; g] = [0; 1]` and `[w; h]^T`
    /// the same from the left.
    fn bordered_vectors(&self, mono: &SMatrix<f64, N, N>) -> Option<(State<N>, State<N>)> {
        let sign = bordered_sign(self.kind)?;
        let (b, c) = self.border.as_ref()?;
        let a = shifted(mono, sign);
        let solve = |a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>| {
            let mut m = DMatrix::<f64>::zeros(N + 1, N + 1);
            m.view_mut((0, 0), (N, N)).copy_from(a);
            m.view_mut((0, N), (N, 1)).copy_from(b);
            m.view_mut((N, 0), (1, N)).copy_from(&c.transpose());
            let mut rhs = DVector::<f64>::zeros(N + 1);
            rhs[N] = 1.0;
            let sol = m.lu().solve(&rhs)?;
            sol.iter()
                .all(|v| v.is_finite())
                .then(|| State::<N>::from_iterator(sol.rows(0, N).iter().copied()))
        };
        Some((solve(&a, b, c)?, solve(&a.transpose(), c, b)?))
    }

    /// `dg/dz = -w^T (dA/dz) v` of the bordered defining function (Govaerts
    /// et al. 2007): per unknown one directional derivative of the
    /// monodromy along `v` (two state integrations), not a monodromy.
    fn bordered_gradient(
        &mut self,
        z: &DVector<f64>,
        mono: &SMatrix<f64, N, N>,
        v: &State<N>,
        w: &State<N>,
        steps: usize,
    ) -> Result<DVector<f64>, String> {
        let mv = mono * v;
        let mut out = DVector::<f64>::zeros(N + 2);
        for k in 0..N + 2 {
            let mut zk = z.clone();
            let h = Self::step_of(z, k);
            zk[k] += h;
            let (xk, pk, qk) = self.unpack(&zk);
            let sys = self.strobe(pk, qk)?;
            let mut m = StrobeMap::new(&sys, 0.0, self.family.period(pk, qk), steps)
                .map_err(|e| e.to_string())?;
            let r = m.map_with_direction(&xk, v, self.n);
            self.steps += m.steps();
            let (_, mvk) = r.map_err(|e| e.to_string())?;
            out[k] = -w.dot(&((mvk - mv) / h));
        }
        Ok(out)
    }

    /// The augmented residual and Jacobian at `z`.
    fn linearise(&mut self, z: &DVector<f64>) -> Result<Lin<N>, String> {
        let (x, p, q) = self.unpack(z);
        let steps = self.family.steps(p, q);
        let (px, mono) = self.monodromy(&x, p, q, steps)?;
        let g = self.defining(&x, p, q, steps, Some(&mono))?;
        let (hp, hq) = (1e-6 * self.sp, 1e-6 * self.sq);
        let gp = (self.map(&x, p + hp, q, steps)? - self.map(&x, p - hp, q, steps)?) / (2.0 * hp);
        let gq = (self.map(&x, p, q + hq, steps)? - self.map(&x, p, q - hq, steps)?) / (2.0 * hq);
        let mut jacobian = DMatrix::<f64>::zeros(N + 1, N + 2);
        for r in 0..N {
            for c in 0..N {
                jacobian[(r, c)] = mono[(r, c)] - if r == c { 1.0 } else { 0.0 };
            }
            jacobian[(r, N)] = gp[r] * self.sp;
            jacobian[(r, N + 1)] = gq[r] * self.sq;
        }
        let gradient = match self.bordered_vectors(&mono) {
            Some((v, w)) => self.bordered_gradient(z, &mono, &v, &w, steps)?,
            None => self.difference_gradient(z, g, steps)?,
        };
        jacobian.row_mut(N).copy_from(&gradient.transpose());
        let mut residual = DVector::<f64>::zeros(N + 1);
        residual.rows_mut(0, N).copy_from(&(px - x));
        residual[N] = g;
        if !residual.iter().all(|v| v.is_finite()) {
            return Err("the map is not finite".into());
        }
        Ok(Lin {
            residual,
            jacobian,
            monodromy: mono,
        })
    }

    /// The unit tangent (null vector of the Jacobian) oriented along
    /// `reference`.
    fn tangent(l: &Lin<N>, reference: &DVector<f64>) -> Option<DVector<f64>> {
        let mut a = DMatrix::<f64>::zeros(N + 2, N + 2);
        a.rows_mut(0, N + 1).copy_from(&l.jacobian);
        a.row_mut(N + 1).copy_from(&reference.transpose());
        let mut rhs = DVector::<f64>::zeros(N + 2);
        rhs[N + 1] = 1.0;
        let t = a.lu().solve(&rhs)?;
        let norm = t.norm();
        (norm.is_finite() && norm > 0.0).then(|| t / norm)
    }

    /// Newton on the augmented system with `t . (z - z_pred) = 0`.
    fn correct(
        &mut self,
        z_pred: &DVector<f64>,
        t: &DVector<f64>,
        tol: f64,
        max_it: usize,
        floor: f64,
    ) -> Result<(DVector<f64>, Lin<N>, usize), String> {
        let mut z = z_pred.clone();
        let mut last = f64::INFINITY;
        let mut best: Option<(f64, DVector<f64>, Lin<N>, usize)> = None;
        for it in 0..=max_it {
            let l = self.linearise(&z)?;
            let res = l.residual.amax();
            if res <= tol && it > 0 {
                return Ok((z, l, it));
            }
            // On a grazing curve the fixed-step map jumps by the contact a
            // step-end test sees on one side and misses on the other: once
            // the residual is at that floor and no longer falling fast,
            // Newton has done what it can.
            if it >= 2 && res <= floor && res > 0.1 * last && self.grazing() {
                return Ok((z, l, it));
            }
            let stalled = it > 5 && res > 0.95 * last;
            if it > 0 && best.as_ref().is_none_or(|b| res < b.0) {
                best = Some((res, z.clone(), l.clone(), it));
            }
            if it == max_it || stalled {
                if let Some((r, zb, lb, _)) = best.take() {
                    if r <= floor {
                        // At the floor the iteration count says nothing
                        // of the step: neither grow nor shrink it.
                        return Ok((zb, lb, 3));
                    }
                }
                return Err(format!(
                    "residual {res:.3e} after {it} iterations (tolerance {tol:.1e})"
                ));
            }
            last = res;
            let mut a = DMatrix::<f64>::zeros(N + 2, N + 2);
            a.rows_mut(0, N + 1).copy_from(&l.jacobian);
            a.row_mut(N + 1).copy_from(&t.transpose());
            let mut rhs = DVector::<f64>::zeros(N + 2);
            rhs.rows_mut(0, N + 1).copy_from(&(-&l.residual));
            rhs[N + 1] = -t.dot(&(&z - z_pred));
            let dz = a
                .lu()
                .solve(&rhs)
                .filter(|d| d.iter().all(|v| v.is_finite()))
                .ok_or("singular augmented Jacobian")?;
            z += dz;
        }
        unreachable!("the loop returns")
    }

    /// A curve node from a converged `z`.
    fn node(
        &mut self,
        z: DVector<f64>,
        l: &Lin<N>,
        reference: &DVector<f64>,
        s: f64,
    ) -> Result<Node<N>, String> {
        let (x, p, q) = self.unpack(&z);
        let tangent = Self::tangent(l, reference).ok_or("no tangent (singular)")?;
        let steps = self.family.steps(p, q);
        let extrema = self.extrema(&x, p, q, steps)?;
        Ok(Node {
            point: CurvePoint {
                p,
                q,
                x,
                s,
                floquet: Floquet::of(&l.monodromy, self.n as f64 * self.family.period(p, q)),
                extrema,
                tangent,
            },
            z,
        })
    }

    /// Refreshes the borders at an accepted point, keeping their sense.
    fn refresh_border(&mut self, mono: &SMatrix<f64, N, N>) {
        let Some(sign) = bordered_sign(self.kind) else {
            return;
        };
        if let Some((mut b, mut c)) = null_vectors(&shifted(mono, sign)) {
            if let Some((b0, c0)) = &self.border {
                if b.dot(b0) < 0.0 {
                    b = -b;
                }
                if c.dot(c0) < 0.0 {
                    c = -c;
                }
            }
            self.border = Some((b, c));
        }
    }

    /// The point at arclength `sigma` from `a` along its tangent.
    fn at_arclength(
        &mut self,
        a: &Node<N>,
        sigma: f64,
        settings: &CurveSettings,
    ) -> Result<Node<N>, String> {
        let t = a.point.tangent.clone();
        let pred = &a.z + &t * sigma;
        let (z, l, _) = self.correct(
            &pred,
            &t,
            settings.tolerance,
            3 * settings.max_iterations,
            settings.floor,
        )?;
        self.node(z, &l, &t, a.point.s + sigma)
    }
}

/// Follows the codimension-one point `start` (a located bifurcation of a
/// period-`n` branch in `p` at `q = q0`) in the plane: the curve of such
/// points through it, in the direction of increasing `q` when `direction
/// > 0` (increasing `p` where the curve starts tangent to `q = q0`), until
/// it leaves the box, spends `max_steps` points, closes, or the corrector
/// fails at `ds_min`.
pub fn follow_curve<F: PlaneFamily<N>, const N: usize>(
    family: &F,
    start: &Bifurcation<N>,
    q0: f64,
    n: usize,
    direction: f64,
    settings: &CurveSettings,
) -> Result<Curve<N>, ContinuationError> {
    let fail = |message: String| ContinuationError::Start {
        p: start.p,
        period: n,
        message,
    };
    family
        .system(start.p, q0)
        .map_err(|e| ContinuationError::Parameter {
            p: start.p,
            message: e.to_string(),
        })?;
    let mut pb = Plane {
        family,
        n,
        kind: start.kind,
        sp: settings.p_scale,
        sq: settings.q_scale,
        steps: 0,
        border: None,
    };
    let steps = family.steps(start.p, q0);
    let (_, mono) = pb.monodromy(&start.x, start.p, q0, steps).map_err(fail)?;
    pb.refresh_border(&mono);
    // Correct at fixed q (the constraint along the q axis).
    let mut axis = DVector::<f64>::zeros(N + 2);
    axis[N + 1] = 1.0;
    let z0 = pb.pack(&start.x, start.p, q0);
    let (z, l, _) = pb
        .correct(
            &z0,
            &axis,
            settings.tolerance,
            4 * settings.max_iterations,
            settings.floor,
        )
        .map_err(fail)?;
    pb.refresh_border(&l.monodromy);
    // The curve's sense: along q, or along p where it is tangent to q = q0.
    let sense = direction.signum();
    let mut reference = DVector::<f64>::zeros(N + 2);
    reference[N + 1] = sense;
    let probe = Plane::<F, N>::tangent(&l, &reference);
    if probe.as_ref().is_none_or(|t| t[N + 1].abs() < 1e-6) {
        reference[N + 1] = 0.0;
        reference[N] = sense;
    }
    let first = pb.node(z, &l, &reference, 0.0).map_err(fail)?;
    Ok(run(&mut pb, first, settings))
}

fn run<F: PlaneFamily<N>, const N: usize>(
    pb: &mut Plane<'_, F, N>,
    start: Node<N>,
    settings: &CurveSettings,
) -> Curve<N> {
    let bounds = |r: (f64, f64)| (r.0.min(r.1), r.0.max(r.1));
    let (plo, phi) = bounds(settings.p_range);
    let (qlo, qhi) = bounds(settings.q_range);
    let mut cur = start;
    let mut points = vec![];
    let mut special = vec![];
    let mut warnings = vec![];
    let mut ds = settings.ds;
    let z_start = cur.z.clone();
    let mut far: f64 = 0.0;
    let end = loop {
        if points.len() + 1 >= settings.max_steps {
            points.push(cur.point.clone());
            break CurveEnd::MaxSteps;
        }
        let t = cur.point.tangent.clone();
        let pred = &cur.z + &t * ds;
        let attempt = pb
            .correct(
                &pred,
                &t,
                settings.tolerance,
                settings.max_iterations,
                settings.floor,
            )
            .and_then(|(z, l, it)| {
                let next = pb.node(z, &l, &t, cur.point.s + ds)?;
                if next.point.tangent.dot(&t) < 0.9 {
                    return Err(format!(
                        "the tangent turned by {:.0} deg",
                        next.point
                            .tangent
                            .dot(&t)
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees()
                    ));
                }
                Ok((next, l.monodromy, it))
            });
        match attempt {
            Ok((next, mono, it)) => {
                let index = points.len();
                special.extend(pb.detect(&cur, &next, index, settings, &mut warnings));
                pb.refresh_border(&mono);
                points.push(cur.point.clone());
                cur = next;
                let (p, q) = (cur.point.p, cur.point.q);
                far = far.max((&cur.z - &z_start).norm());
                if far > 4.0 * ds && (&cur.z - &z_start).norm() < 0.5 * ds {
                    points.push(cur.point.clone());
                    break CurveEnd::ClosedLoop;
                }
                let outside =
                    |v: f64, lo: f64, hi: f64| (v < lo).then_some(lo).or((v > hi).then_some(hi));
                let left = outside(p, plo, phi)
                    .map(|at| ("first", at))
                    .or(outside(q, qlo, qhi).map(|at| ("second", at)));
                if let Some((parameter, at)) = left {
                    points.push(cur.point.clone());
                    special.retain(|c: &Codim2<N>| {
                        (plo..=phi).contains(&c.p) && (qlo..=qhi).contains(&c.q)
                    });
                    break CurveEnd::LeftBox {
                        parameter: parameter.into(),
                        at,
                    };
                }
                if it <= 2 {
                    ds = (ds * 1.5).min(settings.ds_max);
                } else if it >= 5 {
                    ds *= 0.6;
                }
            }
            Err(message) => {
                ds *= 0.5;
                if ds < settings.ds_min {
                    points.push(cur.point.clone());
                    break CurveEnd::CorrectorFailed { message };
                }
            }
        }
    };
    Curve {
        kind: pb.kind,
        period: pb.n,
        points,
        special,
        end,
        rk4_steps: pb.steps,
        warnings,
    }
}

#[cfg(test)]
mod tests;
