//! # Continuation of periodic orbits with located, typed bifurcations
//!
//! Owns pseudo-arclength continuation of the fixed points of the
//! stroboscopic map `P^n(x; p)` of any periodically forced [`OdeSystem`] in
//! one parameter `p`, for a [`Family`] of systems, and the detection and
//! location of the bifurcations met on the way:
//! * **fold** (saddle-node, turning point): the parameter component of the
//!   branch tangent changes sign (a real multiplier passes +1);
//! * **period doubling**: `det(M + I)` changes sign (a real multiplier passes
//!   −1); [`switch_to_doubled`] starts the period-2n branch from it;
//! * **Neimark–Sacker**: a complex pair passes `|mu| = 1` (the count of
//!   complex multipliers outside the unit circle changes), with its rotation
//!   number `arg(mu) / 2 pi`;
//! * **grazing**: the extreme value of a switching function over the orbit
//!   (the orbit's minimum or maximum of `s_i`) passes 0 — for the gear pair
//!   the orbit starts or stops losing contact (`Delta - 1`) or hitting the
//!   back flank (`Delta + 1`); the orbit's segment structure changes and the
//!   continuation goes on across it.
//!
//! Each is located by the Illinois (regula falsi) method on its test
//! function along the arclength between the two branch points that bracket
//! it, every trial point corrected onto the branch, to a set tolerance in
//! the parameter. A branch ends when it leaves the parameter range, when the
//! step budget is spent, or when the corrector fails at the smallest step
//! (with the reason).
//!
//! The derivative `dP^n/dp` is a central difference of two maps (the
//! corrector converges to an exact point of the branch whatever the
//! accuracy of this column; it only affects the rate). The monodromy comes
//! from the variational equation ([`StrobeMap::map_with_jacobian`]).
//!
//! ## References
//! * H. B. Keller, "Numerical solution of bifurcation and nonlinear
//!   eigenvalue problems" (1977): pseudo-arclength continuation.
//! * Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.
//!   (Springer, 2004), ch. 10: test functions for codimension-one
//!   bifurcations of maps.
//! * R. Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed.
//!   (Springer, 2010), ch. 4 and 7: step control, branch switching.
//! * M. di Bernardo et al., *Piecewise-smooth Dynamical Systems* (Springer,
//!   2008), ch. 8: grazing bifurcations of periodic orbits.

pub mod curve;
mod detect;

pub use curve::{
    follow_curve, AtSecond, Codim2, Codim2Kind, Curve, CurveEnd, CurvePoint, CurveSettings,
    ModelCurve, PlaneFamily,
};
pub use detect::switch_extrema;
use detect::Found;

use crate::ode::{OdeSystem, State};
use crate::shooting::{Floquet, StrobeMap};
use nalgebra::{DMatrix, DVector, SMatrix};
use serde::{Deserialize, Serialize};

/// A one-parameter family of periodically forced systems.
pub trait Family<const N: usize>: Sync {
    /// The system type.
    type System: OdeSystem<N>;
    /// Why a parameter value is not admissible (its text is the reason
    /// branch ends and [`ContinuationError`]s give).
    type Error: std::fmt::Display;
    /// The system at parameter value `p` (an error names why `p` is not
    /// admissible).
    fn system(&self, p: f64) -> Result<Self::System, Self::Error>;
    /// The forcing period at `p` (the section interval).
    fn period(&self, p: f64) -> f64;
    /// RK4 steps per period to use at `p`.
    fn steps(&self, p: f64) -> usize;
}

