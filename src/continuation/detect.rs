//! The bifurcations between two branch points: their test functions
//! (fold, period doubling, Neimark–Sacker, grazing from the orbit's
//! switching-function extrema), the detection of a sign change and its
//! location by the Illinois method along the arclength.

use super::{
    Bifurcation, BifurcationKind, BranchPoint, ContinuationSettings, Family, Linearised, Problem,
};
use crate::integrate::{hermite, hermite_critical, Rk4Events, StepOutcome};
use crate::ode::{OdeSystem, State};
use crate::shooting::Floquet;
use nalgebra::{DMatrix, DVector, SMatrix};

/// Per switching function, the `[min, max]` of `s_i` over the orbit of `n`
/// periods from `x`, refined inside each step by the cubic Hermite model of
/// `s_i` from its values and rates at the step ends (4th-order accurate,
/// like the steps themselves).
pub fn switch_extrema<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    period: f64,
    steps: usize,
    x: &State<N>,
    n: usize,
) -> Result<Vec<[f64; 2]>, String> {
    let k = sys.num_switches();
    if k == 0 {
        return Ok(vec![]);
    }
    let mut it = Rk4Events::<S, N>::new(sys, 0.0, *x, period, steps).map_err(|e| e.to_string())?;
    let value = |it: &Rk4Events<S, N>, i: usize| {
        let f = it.last_forcing();
        let x = it.state();
        (
            sys.switch(i, f, x),
            sys.switch_rate(i, f, x).unwrap_or(f64::NAN),
        )
    };
    let mut prev: Vec<(f64, f64)> = (0..k).map(|i| value(&it, i)).collect();
    let mut out: Vec<[f64; 2]> = prev.iter().map(|&(s, _)| [s, s]).collect();
    let mut done = 0;
    while done < n {
        let outcome = it.step::<false>();
        let h = it.last_step();
        for i in 0..k {
            let (s1, r1) = value(&it, i);
            let (s0, r0) = prev[i];
            let mut lo = s1.min(out[i][0]);
            let mut hi = s1.max(out[i][1]);
            if r0.is_finite() && r1.is_finite() && h > 0.0 {
                for t in hermite_critical(s0, h * r0, s1, h * r1) {
                    if t.is_finite() {
                        let v = hermite(s0, h * r0, s1, h * r1, t);
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
            }
            out[i] = [lo, hi];
            prev[i] = (s1, r1);
        }
        if !it.state().iter().all(|v| v.is_finite()) {
            return Err("the orbit is not finite".into());
        }
        if outcome == StepOutcome::SectionReached {
            done += 1;
        }
    }
    Ok(out)
}

/// The test functions of one branch point.
#[derive(Debug, Clone, Copy)]
enum Test {
    Fold,
    PeriodDoubling,
    NeimarkSacker,
    Grazing(usize, bool),
}

fn complex_outside(f: &Floquet) -> usize {
    f.multipliers
        .iter()
        .filter(|m| m[1].abs() > 1e-9 && m[0].hypot(m[1]) > 1.0)
        .count()
}

/// `|mu| - 1` of the complex multiplier nearest the unit circle.
fn ns_value(f: &Floquet) -> f64 {
    f.multipliers
        .iter()
        .filter(|m| m[1].abs() > 1e-9)
        .map(|m| m[0].hypot(m[1]) - 1.0)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(f64::NAN)
}

fn det<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    DMatrix::from_iterator(N, N, m.iter().copied())
        .lu()
        .determinant()
}

impl Test {
    fn value<const N: usize>(&self, pt: &BranchPoint<N>, mono: &SMatrix<f64, N, N>) -> f64 {
        match *self {
            Test::Fold => pt.tangent[N],
            Test::PeriodDoubling => det(&(mono + SMatrix::<f64, N, N>::identity())),
            Test::NeimarkSacker => ns_value(&pt.floquet),
            Test::Grazing(i, min) => pt.extrema[i][if min { 0 } else { 1 }],
        }
    }

    fn kind<const N: usize>(&self, pt: &BranchPoint<N>) -> BifurcationKind {
        match *self {
            Test::Fold => BifurcationKind::Fold,
            Test::PeriodDoubling => BifurcationKind::PeriodDoubling,
            Test::NeimarkSacker => {
                let m = pt
                    .floquet
                    .multipliers
                    .iter()
                    .filter(|m| m[1].abs() > 1e-9)
                    .min_by(|a, b| {
                        (a[0].hypot(a[1]) - 1.0)
                            .abs()
                            .total_cmp(&(b[0].hypot(b[1]) - 1.0).abs())
                    })
                    .copied()
                    .unwrap_or([1.0, 0.0]);
                BifurcationKind::NeimarkSacker {
                    rotation: m[1].atan2(m[0]).abs() / (2.0 * std::f64::consts::PI),
                }
            }
            Test::Grazing(switch, minimum) => BifurcationKind::Grazing { switch, minimum },
        }
    }
}

/// A branch point with its monodromy (kept while continuing).
pub(super) struct Found<const N: usize> {
    pub(super) point: BranchPoint<N>,
    pub(super) z: DVector<f64>,
    pub(super) monodromy: SMatrix<f64, N, N>,
}

impl<F: Family<N>, const N: usize> Problem<'_, F, N> {
    /// A branch point from a converged linearisation.
    pub(super) fn found(
        &mut self,
        z: DVector<f64>,
        l: Linearised<N>,
        reference: &DVector<f64>,
        s: f64,
    ) -> Result<Found<N>, String> {
        let (x, p) = self.unpack(&z);
        let tangent = Self::tangent(&l, reference).ok_or("no tangent (singular)")?;
        let period = self.family.period(p);
        let sys = self.system(p)?;
        let extrema = switch_extrema(&sys, period, self.family.steps(p), &x, self.n)?;
        Ok(Found {
            point: BranchPoint {
                p,
                x,
                s,
                floquet: Floquet::of(&l.monodromy, self.n as f64 * period),
                extrema,
                tangent,
            },
            z,
            monodromy: l.monodromy,
        })
    }

    /// The point at arclength `sigma` from `a` along `a`'s tangent,
    /// corrected onto the branch.
    fn at_arclength(
        &mut self,
        a: &Found<N>,
        sigma: f64,
        tol: f64,
        max_it: usize,
        floor: f64,
    ) -> Result<Found<N>, String> {
        let t = a.point.tangent.clone();
        let pred = &a.z + &t * sigma;
        let (z, l, _) = self.correct(&pred, &t, tol, max_it, floor)?;
        self.found(z, l, &t, a.point.s + sigma)
    }

    /// Locates the zero of `test` between `a` and `b` (opposite signs) by
    /// the Illinois method in the arclength along `a`'s tangent.
    fn locate(
        &mut self,
        value: &mut dyn FnMut(&mut Self, &Found<N>) -> f64,
        a: &Found<N>,
        b: &Found<N>,
        settings: &ContinuationSettings,
    ) -> Result<(Found<N>, f64), String> {
        let (mut s0, mut f0) = (0.0, value(self, a));
        let mut s1 = a.point.tangent.dot(&(&b.z - &a.z));
        let mut f1 = value(self, b);
        let (mut p0, mut p1) = (a.point.p, b.point.p);
        let mut best: Option<Found<N>> = None;
        let mut side = 0i8;
        for _ in 0..60 {
            // |dp/ds| <= param_scale (unit tangent in the scaled norm), so
            // this arclength bracket bounds the error in p, also where p is
            // flat in s (folds, branch points).
            if (s1 - s0).abs() * self.scale <= settings.locate_tolerance && best.is_some() {
                break;
            }
            let mut s = if (f1 - f0).abs() > 0.0 {
                s1 - f1 * (s1 - s0) / (f1 - f0)
            } else {
                0.5 * (s0 + s1)
            };
            if !(s.is_finite() && (s - s0) * (s - s1) <= 0.0) {
                s = 0.5 * (s0 + s1);
            }
            let c = self.at_arclength(
                a,
                s,
                settings.tolerance,
                3 * settings.max_iterations,
                settings.locate_floor,
            )?;
            let fc = value(self, &c);
            let pc = c.point.p;
            if fc == 0.0 {
                return Ok((c, 0.0));
            }
            if (fc > 0.0) == (f1 > 0.0) {
                s1 = s;
                f1 = fc;
                p1 = pc;
                if side == 1 {
                    f0 *= 0.5;
                }
                side = 1;
            } else {
                s0 = s;
                f0 = fc;
                p0 = pc;
                if side == -1 {
                    f1 *= 0.5;
                }
                side = -1;
            }
            best = Some(c);
        }
        let c = best.ok_or("no point in the bracket")?;
        let _ = (p0, p1);
        Ok((c, (s1 - s0).abs() * self.scale))
    }

    fn tests(&self, k: usize) -> Vec<Test> {
        let mut t = vec![Test::Fold, Test::PeriodDoubling];
        for i in 0..k {
            t.push(Test::Grazing(i, true));
            t.push(Test::Grazing(i, false));
        }
        t
    }

    /// The bifurcations between consecutive branch points `a` and `b`.
    pub(super) fn detect(
        &mut self,
        a: &Found<N>,
        b: &Found<N>,
        index: usize,
        settings: &ContinuationSettings,
    ) -> Vec<Bifurcation<N>> {
        let mut out = vec![];
        let mut tests = self.tests(a.point.extrema.len());
        if complex_outside(&a.point.floquet) != complex_outside(&b.point.floquet) {
            tests.push(Test::NeimarkSacker);
        }
        for test in tests {
            let va = test.value(&a.point, &a.monodromy);
            let vb = test.value(&b.point, &b.monodromy);
            let crossed = match test {
                Test::NeimarkSacker => va.is_finite() && vb.is_finite() && va * vb < 0.0,
                _ => (va > 0.0) != (vb > 0.0),
            };
            if !crossed {
                continue;
            }
            // Location failures keep the bracket's nearer end.
            let mut value = |_: &mut Self, f: &Found<N>| test.value(&f.point, &f.monodromy);
            let (c, bracket) = match self.locate(&mut value, a, b, settings) {
                Ok(r) => r,
                Err(e) => {
                    self.warnings.push(format!(
                        "a {} between p = {} and {} was not located: {e}",
                        test.kind(&a.point).name(),
                        a.point.p,
                        b.point.p
                    ));
                    out.push(Bifurcation {
                        kind: test.kind(&a.point),
                        p: 0.5 * (a.point.p + b.point.p),
                        x: a.point.x,
                        floquet: a.point.floquet.clone(),
                        eigenvector: None,
                        after_point: index,
                        bracket: (b.point.p - a.point.p).abs(),
                        located: false,
                    });
                    continue;
                }
            };
            let eigenvector = match test {
                Test::PeriodDoubling => minus_one_eigenvector(&c.monodromy),
                _ => None,
            };
            out.push(Bifurcation {
                kind: test.kind(&c.point),
                p: c.point.p,
                x: c.point.x,
                floquet: c.point.floquet.clone(),
                eigenvector,
                after_point: index,
                bracket,
                located: true,
            });
        }
        out.sort_by(|x, y| {
            let sx = (x.p - a.point.p).abs();
            let sy = (y.p - a.point.p).abs();
            sx.total_cmp(&sy)
        });
        out
    }
}

/// The eigenvector of the real multiplier nearest −1 (inverse iteration on
/// `M + I`), normalised to unit max-norm.
fn minus_one_eigenvector<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<State<N>> {
    let a = DMatrix::from_iterator(
        N,
        N,
        (m + SMatrix::<f64, N, N>::identity() * (1.0 + 1e-9))
            .iter()
            .copied(),
    );
    let lu = a.lu();
    let mut v = DVector::<f64>::from_element(N, 1.0);
    for _ in 0..6 {
        let w = lu.solve(&v)?;
        let norm = w.amax();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v = w / norm;
    }
    Some(State::<N>::from_iterator(v.iter().copied()))
}