/// Settings of [`continue_branch`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSettings {
    /// Parameter range `[from, to]` (either order): the branch ends when it
    /// leaves it.
    pub range: (f64, f64),
    /// First arclength step.
    pub ds: f64,
    /// Smallest step before the branch is declared ended.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most branch points.
    pub max_steps: usize,
    /// Scale of the parameter in the arclength norm: the arclength is
    /// measured in `(x, p / param_scale)`.
    pub param_scale: f64,
    /// Corrector residual `max |P^n(x) - x|` (state units).
    pub tolerance: f64,
    /// Most corrector iterations per step.
    pub max_iterations: usize,
    /// Tolerance of the located bifurcations in the parameter.
    pub locate_tolerance: f64,
    /// Corrector residual accepted at a location trial where Newton stalls
    /// (state units): the fixed-step map's own jump at a grazing orbit (see
    /// the corrector). Branch points themselves always meet `tolerance`.
    #[serde(default = "default_locate_floor")]
    pub locate_floor: f64,
}

impl ContinuationSettings {
    /// Defaults for a range: first step 1/500 of its width (in the scaled
    /// norm), at most 1/100 — small enough that two bifurcations close
    /// together (a test function changing sign twice in one step would go
    /// unseen) are resolved on the seed pair — at least 1e-7 of it.
    pub fn for_range(from: f64, to: f64) -> Self {
        let w = (to - from).abs().max(1e-300);
        Self {
            range: (from, to),
            ds: 0.002,
            ds_min: 1e-7,
            ds_max: 0.01,
            max_steps: 2000,
            param_scale: w,
            tolerance: 1e-10,
            max_iterations: 8,
            locate_tolerance: 1e-8,
            locate_floor: default_locate_floor(),
        }
    }
}

fn default_locate_floor() -> f64 {
    1e-6
}

/// One point of a branch of a system of dimension `N`.
pub type BranchPoint<const N: usize> = BranchPointOf<State<N>>;

/// One point of a branch, its state of type `X` ([`BranchPoint`] in the
/// generic core; plain vectors above the model seam, [`ModelBranch`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPointOf<X> {
    /// Parameter value.
    pub p: f64,
    /// The fixed point of `P^n` at the section.
    pub x: X,
    /// Arclength from the branch start (scaled norm).
    pub s: f64,
    /// Floquet multipliers.
    pub floquet: Floquet,
    /// Per switching function, the orbit's `[min, max]` of `s_i`.
    pub extrema: Vec<[f64; 2]>,
    /// Unit tangent in the scaled coordinates `(x, p / param_scale)`.
    tangent: DVector<f64>,
}

impl<X> BranchPointOf<X> {
    /// Whether the orbit is stable (every multiplier inside the unit circle).
    pub fn stable(&self) -> bool {
        self.floquet.is_stable()
    }
}

/// The type of a located bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "type")]
pub enum BifurcationKind {
    /// A turning point in the parameter (a real multiplier at +1).
    Fold,
    /// A real multiplier at −1.
    PeriodDoubling,
    /// A complex pair on the unit circle.
    NeimarkSacker {
        /// `arg(mu) / (2 pi)` of the critical pair, in (0, 1/2).
        rotation: f64,
    },
    /// The orbit's extreme value of switching function `switch` reaches 0.
    Grazing {
        /// The switching function.
        switch: usize,
        /// Whether it is the orbit's minimum (else its maximum) of `s_i`.
        minimum: bool,
    },
}

impl BifurcationKind {
    /// A short name: `fold`, `period-doubling`, `neimark-sacker`, `grazing`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Fold => "fold",
            Self::PeriodDoubling => "period-doubling",
            Self::NeimarkSacker { .. } => "neimark-sacker",
            Self::Grazing { .. } => "grazing",
        }
    }
}

/// A located bifurcation of a system of dimension `N`.
pub type Bifurcation<const N: usize> = BifurcationOf<State<N>>;

/// A located bifurcation, its states of type `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationOf<X> {
    /// Its type.
    pub kind: BifurcationKind,
    /// Parameter value.
    pub p: f64,
    /// The orbit's section point there.
    pub x: X,
    /// Multipliers there.
    pub floquet: Floquet,
    /// The critical eigenvector (period doubling: the eigenvector of −1).
    pub eigenvector: Option<X>,
    /// Index of the branch point before it.
    pub after_point: usize,
    /// Parameter bracket `|p_hi - p_lo|` when location stopped.
    pub bracket: f64,
    /// Whether it was located (else `p` is the middle of the two branch
    /// points that bracket it, `bracket` their distance, and `x` and
    /// `floquet` those of the first: a regime change is never dropped).
    pub located: bool,
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum BranchEnd {
    /// The parameter left the range.
    LeftRange {
        /// The range end it passed.
        at: f64,
    },
    /// The step budget is spent.
    MaxSteps,
    /// The branch came back to its start (a closed curve, e.g. an isola).
    ClosedLoop,
    /// A doubled branch met its period-`n` branch again (at the period
    /// doubling that ends it).
    Merged {
        /// Parameter value of the branch point nearest the meeting (within
        /// one step; [`crate::continuation`] callers that know the parent
        /// snap it to the parent's located period doubling).
        at: f64,
    },
    /// The corrector failed at the smallest step.
    CorrectorFailed {
        /// Why.
        message: String,
    },
}

impl std::fmt::Display for BranchEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LeftRange { at } => write!(f, "left the range at {at}"),
            Self::MaxSteps => write!(f, "step budget spent"),
            Self::ClosedLoop => write!(f, "closed loop (back at its start)"),
            Self::Merged { at } => write!(f, "merged with the period-n branch at {at}"),
            Self::CorrectorFailed { message } => write!(f, "corrector failed: {message}"),
        }
    }
}

/// A continued branch of period-`period` orbits of a system of dimension
/// `N`.
pub type Branch<const N: usize> = BranchOf<State<N>>;

/// A continued branch of a model known at run time (the erased seam's,
/// [`crate::study::case_model::DynFamily`]): its states as plain vectors.
pub type ModelBranch = BranchOf<DVector<f64>>;

/// A bifurcation of a [`ModelBranch`].
pub type ModelBifurcation = BifurcationOf<DVector<f64>>;

/// A continued branch of period-`period` orbits, its states of type `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchOf<X> {
    /// Period n (forcing periods).
    pub period: usize,
    /// Points in arclength order.
    pub points: Vec<BranchPointOf<X>>,
    /// Located bifurcations, in arclength order.
    pub bifurcations: Vec<BifurcationOf<X>>,
    /// Why it ended.
    pub end: BranchEnd,
    /// RK4 steps spent (all map evaluations).
    pub rk4_steps: u64,
    /// Bifurcations detected but not located (with the reason).
    pub warnings: Vec<String>,
}

fn plain<const N: usize>(x: &State<N>) -> DVector<f64> {
    DVector::from_column_slice(x.as_slice())
}

impl<const N: usize> Bifurcation<N> {
    /// The bifurcation with its states as plain vectors.
    pub fn erase(&self) -> ModelBifurcation {
        BifurcationOf {
            kind: self.kind,
            p: self.p,
            x: plain(&self.x),
            floquet: self.floquet.clone(),
            eigenvector: self.eigenvector.as_ref().map(plain),
            after_point: self.after_point,
            bracket: self.bracket,
            located: self.located,
        }
    }
}

impl ModelBifurcation {
    /// The bifurcation of a system of dimension `N` (None when its states
    /// have another length).
    pub fn typed<const N: usize>(&self) -> Option<Bifurcation<N>> {
        let s =
            |x: &DVector<f64>| (x.len() == N).then(|| State::<N>::from_column_slice(x.as_slice()));
        Some(BifurcationOf {
            kind: self.kind,
            p: self.p,
            x: s(&self.x)?,
            floquet: self.floquet.clone(),
            eigenvector: match &self.eigenvector {
                Some(e) => Some(s(e)?),
                None => None,
            },
            after_point: self.after_point,
            bracket: self.bracket,
            located: self.located,
        })
    }
}

impl<const N: usize> Branch<N> {
    /// The branch with its states as plain vectors.
    pub fn erase(self) -> ModelBranch {
        BranchOf {
            period: self.period,
            points: self
                .points
                .into_iter()
                .map(|q| BranchPointOf {
                    p: q.p,
                    x: plain(&q.x),
                    s: q.s,
                    floquet: q.floquet,
                    extrema: q.extrema,
                    tangent: q.tangent,
                })
                .collect(),
            bifurcations: self.bifurcations.iter().map(Bifurcation::erase).collect(),
            end: self.end,
            rk4_steps: self.rk4_steps,
            warnings: self.warnings,
        }
    }
}

/// Why a branch could not be started.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// The family refused the parameter.
    #[error("parameter {p}: {message}")]
    Parameter {
        /// Parameter value.
        p: f64,
        /// Why.
        message: String,
    },
    /// The starting orbit was not found.
    #[error("no period-{period} orbit at the start {p}: {message}")]
    Start {
        /// Parameter.
        p: f64,
        /// Period.
        period: usize,
        /// Why.
        message: String,
    },
}

/// Evaluations of `G(x, p) = P^n(x; p) - x` and its derivatives.
struct Problem<'f, F: Family<N>, const N: usize> {
    family: &'f F,
    n: usize,
    scale: f64,
    steps: u64,
    warnings: Vec<String>,
    /// For a doubled branch, the period of its parent.
    half: Option<usize>,
}

/// `G`, `dG/dx = M - I`, `dG/dp` (per unit scaled parameter) and `M`.
#[derive(Clone)]
struct Linearised<const N: usize> {
    g: State<N>,
    gx: SMatrix<f64, N, N>,
    gq: State<N>,
    monodromy: SMatrix<f64, N, N>,
}

impl<F: Family<N>, const N: usize> Problem<'_, F, N> {
    fn system(&self, p: f64) -> Result<F::System, String> {
        self.family.system(p).map_err(|e| e.to_string())
    }

    /// `P^periods(x; p)`.
    fn map(
        &mut self,
        x: &State<N>,
        p: f64,
        steps: usize,
        periods: usize,
    ) -> Result<State<N>, String> {
        let sys = self.system(p)?;
        let mut m =
            StrobeMap::new(&sys, 0.0, self.family.period(p), steps).map_err(|e| e.to_string())?;
        let r = m.map(x, periods).map_err(|e| e.to_string());
        self.steps += m.steps();
        r
    }

    fn linearise(&mut self, x: &State<N>, p: f64) -> Result<Linearised<N>, String> {
        let steps = self.family.steps(p);
        let sys = self.system(p)?;
        let mut m =
            StrobeMap::new(&sys, 0.0, self.family.period(p), steps).map_err(|e| e.to_string())?;
        let (px, mono) = m.map_with_jacobian(x, self.n).map_err(|e| e.to_string())?;
        self.steps += m.steps();
        // Central difference in p with the same step count on both sides,
        // so the discretisation is the same smooth map.
        let h = 1e-6 * self.scale.max(p.abs() * 1e-3);
        let plus = self.map(x, p + h, steps, self.n)?;
        let minus = self.map(x, p - h, steps, self.n)?;
        let gp = (plus - minus) / (2.0 * h);
        Ok(Linearised {
            g: px - x,
            gx: mono - SMatrix::<f64, N, N>::identity(),
            gq: gp * self.scale,
            monodromy: mono,
        })
    }

    /// The extended Jacobian `[G_x | G_q]` (N x N+1).
    fn jacobian(l: &Linearised<N>) -> DMatrix<f64> {
        let mut j = DMatrix::<f64>::zeros(N, N + 1);
        for r in 0..N {
            for c in 0..N {
                j[(r, c)] = l.gx[(r, c)];
            }
            j[(r, N)] = l.gq[r];
        }
        j
    }

    fn pack(&self, x: &State<N>, p: f64) -> DVector<f64> {
        let mut z = DVector::<f64>::zeros(N + 1);
        z.rows_mut(0, N).copy_from(x);
        z[N] = p / self.scale;
        z
    }

    fn unpack(&self, z: &DVector<f64>) -> (State<N>, f64) {
        (
            State::<N>::from_iterator(z.rows(0, N).iter().copied()),
            z[N] * self.scale,
        )
    }

    /// The unit tangent of the branch at a linearisation, oriented along
    /// `reference`.
    fn tangent(l: &Linearised<N>, reference: &DVector<f64>) -> Option<DVector<f64>> {
        let j = Self::jacobian(l);
        let mut a = DMatrix::<f64>::zeros(N + 1, N + 1);
        a.rows_mut(0, N).copy_from(&j);
        a.row_mut(N).copy_from(&reference.transpose());
        let mut rhs = DVector::<f64>::zeros(N + 1);
        rhs[N] = 1.0;
        let t = a.lu().solve(&rhs)?;
        let norm = t.norm();
        (norm.is_finite() && norm > 0.0).then(|| t / norm)
    }

    /// Newton's method on `G = 0` with the constraint
    /// `t . (z - z_pred) = 0`; the converged point, its linearisation and
    /// the iterations used.
    ///
    /// `floor` is the residual accepted when Newton stalls (0 accepts none):
    /// at a grazing orbit the fixed-step map is discontinuous by the
    /// contact a step-end sign test sees on one side and misses on the other
    /// (a dip shorter than one step), so Newton cycles between the two sides
    /// at a residual of that jump's size, however small the tolerance. The
    /// best iterate is kept; its test-function value is continuous (the
    /// extrema are refined inside each step), which is all location needs.
    fn correct(
        &mut self,
        z_pred: &DVector<f64>,
        t: &DVector<f64>,
        tol: f64,
        max_it: usize,
        floor: f64,
    ) -> Result<(DVector<f64>, Linearised<N>, usize), String> {
        let mut z = z_pred.clone();
        let mut last = f64::INFINITY;
        let mut best: Option<(f64, DVector<f64>, Linearised<N>, usize)> = None;
        for it in 0..=max_it {
            let (x, p) = self.unpack(&z);
            let l = self.linearise(&x, p)?;
            let res = l.g.amax();
            if !res.is_finite() {
                return Err("the map is not finite".into());
            }
            if res <= tol && it > 0 {
                return Ok((z, l, it));
            }
            let stalled = it > 5 && res > 0.95 * last;
            if it > 0 && best.as_ref().is_none_or(|b| res < b.0) {
                best = Some((res, z.clone(), l.clone(), it));
            }
            if it == max_it || stalled {
                if let Some((r, zb, lb, ib)) = best.take() {
                    if r <= floor {
                        return Ok((zb, lb, ib));
                    }
                }
                return Err(if stalled {
                    format!("residual stalls at {res:.3e}")
                } else {
                    format!("residual {res:.3e} after {max_it} iterations (tolerance {tol:.1e})")
                });
            }
            last = res;
            let j = Self::jacobian(&l);
            let mut a = DMatrix::<f64>::zeros(N + 1, N + 1);
            a.rows_mut(0, N).copy_from(&j);
            a.row_mut(N).copy_from(&t.transpose());
            let mut rhs = DVector::<f64>::zeros(N + 1);
            for r in 0..N {
                rhs[r] = -l.g[r];
            }
            rhs[N] = -t.dot(&(&z - z_pred));
            let dz = a
                .lu()
                .solve(&rhs)
                .ok_or_else(|| "singular extended Jacobian".to_string())?;
            if !dz.iter().all(|v| v.is_finite()) {
                return Err("singular extended Jacobian".into());
            }
            z += dz;
        }
        unreachable!("the loop returns")
    }
}

/// Continues the period-`n` orbit through `x0` at `p0` (a guess: it is
/// corrected first) in the direction of increasing parameter when
/// `direction > 0`, until it leaves `settings.range`, spends
/// `settings.max_steps` points, or the corrector fails at `ds_min`.
pub fn continue_branch<F: Family<N>, const N: usize>(
    family: &F,
    x0: &State<N>,
    p0: f64,
    n: usize,
    direction: f64,
    settings: &ContinuationSettings,
) -> Result<Branch<N>, ContinuationError> {
    let mut pb = Problem {
        family,
        n,
        scale: settings.param_scale,
        steps: 0,
        warnings: vec![],
        half: None,
    };
    family
        .system(p0)
        .map_err(|e| ContinuationError::Parameter {
            p: p0,
            message: e.to_string(),
        })?;
    // Start: correct at fixed p (constraint along the parameter axis).
    let mut axis = DVector::<f64>::zeros(N + 1);
    axis[N] = direction.signum();
    let z0 = pb.pack(x0, p0);
    let start = pb
        .correct(
            &z0,
            &axis,
            settings.tolerance,
            4 * settings.max_iterations,
            0.0,
        )
        .and_then(|(z, l, _)| pb.found(z, l, &axis, 0.0))
        .map_err(|message| ContinuationError::Start {
            p: p0,
            period: n,
            message,
        })?;
    Ok(run(&mut pb, start, settings))
}

/// Continues from an already corrected start point.
fn run<F: Family<N>, const N: usize>(
    pb: &mut Problem<'_, F, N>,
    start: Found<N>,
    settings: &ContinuationSettings,
) -> Branch<N> {
    let (lo, hi) = (
        settings.range.0.min(settings.range.1),
        settings.range.0.max(settings.range.1),
    );
    let mut cur = start;
    let mut points = vec![];
    let mut bifurcations = vec![];
    let mut ds = settings.ds;
    let z_start = cur.z.clone();
    let mut far: f64 = 0.0;
    let mut gap_max: f64 = 0.0;
    let mut half_gap: Option<State<N>> = pb.half.and_then(|h| {
        let p = cur.point.p;
        pb.map(&cur.point.x, p, pb.family.steps(p), h)
            .map(|y| y - cur.point.x)
            .ok()
    });
    let end = loop {
        if points.len() + 1 >= settings.max_steps {
            points.push(cur.point.clone());
            break BranchEnd::MaxSteps;
        }
        let t = cur.point.tangent.clone();
        let pred = &cur.z + &t * ds;
        let attempt = pb
            .correct(&pred, &t, settings.tolerance, settings.max_iterations, 0.0)
            .and_then(|(z, l, it)| {
                let f = pb.found(z, l, &t, cur.point.s + ds)?;
                // A sharp turn of the tangent means the corrector jumped
                // (to another branch, or across a kink): refuse.
                if f.point.tangent.dot(&t) < 0.9 {
                    return Err(format!(
                        "the tangent turned by {:.0} deg",
                        f.point.tangent.dot(&t).clamp(-1.0, 1.0).acos().to_degrees()
                    ));
                }
                Ok((f, it))
            });
        match attempt {
            Ok((next, it)) => {
                let index = points.len();
                let found = pb.detect(&cur, &next, index, settings);
                points.push(cur.point.clone());
                // A doubled branch ends where it passes through its parent
                // (the branch point at the parent's period doubling): there
                // the half-period difference w = P^h x - x passes through 0
                // and reverses.
                if let Some(h) = pb.half {
                    let p = next.point.p;
                    let w = pb
                        .map(&next.point.x, p, pb.family.steps(p), h)
                        .map(|y| y - next.point.x)
                        .ok();
                    if let Some(w1) = &w {
                        gap_max = gap_max.max(w1.norm());
                    }
                    if let (Some(w0), Some(w1)) = (&half_gap, &w) {
                        let (a0, a1) = (w0.norm(), w1.norm());
                        // Through zero, w reverses (antiparallel ends) and is
                        // small against its size elsewhere on the branch.
                        if w0.dot(w1) < -0.9 * a0 * a1 && a0.min(a1) < 0.2 * gap_max {
                            // The nearer end: a located root of w would be
                            // ambiguous (the corrector may land on the
                            // parent, where w = 0 too); callers snap this to
                            // the parent's located period doubling.
                            let at = if a0 <= a1 { cur.point.p } else { p };
                            bifurcations.extend(
                                found
                                    .into_iter()
                                    .filter(|b| b.kind != BifurcationKind::Fold),
                            );
                            points.push(next.point);
                            break BranchEnd::Merged { at };
                        }
                    }
                    half_gap = w;
                }
                bifurcations.extend(found);
                let p = next.point.p;
                cur = next;
                far = far.max((&cur.z - &z_start).norm());
                if far > 4.0 * ds && (&cur.z - &z_start).norm() < 0.5 * ds {
                    points.push(cur.point.clone());
                    break BranchEnd::ClosedLoop;
                }
                if p < lo || p > hi {
                    points.push(cur.point.clone());
                    bifurcations.retain(|b: &Bifurcation<N>| b.p >= lo && b.p <= hi);
                    break BranchEnd::LeftRange {
                        at: if p < lo { lo } else { hi },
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
                    break BranchEnd::CorrectorFailed { message };
                }
            }
        }
    };
    Branch {
        period: pb.n,
        points,
        bifurcations,
        end,
        rk4_steps: pb.steps,
        warnings: std::mem::take(&mut pb.warnings),
    }
}

/// Starts the period-`2n` branch at a period doubling of a period-`n`
/// branch: the point of `P^2n = x` at distance `offset` (max-norm) from the
/// period-`n` orbit along the critical eigenvector, and continues it in
/// both directions. Fails when the corrector falls back onto the period-`n`
/// orbit.
pub fn switch_to_doubled<F: Family<N>, const N: usize>(
    family: &F,
    bif: &Bifurcation<N>,
    n: usize,
    offset: f64,
    settings: &ContinuationSettings,
) -> Result<Branch<N>, ContinuationError> {
    let fail = |message: String| ContinuationError::Start {
        p: bif.p,
        period: 2 * n,
        message,
    };
    let v = bif
        .eigenvector
        .ok_or_else(|| fail("no eigenvector of -1".into()))?;
    let mut pb = Problem {
        family,
        n: 2 * n,
        scale: settings.param_scale,
        steps: 0,
        warnings: vec![],
        half: Some(n),
    };
    // The constraint v . (x - x_pd) = offset |v|^2 picks the doubled orbit
    // off the period-n one (which satisfies P^2n = x too).
    let mut t = DVector::<f64>::zeros(N + 1);
    t.rows_mut(0, N).copy_from(&v);
    let norm = t.norm();
    let t = t / norm;
    let z_pd = pb.pack(&bif.x, bif.p);
    let pred = &z_pd + &t * (offset * norm);
    let (z, _, _) = pb
        .correct(
            &pred,
            &t,
            settings.tolerance,
            4 * settings.max_iterations,
            0.0,
        )
        .map_err(fail)?;
    let (x, p) = pb.unpack(&z);
    // Not the period-n orbit: P^n(x) differs from x.
    let sys = family.system(p).map_err(|e| fail(e.to_string()))?;
    let mut half = StrobeMap::new(&sys, 0.0, family.period(p), family.steps(p))
        .map_err(|e| fail(e.to_string()))?;
    let pn = half.map(&x, n).map_err(|e| fail(e.to_string()))?;
    if (pn - x).amax() < 1e3 * settings.tolerance {
        return Err(fail(
            "the corrector fell back onto the period-n orbit".into(),
        ));
    }
    // Continue away from the period-n orbit (along +v): the other way
    // leads back to the branch point, and the orbit through x_pd - offset v
    // is the same doubled orbit shifted by n periods.
    let l = pb.linearise(&x, p).map_err(fail)?;
    let first = pb.found(z, l, &t, 0.0).map_err(fail)?;
    Ok(run(&mut pb, first, settings))
}
